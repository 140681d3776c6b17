//! `placebench scenario ...`: list, show, check the scenario files, print
//! their schema, and list the recognisers a scenario can name.

use anyhow::{Result, bail};
use clap::Subcommand;

/// Scenario commands.
#[derive(Subcommand, Debug)]
pub enum ScenarioCommand {
    /// The built-in scenarios, one line each.
    List,
    /// A scenario's TOML (a built-in's name, or a file).
    Show {
        /// A built-in scenario's name or a scenario file.
        scenario: String,
    },
    /// Check scenarios: every problem of each, at once.
    Check {
        /// Built-in names or files.
        #[arg(required = true)]
        scenarios: Vec<String>,
    },
    /// The JSON Schema of the scenario format.
    Schema,
    /// The recognisers a scenario can name, with their default parameters.
    Recognisers,
}

/// Run a scenario command.
pub fn run(command: ScenarioCommand) -> Result<()> {
    match command {
        ScenarioCommand::List => {
            for name in scenarios::builtin::names() {
                let loaded = scenarios::check::load(name)?;
                outln!("{name:<20} {}", loaded.scenario.title)?;
            }
        }
        ScenarioCommand::Show { scenario } => match scenarios::builtin::source(&scenario) {
            Some(text) => out!("{text}")?,
            None => {
                let loaded = scenarios::check::load(&scenario)?;
                out!("{}", loaded.scenario.to_toml_string()?)?;
            }
        },
        ScenarioCommand::Check { scenarios: names } => {
            let mut bad = 0;
            for name in &names {
                // A sweep is checked as `sweep` runs it: every assignment of
                // its grid applied and checked, each error named by its
                // assignment.
                let checked = scenarios::check::load(name).and_then(|l| {
                    if l.scenario.sweep.is_empty() {
                        Ok((l, None))
                    } else {
                        let plan = scenarios::sweep::plan(&l)?;
                        let points = plan.points.len();
                        let assignments = plan.assignments.len();
                        Ok((l, Some((assignments, points))))
                    }
                });
                match checked {
                    Ok((l, swept)) => {
                        let tests = scenarios::engine::tests(&l.scenario).len();
                        let recognisers = scenarios::engine::expand(&l.scenario.recognisers).len();
                        outln!(
                            "{}: scenario {:?} is valid ({} recording{}, {tests} test{}, {recognisers} recogniser{}, {} seed{})",
                            l.source,
                            l.scenario.name,
                            l.scenario.recordings.len(),
                            plural(l.scenario.recordings.len()),
                            plural(tests),
                            plural(recognisers),
                            l.scenario.seeds.len(),
                            plural(l.scenario.seeds.len()),
                        )?;
                        if let Some((assignments, points)) = swept {
                            outln!(
                                "  its sweep: {assignments} assignment{} of the grid, each valid; {points} point{} to run",
                                plural(assignments),
                                plural(points)
                            )?;
                        }
                    }
                    Err(e) => {
                        bad += 1;
                        eprintln!("{e}");
                    }
                }
            }
            if bad > 0 {
                bail!("{bad} of {} scenario(s) are not valid", names.len());
            }
        }
        ScenarioCommand::Schema => {
            out!("{}", scenarios::schema_json())?;
        }
        ScenarioCommand::Recognisers => {
            for m in scenarios::registry::METHODS {
                outln!(
                    "{} ({}; reads {})",
                    m.name,
                    m.source,
                    m.sensor.map_or("nothing", |s| s.name())
                )?;
                outln!("  defaults: {}", (m.default_parameters)())?;
            }
        }
    }
    Ok(())
}

fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
}
