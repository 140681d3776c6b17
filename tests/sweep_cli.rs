//! `placebench sweep` and `merge` end to end, on a sweep of seconds
//! (`tests/data/tiny-sweep.toml`):
//! - a sweep killed (`kill -9`) at random moments, several times, and
//!   started again each time, ends with the rows an uninterrupted run writes;
//! - three shards (by `--shard`, by Slurm's array variables, by a
//!   Kubernetes Indexed Job's) merged equal the single run;
//! - a point present twice with different results is an error naming it;
//!   identical duplicates are kept once.

mod common;

use common::{ok, text};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const SCENARIO: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/tiny-sweep.toml");

fn placebench(args: &[&str], env: &[(&str, &str)]) -> Output {
    common::placebench_with(args, env)
}

fn scratch(test: &str) -> PathBuf {
    common::scratch("sweep", test)
}

/// Where two row lists differ: each differing row's point and columns (not
/// the whole rows, which are long).
fn differences(a: &[Vec<String>], b: &[Vec<String>]) -> String {
    let columns = scenarios::db::deterministic_columns();
    let mut out = format!("{} rows against {}\n", a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        if x != y {
            out.push_str(&format!("row {}:", x[1]));
            for ((c, u), v) in columns.iter().zip(x).zip(y) {
                if u != v {
                    out.push_str(&format!(" {c}: {u} / {v};"));
                }
            }
            out.push('\n');
        }
    }
    out
}

fn same(a: &[Vec<String>], b: &[Vec<String>], what: &str) {
    assert!(a == b, "{what}: {}", differences(a, b));
}

fn rows(path: &Path) -> Vec<Vec<String>> {
    scenarios::db::deterministic_rows(path).unwrap_or_else(|e| panic!("{e}"))
}

/// The uninterrupted run's rows (24 points).
fn single(dir: &Path) -> (PathBuf, Vec<Vec<String>>) {
    let db = dir.join("single.sqlite");
    ok(placebench(
        &["sweep", SCENARIO, "--db", text(&db), "--jobs", "2"],
        &[],
    ));
    let r = rows(&db);
    assert_eq!(r.len(), 24, "2 noise levels x 3 seeds x 4 recognisers");
    (db, r)
}

#[test]
fn a_sweep_killed_at_random_moments_resumes_to_the_uninterrupted_rows() {
    let dir = scratch("kill");
    let (_, expected) = single(&dir);
    let db = dir.join("killed.sqlite");
    // Moments from a fixed-seed generator (SplitMix64): random, repeatable.
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = move || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    };
    let mut kills = 0;
    let mut partial_seen = false;
    for _ in 0..6 {
        let mut child = Command::new(env!("CARGO_BIN_EXE_placebench"))
            .args(["sweep", SCENARIO, "--db", text(&db), "--jobs", "2"])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .expect("spawned");
        // Wait until this run has stored a point of its own (however
        // loaded the machine), then kill it a random moment later.
        let before = if db.exists() { rows(&db).len() } else { 0 };
        let started = std::time::Instant::now();
        while child.try_wait().expect("waitable").is_none()
            && started.elapsed() < std::time::Duration::from_secs(120)
            && !(db.exists() && rows(&db).len() > before)
        {
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        let wait_ms = next() % 400;
        std::thread::sleep(std::time::Duration::from_millis(wait_ms));
        if child.try_wait().expect("waitable").is_none() {
            // SIGKILL: no handler runs, nothing is flushed.
            child.kill().expect("killed");
            kills += 1;
        }
        let _ = child.wait();
        let now = rows(&db);
        // Every row there is whole and equals the uninterrupted run's.
        for r in &now {
            assert!(
                expected.contains(r),
                "a row the uninterrupted run does not have: {}",
                r[1]
            );
        }
        partial_seen |= !now.is_empty() && now.len() < expected.len();
    }
    assert!(
        kills >= 3,
        "only {kills} run(s) were killed mid-sweep: the sweep is too short for this test"
    );
    assert!(partial_seen, "no kill left a partial database");
    let out = ok(placebench(&["sweep", SCENARIO, "--db", text(&db)], &[]));
    assert!(out.contains("already in"), "{out}");
    same(&rows(&db), &expected, "resumed against uninterrupted");
    // Run again: nothing to do, nothing twice.
    let out = ok(placebench(&["sweep", SCENARIO, "--db", text(&db)], &[]));
    assert!(out.starts_with("0 point(s) run, 24 already in"), "{out}");
    assert_eq!(rows(&db), expected);
}

#[test]
fn three_shards_merged_equal_the_single_run_by_flag_slurm_and_kubernetes() {
    let dir = scratch("shards");
    let (single_db, expected) = single(&dir);
    type Env = Vec<(&'static str, String)>;
    /// The extra arguments and environment of shard K.
    type Way = Box<dyn Fn(usize) -> (Vec<String>, Env)>;
    let ways: [(&str, Way); 3] = [
        (
            "flag",
            Box::new(|k| (vec!["--shard".into(), format!("{k}/3")], vec![])),
        ),
        (
            // `sbatch --array=1-3`: IDs 1..=3, COUNT 3, MIN 1, MAX 3, STEP 1.
            "slurm",
            Box::new(|k| {
                (
                    vec![],
                    vec![
                        ("SLURM_ARRAY_TASK_ID", (k + 1).to_string()),
                        ("SLURM_ARRAY_TASK_COUNT", "3".into()),
                        ("SLURM_ARRAY_TASK_MIN", "1".into()),
                        ("SLURM_ARRAY_TASK_MAX", "3".into()),
                        ("SLURM_ARRAY_TASK_STEP", "1".into()),
                    ],
                )
            }),
        ),
        (
            // An Indexed Job with `completions: 3`: the controller sets
            // JOB_COMPLETION_INDEX; the manifest sets JOB_COMPLETIONS.
            "kubernetes",
            Box::new(|k| {
                (
                    vec![],
                    vec![
                        ("JOB_COMPLETION_INDEX", k.to_string()),
                        ("JOB_COMPLETIONS", "3".into()),
                    ],
                )
            }),
        ),
    ];
    for (name, way) in &ways {
        let mut shards = Vec::new();
        let mut sizes = Vec::new();
        for k in 0..3 {
            let db = dir.join(format!("{name}-{k}.sqlite"));
            let (extra, env) = way(k);
            let mut args = vec![
                "sweep".to_string(),
                SCENARIO.into(),
                "--db".into(),
                text(&db).into(),
            ];
            args.extend(extra);
            let args: Vec<&str> = args.iter().map(String::as_str).collect();
            let env: Vec<(&str, &str)> = env.iter().map(|(k, v)| (*k, v.as_str())).collect();
            ok(placebench(&args, &env));
            sizes.push(rows(&db).len());
            shards.push(db);
        }
        assert_eq!(sizes, vec![8, 8, 8], "{name}: the shards' sizes");
        let all = dir.join(format!("{name}-all.sqlite"));
        let mut args = vec!["merge".to_string()];
        args.extend(shards.iter().map(|s| text(s).to_string()));
        args.extend(["--out".into(), text(&all).into()]);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        ok(placebench(&args, &[]));
        same(
            &rows(&all),
            &expected,
            &format!("{name}: the merged shards against the single run"),
        );
        let leftovers: Vec<String> = std::fs::read_dir(&dir)
            .expect("readable")
            .filter_map(|e| e.ok()?.file_name().into_string().ok())
            .filter(|n| n.starts_with('.'))
            .collect();
        assert!(leftovers.is_empty(), "{leftovers:?}");
    }
    // Identical duplicates are fine: the single run merged with a shard.
    let both = dir.join("both.sqlite");
    let out = ok(placebench(
        &[
            "merge",
            text(&single_db),
            text(&dir.join("flag-1.sqlite")),
            "--out",
            text(&both),
        ],
        &[],
    ));
    assert!(out.contains("8 duplicate(s)"), "{out}");
    assert_eq!(rows(&both), expected);
}

#[test]
fn a_point_twice_with_different_results_is_an_error_naming_it() {
    let dir = scratch("conflict");
    let a = dir.join("a.sqlite");
    ok(placebench(
        &["sweep", SCENARIO, "--db", text(&a), "--shard", "0/3"],
        &[],
    ));
    let b = dir.join("b.sqlite");
    std::fs::copy(&a, &b).expect("copied");
    let point = {
        let c = rusqlite::Connection::open(&b).expect("opens");
        let point: String = c
            .query_row(
                "SELECT point FROM points ORDER BY ordinal LIMIT 1",
                [],
                |r| r.get(0),
            )
            .expect("a point");
        c.execute(
            "UPDATE points SET result_json = replace(result_json, '\"unanswered\":0', '\"unanswered\":1') WHERE point = ?1",
            [&point],
        )
        .expect("updated");
        point
    };
    let out = dir.join("all.sqlite");
    let output = placebench(&["merge", text(&a), text(&b), "--out", text(&out)], &[]);
    assert!(!output.status.success());
    let message = String::from_utf8_lossy(&output.stderr);
    assert!(
        message.contains(&format!("{point:?}")) && message.contains("different results"),
        "{message}"
    );
    assert!(!out.exists(), "a failed merge leaves no output");
}

#[test]
fn a_bad_shard_and_a_bad_sweep_path_are_named() {
    let output = placebench(&["sweep", SCENARIO, "--shard", "3/3", "--dry-run"], &[]);
    assert!(String::from_utf8_lossy(&output.stderr).contains("0 to 2"));
    let output = placebench(
        &["sweep", SCENARIO, "--dry-run"],
        &[("JOB_COMPLETION_INDEX", "1")],
    );
    assert!(String::from_utf8_lossy(&output.stderr).contains("JOB_COMPLETIONS"));
    let dir = scratch("bad-path");
    let bad = dir.join("bad.toml");
    let text_of = std::fs::read_to_string(SCENARIO).expect("readable");
    std::fs::write(
        &bad,
        text_of.replace(
            "recordings.laps.sensor_settings",
            "recordings.lapz.sensor_settings",
        ),
    )
    .expect("written");
    let output = placebench(&["sweep", text(&bad), "--dry-run"], &[]);
    let message = String::from_utf8_lossy(&output.stderr);
    assert!(
        message.contains("\"lapz\"") && message.contains("sweep"),
        "{message}"
    );
    // A value that is wrong for one assignment only: `scenario check`
    // finds it as `sweep` would, naming the assignment and the value.
    let one_bad = dir.join("one-bad.toml");
    std::fs::write(
        &one_bad,
        text_of.replace(
            "range_noise_sigma\" = [0.0, 0.05]",
            "range_noise_sigma\" = [0.0, -0.5]",
        ),
    )
    .expect("written");
    let output = placebench(&["scenario", "check", text(&one_bad)], &[]);
    let message = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success());
    assert!(
        message.contains("sweep [recordings.laps.sensor_settings.sonar.range_noise_sigma=-0.5]")
            && message.contains("-0.5 is outside"),
        "{message}"
    );
    let output = placebench(&["scenario", "check", SCENARIO], &[]);
    assert!(output.status.success());
    assert!(
        String::from_utf8_lossy(&output.stdout)
            .contains("2 assignments of the grid, each valid; 24 points")
    );
}

#[test]
fn the_report_of_a_sweep_holds_what_the_engine_gives_each_assignment() {
    let dir = scratch("report");
    let (db, _) = single(&dir);
    let out = dir.join("report");
    ok(placebench(
        &["report", "--db", text(&db), "--out", text(&out)],
        &[],
    ));
    assert!(out.join("index.html").is_file());
    let results: scenarios::study::StudyResults =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).expect("results"))
            .expect("reads");
    let names: Vec<&str> = results.scenarios.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, vec!["tiny-sweep-1", "tiny-sweep-2"]);
    // Each assignment run on its own by the engine gives the same results.
    let loaded = scenarios::check::load(SCENARIO).unwrap_or_else(|e| panic!("{e}"));
    let plan = scenarios::sweep::plan(&loaded).unwrap_or_else(|e| panic!("{e}"));
    for (assignment, reported) in plan.assignments.iter().zip(&results.scenarios) {
        let (direct, _) = scenarios::engine::run(
            &assignment.loaded,
            &scenarios::recordings::RecordingCache::new(),
            &|_| {},
        )
        .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(direct.seeds, reported.seeds, "{}", assignment.label);
        assert_eq!(direct.summary, reported.summary, "{}", assignment.label);
    }
    // An incomplete sweep is refused, naming what is missing.
    let part = dir.join("part.sqlite");
    ok(placebench(
        &["sweep", SCENARIO, "--db", text(&part), "--shard", "0/2"],
        &[],
    ));
    let output = placebench(
        &[
            "report",
            "--db",
            text(&part),
            "--out",
            text(&dir.join("r2")),
        ],
        &[],
    );
    let message = String::from_utf8_lossy(&output.stderr);
    assert!(message.contains("12 of its 24 points"), "{message}");
}
