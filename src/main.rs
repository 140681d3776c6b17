//! The placebench command-line program: a thin dispatcher over one module
//! per command group (`cmd_*.rs`).

#![forbid(unsafe_code)]

/// `print!` that returns the write's error instead of panicking, and
/// writes nothing, without error, once the reader of standard output has
/// gone (a broken pipe: `placebench world show NAME | head`): the command
/// finishes its work (a report is still written) and ends with status 0,
/// as `ls | head` does. Use as `out!(...)?`.
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        $crate::stdout_result(write!(std::io::stdout().lock(), $($arg)*))
    }};
}

/// `println!` as [`out!`] is `print!`. Use as `outln!(...)?`.
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        $crate::stdout_result(writeln!(std::io::stdout().lock(), $($arg)*))
    }};
}

mod cmd_data;
mod cmd_scenario;
mod cmd_simulate;
mod cmd_study;
mod cmd_sweep;
mod cmd_world;

use std::process::ExitCode;

use anyhow::Context as _;
use clap::{Parser, Subcommand};

/// The result of a write to standard output: a broken pipe (its reader
/// has gone) is no error, anything else is.
fn stdout_result(result: std::io::Result<()>) -> anyhow::Result<()> {
    match result {
        Err(error) if error.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => other.context("writing to standard output"),
    }
}

/// A testbed for appearance-based place recognition.
#[derive(Parser, Debug)]
#[command(name = "placebench", version, about)]
struct Cli {
    /// What to do; with none, run the built-in study (`placebench study`).
    #[command(subcommand)]
    command: Option<Command>,
}

/// The command groups.
#[derive(Subcommand, Debug)]
enum Command {
    /// Worlds: list, show, check, render, generate, schema.
    #[command(subcommand)]
    World(cmd_world::WorldCommand),
    /// Drive a world's route and write the recording (folder, optionally MCAP).
    Simulate(cmd_simulate::SimulateArgs),
    /// The built-in study (what `placebench` with no subcommand runs): every
    /// built-in scenario, the papers' tables beside ours, and a report.
    Study(cmd_study::StudyArgs),
    /// Run scenarios (built-in names or files) and write their report.
    Run(cmd_study::RunArgs),
    /// Benchmarks that print their figure: `study` (the whole built-in study, cold).
    Bench(cmd_study::BenchArgs),
    /// Run a scenario's sweep grid point by point into SQLite (resumes; shards).
    Sweep(cmd_sweep::SweepArgs),
    /// Join sweep databases (shards) into one.
    Merge(cmd_sweep::MergeArgs),
    /// Draw a sweep database into the study's report.
    Report(cmd_sweep::ReportArgs),
    /// Score a scenario's recognisers on a recorded dataset.
    Eval(cmd_data::EvalArgs),
    /// Score another program's responses (CSV) on a recorded dataset.
    Score(cmd_data::ScoreArgs),
    /// Write a recorded dataset in another tool's layout (`vpr-bench`).
    Export(cmd_data::ExportArgs),
    /// Scenarios: list, show, check, schema, recognisers.
    #[command(subcommand)]
    Scenario(cmd_scenario::ScenarioCommand),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::World(command)) => cmd_world::run(command),
        Some(Command::Simulate(args)) => cmd_simulate::run(args),
        Some(Command::Study(args)) => cmd_study::study(args),
        Some(Command::Run(args)) => cmd_study::run(args),
        Some(Command::Scenario(command)) => cmd_scenario::run(command),
        Some(Command::Sweep(args)) => cmd_sweep::sweep(args),
        Some(Command::Merge(args)) => cmd_sweep::merge(args),
        Some(Command::Report(args)) => cmd_sweep::report(args),
        Some(Command::Eval(args)) => cmd_data::eval(args),
        Some(Command::Score(args)) => cmd_data::score(args),
        Some(Command::Export(args)) => cmd_data::export(args),
        Some(Command::Bench(args)) => cmd_study::bench(args),
        None => cmd_study::study(cmd_study::StudyArgs::default()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            // `{:#}` prints the whole chain of causes on one line each.
            eprintln!("error: {error:#}");
            ExitCode::FAILURE
        }
    }
}
