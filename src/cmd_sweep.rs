//! `placebench sweep` and `placebench merge`: a scenario's sweep grid run
//! point by point into SQLite (resumable, sharded for a cluster), and shard
//! databases joined. The logic is the `scenarios` crate's (`sweep`, `db`).

use anyhow::{Context, Result, bail};
use clap::Args;
use scenarios::db::Db;
use scenarios::sweep::{self, Shard};
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Options of `placebench sweep`.
#[derive(Args, Debug, Clone)]
pub struct SweepArgs {
    /// A scenario file (or a built-in scenario's name) whose `sweep` grid,
    /// seeds, tests and recognisers make the points.
    pub scenario: String,
    /// The results database (SQLite; created if absent, resumed if not).
    #[arg(long, default_value = "results.sqlite")]
    pub db: PathBuf,
    /// Worker threads (default: every core).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Run only the K-th of N slices of the points (K from 0 to N-1). Without
    /// it, the slice comes from a Slurm job array (SLURM_ARRAY_TASK_ID and
    /// SLURM_ARRAY_TASK_COUNT) or a Kubernetes Indexed Job
    /// (JOB_COMPLETION_INDEX and JOB_COMPLETIONS, which the manifest sets),
    /// else the whole grid runs.
    #[arg(long)]
    pub shard: Option<String>,
    /// Plan and print the points without running any.
    #[arg(long)]
    pub dry_run: bool,
}

/// `placebench sweep`.
pub fn sweep(args: SweepArgs) -> Result<()> {
    let loaded = scenarios::check::load(&args.scenario)?;
    let plan = sweep::plan(&loaded)?;
    let shard = match &args.shard {
        Some(text) => Shard::parse(text).map_err(anyhow::Error::msg)?,
        None => Shard::from_env(&|k| std::env::var(k).ok())
            .map_err(anyhow::Error::msg)?
            .unwrap_or(Shard::WHOLE),
    };
    if args.dry_run {
        for p in &plan.points[shard.range(plan.points.len())] {
            outln!("{}", p.id)?;
        }
        return Ok(());
    }
    let jobs = match args.jobs {
        Some(0) => bail!("--jobs must be at least 1"),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .context("starting the worker threads")?;
    let mut db = Db::open(&args.db)?;
    let range = shard.range(plan.points.len());
    eprintln!(
        "sweep {} ({}): {} points in all; shard {}/{} runs points {}..{} on {jobs} thread{}, into {}",
        plan.base.scenario.name,
        plan.hash,
        plan.points.len(),
        shard.index,
        shard.count,
        range.start,
        range.end,
        if jobs == 1 { "" } else { "s" },
        args.db.display()
    );
    let count = AtomicUsize::new(0);
    let progress = |p: &sweep::Point| {
        let n = count.fetch_add(1, Ordering::Relaxed) + 1;
        eprintln!("  [{n}] {}", p.id);
    };
    let outcome = pool.install(|| sweep::run(&plan, &mut db, shard, &progress))?;
    outln!(
        "{} point(s) run, {} already in {} (skipped), {} in this shard of {}; {:.1} s wall, {:.2} points/s; SQLite writes {:.3} s ({:.2} % of the wall time)",
        outcome.ran,
        outcome.skipped,
        args.db.display(),
        outcome.in_shard,
        outcome.total,
        outcome.wall_s,
        outcome.ran as f64 / outcome.wall_s.max(1e-9),
        outcome.sqlite_s,
        100.0 * outcome.sqlite_s / outcome.wall_s.max(1e-9)
    )?;
    Ok(())
}

/// Options of `placebench merge`.
#[derive(Args, Debug, Clone)]
pub struct MergeArgs {
    /// The shard databases.
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// The merged database to write (replaced whole, atomically).
    #[arg(long)]
    pub out: PathBuf,
}

/// `placebench merge`.
pub fn merge(args: MergeArgs) -> Result<()> {
    if args.inputs.contains(&args.out) {
        bail!(
            "--out {} is also an input: write the merge to a new file",
            args.out.display()
        );
    }
    let merged = scenarios::db::merge(&args.inputs, &args.out)?;
    outln!(
        "{}: {} point(s) of {} scenario(s) from {} database(s); {} duplicate(s) with identical results kept once",
        args.out.display(),
        merged.points,
        merged.scenarios,
        args.inputs.len(),
        merged.duplicates
    )?;
    Ok(())
}

/// Options of `placebench report`.
#[derive(Args, Debug, Clone)]
pub struct ReportArgs {
    /// A sweep database (`placebench sweep`, or shards joined by `placebench merge`).
    #[arg(long)]
    pub db: PathBuf,
    /// Where the report goes.
    #[arg(long, default_value = "placebench-out")]
    pub out: PathBuf,
}

/// `placebench report --db`: the sweep drawn into the study's report.
pub fn report(args: ReportArgs) -> Result<()> {
    if !args.db.is_file() {
        bail!("--db {}: no such database", args.db.display());
    }
    let db = Db::open(&args.db)?;
    let (results, timings) = sweep::results_from_db(&db)?;
    if results.is_empty() {
        bail!("{}: no sweep stored", args.db.display());
    }
    let comparisons = scenarios::papers::compare(&results);
    let figures = scenarios::papers::figures(&results);
    let cost = scenarios::papers::duckett_cost(&results, &timings)
        .into_iter()
        .collect();
    let cost_figures = scenarios::papers::duckett_figure_6(&results, &timings)
        .into_iter()
        .collect();
    let study = scenarios::study::StudyResults {
        provenance: scenarios::study::Provenance {
            software: format!("placebench {}", env!("CARGO_PKG_VERSION")),
            commit: option_env!("PLACEBENCH_COMMIT").map(str::to_string),
            command: std::env::args().collect(),
            scenarios: results
                .iter()
                .map(|r| (r.name.clone(), r.source.clone()))
                .collect(),
        },
        scenarios: results,
        comparisons,
        figures,
    };
    let study_timings = scenarios::study::StudyTimings {
        recognisers: timings,
        scenarios: Vec::new(),
        recording_s: Vec::new(),
        recordings: (0, 0),
        total_s: 0.0,
        comparisons: cost,
        figures: cost_figures,
        threads: 0,
    };
    let written = report::write(&args.out, &study, &study_timings)
        .with_context(|| format!("writing the report into {}", args.out.display()))?;
    outln!(
        "Report of {} ({} scenario result(s), {} figures): {}",
        args.db.display(),
        study.scenarios.len(),
        written.figures.len(),
        written.index.display()
    )?;
    Ok(())
}
