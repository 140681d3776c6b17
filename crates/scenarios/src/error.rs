//! What can go wrong with a scenario: reading it, checking it, running it.

use std::fmt;
use std::path::PathBuf;

/// What went wrong reading, checking or running a scenario.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("cannot read {}: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error (in the message, not a separate cause, so it is
        /// printed once).
        error: std::io::Error,
    },
    /// The text is not valid TOML or JSON, or does not match the format.
    #[error("{file}:{line}:{column}: {format} error: {message}")]
    Syntax {
        /// The file (or other source name) the text came from.
        file: String,
        /// `TOML` or `JSON`.
        format: &'static str,
        /// Line, counting from 1.
        line: usize,
        /// Column in characters, counting from 1.
        column: usize,
        /// What the parser said.
        message: String,
    },
    /// No built-in scenario has this name and no such file exists.
    #[error("{name:?} is neither a built-in scenario ({}) nor a scenario file", known.join(", "))]
    UnknownScenario {
        /// The name asked for.
        name: String,
        /// The built-in scenarios.
        known: Vec<String>,
    },
    /// The scenario parsed but is not valid: every problem at once.
    #[error(transparent)]
    Invalid(#[from] CheckErrors),
    /// The scenario could not be written out.
    #[error("scenario {scenario:?} cannot be written: {message}")]
    Serialize {
        /// The scenario's name.
        scenario: String,
        /// Why.
        message: String,
    },
    /// Making a recording failed.
    #[error("scenario {scenario:?}, seed {seed}, recording {recording:?}: {error}")]
    Simulation {
        /// The scenario.
        scenario: String,
        /// The seed.
        seed: u64,
        /// The recording.
        recording: String,
        /// What the simulator said (boxed: it is large; in the message, not
        /// a separate cause, so it is printed once).
        error: Box<sim::SimError>,
    },
    /// A recogniser failed while learning, calibrating or responding.
    #[error(
        "scenario {scenario:?}, seed {seed}, test {test:?}, recogniser {recogniser:?}: {message}"
    )]
    Recogniser {
        /// The scenario.
        scenario: String,
        /// The seed.
        seed: u64,
        /// The test.
        test: String,
        /// The recogniser's label.
        recogniser: String,
        /// What went wrong.
        message: String,
    },
    /// A test selected no frames (a recording shorter than planned).
    #[error(
        "scenario {scenario:?}, seed {seed}, test {test:?}: the {role} selection ({selection}) has no frames"
    )]
    EmptySelection {
        /// The scenario.
        scenario: String,
        /// The seed.
        seed: u64,
        /// The test.
        test: String,
        /// `train`, `test` or `held-out`.
        role: &'static str,
        /// The selection, as written.
        selection: String,
    },
}

/// One problem found by [`crate::check`]: where it is and what is wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CheckError {
    /// Where: the entity and field, e.g. `recognisers[2] "OHM".calibrate.like`.
    pub at: String,
    /// What is wrong, with the offending value.
    pub message: String,
}

impl fmt::Display for CheckError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.at, self.message)
    }
}

/// Every problem of one scenario.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CheckErrors {
    /// The scenario's source (file or `built-in NAME`).
    pub source: String,
    /// The problems, in the order found.
    pub errors: Vec<CheckError>,
}

impl fmt::Display for CheckErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let n = self.errors.len();
        write!(
            f,
            "{}: {n} problem{}:",
            self.source,
            if n == 1 { "" } else { "s" }
        )?;
        for e in &self.errors {
            write!(f, "\n  - {e}")?;
        }
        Ok(())
    }
}

impl std::error::Error for CheckErrors {}

impl From<worlds::SyntaxError> for ScenarioError {
    fn from(e: worlds::SyntaxError) -> Self {
        ScenarioError::Syntax {
            file: e.file,
            format: e.format,
            line: e.line,
            column: e.column,
            message: e.message,
        }
    }
}
