//! The one interface every place recogniser offers the scenario runner.

use crate::observation::{Observation, Ring, SonarScan, TrainingRun};
use serde::{Deserialize, Serialize};

/// How sure a recogniser is of a response (Ulrich & Nourbakhsh, section 4.4,
/// name the three states; recognisers without such a notion say `Confident`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Status {
    /// Sure enough to act on.
    Confident,
    /// Too little evidence to act on.
    Uncertain,
    /// Contradictory evidence.
    Confused,
}

/// A recogniser's answer to one test observation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Response {
    /// The response `R`: the winning stored pattern, prototype, unit, neuron
    /// or location, numbered from 0 up to [`Recogniser::response_count`].
    /// `None` when the recogniser gives no answer (for example when uncertain).
    pub response: Option<usize>,
    /// The location the recogniser believes the robot is at, when it maps
    /// responses to locations (Ulrich's classifier does; the sonar systems'
    /// responses are scored by U(L|R) instead).
    pub location: Option<usize>,
    /// A confidence in [0, 1] where the method defines one, else 1.
    pub confidence: f64,
    /// How sure the recogniser is.
    pub status: Status,
}

/// What went wrong while learning or responding.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum RecogniserError {
    /// The recogniser needs a sensor the frame did not carry.
    #[error("{recogniser} needs a {sensor} reading, but frame {frame} has none")]
    MissingSensor {
        /// The recogniser's name.
        recogniser: &'static str,
        /// The sensor it needs: "ring", "sonar" or "laser".
        sensor: &'static str,
        /// The frame's index in its run (the test frame's index while responding).
        frame: usize,
    },
    /// The training run was empty or unusable.
    #[error("{recogniser} cannot learn: {reason}")]
    BadTraining {
        /// The recogniser's name.
        recogniser: &'static str,
        /// Why.
        reason: String,
    },
    /// A parameter was out of its range.
    #[error("{recogniser}: parameter {parameter} = {value} is out of range ({expected})")]
    BadParameter {
        /// The recogniser's name.
        recogniser: &'static str,
        /// The parameter's name.
        parameter: &'static str,
        /// The offending value.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    /// A test observation (or labelled frame) could not be used: an empty or
    /// inconsistent ring, a sonar scan with a negative range or a different
    /// number of readings from the scans learned, a label outside the
    /// learned locations.
    #[error("{recogniser}: frame {frame} is unusable: {reason}")]
    BadObservation {
        /// The recogniser's name.
        recogniser: &'static str,
        /// The frame's index in its run.
        frame: usize,
        /// Why.
        reason: String,
    },
    /// `respond` was called before `learn`.
    #[error("{recogniser} was asked to respond before it learned")]
    NotTrained {
        /// The recogniser's name.
        recogniser: &'static str,
    },
}

/// A place recogniser: learns from a labelled training run, then responds to
/// each test observation in turn.
///
/// Colour recognisers (Ulrich & Nourbakhsh's classifier, Werner et al.'s
/// self-organising map) and sonar recognisers (Duckett & Nehmzow's six
/// systems) all implement it, so one runner drives them all on the same data.
pub trait Recogniser {
    /// The method's name as the papers spell it, e.g. "occupancy histogram matching".
    fn name(&self) -> &'static str;

    /// Learn from a training run, replacing whatever was learned before.
    fn learn(&mut self, training: &TrainingRun) -> Result<(), RecogniserError>;

    /// Forget any state carried between test frames (such as a belief about
    /// the current location), ready for a new test run.
    fn reset(&mut self) {}

    /// Respond to the next test observation. `frame` is its index in the test
    /// run, for error messages only.
    fn respond(
        &mut self,
        observation: &Observation,
        frame: usize,
    ) -> Result<Response, RecogniserError>;

    /// The number of distinct responses the recogniser can give after learning
    /// (N_R in Duckett & Nehmzow, section "Experimental Results").
    fn response_count(&self) -> usize;
}

/// `observation`'s panoramic ring, or [`RecogniserError::MissingSensor`]
/// naming `recogniser` and `frame` when the camera was off.
pub fn require_ring<'o>(
    recogniser: &'static str,
    observation: &'o Observation,
    frame: usize,
) -> Result<&'o Ring, RecogniserError> {
    observation
        .ring
        .as_ref()
        .ok_or(RecogniserError::MissingSensor {
            recogniser,
            sensor: "ring",
            frame,
        })
}

/// `observation`'s sonar scan, or [`RecogniserError::MissingSensor`] naming
/// `recogniser` and `frame` when the sonar was off.
pub fn require_sonar<'o>(
    recogniser: &'static str,
    observation: &'o Observation,
    frame: usize,
) -> Result<&'o SonarScan, RecogniserError> {
    observation
        .sonar
        .as_ref()
        .ok_or(RecogniserError::MissingSensor {
            recogniser,
            sensor: "sonar",
            frame,
        })
}
