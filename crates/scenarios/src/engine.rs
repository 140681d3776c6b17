//! The engine: one path that runs any scenario. For each seed it makes the
//! recordings (cached), splits them into tests as the protocol says, then
//! for each recogniser builds it from the registry, calibrates and learns,
//! responds to every test frame in order, and scores.
//!
//! Recordings of one seed are made in parallel, and so are the recognisers
//! of one test; results are gathered in the scenario's order and every
//! random choice is seeded from the repetition's seed and a stable name, so
//! the results are the same bits on any number of threads.

use crate::error::ScenarioError;
use crate::labels::{FrameLabels, Labeller};
use crate::metrics;
use crate::recordings::{RecordingCache, make};
use crate::registry::{self, Method, MethodInfo};
use crate::results::{
    CalibrationRecord, RecogniserResult, RecordingSummary, ScenarioResult, SeedResult, Summary,
    TestResult, Timing,
};
use crate::scenario::{
    CalibrationSpec, LapSet, Metric, Protocol, RecogniserSpec, Scenario, Selection, TestSpec,
    ThresholdData,
};
use crate::seeds;
use perception::{CalibrationOptions, Frame, Response, TrainingRun, WernerParameters, calibrate};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

/// A scenario ready to run: parsed, checked, its world resolved.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The scenario.
    pub scenario: Scenario,
    /// Where it came from (a file path, or `built-in NAME`).
    pub source: String,
    /// The folder relative paths in it are resolved against.
    pub base: Option<PathBuf>,
    /// The file's text as read (comments and all), for the record.
    pub text: String,
    /// Its world.
    pub world: worlds::World,
}

/// What running one recogniser on one test gives.
type Outcome = Result<(RecogniserResult, Timing, Answers), ScenarioError>;

/// A recogniser's answers to a test's frames, in order: each response and
/// its total confidence (Ulrich & Nourbakhsh's Σ(c_b − τ_b), where the
/// method has one).
#[derive(Clone, Debug, PartialEq)]
pub struct Answers {
    /// The responses.
    pub responses: Vec<Response>,
    /// The total confidences.
    pub totals: Vec<Option<f64>>,
}

/// One recogniser of a scenario after grids are expanded.
#[derive(Clone, Debug)]
pub struct Instance {
    /// Its unique label.
    pub label: String,
    /// The method.
    pub method: &'static MethodInfo,
    /// Its parameters (the spec's, with the grid point's values set).
    pub parameters: serde_json::Value,
    /// The grid point's values.
    pub varied: BTreeMap<String, serde_json::Value>,
    /// Its calibration.
    pub calibrate: Option<CalibrationSpec>,
    /// The index of the spec it came from.
    pub spec: usize,
}

/// Set the value at a dotted `path` of `value`, making objects on the way.
/// A table is merged into a table already there (so `som = { rows = 5,
/// columns = 3 }` keeps the map's other fields), unless both name a
/// different `kind` (a tagged variant), which replaces it whole.
pub(crate) fn set_path(value: &mut serde_json::Value, path: &str, to: serde_json::Value) {
    let mut at = value;
    for key in path.split('.') {
        if !at.is_object() {
            *at = serde_json::Value::Object(Default::default());
        }
        at = at
            .as_object_mut()
            .expect("made an object above")
            .entry(key.to_string())
            .or_insert(serde_json::Value::Null);
    }
    let other_kind = match (at.get("kind"), to.get("kind")) {
        (Some(a), Some(b)) => a != b,
        _ => false,
    };
    if other_kind {
        *at = to;
    } else {
        crate::recordings::merge(at, &to);
    }
}

/// A grid value as a label writes it: strings bare, tables by their
/// values or `kind`, numbers as JSON writes them.
fn short(value: &serde_json::Value) -> String {
    match value {
        serde_json::Value::String(s) => s.clone(),
        serde_json::Value::Object(m) => {
            if let Some(serde_json::Value::String(kind)) = m.get("kind")
                && m.len() == 1
            {
                return kind.clone();
            }
            m.iter()
                .map(|(k, v)| format!("{k}={}", short(v)))
                .collect::<Vec<_>>()
                .join(" ")
        }
        other => other.to_string(),
    }
}

/// Every assignment of a grid of values (a recogniser's `vary`, a
/// scenario's `sweep`), in order: the last key varies fastest.
pub(crate) fn grid_product(
    grid: &BTreeMap<String, Vec<serde_json::Value>>,
) -> Vec<BTreeMap<String, serde_json::Value>> {
    let mut points: Vec<BTreeMap<String, serde_json::Value>> = vec![BTreeMap::new()];
    for (key, values) in grid {
        let mut next = Vec::with_capacity(points.len() * values.len());
        for p in &points {
            for v in values {
                let mut q = p.clone();
                q.insert(key.clone(), v.clone());
                next.push(q);
            }
        }
        points = next;
    }
    points
}

/// The recognisers of a spec list, grids expanded, in order. Unknown
/// methods are left out (the check reports them).
pub fn expand(specs: &[RecogniserSpec]) -> Vec<Instance> {
    let mut out = Vec::new();
    for (index, spec) in specs.iter().enumerate() {
        let Some(method) = registry::find(&spec.method) else {
            continue;
        };
        let base = spec.label.clone().unwrap_or_else(|| spec.method.clone());
        for point in grid_product(&spec.vary) {
            let mut parameters = serde_json::Value::Object(spec.parameters.clone());
            for (k, v) in &point {
                set_path(&mut parameters, k, v.clone());
            }
            let label = if point.is_empty() {
                base.clone()
            } else {
                let values: Vec<String> = point.values().map(short).collect();
                format!("{base} [{}]", values.join(", "))
            };
            out.push(Instance {
                label,
                method,
                parameters,
                varied: point,
                calibrate: spec.calibrate.clone(),
                spec: index,
            });
        }
    }
    out
}

/// One test, resolved from the protocol.
pub fn tests(scenario: &Scenario) -> Vec<TestSpec> {
    let only = |r: &Option<String>| {
        r.clone().unwrap_or_else(|| {
            scenario
                .recordings
                .first()
                .map(|r| r.name.clone())
                .unwrap_or_default()
        })
    };
    let selection = |recording: &str, laps: &str| Selection {
        recording: recording.to_string(),
        laps: laps.to_string(),
    };
    match &scenario.protocol {
        Protocol::FirstLap { recording } => {
            let r = only(recording);
            vec![TestSpec {
                name: "first lap maps, the rest test".into(),
                train: selection(&r, "0"),
                test: selection(&r, "1.."),
                held_out: None,
            }]
        }
        Protocol::SameRun { recording } => {
            let r = only(recording);
            vec![TestSpec {
                name: "every image".into(),
                train: selection(&r, "all"),
                test: selection(&r, "all"),
                held_out: None,
            }]
        }
        Protocol::CrossRuns { runs, held_out } => {
            let mut out = Vec::new();
            for a in runs {
                for b in runs {
                    if a != b {
                        out.push(TestSpec {
                            name: format!("{a} to {b}"),
                            train: selection(a, "all"),
                            test: selection(b, "all"),
                            held_out: held_out.as_ref().map(|h| selection(h, "all")),
                        });
                    }
                }
            }
            out
        }
        Protocol::Tests { tests } => tests.clone(),
    }
}

/// How much work a scenario is, in the units of [`Progress`] (one report per unit):
/// one per recording and one per recogniser test, per seed.
pub fn work(loaded: &Loaded) -> usize {
    let s = &loaded.scenario;
    s.seeds.len() * (s.recordings.len() + tests(s).len() * expand(&s.recognisers).len())
}

/// A progress report: one unit of [`work`] finished.
#[derive(Clone, Debug)]
pub struct Progress {
    /// The scenario.
    pub scenario: String,
    /// What finished, e.g. `recording laps (seed 1)`.
    pub what: String,
}

/// Frames of a selection, with their labels.
struct Selected {
    frames: Vec<Frame>,
    labels: Vec<FrameLabels>,
    /// Each frame's index in its recording.
    indices: Vec<usize>,
}

fn select(
    recordings: &BTreeMap<String, (Arc<sim::Recording>, Vec<FrameLabels>)>,
    selection: &Selection,
    scenario: &Scenario,
) -> Selected {
    let laps = LapSet::parse(&selection.laps).unwrap_or(LapSet::parse("all").expect("all parses"));
    let Some((recording, labels)) = recordings.get(&selection.recording) else {
        return Selected {
            frames: Vec::new(),
            labels: Vec::new(),
            indices: Vec::new(),
        };
    };
    let mut frames = Vec::new();
    let mut out_labels = Vec::new();
    let mut indices = Vec::new();
    for (i, ((frame, extra), l)) in recording
        .frames
        .iter()
        .zip(&recording.extras)
        .zip(labels)
        .enumerate()
    {
        if laps.contains(extra.lap) {
            indices.push(i);
            let mut f = frame.clone();
            f.truth.location = l.get(scenario.labelling);
            frames.push(f);
            out_labels.push(*l);
        }
    }
    Selected {
        frames,
        labels: out_labels,
        indices,
    }
}

fn describe(selection: &Selection) -> String {
    format!("{} laps {}", selection.recording, selection.laps)
}

/// A seed's recordings, made and labelled: what every test of the seed reads.
pub struct SeedData {
    /// The seed.
    pub seed: u64,
    by_name: BTreeMap<String, (Arc<sim::Recording>, Vec<FrameLabels>)>,
    /// What each recording was, in the scenario's order.
    pub summaries: Vec<RecordingSummary>,
    /// The locations under the scenario's labelling.
    pub locations: perception::Locations,
    /// Location, cell and room names.
    pub names: (Vec<String>, Vec<String>, Vec<String>),
}

impl SeedData {
    /// The recording named `name` with its frames' labels.
    pub fn recording(&self, name: &str) -> Option<&(Arc<sim::Recording>, Vec<FrameLabels>)> {
        self.by_name.get(name)
    }
}

/// Make (or take from the cache, or from the datasets the cache was given)
/// the recordings of repetition `seed`, in parallel, and label them.
pub fn prepare_seed(
    loaded: &Loaded,
    cache: &RecordingCache,
    seed: u64,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<SeedData, ScenarioError> {
    let scenario = &loaded.scenario;
    let recording_started = Instant::now();
    let made: Vec<Result<(Arc<sim::Recording>, bool), ScenarioError>> = scenario
        .recordings
        .par_iter()
        .enumerate()
        .map(|(i, spec)| {
            let r = match cache.dataset(&spec.name) {
                Some(given) => Ok((given, true)),
                None => {
                    make(&loaded.world, spec, seeds::recording(seed, i), cache).map_err(|e| match e
                    {
                        crate::recordings::MakeError::Sim(error) => ScenarioError::Simulation {
                            scenario: scenario.name.clone(),
                            seed,
                            recording: spec.name.clone(),
                            error: Box::new(error),
                        },
                        crate::recordings::MakeError::Spec(message) => ScenarioError::Recogniser {
                            scenario: scenario.name.clone(),
                            seed,
                            test: String::new(),
                            recogniser: format!("recording {}", spec.name),
                            message,
                        },
                    })
                }
            };
            progress(Progress {
                scenario: scenario.name.clone(),
                what: format!("recording {} (seed {seed})", spec.name),
            });
            r
        })
        .collect();
    cache.add_seconds(&scenario.name, recording_started.elapsed().as_secs_f64());
    let made = made.into_iter().collect::<Result<Vec<_>, _>>()?;
    let all: Vec<&sim::Recording> = made.iter().map(|(r, _)| r.as_ref()).collect();
    let labeller = Labeller::new(&loaded.world, &all);
    let mut by_name = BTreeMap::new();
    let mut summaries = Vec::new();
    for ((recording, _), spec) in made.iter().zip(&scenario.recordings) {
        let labels = labeller.labels(recording);
        summaries.push(summarise(recording, spec, seeds_of(scenario, seed, spec)));
        by_name.insert(spec.name.clone(), (recording.clone(), labels));
    }
    let locations = labeller.locations(scenario.labelling).clone();
    let names = (
        locations.names.clone(),
        labeller.cell_locations.names.clone(),
        labeller.room_locations.names.clone(),
    );
    Ok(SeedData {
        seed,
        by_name,
        summaries,
        locations,
        names,
    })
}

/// One test of one seed, ready for its recognisers: the training run, the
/// test and held-out frames, and what recognisers share.
pub struct TestData {
    /// The test, as the protocol resolves it.
    pub plan: TestSpec,
    /// The seed.
    pub seed: u64,
    training: TrainingRun,
    test: Selected,
    held_out: Option<Selected>,
    shared: crate::registry::Shared,
}

impl TestData {
    /// The test frames' labels, in order.
    pub fn test_labels(&self) -> &[FrameLabels] {
        &self.test.labels
    }

    /// The test frames, in order (their `truth.location` under the labelling).
    pub fn test_frames(&self) -> &[Frame] {
        &self.test.frames
    }

    /// Each test frame's index in its recording (the row of the
    /// dataset's `frames.csv`).
    pub fn test_indices(&self) -> &[usize] {
        &self.test.indices
    }

    /// The training run.
    pub fn training(&self) -> &TrainingRun {
        &self.training
    }

    /// The test's result with no recognisers yet.
    pub fn result(&self, recognisers: Vec<RecogniserResult>) -> TestResult {
        let plan = &self.plan;
        let mut test_locations: Vec<usize> =
            self.test.frames.iter().map(|f| f.truth.location).collect();
        test_locations.sort_unstable();
        test_locations.dedup();
        TestResult {
            name: plan.name.clone(),
            train: describe(&plan.train),
            test: describe(&plan.test),
            held_out: plan.held_out.as_ref().map(describe),
            training_frames: self.training.frames.len(),
            test_frames: self.test.frames.len(),
            test_locations: test_locations.len(),
            // The stops drawn over the plan: none for a dataset without
            // positions (rooms only).
            stops: self
                .test
                .frames
                .iter()
                .map(|f| [f.truth.pose.x, f.truth.pose.y])
                .filter(|p| p[0].is_finite() && p[1].is_finite())
                .collect(),
            recognisers,
        }
    }
}

/// Select a test's frames from a seed's recordings.
pub fn prepare_test(
    loaded: &Loaded,
    data: &SeedData,
    plan: &TestSpec,
) -> Result<TestData, ScenarioError> {
    let scenario = &loaded.scenario;
    let seed = data.seed;
    let train = select(&data.by_name, &plan.train, scenario);
    let test = select(&data.by_name, &plan.test, scenario);
    let held_out = plan
        .held_out
        .as_ref()
        .map(|h| select(&data.by_name, h, scenario));
    for (role, s, sel) in [
        ("train", &train, Some(&plan.train)),
        ("test", &test, Some(&plan.test)),
        (
            "held-out",
            held_out.as_ref().unwrap_or(&train),
            plan.held_out.as_ref(),
        ),
    ] {
        if let Some(sel) = sel
            && s.frames.is_empty()
        {
            return Err(ScenarioError::EmptySelection {
                scenario: scenario.name.clone(),
                seed,
                test: plan.name.clone(),
                role,
                selection: describe(sel),
            });
        }
    }
    Ok(TestData {
        plan: plan.clone(),
        seed,
        training: TrainingRun {
            frames: train.frames,
            locations: data.locations.clone(),
        },
        test,
        held_out,
        shared: crate::registry::Shared::new(seed),
    })
}

impl TestData {
    fn context<'a>(
        &'a self,
        scenario: &'a Scenario,
        progress: &'a (dyn Fn(Progress) + Sync),
    ) -> Context<'a> {
        Context {
            scenario,
            shared: &self.shared,
            seed: self.seed,
            test_name: &self.plan.name,
            training: &self.training,
            test: &self.test,
            held_out: self.held_out.as_ref(),
            progress,
        }
    }
}

/// Prepare what `instance` shares with the test's other recognisers. Call
/// it for every instance before running any of them in parallel (each
/// preparation is itself parallel: a recogniser never waits inside the
/// parallel section for work another started).
pub fn share(loaded: &Loaded, data: &TestData, instance: &Instance) -> Result<(), ScenarioError> {
    let scenario = &loaded.scenario;
    let fail = |message: String| ScenarioError::Recogniser {
        scenario: scenario.name.clone(),
        seed: data.seed,
        test: data.plan.name.clone(),
        recogniser: instance.label.clone(),
        message,
    };
    let seed_r = seeds::recogniser(data.seed, &instance.label);
    let method = (instance.method.build)(&instance.parameters, seed_r).map_err(fail)?;
    method
        .share(&data.training, &data.test.frames, &data.shared)
        .map_err(|e| fail(e.to_string()))
}

/// Whether `instance` copies its N_R from another recogniser (and so runs
/// after it); the label it copies.
pub fn copies_from(instance: &Instance) -> Option<&str> {
    match &instance.calibrate {
        Some(CalibrationSpec::Responses { like: Some(l), .. }) => Some(l),
        _ => None,
    }
}

/// The N_R a `like` calibration copies: the stored responses of the
/// recogniser labelled `like`, or of the first of its grid.
pub fn like_target(stored: &BTreeMap<String, usize>, like: &str) -> Option<usize> {
    stored.get(like).copied().or_else(|| {
        stored
            .iter()
            .find(|(k, _)| k.starts_with(&format!("{like} [")))
            .map(|(_, v)| *v)
    })
}

/// The labels a `like` calibration may copy from, in `instances`: the label
/// itself, or the first instance of that spec's grid.
pub fn like_source<'a>(instances: &'a [Instance], like: &str) -> Option<&'a Instance> {
    instances.iter().find(|o| o.label == like).or_else(|| {
        instances
            .iter()
            .find(|o| o.label.starts_with(&format!("{like} [")))
    })
}

/// Run one recogniser on a prepared test (after [`share`]); `like` is the
/// N_R to copy and whose it is, for `like` calibrations. Returns its result,
/// its timing and its responses to the test frames, in order.
pub fn run_instance(
    loaded: &Loaded,
    data: &TestData,
    instance: &Instance,
    like: Option<(usize, String)>,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<(RecogniserResult, Timing, Answers), ScenarioError> {
    run_one(&data.context(&loaded.scenario, progress), instance, like)
}

/// Run a checked scenario: every seed, test and recogniser. Returns the
/// results and the measured times.
pub fn run(
    loaded: &Loaded,
    cache: &RecordingCache,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<(ScenarioResult, Vec<Timing>), ScenarioError> {
    run_collecting(loaded, cache, progress).map(|(r, t, _)| (r, t))
}

/// One recogniser's answers on one test of one seed, with the test frames'
/// indices in their recording.
#[derive(Clone, Debug)]
pub struct Collected {
    /// The seed.
    pub seed: u64,
    /// The test's name.
    pub test: String,
    /// The recogniser's label.
    pub label: String,
    /// The test frames' indices in their recording.
    pub frames: Vec<usize>,
    /// Its answers.
    pub answers: Answers,
}

/// [`run`], also returning every recogniser's answers.
pub fn run_collecting(
    loaded: &Loaded,
    cache: &RecordingCache,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<(ScenarioResult, Vec<Timing>, Vec<Collected>), ScenarioError> {
    let mut collected = Vec::new();
    let scenario = &loaded.scenario;
    let instances = expand(&scenario.recognisers);
    let plans = tests(scenario);
    let mut seed_results = Vec::new();
    let mut timings = Vec::new();
    let mut names = (Vec::new(), Vec::new(), Vec::new());
    for &seed in &scenario.seeds {
        let data = prepare_seed(loaded, cache, seed, progress)?;
        names = data.names.clone();
        let mut test_results = Vec::new();
        for plan in &plans {
            let test = prepare_test(loaded, &data, plan)?;
            for instance in &instances {
                share(loaded, &test, instance)?;
            }
            // Recognisers that copy another's N_R wait for it.
            let independent: Vec<usize> = (0..instances.len())
                .filter(|&i| copies_from(&instances[i]).is_none())
                .collect();
            let mut results: Vec<Option<(RecogniserResult, Timing, Answers)>> =
                vec![None; instances.len()];
            let first: Vec<(usize, Outcome)> = independent
                .par_iter()
                .map(|&i| {
                    (
                        i,
                        run_instance(loaded, &test, &instances[i], None, progress),
                    )
                })
                .collect();
            for (i, r) in first {
                results[i] = Some(r?);
            }
            let stored: BTreeMap<String, usize> = results
                .iter()
                .flatten()
                .map(|(r, _, _)| (r.label.clone(), r.responses_stored))
                .collect();
            let dependent: Vec<usize> = (0..instances.len())
                .filter(|i| results[*i].is_none())
                .collect();
            let second: Vec<(usize, Outcome)> = dependent
                .par_iter()
                .map(|&i| {
                    let like = copies_from(&instances[i]).expect("only `like` calibrations wait");
                    let target = like_target(&stored, like);
                    (
                        i,
                        run_instance(
                            loaded,
                            &test,
                            &instances[i],
                            target.map(|t| (t, like.to_string())),
                            progress,
                        ),
                    )
                })
                .collect();
            for (i, r) in second {
                results[i] = Some(r?);
            }
            let mut recogniser_results = Vec::with_capacity(instances.len());
            for (r, t, a) in results.into_iter().flatten() {
                collected.push(Collected {
                    seed,
                    test: plan.name.clone(),
                    label: r.label.clone(),
                    frames: test.test_indices().to_vec(),
                    answers: a,
                });
                recogniser_results.push(r);
                timings.push(t);
            }
            test_results.push(test.result(recogniser_results));
        }
        seed_results.push(SeedResult {
            seed,
            recordings: data.summaries,
            tests: test_results,
        });
    }
    let summary = summarise_seeds(&seed_results);
    Ok((
        assemble(loaded, names, seed_results, summary),
        timings,
        collected,
    ))
}

/// A scenario's result from its seeds' results.
pub fn assemble(
    loaded: &Loaded,
    names: (Vec<String>, Vec<String>, Vec<String>),
    seed_results: Vec<SeedResult>,
    summary: Vec<Summary>,
) -> ScenarioResult {
    let scenario = &loaded.scenario;
    ScenarioResult {
        name: scenario.name.clone(),
        title: scenario.title.clone(),
        description: scenario.description.clone(),
        paper: scenario.paper.clone(),
        environment: scenario.environment.clone(),
        world: loaded.world.name.clone(),
        world_toml: loaded.world.to_toml_string().unwrap_or_default(),
        source: loaded.source.clone(),
        scenario_toml: scenario.to_toml_string().unwrap_or_default(),
        scenario_file: loaded.text.clone(),
        labelling: match scenario.labelling {
            crate::scenario::Labelling::Cells => "cells".into(),
            crate::scenario::Labelling::Rooms => "rooms".into(),
        },
        locations: names.0,
        cells: names.1,
        rooms: names.2,
        seeds: seed_results,
        summary,
    }
}
fn seeds_of(scenario: &Scenario, seed: u64, spec: &crate::scenario::RecordingSpec) -> u64 {
    let index = scenario
        .recordings
        .iter()
        .position(|r| r.name == spec.name)
        .unwrap_or(0);
    seeds::recording(seed, index)
}

fn summarise(
    recording: &sim::Recording,
    spec: &crate::scenario::RecordingSpec,
    seed: u64,
) -> RecordingSummary {
    let mut cells: Vec<(i64, i64)> = recording.extras.iter().map(|e| e.cell).collect();
    cells.sort_unstable();
    cells.dedup();
    let mut rooms: Vec<usize> = recording.frames.iter().map(|f| f.truth.location).collect();
    rooms.sort_unstable();
    rooms.dedup();
    let first: Vec<[f64; 2]> = recording
        .frames
        .iter()
        .zip(&recording.extras)
        .filter(|(_, e)| e.lap == 0)
        .map(|(f, _)| [f.truth.pose.x, f.truth.pose.y])
        .collect();
    let mut spread: Vec<f64> = recording
        .frames
        .iter()
        .zip(&recording.extras)
        .filter(|(_, e)| e.lap > 0)
        .map(|(f, _)| {
            first
                .iter()
                .map(|p| (p[0] - f.truth.pose.x).hypot(p[1] - f.truth.pose.y))
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    spread.sort_by(f64::total_cmp);
    // A dataset without positions (rooms only) has no spread to report.
    let lap_spread_m = (!spread.is_empty() && recording.has_positions())
        .then(|| (spread[spread.len() / 2], spread[spread.len() - 1]));
    RecordingSummary {
        name: spec.name.clone(),
        route: recording.route.clone(),
        frames: recording.frames.len(),
        laps: recording
            .extras
            .iter()
            .map(|e| e.lap + 1)
            .max()
            .unwrap_or(0),
        length_m: recording.frames.last().map_or(0.0, |f| f.truth.travelled),
        seed,
        cells_visited: cells.len(),
        rooms_visited: rooms.len(),
        lap_spread_m,
    }
}

/// What one recogniser run needs.
struct Context<'a> {
    scenario: &'a Scenario,
    shared: &'a crate::registry::Shared,
    seed: u64,
    test_name: &'a str,
    training: &'a TrainingRun,
    test: &'a Selected,
    held_out: Option<&'a Selected>,
    progress: &'a (dyn Fn(Progress) + Sync),
}

fn run_one(
    cx: &Context<'_>,
    instance: &Instance,
    like: Option<(usize, String)>,
) -> Result<(RecogniserResult, Timing, Answers), ScenarioError> {
    let fail = |message: String| ScenarioError::Recogniser {
        scenario: cx.scenario.name.clone(),
        seed: cx.seed,
        test: cx.test_name.to_string(),
        recogniser: instance.label.clone(),
        message,
    };
    let seed = seeds::recogniser(cx.seed, &instance.label);
    let mut method: Box<dyn Method> =
        (instance.method.build)(&instance.parameters, seed).map_err(fail)?;
    let started = Instant::now();
    let mut learns = 1usize;
    let calibration = match &instance.calibrate {
        Some(CalibrationSpec::Responses {
            target,
            like: like_label,
        }) => {
            let (target, from) = match (target, like_label, &like) {
                (Some(t), _, _) => (*t, "given".to_string()),
                (None, Some(_), Some((t, l))) => (*t, l.clone()),
                _ => return Err(fail("its `like` recogniser gave no N_R".into())),
            };
            let tunable = method.tunable().ok_or_else(|| {
                fail(format!(
                    "{} has no parameter to tune to N_R",
                    instance.method.name
                ))
            })?;
            let options = CalibrationOptions {
                seed,
                ..CalibrationOptions::default()
            };
            let found = calibrate(tunable, cx.training, target, &options)
                .map_err(|e| fail(e.to_string()))?;
            learns = found.trials.len()
                + usize::from(found.trials.last().map(|t| t.parameter) != Some(found.parameter));
            Some(CalibrationRecord::Responses {
                parameter: found.parameter_name,
                value: found.parameter,
                target,
                target_from: from,
                reached: found.response_count,
            })
        }
        Some(CalibrationSpec::BandThresholds { from }) => {
            method
                .learn(cx.training, cx.shared)
                .map_err(|e| fail(e.to_string()))?;
            let ulrich = method
                .ulrich()
                .ok_or_else(|| fail(format!("{} has no band thresholds", instance.method.name)))?;
            let thresholds = match from {
                ThresholdData::TestData => {
                    ulrich.set_band_thresholds_from_test_data(&cx.test.frames)
                }
                ThresholdData::HeldOut => {
                    let held = cx.held_out.ok_or_else(|| {
                        fail("held-out thresholds need a held-out selection".into())
                    })?;
                    ulrich.calibrate_band_thresholds(&held.frames)
                }
            }
            .map_err(|e| fail(e.to_string()))?;
            Some(CalibrationRecord::BandThresholds {
                source: match from {
                    ThresholdData::TestData => "test_data".into(),
                    ThresholdData::HeldOut => "held_out".into(),
                },
                thresholds: thresholds.to_vec(),
            })
        }
        None => {
            method
                .learn(cx.training, cx.shared)
                .map_err(|e| fail(e.to_string()))?;
            None
        }
    };
    let learn_s = started.elapsed().as_secs_f64();
    let stored = method.recogniser().response_count();
    // Respond to every test frame in order, from the known start.
    method.recogniser_mut().reset();
    if let Some(first) = cx.test.frames.first() {
        method.start_at(first.truth.location);
    }
    method
        .prepare_test(&cx.test.frames)
        .map_err(|e| fail(e.to_string()))?;
    let mut responses: Vec<Response> = Vec::with_capacity(cx.test.frames.len());
    let mut totals = Vec::with_capacity(cx.test.frames.len());
    let mut times = Vec::with_capacity(cx.test.frames.len());
    for (i, frame) in cx.test.frames.iter().enumerate() {
        let t = Instant::now();
        let r = method.respond(frame, i).map_err(|e| fail(e.to_string()))?;
        times.push(t.elapsed().as_secs_f64());
        totals.push(method.total_confidence());
        responses.push(r);
    }
    times.sort_by(f64::total_cmp);
    let per_response_s = times.get(times.len() / 2).copied().unwrap_or(0.0);
    let metrics = &cx.scenario.metrics;
    let shuffles = cx.scenario.scoring.shuffles;
    let score_seed = seeds::mix(seed, seeds::name_stream(cx.test_name));
    let answers: Vec<Option<usize>> = responses.iter().map(|r| r.response).collect();
    let cells: Vec<usize> = cx.test.labels.iter().map(|l| l.cell).collect();
    let rooms: Vec<usize> = cx.test.labels.iter().map(|l| l.room).collect();
    let truth: Vec<usize> = cx.test.frames.iter().map(|f| f.truth.location).collect();
    let wants = |m: Metric| metrics.contains(&m);
    let mut used: Vec<usize> = answers.iter().flatten().copied().collect();
    used.sort_unstable();
    used.dedup();
    let werner = if wants(Metric::Werner) {
        match method.som() {
            Some(som) => Some(
                metrics::werner(
                    som,
                    &cx.test.frames,
                    &method
                        .test_features(&cx.test.frames)
                        .unwrap_or_else(|| Err("no features".into()))
                        .map_err(fail)?,
                    &rooms,
                    &WernerParameters::default(),
                    shuffles,
                    seeds::mix(score_seed, 3),
                )
                .map_err(fail)?,
            ),
            None => None,
        }
    } else {
        None
    };
    let result = RecogniserResult {
        label: instance.label.clone(),
        method: instance.method.name.to_string(),
        parameters: instance.parameters.clone(),
        varied: instance.varied.clone(),
        calibration,
        responses_stored: stored,
        responses_used: used.len(),
        bytes_per_place: method
            .stored_bytes()
            .map(|b| b as f64 / stored.max(1) as f64),
        unanswered: answers.iter().filter(|a| a.is_none()).count(),
        uncertainty_cells: wants(Metric::Uncertainty)
            .then(|| metrics::uncertainty(&cells, &answers, shuffles, seeds::mix(score_seed, 1)))
            .flatten(),
        uncertainty_rooms: wants(Metric::Uncertainty)
            .then(|| metrics::uncertainty(&rooms, &answers, shuffles, seeds::mix(score_seed, 2)))
            .flatten(),
        classification: wants(Metric::Classification)
            .then(|| {
                metrics::classification(
                    &truth,
                    &responses,
                    &totals,
                    cx.scenario.scoring.transition_frames,
                )
            })
            .flatten(),
        werner,
        confusion: wants(Metric::Confusion)
            .then(|| metrics::confusion(&truth, &responses, cx.training.locations.names.len())),
    };
    let timing = Timing {
        scenario: cx.scenario.name.clone(),
        seed: cx.seed,
        test: cx.test_name.to_string(),
        label: instance.label.clone(),
        learn_s,
        per_learned_frame_s: learn_s / (learns.max(1) * cx.training.frames.len().max(1)) as f64,
        per_response_s,
        per_match_s: per_response_s / stored.max(1) as f64,
        responses_stored: stored,
    };
    (cx.progress)(Progress {
        scenario: cx.scenario.name.clone(),
        what: format!("{} on {} (seed {})", instance.label, cx.test_name, cx.seed),
    });
    Ok((result, timing, Answers { responses, totals }))
}

/// Each test's and recogniser's scores over the seeds.
pub fn summarise_seeds(seeds: &[SeedResult]) -> Vec<Summary> {
    let mut out: Vec<Summary> = Vec::new();
    let Some(first) = seeds.first() else {
        return out;
    };
    for (t, test) in first.tests.iter().enumerate() {
        for (k, r) in test.recognisers.iter().enumerate() {
            let mut values: BTreeMap<String, Vec<f64>> = BTreeMap::new();
            for s in seeds {
                if let Some(other) = s.tests.get(t).and_then(|t| t.recognisers.get(k)) {
                    for (name, v) in other.scores() {
                        values.entry(name).or_default().push(v);
                    }
                }
            }
            out.push(Summary {
                test: test.name.clone(),
                label: r.label.clone(),
                method: r.method.clone(),
                varied: r.varied.clone(),
                scores: values
                    .into_iter()
                    .map(|(k, v)| (k, metrics::estimate(&v)))
                    .collect(),
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grids_expand_to_their_product_with_labels() {
        let specs: Vec<RecogniserSpec> = toml::from_str::<toml::Table>(
            r#"
            [[r]]
            label = "SOM"
            method = "self_organising_map"
            vary = { "som.rows" = [3, 4], "som.dissimilarity" = [{ kind = "euclidean" }, { kind = "manhattan" }] }
            "#,
        )
        .unwrap()["r"]
            .clone()
            .try_into()
            .unwrap();
        let all = expand(&specs);
        assert_eq!(all.len(), 4);
        assert_eq!(all[0].label, "SOM [euclidean, 3]");
        assert_eq!(all[0].parameters["som"]["rows"], 3);
        assert_eq!(all[3].label, "SOM [manhattan, 4]");
        assert_eq!(
            all[3].parameters["som"]["dissimilarity"]["kind"],
            "manhattan"
        );
    }

    #[test]
    fn a_grid_table_merges_unless_its_kind_differs() {
        let mut v = serde_json::json!({ "som": { "rows": 9, "epochs": 100 }, "feature": { "kind": "entropy_constrained", "clusters": 16 } });
        set_path(
            &mut v,
            "som",
            serde_json::json!({ "rows": 5, "columns": 3 }),
        );
        assert_eq!(
            v["som"],
            serde_json::json!({ "rows": 5, "columns": 3, "epochs": 100 })
        );
        set_path(
            &mut v,
            "feature",
            serde_json::json!({ "kind": "entropy_constrained", "clusters": 32 }),
        );
        assert_eq!(v["feature"]["clusters"], 32);
        set_path(
            &mut v,
            "feature",
            serde_json::json!({ "kind": "plain_rgb" }),
        );
        assert_eq!(v["feature"], serde_json::json!({ "kind": "plain_rgb" }));
    }

    #[test]
    fn protocols_resolve_to_tests() {
        let s = Scenario::from_toml_str(
            r#"
            name = "x"
            world = "ulrich-apartment"
            [[recordings]]
            name = "a"
            laps = 1
            [[recordings]]
            name = "b"
            laps = 1
            [[recordings]]
            name = "c"
            laps = 1
            [protocol]
            kind = "cross_runs"
            runs = ["a", "b"]
            held_out = "c"
            [[recognisers]]
            method = "oracle"
            "#,
            "x.toml",
        )
        .unwrap();
        let t = tests(&s);
        assert_eq!(t.len(), 2);
        assert_eq!(t[0].name, "a to b");
        assert_eq!(t[1].train.recording, "b");
        assert_eq!(t[1].held_out.as_ref().unwrap().recording, "c");
    }
}
