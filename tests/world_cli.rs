//! End to end: the `placebench world ...` commands as a user runs them.

use std::process::{Command, Output};

fn placebench(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_placebench"))
        .args(args)
        .output()
        .expect("the placebench binary runs")
}

fn stdout(output: &Output) -> String {
    String::from_utf8_lossy(&output.stdout).into_owned()
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

#[test]
fn help_names_every_command_group() {
    // With no subcommand placebench runs the whole study (see
    // tests/every_recogniser.rs for its parts); --help is the quick check.
    let output = placebench(&["--help"]);
    assert!(output.status.success(), "{}", stderr(&output));
    let text = stdout(&output);
    for group in ["world", "simulate", "study"] {
        assert!(text.contains(group), "{group} missing from:\n{text}");
    }
}

#[test]
fn list_names_every_builtin_first_on_its_line() {
    let output = placebench(&["world", "list"]);
    assert!(output.status.success());
    let text = stdout(&output);
    let generators = ["aliasing", "office"];
    for name in worlds::builtin::names().iter().chain(&generators) {
        assert!(
            text.lines()
                .any(|line| line.split_whitespace().next() == Some(name)),
            "{name} missing from:\n{text}"
        );
    }
}

#[test]
fn show_prints_size_rooms_adjacency_route_length_and_cells() {
    let output = placebench(&["world", "show", "duckett-a"]);
    assert!(output.status.success(), "{}", stderr(&output));
    let text = stdout(&output);
    for part in [
        "size:",
        "rooms (",
        "adjacency (",
        "m a lap",
        "location cells (",
    ] {
        assert!(text.contains(part), "no {part:?} in:\n{text}");
    }
}

#[test]
fn check_exits_zero_for_a_valid_file_and_lists_every_error_otherwise() {
    let dir = std::env::temp_dir().join(format!("placebench-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let good = dir.join("good.toml");
    std::fs::write(&good, worlds::builtin::source("duckett-a").unwrap()).unwrap();
    let output = placebench(&["world", "check", good.to_str().unwrap()]);
    assert!(output.status.success(), "{}", stderr(&output));
    assert!(stdout(&output).contains("is valid"));

    // Two independent mistakes: both are reported, and the exit code is not 0.
    let bad = dir.join("bad.toml");
    let text = r##"
name = "bad"
[[materials]]
name = "paint"
colour = "#808080"
[[walls]]
points = [[0, 0], [4, 0]]
thickness = -0.1
material = "paint"
[[lights]]
name = "lamp"
position = [1, 1, 2]
"##;
    std::fs::write(&bad, text).unwrap();
    let output = placebench(&["world", "check", bad.to_str().unwrap()]);
    assert!(!output.status.success());
    let message = stderr(&output);
    assert!(message.contains("bad.toml"), "{message}");
    assert!(message.contains("no rooms"), "{message}");
    assert!(message.contains("wall 0: thickness is -0.1"), "{message}");

    // A syntax error names file, line and column.
    let broken = dir.join("broken.toml");
    std::fs::write(&broken, "name = \"x\"\nwalls = [\n").unwrap();
    let output = placebench(&["world", "check", broken.to_str().unwrap()]);
    assert!(!output.status.success());
    assert!(
        stderr(&output).contains("broken.toml:2:10: TOML error"),
        "{}",
        stderr(&output)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn schema_command_prints_the_checked_in_schema() {
    let output = placebench(&["world", "schema"]);
    assert!(output.status.success());
    let checked_in = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("schema/world.schema.json"),
    )
    .unwrap();
    assert_eq!(stdout(&output), checked_in);
}

/// Run placebench with its standard output a pipe whose reader is already
/// closed, as `placebench ... | head` leaves it once `head` has its lines.
fn placebench_into_closed_pipe(args: &[&str]) -> Output {
    let (reader, writer) = std::io::pipe().expect("a pipe");
    drop(reader);
    Command::new(env!("CARGO_BIN_EXE_placebench"))
        .args(args)
        .stdout(writer)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("the placebench binary runs")
        .wait_with_output()
        .expect("placebench ends")
}

#[test]
fn a_closed_stdout_ends_every_printing_command_quietly() {
    // `placebench world show NAME | head` panicked on the broken pipe.
    for args in [
        &["world", "show", "ulrich-apartment"][..],
        &["world", "list"],
        &["world", "schema"],
        &["world", "check", "ulrich-apartment"],
        &["scenario", "list"],
        &["scenario", "show", "ulrich-office"],
        &["scenario", "recognisers"],
        &["scenario", "schema"],
    ] {
        let output = placebench_into_closed_pipe(args);
        let err = stderr(&output);
        assert!(
            output.status.success() && err.is_empty(),
            "placebench {} into a closed pipe: {}\n{err}",
            args.join(" "),
            output.status
        );
    }
}
