//! The nearest-neighbour classifier of Duckett & Nehmzow (1998).
//!
//! Duckett & Nehmzow (AAAI 2000, section "Nearest Neighbour Classifier"):
//! "identical to the RCE classifier described above, except that it uses a
//! priori position information (from the retrospectively corrected odometry
//! in these experiments) to decide when to add new patterns to the robot's
//! map. In these experiments, new sensor patterns were added to the map at
//! 1.5 m intervals."
//!
//! What we take from where:
//! - input and similarity as the RCE classifier ([`crate::RceClassifier`]):
//!   the unit vector of the ranges ([`crate::sonar::input`]) and the dot product;
//! - the position information is the training frames' true distance travelled,
//!   [`crate::GroundTruth::travelled`] (our stand-in for corrected odometry);
//! - the first training frame is stored; after that a frame is stored when
//!   the distance travelled since the last stored frame is at least the
//!   spacing (less 1 micrometre, so that three 0.5 m steps count as 1.5 m in
//!   floating point): the places of `sonar::places::place_frames`,
//!   as the grid matchers store theirs. Training is one pass in the run's
//!   order (the first lap);
//! - the response is the stored pattern with the largest dot product, ties
//!   to the earlier pattern; the confidence is that dot product (a cosine in
//!   [0, 1]).

use crate::observation::{Observation, TrainingRun};
use crate::recogniser::{Recogniser, RecogniserError, Response};
use crate::sonar::input::{nearest_pattern_response, observation_input};
use crate::sonar::places::{check_spacing, place_frames};
use serde::{Deserialize, Serialize};

const NAME: &str = "nearest neighbour classifier";

/// The nearest-neighbour classifier's parameter.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NearestNeighbourParameters {
    /// Distance travelled between stored patterns, in metres. Default 1.5 m
    /// (Duckett & Nehmzow 2000, section "Nearest Neighbour Classifier").
    pub spacing: f64,
}

impl Default for NearestNeighbourParameters {
    fn default() -> Self {
        Self { spacing: 1.5 }
    }
}

/// Duckett & Nehmzow's (1998) nearest-neighbour classifier (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct NearestNeighbourClassifier {
    parameters: NearestNeighbourParameters,
    patterns: Vec<Vec<f64>>,
    /// The distance travelled at which each pattern was stored, in metres.
    stored_at: Vec<f64>,
    dimension: Option<usize>,
}

impl NearestNeighbourClassifier {
    /// A classifier with no stored patterns yet.
    ///
    /// # Errors
    /// [`RecogniserError::BadParameter`] for a negative or non-finite spacing.
    pub fn new(parameters: NearestNeighbourParameters) -> Result<Self, RecogniserError> {
        check_spacing(NAME, parameters.spacing)?;
        Ok(Self {
            parameters,
            patterns: Vec::new(),
            stored_at: Vec::new(),
            dimension: None,
        })
    }

    /// The parameters.
    pub fn parameters(&self) -> &NearestNeighbourParameters {
        &self.parameters
    }

    /// The stored patterns (unit vectors), numbered as the responses.
    pub fn patterns(&self) -> &[Vec<f64>] {
        &self.patterns
    }

    /// The distance travelled at which each pattern was stored, in metres.
    pub fn stored_at(&self) -> &[f64] {
        &self.stored_at
    }
}

impl Recogniser for NearestNeighbourClassifier {
    fn name(&self) -> &'static str {
        NAME
    }

    fn learn(&mut self, training: &TrainingRun) -> Result<(), RecogniserError> {
        check_spacing(NAME, self.parameters.spacing)?;
        let places = place_frames(NAME, training, self.parameters.spacing)?;
        self.patterns.clear();
        self.stored_at.clear();
        self.dimension = None;
        for i in places {
            let frame = &training.frames[i];
            let v = observation_input(NAME, &frame.observation, i, self.dimension, true)?;
            self.dimension = Some(v.len());
            self.patterns.push(v);
            self.stored_at.push(frame.truth.travelled);
        }
        Ok(())
    }

    fn respond(
        &mut self,
        observation: &Observation,
        frame: usize,
    ) -> Result<Response, RecogniserError> {
        nearest_pattern_response(NAME, &self.patterns, self.dimension, observation, frame)
    }

    fn response_count(&self) -> usize {
        self.patterns.len()
    }
}

crate::sonar::places::place_spacing_tunable!(NearestNeighbourClassifier);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibration::{CalibrationOptions, calibrate};
    use crate::sonar::input::rooms::*;

    #[test]
    fn patterns_are_stored_every_spacing_of_travel() {
        // Frames every 0.5 m from 0 m: with 1.5 m spacing, those at 0, 1.5,
        // 3.0, ... m are stored: frames 0, 3, 6, ...
        let run = run_through_rooms(&[(6.0, 3.0), (4.0, 2.0)], 0.5);
        // 6 m room: x = 0.5..5.5 (11 frames); 4 m room: 0.5..3.5 (7): 18 frames,
        // travelled 0, 0.5, ..., 8.5 m; stored at 0, 1.5, ..., 7.5: 6 patterns.
        assert_eq!(run.frames.len(), 18);
        let mut nn = NearestNeighbourClassifier::new(Default::default()).unwrap();
        nn.learn(&run).unwrap();
        assert_eq!(nn.response_count(), 6);
        let want = [0.0, 1.5, 3.0, 4.5, 6.0, 7.5];
        for (a, b) in nn.stored_at().iter().zip(want) {
            assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        }
        // Irregular steps: stored when at least the spacing since the last stored.
        let mut run = run.clone();
        let travelled = [0.0, 1.0, 1.4, 1.6, 2.0, 3.0, 3.2];
        run.frames.truncate(travelled.len());
        for (f, t) in run.frames.iter_mut().zip(travelled) {
            f.truth.travelled = t;
        }
        nn.learn(&run).unwrap();
        assert_eq!(nn.stored_at(), &[0.0, 1.6, 3.2]);
    }

    #[test]
    fn room_shapes_are_told_apart_and_places_recognised() {
        let run = run_through_rooms(&[(4.0, 3.0), (8.0, 2.0), (3.0, 6.0)], 0.5);
        let mut nn = NearestNeighbourClassifier::new(Default::default()).unwrap();
        nn.learn(&run).unwrap();
        let a = nn
            .respond(&observation(room_scan(4.0, 3.0, 2.0, 1.5)), 0)
            .unwrap();
        let b = nn
            .respond(&observation(room_scan(3.0, 6.0, 1.5, 3.0)), 1)
            .unwrap();
        assert_ne!(a.response, b.response);
        // A stored frame's own scan gets its own pattern back, cosine 1.
        let r = nn.respond(&run.frames[3].observation, 2).unwrap();
        assert_eq!(r.response, Some(1));
        assert!((r.confidence - 1.0).abs() < 1e-12);
    }

    #[test]
    fn calibration_reaches_a_requested_count() {
        let run = run_through_rooms(&[(4.0, 3.0), (8.0, 2.0), (3.0, 6.0), (6.0, 5.0)], 0.5);
        let mut nn = NearestNeighbourClassifier::new(Default::default()).unwrap();
        let c = calibrate(&mut nn, &run, 7, &CalibrationOptions::default()).unwrap();
        assert!(c.exact, "{c:?}");
        assert_eq!(nn.response_count(), 7);
    }

    #[test]
    fn bad_input_is_an_error() {
        assert!(matches!(
            NearestNeighbourClassifier::new(NearestNeighbourParameters { spacing: f64::NAN }),
            Err(RecogniserError::BadParameter { .. })
        ));
        let mut run = run_through_rooms(&[(4.0, 3.0)], 0.5);
        run.frames[2].truth.travelled = 0.1;
        let mut nn = NearestNeighbourClassifier::new(Default::default()).unwrap();
        assert!(matches!(
            nn.learn(&run),
            Err(RecogniserError::BadTraining { .. })
        ));
    }
}
