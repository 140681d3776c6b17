//! `placebench world render` and `placebench world generate`, end to end.

use std::path::PathBuf;
use std::process::{Command, Output};

fn placebench(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_placebench"))
        .args(args)
        .output()
        .expect("the placebench binary runs")
}

/// A fresh directory for one test's files.
fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("placebench-{test}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

fn leftovers(dir: &PathBuf) -> Vec<String> {
    std::fs::read_dir(dir)
        .expect("readable")
        .filter_map(|e| e.ok())
        .filter_map(|e| e.file_name().into_string().ok())
        .filter(|n| n.starts_with('.'))
        .collect()
}

#[test]
fn render_writes_a_png_of_a_builtin_and_of_a_file() {
    let dir = scratch("render");
    let out = dir.join("plan.png");
    let out_text = out.to_str().expect("utf-8 path");
    let output = placebench(&["world", "render", "duckett-a", "--out", out_text]);
    assert!(output.status.success(), "{output:?}");
    let png = std::fs::read(&out).expect("the PNG was written");
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    // Width from the IHDR chunk: bytes 16..20, big-endian.
    let width = u32::from_be_bytes([png[16], png[17], png[18], png[19]]);
    assert!((1000..=1700).contains(&width), "{width}");
    assert!(leftovers(&dir).is_empty(), "no temporary file left");

    let file = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("worlds/duckett-b.toml");
    let output = placebench(&[
        "world",
        "render",
        file.to_str().expect("utf-8 path"),
        "--out",
        out_text,
        "--scale",
        "20",
    ]);
    assert!(output.status.success(), "{output:?}");
    // 16.2 m at 20 px/m is 324 px of plan: the picture is its 640 px minimum.
    let png = std::fs::read(&out).expect("the PNG was written");
    assert_eq!(
        u32::from_be_bytes([png[16], png[17], png[18], png[19]]),
        640
    );
}

#[test]
fn render_refuses_a_bad_scale_and_an_unknown_world() {
    let dir = scratch("render-bad");
    let out = dir.join("plan.png");
    let out_text = out.to_str().expect("utf-8 path");
    let output = placebench(&[
        "world",
        "render",
        "duckett-a",
        "--out",
        out_text,
        "--scale=-2",
    ]);
    assert!(!output.status.success());
    let message = String::from_utf8_lossy(&output.stderr);
    assert!(message.contains("not -2"), "{message}");
    let output = placebench(&["world", "render", "no-such-world", "--out", out_text]);
    assert!(!output.status.success());
    assert!(!out.exists());
}

#[test]
fn generate_writes_worlds_that_check_and_are_seeded() {
    let dir = scratch("generate");
    let first = dir.join("w.toml");
    let second = dir.join("w2.toml");
    for out in [&first, &second] {
        let output = placebench(&[
            "world",
            "generate",
            "aliasing",
            "--rooms",
            "6",
            "--alike",
            "0.8",
            "--seed",
            "3",
            "--out",
            out.to_str().expect("utf-8 path"),
        ]);
        assert!(output.status.success(), "{output:?}");
    }
    let a = std::fs::read_to_string(&first).expect("written");
    assert_eq!(
        a,
        std::fs::read_to_string(&second).expect("written"),
        "same seed, same file"
    );
    assert!(a.contains("name = \"room-6\""));
    let output = placebench(&["world", "check", first.to_str().expect("utf-8 path")]);
    assert!(output.status.success(), "{output:?}");

    let office = dir.join("o.json");
    let output = placebench(&[
        "world",
        "generate",
        "office",
        "--width",
        "40",
        "--depth",
        "20",
        "--seed",
        "1",
        "--out",
        office.to_str().expect("utf-8 path"),
    ]);
    assert!(output.status.success(), "{output:?}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&office).expect("written")).expect("JSON");
    assert_eq!(json["name"], "office-40x20-1");
    assert!(leftovers(&dir).is_empty(), "no temporary file left");
}

#[test]
fn generate_names_a_bad_parameter() {
    let dir = scratch("generate-bad");
    let out = dir.join("w.toml");
    let out_text = out.to_str().expect("utf-8 path");
    let cases: [(&[&str], &str); 5] = [
        (
            &["aliasing", "--rooms", "4", "--alike", "1.5"],
            "--alike 1.5 is outside 0 ..= 1",
        ),
        // A negative number is a value, not a flag.
        (
            &["aliasing", "--rooms", "4", "--alike", "-0.1"],
            "--alike -0.1 is outside 0 ..= 1",
        ),
        (
            &["aliasing", "--rooms", "0", "--alike", "0.5"],
            "--rooms 0: at least 1 room",
        ),
        (
            &["office", "--width", "5", "--depth", "20"],
            "--width 5 is too small for an office floor: at least 8 m",
        ),
        (
            &["office", "--width", "20", "--depth", "-3"],
            "--depth -3 is too small",
        ),
    ];
    for (args, expected) in cases {
        let mut all = vec!["world", "generate"];
        all.extend_from_slice(args);
        all.extend_from_slice(&["--out", out_text]);
        let output = placebench(&all);
        assert!(!output.status.success(), "{args:?}");
        let message = String::from_utf8_lossy(&output.stderr);
        assert!(message.contains(expected), "{args:?}: {message}");
        assert!(!out.exists());
    }
}

/// A world file that validates but whose route the robot cannot drive: a
/// person stands (walking a 1 cm path at 1 cm/s) against the wall the
/// robot follows, and the robot, giving way, makes no progress (stuck).
/// (Until the one doorway rule of `worlds::plan::Doorway::passed_by`, a
/// doorway between twice the following distance and that plus the wall's
/// thickness wide did this; now the follower and the trace agree there.)
fn stuck_world(dir: &std::path::Path) -> PathBuf {
    let path = dir.join("narrow.toml");
    std::fs::write(
        &path,
        r##"
name = "narrow"
[[materials]]
name = "paint"
colour = "#c8c8b4"
[[walls]]
points = [[0, 0], [12, 0], [12, 4], [0, 4]]
closed = true
thickness = 0.15
material = "paint"
[[rooms]]
name = "hall"
polygon = [[0, 0], [12, 0], [12, 4], [0, 4]]
floor = "paint"
ceiling = "paint"
[[people]]
name = "guard"
path = [[6.0, 0.6], [6.0, 0.61]]
looped = false
speed = 0.01
clothing = "#b83b3b"
[[routes]]
kind = "wall_follow"
name = "lap"
start = { position = [3, 0.575], heading_deg = 0 }
side = "right"
distance = 0.5
"##,
    )
    .expect("written");
    path
}

#[test]
fn check_drives_every_route_and_refuses_what_simulate_would_fail_on_with_its_message() {
    let dir = scratch("check-drive");
    let good = placebench(&["world", "check", "duckett-a"]);
    assert!(good.status.success(), "{good:?}");
    let text = String::from_utf8_lossy(&good.stdout);
    assert!(text.contains("route \"perimeter\": 1 lap(s) of"), "{text}");

    let world = stuck_world(&dir);
    let world_text = world.to_str().expect("utf-8 path");
    let check = placebench(&["world", "check", world_text]);
    assert!(!check.status.success(), "{check:?}");
    let check_message = String::from_utf8_lossy(&check.stderr).to_string();
    let out = dir.join("d");
    let simulate = placebench(&[
        "simulate",
        world_text,
        "--out",
        out.to_str().expect("utf-8 path"),
    ]);
    assert!(!simulate.status.success());
    let simulate_message = String::from_utf8_lossy(&simulate.stderr).to_string();
    // The reason simulate gives (after its "simulating world" context) is
    // the reason check gives.
    let reason = simulate_message
        .trim()
        .rsplit_once("simulating world \"narrow\": ")
        .map(|(_, r)| r.to_string())
        .unwrap_or_else(|| panic!("{simulate_message}"));
    assert!(
        check_message.contains(&reason),
        "check: {check_message}\nsimulate: {simulate_message}"
    );
    assert!(!out.exists());
    assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
}

#[test]
fn render_refuses_an_invalid_world_a_non_png_name_and_another_worlds_recording() {
    let dir = scratch("render-refuse");
    let png = dir.join("plan.png");
    let png_text = png.to_str().expect("utf-8 path");
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "name = \"bad\"\n").expect("written");
    let output = placebench(&[
        "world",
        "render",
        bad.to_str().expect("utf-8 path"),
        "--out",
        png_text,
    ]);
    assert!(!output.status.success());
    assert!(
        String::from_utf8_lossy(&output.stderr).contains("no rooms"),
        "{output:?}"
    );
    assert!(!png.exists());

    let jpg = dir.join("plan.jpg");
    let output = placebench(&[
        "world",
        "render",
        "duckett-a",
        "--out",
        jpg.to_str().expect("utf-8 path"),
    ]);
    assert!(!output.status.success());
    assert!(
        String::from_utf8_lossy(&output.stderr).contains("must end in .png"),
        "{output:?}"
    );
    assert!(!jpg.exists());

    // A one-lap recording of duckett-a without sensors, drawn over duckett-b.
    let config = dir.join("config.json");
    std::fs::write(
        &config,
        r#"{"sensors": {"camera": null, "sonar": null, "laser": null}}"#,
    )
    .expect("written");
    let rec = dir.join("a");
    let rec_text = rec.to_str().expect("utf-8 path");
    let output = placebench(&[
        "simulate",
        "duckett-a",
        "--config",
        config.to_str().expect("utf-8 path"),
        "--out",
        rec_text,
    ]);
    assert!(output.status.success(), "{output:?}");
    let output = placebench(&[
        "world",
        "render",
        "duckett-b",
        "--recording",
        rec_text,
        "--out",
        png_text,
    ]);
    assert!(!output.status.success());
    let message = String::from_utf8_lossy(&output.stderr);
    assert!(
        message.contains("made in world \"duckett-a\", not \"duckett-b\""),
        "{message}"
    );
    assert!(!png.exists());
    let output = placebench(&[
        "world",
        "render",
        "duckett-a",
        "--recording",
        rec_text,
        "--out",
        png_text,
    ]);
    assert!(output.status.success(), "{output:?}");
}
