//! The scenario file format: an experiment as data.
//!
//! A scenario names the world, the recordings to make in it (laps, seed,
//! frame schedule, sensors, perturbations per run or per lap), the protocol
//! (which runs or laps train and which test), the labelling the recognisers
//! learn with, the recognisers by registry name with their parameters and
//! calibration, the metrics and the seeds. TOML is the main format, JSON is
//! accepted too; `schema/scenario.schema.json` is generated from these types.
//!
//! ```
//! let scenario = scenarios::Scenario::from_toml_str(r#"
//!     name = "tiny"
//!     world = "duckett-a"
//!     seeds = [1]
//!     [[recordings]]
//!     name = "laps"
//!     laps = 2
//!     sensors = ["sonar"]
//!     [protocol]
//!     kind = "first_lap"
//!     [[recognisers]]
//!     method = "nearest_neighbour"
//!     parameters = { spacing = 1.5 }
//! "#, "tiny.toml").unwrap();
//! assert_eq!(scenario.recordings[0].laps, 2);
//! ```

use crate::error::ScenarioError;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// One experiment: world, recordings, protocol, labelling, recognisers,
/// metrics and seeds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// A short name, unique in a study: letters, digits, `-` and `_`.
    pub name: String,
    /// A one-line title for reports.
    #[serde(default)]
    pub title: String,
    /// What the experiment is for, and every choice it makes with the paper's
    /// section it follows.
    #[serde(default)]
    pub description: String,
    /// The paper whose experiment this reproduces, when it does one:
    /// `duckett-nehmzow-2000`, `ulrich-nourbakhsh-2000` or
    /// `werner-sitte-maire-2007`. The study compares such scenarios with the
    /// paper's own numbers.
    #[serde(default)]
    pub paper: Option<String>,
    /// Which of the paper's environments or tests this is (e.g. `A` of
    /// Duckett & Nehmzow's Table 1).
    #[serde(default)]
    pub environment: Option<String>,
    /// The world: a built-in world's name, or a world file (TOML or JSON)
    /// relative to the scenario file.
    pub world: String,
    /// The recordings to make in the world, each a run of the robot.
    pub recordings: Vec<RecordingSpec>,
    /// Which frames train and which test.
    pub protocol: Protocol,
    /// What the recognisers learn as locations. Default `cells`.
    #[serde(default)]
    pub labelling: Labelling,
    /// The recognisers, by registry name (`placebench scenario recognisers`).
    pub recognisers: Vec<RecogniserSpec>,
    /// What to score; default every metric that applies.
    #[serde(default = "Metric::all")]
    pub metrics: Vec<Metric>,
    /// The seeds: every random choice of one repetition (recordings,
    /// recognisers, shuffles) flows from its seed. Results are given per
    /// seed and as a mean with a 95 % interval. Default `[1]`.
    #[serde(default = "default_seeds")]
    pub seeds: Vec<u64>,
    /// Scoring options.
    #[serde(default)]
    pub scoring: ScoringOptions,
    /// A sweep (`placebench sweep`): each key a dotted path into this
    /// scenario as its file writes it, each value the list of values that
    /// path takes; the sweep runs the scenario once per point of the
    /// product. A list is entered by an element's index or by its `name`
    /// (recordings) or `label`, else `method` (recognisers), e.g.
    /// `"recordings.tour.sensor_settings.camera.noise_sigma" = [0.0, 0.02]`,
    /// `"recordings.laps.perturbations.0.gain" = [0.6, 1.0]` or
    /// `"recognisers.SOM.parameters.som.epochs" = [100, 500]`; a table value
    /// merges into a table already there, as `vary` does. Seeds are not
    /// swept here: every seed of `seeds` is a point already. `placebench
    /// run` ignores the sweep and runs the scenario as written.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    #[schemars(with = "BTreeMap<String, Vec<serde_json::Value>>")]
    pub sweep: BTreeMap<String, Vec<serde_json::Value>>,
}

fn default_seeds() -> Vec<u64> {
    vec![1]
}

/// One run of the robot through the world.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RecordingSpec {
    /// Its name, which the protocol refers to.
    pub name: String,
    /// The route; default the world's first.
    #[serde(default)]
    pub route: Option<String>,
    /// Laps to drive, at least 1.
    pub laps: u32,
    /// Drive the route backwards (waypoint routes only: the waypoints in
    /// reverse order).
    #[serde(default)]
    pub reverse: bool,
    /// When frames are taken; default a stop every 0.5 m (Duckett &
    /// Nehmzow, section "Experiments").
    #[serde(default)]
    #[schemars(with = "serde_json::Value")]
    pub schedule: Option<sim::FrameSchedule>,
    /// The sensors the robot carries; default all three. Sensors not
    /// listed are off, which makes recording faster.
    #[serde(default = "SensorKind::all")]
    pub sensors: Vec<SensorKind>,
    /// Whether the camera also renders the catadioptric donut image
    /// (datasets want it; recognisers read the ring). Default false.
    #[serde(default)]
    pub donut: bool,
    /// Settings of the sensors carried, as `sim`'s configuration types
    /// write them (`camera`, `sonar`, `laser`, `odometry`, `compass`
    /// tables); what is not given keeps its default.
    #[serde(default)]
    #[schemars(with = "BTreeMap<String, serde_json::Value>")]
    pub sensor_settings: BTreeMap<String, serde_json::Value>,
    /// Robot settings (`sim::RobotConfig` fields); what is not given keeps its default.
    #[serde(default)]
    #[schemars(with = "BTreeMap<String, serde_json::Value>")]
    pub robot: BTreeMap<String, serde_json::Value>,
    /// Changes to the world and sensors for the whole run, in order
    /// (`sim::Perturbation`, tagged by `kind`).
    #[serde(default)]
    #[schemars(with = "Vec<PerturbationSchema>")]
    pub perturbations: Vec<sim::Perturbation>,
    /// Changes for some laps only. A run with lap perturbations is driven
    /// as consecutive groups of laps with the same changes, each group from
    /// the route's start, seeded from the run's seed and the group's first
    /// lap; lap numbers count on across the groups.
    #[serde(default)]
    pub lap_perturbations: Vec<LapPerturbations>,
}

/// Perturbations that apply to some laps of a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LapPerturbations {
    /// The laps, counted from 0: `"2"`, `"1-3"`, `"4.."`, `"0,2,4"` or `"all"`.
    pub laps: String,
    /// The changes, applied after the run's own.
    #[schemars(with = "Vec<PerturbationSchema>")]
    pub perturbations: Vec<sim::Perturbation>,
}

/// A sensor the robot may carry.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize, JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum SensorKind {
    /// The panoramic camera (the unwarped ring).
    Ring,
    /// The sonar ring, 144 readings a stop.
    Sonar,
    /// The planar laser.
    Laser,
}

impl SensorKind {
    /// All three.
    pub fn all() -> Vec<SensorKind> {
        vec![SensorKind::Ring, SensorKind::Sonar, SensorKind::Laser]
    }

    /// The name as written in scenario files.
    pub fn name(self) -> &'static str {
        match self {
            SensorKind::Ring => "ring",
            SensorKind::Sonar => "sonar",
            SensorKind::Laser => "laser",
        }
    }
}

/// Which frames train and which test.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Protocol {
    /// Duckett & Nehmzow (section "Performance Measurement"): "the data
    /// from the robot's first lap ... was used for landmark learning ("map
    /// building"), and the data from the subsequent laps was used for
    /// testing". One test.
    FirstLap {
        /// The recording; default the only one.
        #[serde(default)]
        recording: Option<String>,
    },
    /// Ulrich & Nourbakhsh (section 6): "One of the sequences is used as
    /// training data, while the other sequence is used as test data", each
    /// environment "evaluated twice": one test per ordered pair of the runs.
    CrossRuns {
        /// The runs (recording names), at least two.
        runs: Vec<String>,
        /// A run that is neither trained nor scored, used only to calibrate
        /// (e.g. Ulrich & Nourbakhsh's band thresholds, held out).
        #[serde(default)]
        held_out: Option<String>,
    },
    /// Werner, Sitte & Maire (section III): the map is learned from every
    /// image and evaluated on the same images. One test.
    SameRun {
        /// The recording; default the only one.
        #[serde(default)]
        recording: Option<String>,
    },
    /// Tests spelled out.
    Tests {
        /// The tests, each a training and a test selection.
        tests: Vec<TestSpec>,
    },
}

/// One test: what trains, what is scored, and what calibrates.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TestSpec {
    /// The test's name in results.
    pub name: String,
    /// The frames learned from.
    pub train: Selection,
    /// The frames scored.
    pub test: Selection,
    /// Frames used only to calibrate, neither learned nor scored.
    #[serde(default)]
    pub held_out: Option<Selection>,
}

/// Some laps of one recording.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Selection {
    /// The recording's name.
    pub recording: String,
    /// The laps, counted from 0: `"0"`, `"1-3"`, `"1.."`, `"0,2"` or
    /// `"all"` (the default).
    #[serde(default = "all_laps")]
    pub laps: String,
}

fn all_laps() -> String {
    "all".into()
}

/// What the recognisers learn as the true location of a frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Labelling {
    /// The cell of the world's location grid (Duckett & Nehmzow's 6 m x 6 m
    /// bins of corrected odometry, section "Performance Measurement"); two
    /// cells are adjacent when they share an edge.
    #[default]
    Cells,
    /// The room the robot is in (Ulrich & Nourbakhsh's locations, section
    /// 2); rooms are adjacent when the robot drove from one to the other.
    Rooms,
}

/// One recogniser, or a grid of them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RecogniserSpec {
    /// Its name in results; default the method's registry name. Unique in
    /// the scenario (a grid appends its values).
    #[serde(default)]
    pub label: Option<String>,
    /// The registry name of the method (`placebench scenario recognisers`).
    pub method: String,
    /// The method's parameters; what is not given keeps its default.
    #[serde(default)]
    #[schemars(with = "BTreeMap<String, serde_json::Value>")]
    pub parameters: serde_json::Map<String, serde_json::Value>,
    /// How a parameter is tuned before the test, if at all.
    #[serde(default)]
    pub calibrate: Option<CalibrationSpec>,
    /// A grid: each key a dotted path into the parameters
    /// (`som.dissimilarity`), each value the list of values it takes; one
    /// recogniser per point of the product, labelled with its values.
    #[serde(default)]
    #[schemars(with = "BTreeMap<String, Vec<serde_json::Value>>")]
    pub vary: BTreeMap<String, Vec<serde_json::Value>>,
}

/// How a recogniser is calibrated before it is tested.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum CalibrationSpec {
    /// Tune the method's own parameter until it stores a number of
    /// responses N_R (Duckett & Nehmzow, section "Experiments": "the
    /// parameters for each of the mechanisms were configured as closely as
    /// possible so that each system produced the same number of responses").
    Responses {
        /// N_R, when given as a number.
        #[serde(default)]
        target: Option<usize>,
        /// As many responses as the recogniser with this label stores after
        /// learning the same training frames.
        #[serde(default)]
        like: Option<String>,
    },
    /// Ulrich & Nourbakhsh's band thresholds (section 6): each band's
    /// threshold is the highest confidence of its wrong votes.
    BandThresholds {
        /// Whose wrong votes: `test_data` (the paper's way, optimistic) or
        /// `held_out` (the protocol's held-out frames).
        from: ThresholdData,
    },
}

/// Which frames set Ulrich & Nourbakhsh's band thresholds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ThresholdData {
    /// The test frames themselves, as the paper did.
    TestData,
    /// Frames held out from training and testing.
    HeldOut,
}

/// A family of scores.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize, JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Metric {
    /// Duckett & Nehmzow's uncertainty coefficient U(L|R) over cells and
    /// over rooms, with its chance level.
    Uncertainty,
    /// Ulrich & Nourbakhsh's Table 1: confident correct and wrong,
    /// uncertain and confused at locations and transitions, average
    /// confidence (recognisers that report a status).
    Classification,
    /// Werner et al.'s σ̄ and mean maximum distance, aliases and outliers
    /// (self-organising maps), with chance and oracle levels.
    Werner,
    /// Time per match, per learned frame, and per response.
    Cost,
    /// The confusion table of responses against true locations, and each
    /// test stop's outcome for the plan.
    Confusion,
}

impl Metric {
    /// Every metric.
    pub fn all() -> Vec<Metric> {
        vec![
            Metric::Uncertainty,
            Metric::Classification,
            Metric::Werner,
            Metric::Cost,
            Metric::Confusion,
        ]
    }
}

/// Options of the scoring.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct ScoringOptions {
    /// Shuffles of the responses over the test frames whose mean U is the
    /// chance level; at least 20. Default 20.
    pub shuffles: usize,
    /// A test frame is a transition frame when the true location changes
    /// within this many frames of it, before or after (Ulrich & Nourbakhsh
    /// split their table into location and transition frames without
    /// saying how). Default 2.
    pub transition_frames: usize,
}

impl Default for ScoringOptions {
    fn default() -> Self {
        Self {
            shuffles: 20,
            transition_frames: 2,
        }
    }
}

/// A set of laps, parsed from `"all"`, `"3"`, `"1-3"`, `"2.."` or a
/// comma-separated list of those.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LapSet {
    parts: Vec<(u32, Option<u32>)>,
}

impl LapSet {
    /// Parse a lap set; the error says what was expected.
    pub fn parse(text: &str) -> Result<LapSet, String> {
        let text = text.trim();
        if text == "all" {
            return Ok(LapSet {
                parts: vec![(0, None)],
            });
        }
        let mut parts = Vec::new();
        for part in text.split(',') {
            let part = part.trim();
            let number = |s: &str| {
                s.trim().parse::<u32>().map_err(|_| {
                    format!(
                        "{text:?} is not a lap set (\"all\", \"3\", \"1-3\", \"2..\" or a list such as \"0,2\")"
                    )
                })
            };
            if let Some(from) = part.strip_suffix("..") {
                parts.push((number(from)?, None));
            } else if let Some((a, b)) = part.split_once('-') {
                let (a, b) = (number(a)?, number(b)?);
                if b < a {
                    return Err(format!("lap range {part:?} runs backwards"));
                }
                parts.push((a, Some(b)));
            } else {
                let n = number(part)?;
                parts.push((n, Some(n)));
            }
        }
        Ok(LapSet { parts })
    }

    /// Whether lap `lap` is in the set.
    pub fn contains(&self, lap: u32) -> bool {
        self.parts
            .iter()
            .any(|&(a, b)| lap >= a && b.is_none_or(|b| lap <= b))
    }

    /// The highest lap named explicitly (the end of a range or a single
    /// lap); `None` for open sets such as `"2.."`, whose start is returned
    /// by [`LapSet::lowest`].
    pub fn highest(&self) -> Option<u32> {
        self.parts
            .iter()
            .map(|&(a, b)| b.unwrap_or(a))
            .max()
            .filter(|_| self.parts.iter().all(|p| p.1.is_some()))
    }

    /// The lowest lap of the set.
    pub fn lowest(&self) -> u32 {
        self.parts.iter().map(|p| p.0).min().unwrap_or(0)
    }

    /// The laps of the set among `0..laps`.
    pub fn within(&self, laps: u32) -> Vec<u32> {
        (0..laps).filter(|&l| self.contains(l)).collect()
    }
}

impl Scenario {
    /// Parse a scenario from TOML text; `source` names where the text came
    /// from, for error messages (syntax and type errors give the line and
    /// column). Meaning is checked by [`crate::check`].
    pub fn from_toml_str(text: &str, source: &str) -> Result<Scenario, ScenarioError> {
        Ok(worlds::parse_toml(text, source)?)
    }

    /// Parse a scenario from JSON text.
    pub fn from_json_str(text: &str, source: &str) -> Result<Scenario, ScenarioError> {
        Ok(worlds::parse_json(text, source)?)
    }

    /// Parse TOML or JSON by the name's extension (`.json` is JSON, anything
    /// else TOML).
    pub fn from_str_named(text: &str, source: &str) -> Result<Scenario, ScenarioError> {
        if source.to_ascii_lowercase().ends_with(".json") {
            Scenario::from_json_str(text, source)
        } else {
            Scenario::from_toml_str(text, source)
        }
    }

    /// The scenario as TOML that [`Scenario::from_toml_str`] reads back equal.
    pub fn to_toml_string(&self) -> Result<String, ScenarioError> {
        toml::to_string_pretty(self).map_err(|e| ScenarioError::Serialize {
            scenario: self.name.clone(),
            message: e.to_string(),
        })
    }

    /// The recording named `name`.
    pub fn recording(&self, name: &str) -> Option<&RecordingSpec> {
        self.recordings.iter().find(|r| r.name == name)
    }
}

/// The JSON Schema of the scenario format.
pub fn schema() -> schemars::Schema {
    schemars::schema_for!(Scenario)
}

/// The schema as pretty-printed JSON ending in a newline: exactly the text
/// of `schema/scenario.schema.json` (a test fails when they differ; run it
/// with `UPDATE_SCHEMA=1` to rewrite the file).
pub fn schema_json() -> String {
    let mut text = serde_json::to_string_pretty(&schema())
        .expect("a schemars schema is plain JSON and always serialises");
    text.push('\n');
    text
}

/// The schema of one `sim::Perturbation`: a table tagged by `kind` (the
/// simulator's types carry no schema of their own, so the kinds are listed
/// here and a test keeps the list equal to the simulator's).
pub struct PerturbationSchema;

/// The perturbation kinds, as scenario files write them.
pub const PERTURBATION_KINDS: &[&str] = &[
    "illumination",
    "light_level",
    "people",
    "add_person",
    "remove_person",
    "door",
    "all_doors",
    "move_furniture",
    "time_of_day",
    "daylight",
    "camera_exposure",
    "sonar_faults",
];

impl JsonSchema for PerturbationSchema {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "Perturbation".into()
    }

    fn json_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
        schemars::json_schema!({
            "description": "A change to the world or the sensors (sim::Perturbation), tagged by `kind`; its other fields are the variant's (see the sim crate's docs), e.g. { kind = \"illumination\", gain = 0.8, cast = [1.0, 0.92, 0.8] } or { kind = \"door\", name = \"kitchen-hall\", open = false }.",
            "type": "object",
            "required": ["kind"],
            "properties": { "kind": { "enum": PERTURBATION_KINDS } }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_checked_in_schema_is_current() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../schema/scenario.schema.json"
        );
        let now = schema_json();
        if std::env::var_os("UPDATE_SCHEMA").is_some() {
            std::fs::write(path, &now).unwrap();
        }
        let checked_in = std::fs::read_to_string(path).unwrap_or_default();
        assert!(
            checked_in == now,
            "schema/scenario.schema.json is stale: run `cargo run --release -- scenario schema > schema/scenario.schema.json` (or this test with UPDATE_SCHEMA=1)"
        );
    }

    #[test]
    fn the_perturbation_kinds_are_the_simulators() {
        // Each listed kind parses as a perturbation (with its fields), and
        // an unlisted one does not.
        let examples = [
            r#"{"kind":"illumination","gain":1.0}"#,
            r#"{"kind":"light_level","name":"l","level":0.5}"#,
            r#"{"kind":"people","present":false}"#,
            r##"{"kind":"add_person","person":{"name":"p","path":[[0,0],[1,0]],"speed":1.0,"clothing":"#ffffff"}}"##,
            r#"{"kind":"remove_person","name":"p"}"#,
            r#"{"kind":"door","name":"d","open":true}"#,
            r#"{"kind":"all_doors","open":true}"#,
            r#"{"kind":"move_furniture","name":"f","offset":[1,0]}"#,
            r#"{"kind":"time_of_day","hour":9.0}"#,
            r#"{"kind":"daylight","gain":0.5,"facing_deg":90.0}"#,
            r#"{"kind":"camera_exposure","exposure":1.0}"#,
            r#"{"kind":"sonar_faults"}"#,
        ];
        assert_eq!(examples.len(), PERTURBATION_KINDS.len());
        for (kind, text) in PERTURBATION_KINDS.iter().zip(examples) {
            let p: sim::Perturbation =
                serde_json::from_str(text).unwrap_or_else(|e| panic!("{kind}: {e}"));
            let back = serde_json::to_value(&p).unwrap();
            assert_eq!(back["kind"], *kind);
        }
        assert!(serde_json::from_str::<sim::Perturbation>(r#"{"kind":"earthquake"}"#).is_err());
    }

    #[test]
    fn lap_sets() {
        let all = LapSet::parse("all").unwrap();
        assert!(all.contains(0) && all.contains(99));
        let rest = LapSet::parse("1..").unwrap();
        assert!(!rest.contains(0) && rest.contains(1) && rest.contains(7));
        assert_eq!(rest.highest(), None);
        assert_eq!(rest.lowest(), 1);
        let some = LapSet::parse("0, 2-3,5").unwrap();
        assert_eq!(some.within(7), vec![0, 2, 3, 5]);
        assert_eq!(some.highest(), Some(5));
        assert!(LapSet::parse("3-1").unwrap_err().contains("backwards"));
        assert!(LapSet::parse("x").unwrap_err().contains("not a lap set"));
        assert!(LapSet::parse("").is_err());
    }

    #[test]
    fn a_syntax_error_names_the_line_and_column() {
        let error = Scenario::from_toml_str("name = \"x\"\nworld = 3\n", "bad.toml").unwrap_err();
        assert!(
            error.to_string().starts_with("bad.toml:2:9: TOML error"),
            "{error}"
        );
        let error = Scenario::from_toml_str(
            "name = \"x\"\nworld = \"w\"\nrecordings = []\nrecognisers = []\nbogus = 1\n[protocol]\nkind = \"first_lap\"\n",
            "bad.toml",
        )
        .unwrap_err();
        assert!(error.to_string().contains("bogus"), "{error}");
    }
}
