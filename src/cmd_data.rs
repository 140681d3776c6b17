//! `placebench eval` and `placebench score`: the study's recognisers, or
//! anyone's responses, scored on a recorded dataset (the folder layout
//! `placebench simulate` writes), with the study's results and report.

use anyhow::{Context, Result, bail};
use clap::Args;
use scenarios::Labelling;
use scenarios::labels::Labeller;
use scenarios::results::{ScenarioResult, SeedResult};
use scenarios::study::{Provenance, StudyResults, StudyTimings};
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

fn provenance(scenarios: Vec<(String, String)>) -> Provenance {
    Provenance {
        software: format!("placebench {}", env!("CARGO_PKG_VERSION")),
        commit: option_env!("PLACEBENCH_COMMIT").map(str::to_string),
        command: std::env::args().collect(),
        scenarios,
    }
}

fn load_dataset(dir: &std::path::Path) -> Result<sim::Recording> {
    sim::Recording::load(dir).with_context(|| format!("reading the dataset {}", dir.display()))
}

/// Options of `placebench eval`.
#[derive(Args, Debug, Clone)]
pub struct EvalArgs {
    /// The recorded dataset: `DIR` for a scenario of one recording, or
    /// `NAME=DIR` for the scenario's recording NAME (give one per recording).
    #[arg(long, required = true)]
    pub dataset: Vec<String>,
    /// The scenario (a file or a built-in name) whose protocol, labelling,
    /// recognisers and metrics to use; its recordings are the datasets.
    #[arg(long)]
    pub scenario: String,
    /// Where the report goes.
    #[arg(long, default_value = "placebench-out")]
    pub out: PathBuf,
    /// Also write each recogniser's answers, per seed and test, as responses
    /// CSVs (`placebench score` reads them) into this folder.
    #[arg(long)]
    pub responses_out: Option<PathBuf>,
}

/// The file name of a recogniser's responses CSV.
pub fn responses_file(label: &str, seed: u64, test: &str) -> String {
    let clean = |s: &str| -> String {
        s.chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '-' || c == '.' {
                    c
                } else {
                    '_'
                }
            })
            .collect()
    };
    format!("{}-seed{seed}-{}.csv", clean(label), clean(test))
}

/// `placebench eval`.
pub fn eval(args: EvalArgs) -> Result<()> {
    let loaded = scenarios::check::load(&args.scenario)?;
    let s = &loaded.scenario;
    let mut datasets: HashMap<String, Arc<sim::Recording>> = HashMap::new();
    for given in &args.dataset {
        let (name, dir) = match given.split_once('=') {
            Some((n, d)) => (n.to_string(), PathBuf::from(d)),
            None if s.recordings.len() == 1 => (s.recordings[0].name.clone(), PathBuf::from(given)),
            None => bail!(
                "--dataset {given}: scenario {:?} has {} recordings ({}): give each as NAME=DIR",
                s.name,
                s.recordings.len(),
                s.recordings
                    .iter()
                    .map(|r| r.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        };
        if s.recording(&name).is_none() {
            bail!(
                "--dataset {given}: scenario {:?} has no recording {name:?}",
                s.name
            );
        }
        let recording = load_dataset(&dir)?;
        if s.labelling == Labelling::Cells && !recording.has_positions() {
            bail!(
                "{}: the dataset has no positions (no x, y columns in frames.csv), but scenario {:?} scores cells: use `labelling = \"rooms\"`",
                dir.join("frames.csv").display(),
                s.name
            );
        }
        if s.labelling == Labelling::Rooms && !Labeller::has_rooms(&recording) {
            bail!(
                "{}: the dataset labels no frame with a room (no `room` or `location` column in frames.csv, no world), but scenario {:?} scores rooms: use `labelling = \"cells\"`",
                dir.join("frames.csv").display(),
                s.name
            );
        }
        if datasets.insert(name.clone(), Arc::new(recording)).is_some() {
            bail!("--dataset: recording {name:?} is given twice");
        }
    }
    for r in &s.recordings {
        if !datasets.contains_key(&r.name) {
            bail!(
                "scenario {:?} has recording {:?}, but no --dataset {}=DIR stands for it",
                s.name,
                r.name,
                r.name
            );
        }
    }
    let cache = scenarios::recordings::RecordingCache::with_datasets(datasets);
    let mut collected = Vec::new();
    let (results, timings) = scenarios::study::run_with(
        std::slice::from_ref(&loaded),
        provenance(vec![(s.name.clone(), loaded.source.clone())]),
        &|_| {},
        &cache,
        &mut |c| collected.extend(c),
    )?;
    print_summary(&results.scenarios[0])?;
    if let Some(dir) = &args.responses_out {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let names = &results.scenarios[0].locations;
        for c in &collected {
            let text = scenarios::responses::write(
                &c.frames,
                &c.answers.responses,
                &c.answers.totals,
                names,
            );
            let path = dir.join(responses_file(&c.label, c.seed, &c.test));
            report::write_atomically(&path, text.as_bytes())?;
        }
        outln!(
            "responses: {} file(s) in {}",
            collected.len(),
            dir.display()
        )?;
    }
    let written = report::write(&args.out, &results, &timings)
        .with_context(|| format!("writing the report into {}", args.out.display()))?;
    outln!("Report: {}", written.index.display())?;
    Ok(())
}

fn print_summary(r: &ScenarioResult) -> Result<()> {
    for x in &r.summary {
        let mut parts = Vec::new();
        for k in [
            "u_cells",
            "u_cells_chance",
            "u_rooms",
            "u_rooms_chance",
            "confident_correct",
            "confident_wrong",
            "sigma_bar",
            "responses_stored",
        ] {
            if let Some(e) = x.scores.get(k) {
                parts.push(format!("{k} {}", crate::cmd_study::number(e.mean)));
            }
        }
        outln!("{} / {}: {}", x.test, x.label, parts.join(", "))?;
    }
    Ok(())
}

/// Options of `placebench score`.
#[derive(Args, Debug, Clone)]
pub struct ScoreArgs {
    /// The recorded dataset (the folder layout `placebench simulate` writes).
    #[arg(long)]
    pub dataset: PathBuf,
    /// The responses: CSV of frame,response[,confidence][,location][,status][,total][,ranked].
    #[arg(long)]
    pub responses: PathBuf,
    /// The recogniser's name in results (its chance shuffles are seeded from it).
    #[arg(long, default_value = "responses")]
    pub label: String,
    /// The seed of the chance shuffles (with the label and test name, as
    /// the engine seeds a recogniser's).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The test's name in results.
    #[arg(long, default_value = "responses")]
    pub test: String,
    /// What the `location` column and Ulrich & Nourbakhsh's table name:
    /// `rooms` or `cells`. Default rooms where the dataset has room labels, else cells.
    #[arg(long)]
    pub labelling: Option<String>,
    /// Where the report goes.
    #[arg(long, default_value = "placebench-out")]
    pub out: PathBuf,
}

/// `placebench score`.
pub fn score(args: ScoreArgs) -> Result<()> {
    let recording = load_dataset(&args.dataset)?;
    let labelling = match args.labelling.as_deref() {
        None if Labeller::has_rooms(&recording) => Labelling::Rooms,
        None => Labelling::Cells,
        Some("rooms") if !Labeller::has_rooms(&recording) => bail!(
            "--labelling rooms: {} labels no frame with a room",
            args.dataset.join("frames.csv").display()
        ),
        Some("rooms") => Labelling::Rooms,
        Some("cells") => Labelling::Cells,
        Some(other) => bail!("--labelling {other:?}: expected rooms or cells"),
    };
    if labelling == Labelling::Cells && !recording.has_positions() {
        bail!(
            "scoring on cells: {} has no positions (no x, y columns) to place frames in cells; it can be scored on rooms",
            args.dataset.join("frames.csv").display()
        );
    }
    let labeller = Labeller::of_dataset(&recording);
    let labels = labeller.labels(&recording);
    let locations = labeller.locations(labelling).names.clone();
    let text = std::fs::read_to_string(&args.responses)
        .with_context(|| format!("reading {}", args.responses.display()))?;
    let answers =
        scenarios::responses::parse(&text, &args.responses, recording.frames.len(), &locations)?;
    let scored: Vec<scenarios::labels::FrameLabels> =
        answers.frames.iter().map(|&i| labels[i]).collect();
    let options = scenarios::responses::ScoreOptions {
        label: args.label.clone(),
        seed: args.seed,
        test: args.test.clone(),
        shuffles: scenarios::scenario::ScoringOptions::default().shuffles,
        transition_frames: scenarios::scenario::ScoringOptions::default().transition_frames,
        labelling,
    };
    let result = scenarios::responses::score(&answers, &scored, locations.len(), &options);
    let test = scenarios::results::TestResult {
        name: args.test.clone(),
        train: "(another program)".into(),
        test: format!(
            "{} frames of {}",
            answers.frames.len(),
            args.dataset.display()
        ),
        held_out: None,
        training_frames: 0,
        test_frames: answers.frames.len(),
        test_locations: {
            let mut t: Vec<usize> = scored.iter().map(|l| l.get(labelling)).collect();
            t.sort_unstable();
            t.dedup();
            t.len()
        },
        stops: answers
            .frames
            .iter()
            .map(|&i| {
                let p = recording.frames[i].truth.pose;
                [p.x, p.y]
            })
            .collect(),
        recognisers: vec![result],
    };
    let seeds = vec![SeedResult {
        seed: args.seed,
        recordings: Vec::new(),
        tests: vec![test],
    }];
    let summary = scenarios::engine::summarise_seeds(&seeds);
    let name = format!(
        "score-{}",
        args.label
            .replace(|c: char| !c.is_ascii_alphanumeric() && c != '-', "_")
    );
    let scenario = ScenarioResult {
        name: name.clone(),
        title: format!("{} scored on {}", args.label, args.dataset.display()),
        description: format!(
            "Responses from {} scored by placebench's metrics on the dataset {}.",
            args.responses.display(),
            args.dataset.display()
        ),
        paper: None,
        environment: None,
        world: recording
            .world
            .as_ref()
            .map(|w| w.name.clone())
            .unwrap_or_default(),
        world_toml: recording
            .world
            .as_ref()
            .and_then(|w| w.to_toml_string().ok())
            .unwrap_or_default(),
        source: args.responses.display().to_string(),
        scenario_toml: String::new(),
        scenario_file: String::new(),
        labelling: match labelling {
            Labelling::Cells => "cells".into(),
            Labelling::Rooms => "rooms".into(),
        },
        locations,
        cells: labeller.cell_locations.names.clone(),
        rooms: labeller.room_locations.names.clone(),
        seeds,
        summary,
    };
    print_summary(&scenario)?;
    let results = StudyResults {
        provenance: provenance(vec![(name, args.responses.display().to_string())]),
        scenarios: vec![scenario],
        comparisons: Vec::new(),
        figures: Vec::new(),
    };
    let timings = StudyTimings {
        recognisers: Vec::new(),
        scenarios: Vec::new(),
        recording_s: Vec::new(),
        recordings: (0, 0),
        total_s: 0.0,
        comparisons: Vec::new(),
        figures: Vec::new(),
        threads: 1,
    };
    let written = report::write(&args.out, &results, &timings)
        .with_context(|| format!("writing the report into {}", args.out.display()))?;
    outln!("Report: {}", written.index.display())?;
    Ok(())
}

/// Options of `placebench export`.
#[derive(Args, Debug, Clone)]
pub struct ExportArgs {
    /// The recorded dataset (the folder layout `placebench simulate` writes).
    #[arg(long)]
    pub dataset: PathBuf,
    /// The layout to write: `vpr-bench` (`ref/` and `query/` JPEG images
    /// and `ground_truth_new.npy`, as VPR-Bench's evaluation code reads them).
    #[arg(long)]
    pub format: String,
    /// Where to write it (a new folder, or an earlier export to replace).
    #[arg(long)]
    pub out: PathBuf,
    /// The laps of `--dataset` whose frames are the references (the map),
    /// counted from 0 as `frames.csv`'s `lap` column; the other laps are the
    /// queries. Ignored with `--query`.
    #[arg(long, value_delimiter = ',', default_value = "0")]
    pub reference_laps: Vec<u32>,
    /// A second dataset whose frames are the queries (then every frame of
    /// `--dataset` is a reference): another run, another day, another light.
    #[arg(long)]
    pub query: Option<PathBuf>,
    /// Ground truth: a reference is correct when its true position lies
    /// within this many metres of the query's.
    #[arg(long, default_value_t = 1.0, conflicts_with = "same_location")]
    pub within: f64,
    /// Ground truth: a reference is correct when it carries the query's
    /// location label (for datasets without positions).
    #[arg(long)]
    pub same_location: bool,
    /// JPEG quality, 1 ..= 100.
    #[arg(long, default_value_t = 95)]
    pub quality: u8,
}

/// `placebench export`.
pub fn export(args: ExportArgs) -> Result<()> {
    use sim::dataset::vpr_bench::{VprBenchOptions, VprFrames, VprTruth, write_vpr_bench};
    if args.format != "vpr-bench" {
        bail!("--format {:?}: the one format is vpr-bench", args.format);
    }
    let reference = load_dataset(&args.dataset)?;
    let query = match &args.query {
        Some(dir) => Some(load_dataset(dir)?),
        None => None,
    };
    let all: Vec<usize> = (0..reference.frames.len()).collect();
    let (ref_frames, query_frames): (Vec<usize>, Vec<usize>) = match &query {
        Some(q) => (all, (0..q.frames.len()).collect()),
        None => all
            .iter()
            .partition(|&&i| args.reference_laps.contains(&reference.extras[i].lap)),
    };
    if query.is_none() && query_frames.is_empty() {
        let mut laps: Vec<u32> = reference.extras.iter().map(|e| e.lap).collect();
        laps.dedup();
        bail!(
            "{}: every frame is in the reference laps {:?} (the dataset has laps {laps:?}): give other --reference-laps, or the queries as --query DIR",
            args.dataset.join("frames.csv").display(),
            args.reference_laps
        );
    }
    if ref_frames.is_empty() {
        bail!(
            "{}: no frame is in the reference laps {:?}",
            args.dataset.join("frames.csv").display(),
            args.reference_laps
        );
    }
    let options = VprBenchOptions {
        truth: if args.same_location {
            VprTruth::SameLocation
        } else {
            VprTruth::Within {
                metres: args.within,
            }
        },
        quality: args.quality,
    };
    let summary = write_vpr_bench(
        &args.out,
        VprFrames {
            recording: &reference,
            frames: &ref_frames,
        },
        VprFrames {
            recording: query.as_ref().unwrap_or(&reference),
            frames: &query_frames,
        },
        &options,
    )
    .with_context(|| format!("writing {}", args.out.display()))?;
    outln!(
        "wrote {}: {} reference and {} query images, {:.1} correct references per query ({} queries have none)",
        args.out.display(),
        summary.references,
        summary.queries,
        summary.matches_per_query,
        summary.queries_without_match
    )?;
    Ok(())
}
