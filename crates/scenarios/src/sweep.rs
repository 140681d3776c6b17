//! Sweeps: a scenario's `sweep` grid (any path into the scenario) times its
//! seeds, tests and recognisers (their `vary` grids expanded), as a list of
//! points, each run and stored on its own ([`crate::db`]), sliced into
//! shards for a cluster.
//!
//! A *point* is one recogniser instance on one test of one seed of one
//! sweep assignment. Its id names all four (`noise_sigma=0.02 | seed 1 |
//! every image | SOM [euclidean, 3]`); with the scenario's hash it is the
//! key a resumed or merged sweep knows a point by. Points are listed
//! assignment by assignment, then seed, test and recogniser, so that a
//! shard (a contiguous slice of the list) makes each recording it needs
//! about once.

use crate::db::{Db, DbError, PointRow, PreparedPoint, PreparedTest, ScenarioRow, TestInfo};
use crate::engine::{self, Instance, Loaded};
use crate::error::{CheckError, CheckErrors, ScenarioError};
use crate::recordings::RecordingCache;
use crate::results::{RecogniserResult, Timing};
use crate::scenario::{Scenario, TestSpec};
use rayon::prelude::*;
use serde_json::Value;
use std::collections::BTreeMap;
use std::sync::Mutex;
use std::time::Instant;

/// The most sweep assignments a scenario may ask for (a typo should not
/// ask for a year of simulation).
pub const MAX_ASSIGNMENTS: usize = 10_000;

/// One point of a scenario's `sweep` grid: the scenario with those values set.
#[derive(Clone, Debug)]
pub struct Assignment {
    /// The values, by path.
    pub values: BTreeMap<String, Value>,
    /// `path=value, ...` (empty for a scenario without a sweep).
    pub label: String,
    /// The scenario with the values set, checked.
    pub loaded: Loaded,
    /// Its tests, as the protocol resolves them.
    pub tests: Vec<TestSpec>,
    /// Its recognisers, grids expanded.
    pub instances: Vec<Instance>,
}

/// One point: a recogniser on a test of a seed of an assignment.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Point {
    /// Its id within the sweep.
    pub id: String,
    /// Its place in [`Plan::points`].
    pub ordinal: usize,
    /// Index into [`Plan::assignments`].
    pub assignment: usize,
    /// The seed.
    pub seed: u64,
    /// Index into the assignment's tests.
    pub test: usize,
    /// Index into the assignment's instances.
    pub instance: usize,
}

/// A sweep planned: its assignments and every point, in order.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The scenario as written (with its `sweep`).
    pub base: Loaded,
    /// The scenario's hash: 16 hex digits of FNV-1a 64 over the scenario
    /// (as JSON) and its world (as TOML).
    pub hash: String,
    /// The sweep's assignments, in order (one, with no values, when the
    /// scenario has no sweep).
    pub assignments: Vec<Assignment>,
    /// Every point, in order.
    pub points: Vec<Point>,
}

/// The hash a sweep's rows are keyed by.
pub fn scenario_hash(loaded: &Loaded) -> String {
    let json = serde_json::to_string(&loaded.scenario).unwrap_or_default();
    let world = loaded.world.to_toml_string().unwrap_or_default();
    let mut h = crate::seeds::name_stream(&json);
    h ^= crate::seeds::name_stream(&world).rotate_left(17);
    format!("{:016x}", crate::seeds::mix(h, 0x5EE9))
}

/// A value as a point's id writes it: strings bare, tables by their values.
fn short(value: &Value) -> String {
    match value {
        Value::String(s) => s.clone(),
        Value::Object(m) => m
            .iter()
            .map(|(k, v)| format!("{k}={}", short(v)))
            .collect::<Vec<_>>()
            .join(" "),
        other => other.to_string(),
    }
}

/// Set `path` of `json` (a scenario as JSON) to `to`. A list is entered by
/// index or by an element's `name`, `label` or `method`; objects are made
/// on the way; a table merges into a table, unless their `kind`s differ.
pub fn set_in_scenario(json: &mut Value, path: &str, to: Value) -> Result<(), String> {
    let mut at = json;
    let mut walked = Vec::new();
    for key in path.split('.') {
        walked.push(key);
        if let Value::Array(items) = at {
            let index = match key.parse::<usize>() {
                Ok(i) if i < items.len() => i,
                Ok(i) => {
                    return Err(format!(
                        "{}: index {i}, but the list has {} element(s)",
                        walked.join("."),
                        items.len()
                    ));
                }
                Err(_) => {
                    let named =
                        |v: &Value, field: &str| v.get(field).and_then(Value::as_str) == Some(key);
                    items
                        .iter()
                        .position(|v| named(v, "name") || named(v, "label"))
                        .or_else(|| {
                            items.iter().position(|v| {
                                v.get("label").is_none_or(Value::is_null) && named(v, "method")
                            })
                        })
                        .ok_or_else(|| {
                            format!(
                                "{}: no element of the list is named {key:?} (give an index, a recording's name or a recogniser's label)",
                                walked.join(".")
                            )
                        })?
                }
            };
            at = &mut items[index];
            continue;
        }
        if !at.is_object() {
            if at.is_null() {
                *at = Value::Object(Default::default());
            } else {
                return Err(format!(
                    "{}: {} is not a table, so it has no field {key:?}",
                    walked[..walked.len() - 1].join("."),
                    at
                ));
            }
        }
        at = at
            .as_object_mut()
            .expect("an object, made above")
            .entry(key.to_string())
            .or_insert(Value::Null);
    }
    let other_kind = matches!((at.get("kind"), to.get("kind")), (Some(a), Some(b)) if a != b);
    if other_kind || !(at.is_object() && to.is_object()) {
        *at = to;
    } else {
        crate::recordings::merge(at, &to);
    }
    Ok(())
}

/// The errors of a sweep grid in itself (keys and sizes), each naming the key.
pub fn grid_errors(scenario: &Scenario) -> Vec<CheckError> {
    let mut out = Vec::new();
    let mut size: usize = 1;
    for (key, values) in &scenario.sweep {
        let at = format!("sweep.{key}");
        if values.is_empty() {
            out.push(CheckError {
                at: at.clone(),
                message: "an empty list of values".into(),
            });
        }
        let first = key.split('.').next().unwrap_or_default();
        if key.is_empty() || key.split('.').any(str::is_empty) {
            out.push(CheckError {
                at: "sweep".into(),
                message: format!("{key:?} is not a dotted path into the scenario"),
            });
        } else if matches!(first, "name" | "sweep" | "seeds") {
            out.push(CheckError {
                at,
                message: format!(
                    "{first:?} cannot be swept{}",
                    if first == "seeds" {
                        ": every seed of `seeds` is a point already"
                    } else {
                        ""
                    }
                ),
            });
        }
        size = size.saturating_mul(values.len().max(1));
    }
    if size > MAX_ASSIGNMENTS {
        out.push(CheckError {
            at: "sweep".into(),
            message: format!("{size} assignments; at most {MAX_ASSIGNMENTS}"),
        });
    }
    out
}

/// Plan a checked scenario's sweep: every assignment checked (every problem
/// of every assignment at once, each named by its assignment), then every point.
pub fn plan(base: &Loaded) -> Result<Plan, ScenarioError> {
    let scenario = &base.scenario;
    let mut errors = grid_errors(scenario);
    if !errors.is_empty() {
        return Err(ScenarioError::Invalid(CheckErrors {
            source: base.source.clone(),
            errors,
        }));
    }
    let mut assignments = Vec::new();
    let json = serde_json::to_value(scenario).map_err(|e| ScenarioError::Serialize {
        scenario: scenario.name.clone(),
        message: e.to_string(),
    })?;
    for values in engine::grid_product(&scenario.sweep) {
        let label = values
            .iter()
            .map(|(k, v)| format!("{k}={}", short(v)))
            .collect::<Vec<_>>()
            .join(", ");
        let at = |a: &str| {
            if label.is_empty() {
                a.to_string()
            } else {
                format!("sweep [{label}] {a}")
            }
        };
        let mut j = json.clone();
        let mut bad = false;
        for (k, v) in &values {
            if let Err(message) = set_in_scenario(&mut j, k, v.clone()) {
                errors.push(CheckError {
                    at: at(&format!("sweep.{k}")),
                    message,
                });
                bad = true;
            }
        }
        if bad {
            continue;
        }
        if let Some(m) = j.as_object_mut() {
            m.remove("sweep");
        }
        let assigned: Scenario = match serde_json::from_value(j) {
            Ok(s) => s,
            Err(e) => {
                errors.push(CheckError {
                    at: at("sweep"),
                    message: format!("the swept scenario does not read: {e}"),
                });
                continue;
            }
        };
        match crate::check::check(assigned, &base.source, base.base.as_deref(), &base.text) {
            Ok(loaded) => {
                let tests = engine::tests(&loaded.scenario);
                let instances = engine::expand(&loaded.scenario.recognisers);
                assignments.push(Assignment {
                    values,
                    label,
                    loaded,
                    tests,
                    instances,
                });
            }
            Err(ScenarioError::Invalid(e)) => {
                errors.extend(e.errors.into_iter().map(|c| CheckError {
                    at: at(&c.at),
                    message: c.message,
                }));
            }
            Err(other) => return Err(other),
        }
    }
    if !errors.is_empty() {
        return Err(ScenarioError::Invalid(CheckErrors {
            source: base.source.clone(),
            errors,
        }));
    }
    let mut points = Vec::new();
    for (a, assignment) in assignments.iter().enumerate() {
        for &seed in &assignment.loaded.scenario.seeds {
            for (t, test) in assignment.tests.iter().enumerate() {
                for (i, instance) in assignment.instances.iter().enumerate() {
                    points.push(Point {
                        id: point_id(&assignment.label, seed, &test.name, &instance.label),
                        ordinal: points.len(),
                        assignment: a,
                        seed,
                        test: t,
                        instance: i,
                    });
                }
            }
        }
    }
    Ok(Plan {
        hash: scenario_hash(base),
        base: base.clone(),
        assignments,
        points,
    })
}

/// A point's id.
pub fn point_id(assignment: &str, seed: u64, test: &str, label: &str) -> String {
    if assignment.is_empty() {
        format!("seed {seed} | {test} | {label}")
    } else {
        format!("{assignment} | seed {seed} | {test} | {label}")
    }
}

/// The K-th of N slices of a sweep's points (K from 0).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// K, from 0 to N − 1.
    pub index: usize,
    /// N, at least 1.
    pub count: usize,
}

impl Shard {
    /// The whole sweep.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Parse `K/N` (K from 0 to N − 1).
    pub fn parse(text: &str) -> Result<Shard, String> {
        let bad = || format!("--shard {text:?}: expected K/N with 0 <= K < N, e.g. 0/4");
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let index: usize = k.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        Shard::new(index, count).map_err(|e| format!("--shard {text:?}: {e}"))
    }

    /// Shard `index` of `count`, checked.
    pub fn new(index: usize, count: usize) -> Result<Shard, String> {
        if count == 0 {
            return Err("a sweep cannot be cut into 0 shards".into());
        }
        if index >= count {
            return Err(format!(
                "shard {index} of {count}: shards are numbered 0 to {}",
                count - 1
            ));
        }
        Ok(Shard { index, count })
    }

    /// The shard a cluster's job scheduler gives this process, from the
    /// environment `var` reads, or `None` when it names none:
    /// - a Slurm job array: `SLURM_ARRAY_TASK_ID` with
    ///   `SLURM_ARRAY_TASK_COUNT`; K counts from `SLURM_ARRAY_TASK_MIN` in
    ///   steps of `SLURM_ARRAY_TASK_STEP` (so `--array=1-8` works as well
    ///   as `--array=0-7`);
    /// - a Kubernetes Indexed Job: `JOB_COMPLETION_INDEX` (set by the Job
    ///   controller) with `JOB_COMPLETIONS`, which Kubernetes does not set:
    ///   the manifest sets it to the Job's `spec.completions`
    ///   (`examples/cluster/indexed-job.yaml`).
    pub fn from_env(var: &dyn Fn(&str) -> Option<String>) -> Result<Option<Shard>, String> {
        let number = |name: &str| -> Result<Option<usize>, String> {
            match var(name) {
                None => Ok(None),
                Some(v) if v.trim().is_empty() => Ok(None),
                Some(v) => v
                    .trim()
                    .parse::<usize>()
                    .map(Some)
                    .map_err(|_| format!("{name}={v:?} is not a whole number")),
            }
        };
        if let Some(id) = number("SLURM_ARRAY_TASK_ID")? {
            let count = number("SLURM_ARRAY_TASK_COUNT")?.ok_or(
                "SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not (run under `sbatch --array`)",
            )?;
            let min = number("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let step = number("SLURM_ARRAY_TASK_STEP")?.unwrap_or(1).max(1);
            if id < min || (id - min) % step != 0 {
                return Err(format!(
                    "SLURM_ARRAY_TASK_ID={id} is not in the array (from {min} in steps of {step})"
                ));
            }
            return Shard::new((id - min) / step, count)
                .map(Some)
                .map_err(|e| format!("from SLURM_ARRAY_TASK_ID and _COUNT: {e}"));
        }
        if let Some(index) = number("JOB_COMPLETION_INDEX")? {
            let count = number("JOB_COMPLETIONS")?.ok_or(
                "JOB_COMPLETION_INDEX is set but JOB_COMPLETIONS is not: Kubernetes does not export the Job's completions, so set JOB_COMPLETIONS to spec.completions in the manifest's env",
            )?;
            return Shard::new(index, count)
                .map(Some)
                .map_err(|e| format!("from JOB_COMPLETION_INDEX and JOB_COMPLETIONS: {e}"));
        }
        Ok(None)
    }

    /// The range of `points` indices this shard runs: contiguous slices of
    /// sizes differing by at most one.
    pub fn range(&self, points: usize) -> std::ops::Range<usize> {
        let start = points * self.index / self.count;
        let end = points * (self.index + 1) / self.count;
        start..end
    }
}

/// What a sweep run did.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// Points in the whole grid.
    pub total: usize,
    /// Points in this shard.
    pub in_shard: usize,
    /// Points of the shard already in the database (skipped).
    pub skipped: usize,
    /// Points run and stored now.
    pub ran: usize,
    /// Wall time, in seconds.
    pub wall_s: f64,
    /// Time spent in SQLite writes (from holding the connection to the
    /// commit), in seconds. Writes hold the one connection in turn, so this
    /// is the time the database was busy writing, whatever the jobs.
    pub sqlite_s: f64,
    /// Time the worker threads spent preparing rows for SQLite (serialising
    /// each point's results to JSON), summed over the threads, in seconds;
    /// it runs in parallel, outside the database's lock.
    pub prepare_s: f64,
}

/// The database row of the scenario a plan sweeps.
pub fn scenario_row(plan: &Plan) -> ScenarioRow {
    let s = &plan.base.scenario;
    ScenarioRow {
        hash: plan.hash.clone(),
        name: s.name.clone(),
        paper: s.paper.clone(),
        source: plan.base.source.clone(),
        scenario_file: plan.base.text.clone(),
        scenario_json: serde_json::to_string(s).unwrap_or_default(),
        world: plan.base.world.name.clone(),
        world_toml: plan.base.world.to_toml_string().unwrap_or_default(),
        points: plan.points.len(),
    }
}

/// Run the points of `shard` not yet in `db`, storing each as it finishes
/// (one transaction a point). Points of one assignment and seed share their
/// recordings; within it, the points of a test run in parallel on the
/// current rayon pool. `progress` hears of every point stored.
pub fn run(
    plan: &Plan,
    db: &mut Db,
    shard: Shard,
    progress: &(dyn Fn(&Point) + Sync),
) -> Result<Outcome, SweepError> {
    let started = Instant::now();
    db.put_scenario(&scenario_row(plan))?;
    let range = shard.range(plan.points.len());
    let in_shard = range.len();
    let done = db.finished(&plan.hash)?;
    let pending: Vec<&Point> = plan.points[range]
        .iter()
        .filter(|p| !done.contains(&p.id))
        .collect();
    let skipped = in_shard - pending.len();
    let db = Mutex::new(db);
    let sqlite = Mutex::new(0.0f64);
    let prepare = Mutex::new(0.0f64);
    let mut ran = 0usize;
    let mut at = 0;
    while at < pending.len() {
        let (a, seed) = (pending[at].assignment, pending[at].seed);
        let mut end = at;
        while end < pending.len() && pending[end].assignment == a && pending[end].seed == seed {
            end += 1;
        }
        let group = &pending[at..end];
        at = end;
        let assignment = &plan.assignments[a];
        let loaded = &assignment.loaded;
        // A fresh cache a group: memory stays that of one seed's recordings.
        let cache = RecordingCache::new();
        let data = engine::prepare_seed(loaded, &cache, seed, &|_| {})?;
        let mut tests: Vec<usize> = group.iter().map(|p| p.test).collect();
        tests.dedup();
        for t in tests {
            let these: Vec<&Point> = group.iter().copied().filter(|p| p.test == t).collect();
            let test = engine::prepare_test(loaded, &data, &assignment.tests[t])?;
            let info = TestInfo {
                test: test.result(Vec::new()),
                recordings: data.summaries.clone(),
                locations: data.names.0.clone(),
                cells: data.names.1.clone(),
                rooms: data.names.2.clone(),
            };
            // Serialised once; stored with the test's first point.
            let test_row = std::sync::Arc::new(PreparedTest::new(
                &plan.hash,
                &assignment.label,
                seed,
                &info,
            ));
            // The instances to run, and the ones `like` calibrations copy from.
            let instances = &assignment.instances;
            let mut needed: Vec<usize> = these.iter().map(|p| p.instance).collect();
            for p in &these {
                if let Some(like) = engine::copies_from(&instances[p.instance])
                    && let Some(src) = engine::like_source(instances, like)
                {
                    let i = instances
                        .iter()
                        .position(|x| x.label == src.label)
                        .expect("found in the list");
                    needed.push(i);
                }
            }
            needed.sort_unstable();
            needed.dedup();
            for &i in &needed {
                engine::share(loaded, &test, &instances[i])?;
            }
            let store =
                |p: &Point, result: RecogniserResult, timing: Timing| -> Result<(), SweepError> {
                    let row = PointRow {
                        point: p.id.clone(),
                        ordinal: p.ordinal,
                        assignment: assignment.label.clone(),
                        assignment_index: p.assignment,
                        sweep_json: serde_json::to_string(&assignment.values).unwrap_or_default(),
                        seed: p.seed,
                        test: assignment.tests[p.test].name.clone(),
                        test_index: p.test,
                        recogniser_index: p.instance,
                        result,
                        timing,
                    };
                    let w = Instant::now();
                    let prepared = PreparedPoint::new(&plan.hash, &row, test_row.clone());
                    *prepare.lock().unwrap_or_else(|e| e.into_inner()) += w.elapsed().as_secs_f64();
                    let mut guard = db.lock().unwrap_or_else(|e| e.into_inner());
                    // Timed from holding the database: the write itself.
                    let w = Instant::now();
                    guard.put_prepared(&prepared)?;
                    drop(guard);
                    *sqlite.lock().unwrap_or_else(|e| e.into_inner()) += w.elapsed().as_secs_f64();
                    progress(p);
                    Ok(())
                };
            let (first, second): (Vec<&Point>, Vec<&Point>) = these
                .iter()
                .copied()
                .partition(|p| engine::copies_from(&instances[p.instance]).is_none());
            let stored: Mutex<BTreeMap<String, usize>> = Mutex::new(BTreeMap::new());
            first
                .par_iter()
                .map(|p| {
                    let (r, timing, _) =
                        engine::run_instance(loaded, &test, &instances[p.instance], None, &|_| {})?;
                    stored
                        .lock()
                        .unwrap_or_else(|e| e.into_inner())
                        .insert(r.label.clone(), r.responses_stored);
                    store(p, r, timing)
                })
                .collect::<Result<Vec<()>, SweepError>>()?;
            ran += first.len();
            let stored = stored.into_inner().unwrap_or_else(|e| e.into_inner());
            second
                .par_iter()
                .map(|p| {
                    let instance = &instances[p.instance];
                    let like = engine::copies_from(instance).expect("partitioned on it");
                    let target = match engine::like_target(&stored, like) {
                        Some(t) => Some(t),
                        None => match engine::like_source(instances, like) {
                            None => None,
                            Some(src) => {
                                let id = point_id(
                                    &assignment.label,
                                    p.seed,
                                    &test.plan.name,
                                    &src.label,
                                );
                                let known = db
                                    .lock()
                                    .unwrap_or_else(|e| e.into_inner())
                                    .responses_stored(&plan.hash, &id)?;
                                match known {
                                    Some(n) => Some(n),
                                    None => Some(
                                        engine::run_instance(loaded, &test, src, None, &|_| {})?
                                            .0
                                            .responses_stored,
                                    ),
                                }
                            }
                        },
                    };
                    let (r, timing, _) = engine::run_instance(
                        loaded,
                        &test,
                        instance,
                        target.map(|t| (t, like.to_string())),
                        &|_| {},
                    )?;
                    store(p, r, timing)
                })
                .collect::<Result<Vec<()>, SweepError>>()?;
            ran += second.len();
        }
    }
    let sqlite_s = sqlite.into_inner().unwrap_or_else(|e| e.into_inner());
    let prepare_s = prepare.into_inner().unwrap_or_else(|e| e.into_inner());
    Ok(Outcome {
        total: plan.points.len(),
        in_shard,
        skipped,
        ran,
        wall_s: started.elapsed().as_secs_f64(),
        sqlite_s,
        prepare_s,
    })
}

/// Why a sweep stopped.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A point failed.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The database failed.
    #[error(transparent)]
    Db(#[from] DbError),
}

/// The results a sweep database holds, as the study's results: one
/// scenario result per scenario and assignment (named `NAME` without a
/// sweep grid, else `NAME-1`, `NAME-2`, ... in grid order, the assignment
/// in its title), with the measured times. Every point of each scenario's
/// grid must be there (merge the shards first).
pub fn results_from_db(
    db: &Db,
) -> Result<(Vec<crate::results::ScenarioResult>, Vec<Timing>), SweepError> {
    use crate::results::{SeedResult, TestResult};
    let corrupt = |what: String, message: String| {
        SweepError::Db(DbError::Corrupt {
            path: db.path().to_path_buf(),
            what,
            message,
        })
    };
    let mut out = Vec::new();
    let mut timings = Vec::new();
    for row in db.scenarios()? {
        let scenario: Scenario = serde_json::from_str(&row.scenario_json).map_err(|e| {
            corrupt(
                format!("scenario {} scenario_json", row.name),
                e.to_string(),
            )
        })?;
        let world = worlds::World::from_toml_str(&row.world_toml, "the stored world")
            .map_err(|e| corrupt(format!("scenario {} world_toml", row.name), e.to_string()))?;
        let points = db.points(&row.hash)?;
        if points.len() != row.points {
            return Err(corrupt(
                format!("scenario {} ({})", row.name, row.hash),
                format!(
                    "{} of its {} points are stored: run the missing shards (or resume the sweep) and merge them first",
                    points.len(),
                    row.points
                ),
            ));
        }
        let tests = db.tests(&row.hash)?;
        let assignments = points
            .iter()
            .map(|p| p.assignment_index)
            .max()
            .map_or(0, |m| m + 1);
        let swept = !scenario.sweep.is_empty();
        for a in 0..assignments {
            let mine: Vec<&PointRow> = points.iter().filter(|p| p.assignment_index == a).collect();
            let Some(first) = mine.first() else { continue };
            let label = first.assignment.clone();
            let mut seeds: Vec<u64> = Vec::new();
            for p in &mine {
                if !seeds.contains(&p.seed) {
                    seeds.push(p.seed);
                }
            }
            let mut names = (Vec::new(), Vec::new(), Vec::new());
            let mut seed_results = Vec::new();
            for &seed in &seeds {
                let of_seed: Vec<&&PointRow> = mine.iter().filter(|p| p.seed == seed).collect();
                let test_count = of_seed
                    .iter()
                    .map(|p| p.test_index)
                    .max()
                    .map_or(0, |m| m + 1);
                let mut test_results: Vec<TestResult> = Vec::new();
                let mut recordings = Vec::new();
                for t in 0..test_count {
                    let mut of_test: Vec<&&&PointRow> =
                        of_seed.iter().filter(|p| p.test_index == t).collect();
                    of_test.sort_by_key(|p| p.recogniser_index);
                    let Some(p0) = of_test.first() else { continue };
                    let info = tests
                        .get(&(label.clone(), seed, p0.test.clone()))
                        .ok_or_else(|| {
                            corrupt(
                                format!("scenario {}", row.name),
                                format!(
                                    "no tests row for test {:?} of seed {seed} [{label}]",
                                    p0.test
                                ),
                            )
                        })?;
                    let mut test = info.test.clone();
                    test.recognisers = of_test.iter().map(|p| p.result.clone()).collect();
                    for p in &of_test {
                        let mut timing = p.timing.clone();
                        timing.scenario = row.name.clone();
                        timings.push(timing);
                    }
                    recordings = info.recordings.clone();
                    names = (
                        info.locations.clone(),
                        info.cells.clone(),
                        info.rooms.clone(),
                    );
                    test_results.push(test);
                }
                seed_results.push(SeedResult {
                    seed,
                    recordings,
                    tests: test_results,
                });
            }
            let summary = engine::summarise_seeds(&seed_results);
            let mut s = scenario.clone();
            s.sweep.clear();
            if swept {
                s.name = format!("{}-{}", row.name, a + 1);
                s.title = format!(
                    "{} [{label}]",
                    if s.title.is_empty() {
                        &row.name
                    } else {
                        &s.title
                    }
                );
            }
            let loaded = Loaded {
                scenario: s,
                source: row.source.clone(),
                base: None,
                text: row.scenario_file.clone(),
                world: world.clone(),
            };
            out.push(engine::assemble(&loaded, names, seed_results, summary));
        }
    }
    Ok((out, timings))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_enter_lists_by_name_label_or_index() {
        let mut j = serde_json::json!({
            "recordings": [{ "name": "a", "laps": 1 }, { "name": "b", "laps": 2 }],
            "recognisers": [{ "method": "rce" }, { "label": "X", "method": "rce", "parameters": { "som": { "rows": 3 } } }]
        });
        set_in_scenario(&mut j, "recordings.b.laps", serde_json::json!(5)).unwrap();
        assert_eq!(j["recordings"][1]["laps"], 5);
        set_in_scenario(
            &mut j,
            "recordings.0.sensor_settings.sonar.noise",
            serde_json::json!(0.1),
        )
        .unwrap();
        assert_eq!(j["recordings"][0]["sensor_settings"]["sonar"]["noise"], 0.1);
        set_in_scenario(
            &mut j,
            "recognisers.X.parameters.som",
            serde_json::json!({ "columns": 2 }),
        )
        .unwrap();
        assert_eq!(
            j["recognisers"][1]["parameters"]["som"],
            serde_json::json!({ "rows": 3, "columns": 2 })
        );
        set_in_scenario(
            &mut j,
            "recognisers.rce.parameters.spacing",
            serde_json::json!(2.0),
        )
        .unwrap();
        assert_eq!(j["recognisers"][0]["parameters"]["spacing"], 2.0);
        let e = set_in_scenario(&mut j, "recordings.c.laps", serde_json::json!(1)).unwrap_err();
        assert!(e.contains("recordings.c") && e.contains("\"c\""), "{e}");
        let e = set_in_scenario(&mut j, "recordings.7.laps", serde_json::json!(1)).unwrap_err();
        assert!(e.contains("index 7") && e.contains("2 element"), "{e}");
        let e = set_in_scenario(&mut j, "recordings.a.laps.x", serde_json::json!(1)).unwrap_err();
        assert!(
            e.contains("recordings.a.laps") && e.contains("not a table"),
            "{e}"
        );
    }

    #[test]
    fn shards_cover_every_point_once_in_near_equal_slices() {
        for n in 1..7 {
            for points in [0, 1, 5, 17, 100] {
                let mut seen = Vec::new();
                for k in 0..n {
                    let r = Shard::new(k, n).unwrap().range(points);
                    assert!(r.len() <= points / n + 1 && r.len() + 1 >= points / n);
                    seen.extend(r);
                }
                assert_eq!(seen, (0..points).collect::<Vec<_>>());
            }
        }
        assert_eq!(Shard::parse("2/3").unwrap(), Shard { index: 2, count: 3 });
        assert!(Shard::parse("3/3").unwrap_err().contains("0 to 2"));
        assert!(Shard::parse("1/0").is_err());
        assert!(Shard::parse("x").is_err());
    }

    fn env(pairs: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
        let map: BTreeMap<String, String> = pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        move |k| map.get(k).cloned()
    }

    #[test]
    fn shards_from_slurm_and_kubernetes_as_they_set_them() {
        // `sbatch --array=0-2`: Slurm sets the ID, COUNT, MIN, MAX and STEP.
        let slurm = env(&[
            ("SLURM_ARRAY_TASK_ID", "2"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_MAX", "2"),
            ("SLURM_ARRAY_TASK_STEP", "1"),
        ]);
        assert_eq!(
            Shard::from_env(&slurm).unwrap(),
            Some(Shard { index: 2, count: 3 })
        );
        // `--array=1-3`: the first task is shard 0.
        let slurm1 = env(&[
            ("SLURM_ARRAY_TASK_ID", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
        ]);
        assert_eq!(
            Shard::from_env(&slurm1).unwrap(),
            Some(Shard { index: 0, count: 3 })
        );
        // An Indexed Job with completions 4, JOB_COMPLETIONS set in the manifest.
        let k8s = env(&[("JOB_COMPLETION_INDEX", "3"), ("JOB_COMPLETIONS", "4")]);
        assert_eq!(
            Shard::from_env(&k8s).unwrap(),
            Some(Shard { index: 3, count: 4 })
        );
        let e = Shard::from_env(&env(&[("JOB_COMPLETION_INDEX", "0")])).unwrap_err();
        assert!(e.contains("JOB_COMPLETIONS"), "{e}");
        let e = Shard::from_env(&env(&[("SLURM_ARRAY_TASK_ID", "x")])).unwrap_err();
        assert!(e.contains("SLURM_ARRAY_TASK_ID=\"x\""), "{e}");
        assert_eq!(Shard::from_env(&env(&[])).unwrap(), None);
    }
}
