//! `placebench study` (what `placebench` with no subcommand runs) and
//! `placebench run`: load scenarios, run them with a progress bar, print the
//! tables and write the report. The logic is the `scenarios` crate's; this
//! module loads, runs and prints.

use anyhow::{Context, Result, bail};
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use scenarios::engine::{Loaded, work};
use scenarios::papers::Comparison;
use scenarios::results::Estimate;
use scenarios::study::{Provenance, StudyResults, StudyTimings};
use std::io::IsTerminal;
use std::path::PathBuf;

/// Options of `placebench study`.
#[derive(Args, Debug, Clone)]
pub struct StudyArgs {
    /// Where the report goes (`index.html`, `results.json`, CSVs, figures).
    #[arg(long, default_value = "placebench-out")]
    pub out: PathBuf,
}

impl Default for StudyArgs {
    fn default() -> Self {
        Self {
            out: PathBuf::from("placebench-out"),
        }
    }
}

/// Options of `placebench run`.
#[derive(Args, Debug, Clone)]
pub struct RunArgs {
    /// Built-in scenario names (`placebench scenario list`) or scenario files.
    #[arg(required = true)]
    pub scenarios: Vec<String>,
    /// Where the report goes.
    #[arg(long, default_value = "placebench-out")]
    pub out: PathBuf,
    /// Run with these seeds instead of each scenario's own (comma-separated).
    #[arg(long, value_delimiter = ',')]
    pub seeds: Option<Vec<u64>>,
}

/// `placebench study`: every built-in scenario.
pub fn study(args: StudyArgs) -> Result<()> {
    let mut loaded = Vec::new();
    for name in scenarios::builtin::names() {
        loaded.push(
            scenarios::check::load(name).with_context(|| format!("built-in scenario {name}"))?,
        );
    }
    run_loaded(loaded, &args.out)
}

/// `placebench run`.
pub fn run(args: RunArgs) -> Result<()> {
    let mut loaded = Vec::new();
    let mut failures = Vec::new();
    for name in &args.scenarios {
        match scenarios::check::load(name) {
            Ok(mut l) => {
                if let Some(seeds) = &args.seeds {
                    if seeds.is_empty() {
                        bail!("--seeds needs at least one seed");
                    }
                    l.scenario.seeds = seeds.clone();
                }
                loaded.push(l);
            }
            Err(e) => failures.push(format!("{e}")),
        }
    }
    if !failures.is_empty() {
        bail!("{}", failures.join("\n"));
    }
    let mut names = std::collections::BTreeSet::new();
    for l in &loaded {
        if !names.insert(l.scenario.name.clone()) {
            bail!(
                "two scenarios are named {:?}: results are kept by name, so each must be unique",
                l.scenario.name
            );
        }
    }
    run_loaded(loaded, &args.out)
}

fn run_loaded(loaded: Vec<Loaded>, out: &std::path::Path) -> Result<()> {
    let total: usize = loaded.iter().map(work).sum();
    let bar = ProgressBar::with_draw_target(Some(total as u64), ProgressDrawTarget::stderr());
    if !std::io::stderr().is_terminal() {
        bar.set_draw_target(ProgressDrawTarget::hidden());
    }
    bar.set_style(
        ProgressStyle::with_template("{elapsed:>4} [{bar:30}] {pos}/{len} {wide_msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    let progress = |p: scenarios::engine::Progress| {
        bar.inc(1);
        bar.set_message(format!("{}: {}", p.scenario, p.what));
    };
    let provenance = Provenance {
        software: format!("placebench {}", env!("CARGO_PKG_VERSION")),
        commit: option_env!("PLACEBENCH_COMMIT").map(str::to_string),
        command: std::env::args().collect(),
        scenarios: loaded
            .iter()
            .map(|l| (l.scenario.name.clone(), l.source.clone()))
            .collect(),
    };
    eprintln!(
        "running {} scenario{} ({} units of work) on {} thread{}",
        loaded.len(),
        if loaded.len() == 1 { "" } else { "s" },
        total,
        rayon_threads(),
        if rayon_threads() == 1 { "" } else { "s" }
    );
    let (results, timings) = scenarios::study::run(&loaded, provenance, &progress)?;
    bar.finish_and_clear();
    print_results(&results, &timings)?;
    let written = report::write(out, &results, &timings)
        .with_context(|| format!("writing the report into {}", out.display()))?;
    outln!(
        "\nReport: {} ({} figures, {} tables; every number in {}, measured times in {}); {:.1} s in all",
        written.index.display(),
        written.figures.len(),
        written.csv.len(),
        written.results.display(),
        written.timings.display(),
        timings.total_s
    )?;
    Ok(())
}

fn rayon_threads() -> usize {
    std::env::var("RAYON_NUM_THREADS")
        .ok()
        .and_then(|v| v.parse().ok())
        .filter(|&n| n > 0)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// A number as a table shows it: up to three decimals, no trailing noise.
pub fn number(v: f64) -> String {
    if !v.is_finite() {
        return "-".into();
    }
    let a = v.abs();
    if a >= 1000.0 || (v.fract() == 0.0 && a < 1e15) {
        format!("{v:.0}")
    } else if a >= 10.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.3}")
    }
}

fn estimate_text(e: &Estimate) -> String {
    if e.n > 1 && e.high > e.low {
        format!("{} ±{}", number(e.mean), number((e.high - e.low) / 2.0))
    } else {
        number(e.mean)
    }
}

fn print_comparison(c: &Comparison) -> Result<()> {
    outln!("\n{}", c.title)?;
    let width = c
        .rows
        .iter()
        .map(|r| r.label.chars().count())
        .max()
        .unwrap_or(0)
        .max(6);
    let cell = 28;
    out!("{:<width$}", "")?;
    for col in &c.columns {
        let col: String = col.chars().take(cell - 1).collect();
        out!(" {col:>cell$}")?;
    }
    outln!()?;
    for row in &c.rows {
        out!("{:<width$}", row.label)?;
        for i in 0..c.columns.len() {
            let ours = row.ours.get(i).cloned().flatten();
            let paper = row.paper.get(i).copied().flatten();
            let chance = row
                .chance
                .get(i)
                .copied()
                .flatten()
                .map(|c| format!(" [{}]", number(c)))
                .unwrap_or_default();
            let text = match (ours, paper) {
                (Some(o), Some(p)) => format!("{}{chance} ({})", estimate_text(&o), number(p)),
                (Some(o), None) => format!("{}{chance}", estimate_text(&o)),
                (None, Some(p)) => format!("- ({})", number(p)),
                (None, None) => "-".into(),
            };
            out!(" {text:>cell$}")?;
        }
        outln!()?;
    }
    for a in &c.agreements {
        let verdict = match (a.tau, a.holds) {
            (Some(t), _) => format!("Kendall tau {t:+.2}"),
            (None, Some(true)) => "holds".into(),
            (None, Some(false)) => "does not hold".into(),
            (None, None) => "cannot be judged".into(),
        };
        outln!("  - {}: {verdict} ({})", a.claim, a.detail)?;
    }
    Ok(())
}

fn print_results(results: &StudyResults, timings: &StudyTimings) -> Result<()> {
    outln!("ours ± half the 95 % interval over seeds, [chance level], (the paper's value)")?;
    for c in &results.comparisons {
        print_comparison(c)?;
    }
    for c in &timings.comparisons {
        print_comparison(c)?;
    }
    // Scenarios that reproduce no paper: their own summary.
    for s in results.scenarios.iter().filter(|s| s.paper.is_none()) {
        outln!("\n{} ({})", s.title_or_name(), s.source)?;
        for x in &s.summary {
            let score = |k: &str| x.scores.get(k).map(estimate_text);
            let mut parts = Vec::new();
            if let Some(u) = score("u_cells") {
                parts.push(format!(
                    "U cells {u} (chance {})",
                    score("u_cells_chance").unwrap_or_default()
                ));
            }
            if let Some(u) = score("u_rooms") {
                parts.push(format!("U rooms {u}"));
            }
            if let Some(c) = score("confident_correct") {
                parts.push(format!(
                    "confident correct {c} %, wrong {} %",
                    score("confident_wrong").unwrap_or_default()
                ));
            }
            if let Some(s) = score("sigma_bar") {
                parts.push(format!(
                    "sigma-bar {s} m (chance {}, oracle {})",
                    score("sigma_bar_chance").unwrap_or_default(),
                    score("sigma_bar_oracle").unwrap_or_default()
                ));
            }
            if let Some(n) = score("responses_stored") {
                parts.push(format!("N_R {n}"));
            }
            outln!("  {} / {}: {}", x.test, x.label, parts.join(", "))?;
        }
    }
    outln!("\nWhere the time went (wall time; recording is part of it):")?;
    for ((name, s), (_, r)) in timings.scenarios.iter().zip(&timings.recording_s) {
        outln!(
            "  {name:<26} {s:>7.1} s  (recording {r:.1} s, recognisers and scoring {:.1} s)",
            s - r
        )?;
    }
    outln!(
        "  recordings made {}, reused from the cache {}",
        timings.recordings.0,
        timings.recordings.1
    )?;
    Ok(())
}

trait TitleOrName {
    fn title_or_name(&self) -> &str;
}

impl TitleOrName for scenarios::results::ScenarioResult {
    fn title_or_name(&self) -> &str {
        if self.title.is_empty() {
            &self.name
        } else {
            &self.title
        }
    }
}

/// Options of `placebench bench`.
#[derive(Args, Debug, Clone)]
pub struct BenchArgs {
    /// What to measure: `study`, the whole built-in study from a cold
    /// recording cache (issue figure: under 120 s on 2 cores); `sweep`, a
    /// 500-point Werner sweep into SQLite with 1 and 2 jobs (points per
    /// second, and the share of the wall time spent writing SQLite; issue
    /// figure: under 1 %).
    #[arg(default_value = "study")]
    pub what: String,
    /// How many times to run it.
    #[arg(long, default_value_t = 1)]
    pub runs: usize,
}

/// `placebench bench study`: the whole built-in study, timed, from a cold
/// cache each run; prints the wall time, its ratio to the 120 s figure and
/// where the time went. Writes no report.
pub fn bench(args: BenchArgs) -> Result<()> {
    if args.what == "sweep" {
        return bench_sweep(&args);
    }
    if args.what != "study" {
        bail!(
            "unknown benchmark {:?}: \"study\" or \"sweep\" (the simulator's and recognisers' are `cargo bench`)",
            args.what
        );
    }
    if args.runs == 0 {
        bail!("--runs must be at least 1");
    }
    let mut loaded = Vec::new();
    for name in scenarios::builtin::names() {
        loaded.push(scenarios::check::load(name)?);
    }
    let provenance = Provenance {
        software: format!("placebench {}", env!("CARGO_PKG_VERSION")),
        commit: option_env!("PLACEBENCH_COMMIT").map(str::to_string),
        command: std::env::args().collect(),
        scenarios: Vec::new(),
    };
    let mut walls = Vec::new();
    for run in 0..args.runs {
        let started = std::time::Instant::now();
        let (_, timings) = scenarios::study::run(&loaded, provenance.clone(), &|_| {})?;
        let wall = started.elapsed().as_secs_f64();
        walls.push(wall);
        outln!(
            "run {}: the built-in study in {wall:.1} s wall on {} threads ({:.2} of the 120 s figure)",
            run + 1,
            timings.threads,
            wall / 120.0
        )?;
        for ((name, s), (_, r)) in timings.scenarios.iter().zip(&timings.recording_s) {
            outln!("  {name:<26} {s:>7.1} s  (recording {r:.1} s)")?;
        }
    }
    walls.sort_by(f64::total_cmp);
    outln!(
        "median {:.1} s over {} run(s), range {:.1}-{:.1} s",
        walls[walls.len() / 2],
        walls.len(),
        walls[0],
        walls[walls.len() - 1]
    )?;
    Ok(())
}

/// The benchmark sweep: Werner, Sitte & Maire's grid, small per point (one
/// lap of werner-building's tour at a stop every 1.5 m, 10 epochs): 5 map
/// sizes x 5 dissimilarities x 4 feature sets x 5 seeds = 500 points.
const BENCH_SWEEP: &str = r#"
name = "bench-werner-sweep"
world = "werner-building"
seeds = [1, 2, 3, 4, 5]
labelling = "rooms"
metrics = ["werner", "uncertainty", "cost"]
[[recordings]]
name = "tour"
route = "tour"
laps = 1
sensors = ["ring"]
schedule = { kind = "stop_and_scan", spacing = 1.5, pause = 0.0 }
[protocol]
kind = "same_run"
[[recognisers]]
label = "som"
method = "self_organising_map"
parameters = { som = { epochs = 10 } }
[recognisers.vary]
feature = [
    { kind = "entropy_constrained", clusters = 16, space = "hue_saturation" },
    { kind = "entropy_constrained", clusters = 16, space = "rgb", rgb_bits = 6 },
    { kind = "plain_rgb", bins = 100 },
    { kind = "plain_hue_saturation", bins = 100 },
]
"som.dissimilarity" = [
    { kind = "euclidean" }, { kind = "manhattan" }, { kind = "kolmogorov_smirnov" },
    { kind = "jeffrey_divergence" }, { kind = "histogram_intersection" },
]
"som.rows" = [2, 3, 4, 5, 6]
"#;

/// `placebench bench sweep`.
fn bench_sweep(args: &BenchArgs) -> Result<()> {
    let loaded = scenarios::check::load_str(BENCH_SWEEP, "the benchmark sweep", None)?;
    let plan = scenarios::sweep::plan(&loaded)?;
    outln!(
        "a Werner sweep of {} points (5 map sizes x 5 dissimilarities x 4 feature sets x 5 seeds)",
        plan.points.len()
    )?;
    let dir = std::env::temp_dir().join(format!("placebench-bench-sweep-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    for run in 0..args.runs.max(1) {
        for jobs in [1usize, 2] {
            let path = dir.join(format!("run{run}-jobs{jobs}.sqlite"));
            for suffix in ["", "-wal", "-shm"] {
                let _ = std::fs::remove_file(format!("{}{suffix}", path.display()));
            }
            let mut db = scenarios::db::Db::open(&path)?;
            let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs).build()?;
            let o = pool.install(|| {
                scenarios::sweep::run(&plan, &mut db, scenarios::sweep::Shard::WHOLE, &|_| {})
            })?;
            outln!(
                "run {} with {jobs} job(s): {} points in {:.1} s wall, {:.1} points/s; SQLite writes {:.3} s, {:.2} % of the wall time; rows prepared on the workers (results to JSON) {:.3} s, {:.2} % of the workers' time",
                run + 1,
                o.ran,
                o.wall_s,
                o.ran as f64 / o.wall_s,
                o.sqlite_s,
                100.0 * o.sqlite_s / o.wall_s,
                o.prepare_s,
                100.0 * o.prepare_s / (o.wall_s * jobs as f64)
            )?;
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(())
}
