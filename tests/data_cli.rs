//! `placebench eval` and `placebench score` end to end: on a dataset that
//! `placebench simulate` wrote with the scenario's own configuration and
//! seed, `eval` gives the numbers `run` gives; `score` on the responses
//! `eval` wrote for our own recognisers gives them too; bad input is named.

mod common;

use common::{ok, text};
use std::path::{Path, PathBuf};
use std::process::Output;

const SCENARIO: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/eval-duckett.toml");

fn placebench(args: &[&str]) -> Output {
    common::placebench_with(args, &[])
}

fn scratch(test: &str) -> PathBuf {
    common::scratch("data", test)
}

fn results(dir: &Path) -> scenarios::study::StudyResults {
    let text = std::fs::read_to_string(dir.join("results.json")).expect("results.json");
    serde_json::from_str(&text).expect("results read")
}

/// `placebench eval` of the test scenario on `data`, its report into `out`.
fn eval(data: &Path, out: &Path) -> Output {
    placebench(&[
        "eval",
        "--dataset",
        text(data),
        "--scenario",
        SCENARIO,
        "--out",
        text(out),
    ])
}

/// Set the named columns of data row `row` (from 1; the header is row 0)
/// of the CSV file `path`.
fn edit_row(path: &Path, row: usize, columns: &[(&str, &str)]) {
    let table = std::fs::read_to_string(path).expect("readable");
    let mut lines: Vec<String> = table.lines().map(str::to_string).collect();
    let header: Vec<String> = lines[0].split(',').map(str::to_string).collect();
    let mut fields: Vec<String> = lines[row].split(',').map(str::to_string).collect();
    for (name, value) in columns {
        let at = header
            .iter()
            .position(|h| h == name)
            .expect("a column of that name");
        fields[at] = value.to_string();
    }
    lines[row] = fields.join(",");
    std::fs::write(path, lines.join("\n") + "\n").expect("written");
}

/// `placebench export --format vpr-bench` of `data` into `out`, with `extra` arguments.
fn export(data: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "export",
        "--dataset",
        text(data),
        "--format",
        "vpr-bench",
        "--out",
        text(out),
    ];
    args.extend_from_slice(extra);
    placebench(&args)
}

/// Simulate the scenario's recording as the engine makes it for seed 1.
fn dataset(dir: &Path) -> PathBuf {
    dataset_with(dir, scenarios::seeds::recording(1, 0), "data")
}

fn dataset_with(dir: &Path, seed: u64, name: &str) -> PathBuf {
    let loaded = scenarios::check::load(SCENARIO).unwrap_or_else(|e| panic!("{e}"));
    let spec = &loaded.scenario.recordings[0];
    let config = scenarios::recordings::sim_config(spec, seed).expect("a configuration");
    let path = dir.join("config.json");
    std::fs::write(&path, serde_json::to_string(&config).expect("json")).expect("written");
    let data = dir.join(name);
    ok(placebench(&[
        "simulate",
        "duckett-a",
        "--config",
        text(&path),
        "--seed",
        &seed.to_string(),
        "--out",
        text(&data),
    ]));
    data
}

#[test]
fn eval_on_a_simulated_dataset_and_score_on_its_responses_give_the_run_numbers() {
    let dir = scratch("eval");
    let data = dataset(&dir);
    let run_out = dir.join("run");
    ok(placebench(&["run", SCENARIO, "--out", text(&run_out)]));
    let eval_out = dir.join("eval");
    let responses = dir.join("responses");
    ok(placebench(&[
        "eval",
        "--dataset",
        text(&data),
        "--scenario",
        SCENARIO,
        "--out",
        text(&eval_out),
        "--responses-out",
        text(&responses),
    ]));
    let ran = results(&run_out).scenarios.remove(0);
    let evaluated = results(&eval_out).scenarios.remove(0);
    assert_eq!(
        ran.seeds[0].tests[0].test_frames,
        evaluated.seeds[0].tests[0].test_frames
    );
    // The dataset is what eval scores: another seed's dataset scores otherwise.
    let other = dataset_with(&dir, 12345, "other");
    let other_out = dir.join("other-eval");
    ok(placebench(&[
        "eval",
        "--dataset",
        text(&other),
        "--scenario",
        SCENARIO,
        "--out",
        text(&other_out),
    ]));
    let o = results(&other_out).scenarios.remove(0);
    assert_ne!(
        o.seeds[0].tests[0].recognisers[0],
        ran.seeds[0].tests[0].recognisers[0]
    );
    let test = ran.seeds[0].tests[0].name.clone();
    for (a, b) in ran.seeds[0].tests[0]
        .recognisers
        .iter()
        .zip(&evaluated.seeds[0].tests[0].recognisers)
    {
        // Everything but the memory figure, which is the same too, and
        // the calibration record: the whole result.
        assert_eq!(a, b, "{}: eval differs from run", a.label);
    }
    for r in &ran.seeds[0].tests[0].recognisers {
        let file = responses.join(format!(
            "{}-seed1-{}.csv",
            r.label,
            test.replace(
                |c: char| !c.is_ascii_alphanumeric() && c != '-' && c != '.',
                "_"
            )
        ));
        let out = dir.join(format!("score-{}", r.label));
        ok(placebench(&[
            "score",
            "--dataset",
            text(&data),
            "--responses",
            text(&file),
            "--label",
            &r.label,
            "--seed",
            "1",
            "--test",
            &test,
            "--out",
            text(&out),
        ]));
        let scored = results(&out).scenarios.remove(0);
        let s = &scored.seeds[0].tests[0].recognisers[0];
        assert_eq!(
            s.uncertainty_cells, r.uncertainty_cells,
            "{}: U over cells",
            r.label
        );
        assert_eq!(
            s.uncertainty_rooms, r.uncertainty_rooms,
            "{}: U over rooms",
            r.label
        );
        assert_eq!(s.classification, r.classification, "{}: the table", r.label);
        assert_eq!(s.confusion, r.confusion, "{}: the confusion table", r.label);
        assert_eq!(s.responses_used, r.responses_used);
        assert!(out.join("index.html").is_file());
    }
}

#[test]
fn bad_datasets_and_responses_are_named() {
    let dir = scratch("bad");
    let data = dataset(&dir);
    // A response row beyond the dataset.
    let csv = dir.join("r.csv");
    std::fs::write(&csv, "frame,response\n0,1\n100000,2\n").expect("written");
    let output = placebench(&[
        "score",
        "--dataset",
        text(&data),
        "--responses",
        text(&csv),
        "--out",
        text(&dir.join("o")),
    ]);
    let message = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success());
    assert!(
        message.contains("r.csv:3: frame \"100000\" is beyond"),
        "{message}"
    );
    // A damaged frames.csv: the loader names the file and row.
    let frames = data.join("frames.csv");
    edit_row(&frames, 3, &[("x", "nowhere")]);
    let output = eval(&data, &dir.join("o"));
    let message = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success());
    assert!(
        message.contains("frames.csv") && message.contains("nowhere"),
        "{message}"
    );
    // A missing dataset.
    let output = placebench(&[
        "eval",
        "--dataset",
        text(&dir.join("none")),
        "--scenario",
        SCENARIO,
    ]);
    assert!(String::from_utf8_lossy(&output.stderr).contains("none"));
}

/// `placebench export --format vpr-bench`: the references are the first
/// lap's rings, the queries the later laps', as JPEG files numbered from 0;
/// `ground_truth.csv` and `ground_truth_new.npy` hold, for each query, the
/// references within the radius, recomputed here from `frames.csv`'s
/// positions; bad requests are refused, naming what is wrong.
#[test]
fn export_writes_vpr_bench_layout_with_ground_truth_by_distance() {
    let dir = scratch("export");
    let data = dir.join("data");
    ok(placebench(&[
        "simulate",
        "ulrich-apartment",
        "--laps",
        "2",
        "--out",
        text(&data),
    ]));
    let out = dir.join("vpr");
    let printed = ok(export(&data, &out, &["--within", "0.75"]));
    // The frames' positions and laps, read from the dataset's own table.
    let frames = std::fs::read_to_string(data.join("frames.csv")).unwrap();
    let mut lines = frames.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|c| *c == name).unwrap();
    let (x, y, lap) = (col("x"), col("y"), col("lap"));
    let mut refs = Vec::new();
    let mut queries = Vec::new();
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        let p: [f64; 2] = [f[x].parse().unwrap(), f[y].parse().unwrap()];
        if f[lap] == "0" {
            refs.push(p)
        } else {
            queries.push(p)
        }
    }
    assert!(!refs.is_empty() && !queries.is_empty());
    let count = |sub: &str| std::fs::read_dir(out.join(sub)).unwrap().count();
    assert_eq!(count("ref"), refs.len());
    assert_eq!(count("query"), queries.len());
    let last = out
        .join("query")
        .join(format!("{:07}.jpg", queries.len() - 1));
    let jpeg = std::fs::read(&last).unwrap();
    assert_eq!(
        &jpeg[..3],
        &[0xff, 0xd8, 0xff],
        "{} is a JPEG",
        last.display()
    );
    assert!(printed.contains(&format!(
        "{} reference and {} query images",
        refs.len(),
        queries.len()
    )));
    let truth = std::fs::read_to_string(out.join("ground_truth.csv")).unwrap();
    let rows: Vec<&str> = truth.lines().skip(1).collect();
    assert_eq!(rows.len(), queries.len());
    let mut matched = 0;
    for (q, row) in rows.iter().enumerate() {
        let (index, list) = row.split_once(',').unwrap();
        assert_eq!(index, q.to_string());
        let expected: Vec<String> = refs
            .iter()
            .enumerate()
            .filter(|(_, r)| (r[0] - queries[q][0]).hypot(r[1] - queries[q][1]) <= 0.75)
            .map(|(i, _)| i.to_string())
            .collect();
        assert_eq!(list, expected.join(" "), "query {q}");
        matched += usize::from(!expected.is_empty());
    }
    assert!(
        matched > queries.len() / 2,
        "{matched} of {} queries have a match",
        queries.len()
    );
    let npy = std::fs::read(out.join("ground_truth_new.npy")).unwrap();
    assert_eq!(&npy[..8], b"\x93NUMPY\x01\x00");
    let shape = format!("'shape': ({}, 2)", queries.len());
    assert!(String::from_utf8_lossy(&npy[..128]).contains(&shape));

    // Exporting again replaces the earlier export; a folder that is not
    // one is left alone; every lap as references leaves no queries.
    ok(export(&data, &out, &[]));
    let other = dir.join("other");
    std::fs::create_dir_all(&other).unwrap();
    std::fs::write(other.join("keep.txt"), "mine").unwrap();
    let refused = export(&data, &other, &[]);
    assert!(!refused.status.success());
    assert!(String::from_utf8_lossy(&refused.stderr).contains("not overwriting it"));
    assert_eq!(
        std::fs::read_to_string(other.join("keep.txt")).unwrap(),
        "mine"
    );
    let all_laps = export(&data, &dir.join("none"), &["--reference-laps", "0,1"]);
    assert!(!all_laps.status.success());
    assert!(
        String::from_utf8_lossy(&all_laps.stderr).contains("every frame is in the reference laps")
    );
    let bad_format = placebench(&[
        "export",
        "--dataset",
        text(&data),
        "--format",
        "kitti",
        "--out",
        text(&dir.join("k")),
    ]);
    assert!(String::from_utf8_lossy(&bad_format.stderr).contains("\"kitti\""));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A dataset labelled with rooms and no positions (the `x`, `y`, `heading`
/// and cell columns taken out of a simulated one): `eval` scores it on
/// rooms and gives the numbers of the whole dataset (the sonar recognisers
/// read scans and the distance travelled, not positions); scoring it on
/// cells is refused, naming the file.
#[test]
fn a_dataset_with_rooms_and_no_positions_is_scored_on_rooms() {
    let dir = scratch("rooms-only");
    let data = dataset(&dir);
    let whole_out = dir.join("whole");
    ok(eval(&data, &whole_out));
    let frames = data.join("frames.csv");
    let table = std::fs::read_to_string(&frames).unwrap();
    let mut lines = table.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let dropped = ["x", "y", "heading", "cell_i", "cell_j"];
    let keep: Vec<usize> = (0..header.len())
        .filter(|&i| !dropped.contains(&header[i]))
        .collect();
    let pick = |fields: Vec<&str>| -> String {
        keep.iter()
            .map(|&i| fields[i])
            .collect::<Vec<_>>()
            .join(",")
    };
    let mut out = pick(header.clone()) + "\n";
    for line in lines {
        out += &(pick(line.split(',').collect()) + "\n");
    }
    std::fs::write(&frames, out).unwrap();
    let rooms_out = dir.join("rooms");
    ok(eval(&data, &rooms_out));
    let whole = results(&whole_out).scenarios.remove(0);
    let rooms = results(&rooms_out).scenarios.remove(0);
    let (w, r) = (&whole.seeds[0].tests[0], &rooms.seeds[0].tests[0]);
    assert_eq!(w.test_frames, r.test_frames);
    assert!(r.stops.is_empty(), "no positions, no stops to draw");
    for (a, b) in w.recognisers.iter().zip(&r.recognisers) {
        assert_eq!(
            a.uncertainty_rooms, b.uncertainty_rooms,
            "{}: U over rooms",
            a.label
        );
        assert_eq!(a.classification, b.classification, "{}: the table", a.label);
    }
    // Cells need positions.
    let csv = dir.join("r.csv");
    std::fs::write(&csv, "frame,response\n0,1\n1,1\n").unwrap();
    let refused = placebench(&[
        "score",
        "--dataset",
        text(&data),
        "--responses",
        text(&csv),
        "--labelling",
        "cells",
        "--out",
        text(&dir.join("o")),
    ]);
    let message = String::from_utf8_lossy(&refused.stderr);
    assert!(!refused.status.success());
    assert!(
        message.contains("frames.csv") && message.contains("no positions"),
        "{message}"
    );
    // A row without a room or location label cannot be scored at all.
    edit_row(&frames, 2, &[("room", ""), ("location", "")]);
    let refused = eval(&data, &dir.join("p"));
    let message = String::from_utf8_lossy(&refused.stderr);
    assert!(!refused.status.success());
    assert!(
        message.contains("frames.csv") && message.contains("line 3"),
        "{message}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
