//! Places every spacing of travel, and the place matcher both grid matchers
//! are (Duckett & Nehmzow, AAAI 2000: "places added at 1.5 m intervals").
//!
//! - `place_frames`: which training frames become places — the first,
//!   then each at least the spacing of true travel
//!   ([`crate::GroundTruth::travelled`], the paper's retrospectively
//!   corrected odometry) past the last place, less [`SPACING_SLACK`]. The
//!   nearest-neighbour classifier, occupancy-grid matching and occupancy
//!   histogram matching all store their places so.
//! - `PlaceMatcher`: a place recogniser over local occupancy grids, generic
//!   over what it keeps of each place's grid and how it scores a scan's grid
//!   against it (`PlaceFeature`): occupancy-grid matching keeps the grid
//!   and hill-climbs translations, OHM keeps the grid's two histograms and
//!   convolves them. Both respond with the place of the highest score, ties
//!   to the earlier place.
//! - [`TranslationSearch`]: how far both translate a scan over a place.

use crate::observation::{Observation, TrainingRun};
use crate::recogniser::{RecogniserError, Response, Status, require_sonar};
use crate::sonar::occupancy::{
    GridScratch, OccupancyError, OccupancyGrid, OccupancyGridBuilder, OccupancyGridConfig,
};
use serde::{Deserialize, Serialize};

/// Slack on the place-spacing test, in metres: a frame is a place when it is
/// at least `spacing − SPACING_SLACK` past the last, so that three 0.5 m
/// steps count as 1.5 m in floating point.
pub const SPACING_SLACK: f64 = 1e-6;

/// Check a place spacing, in metres.
pub(crate) fn check_spacing(recogniser: &'static str, spacing: f64) -> Result<(), RecogniserError> {
    if spacing.is_finite() && spacing >= 0.0 {
        Ok(())
    } else {
        Err(RecogniserError::BadParameter {
            recogniser,
            parameter: "spacing",
            value: spacing,
            expected: "a finite distance >= 0 m",
        })
    }
}

/// The indices of the training frames that become places: the first, then
/// each at least `spacing` metres of true travel past the last place.
///
/// # Errors
/// [`RecogniserError::BadTraining`] for an empty run or a distance travelled
/// that is not finite or goes backwards.
pub(crate) fn place_frames(
    recogniser: &'static str,
    training: &TrainingRun,
    spacing: f64,
) -> Result<Vec<usize>, RecogniserError> {
    if training.frames.is_empty() {
        return Err(RecogniserError::BadTraining {
            recogniser,
            reason: "the training run has no frames".into(),
        });
    }
    let mut places = Vec::new();
    let mut last: Option<f64> = None;
    let mut previous = f64::NEG_INFINITY;
    for (i, frame) in training.frames.iter().enumerate() {
        let travelled = frame.truth.travelled;
        if !travelled.is_finite() || travelled < previous {
            return Err(RecogniserError::BadTraining {
                recogniser,
                reason: format!(
                    "training frame {i}: distance travelled {travelled} m is not finite \
                     or less than the previous frame's {previous} m"
                ),
            });
        }
        previous = travelled;
        if last.is_none_or(|l| travelled - l >= spacing - SPACING_SLACK) {
            places.push(i);
            last = Some(travelled);
        }
    }
    Ok(places)
}

/// Build the grid of an observation's sonar scan, with errors in the
/// recogniser's terms (training frames: [`RecogniserError::BadTraining`];
/// test frames: [`RecogniserError::BadObservation`]).
fn observation_grid(
    recogniser: &'static str,
    builder: &OccupancyGridBuilder,
    observation: &Observation,
    frame: usize,
    training: bool,
    grid: &mut OccupancyGrid,
    scratch: &mut GridScratch,
) -> Result<(), RecogniserError> {
    let scan = require_sonar(recogniser, observation, frame)?;
    builder.build_into(scan, grid, scratch).map_err(|e| {
        if training {
            RecogniserError::BadTraining {
                recogniser,
                reason: format!("training frame {frame}: {e}"),
            }
        } else {
            RecogniserError::BadObservation {
                recogniser,
                frame,
                reason: e.to_string(),
            }
        }
    })
}

/// The grid builder for a configuration, with errors in the recogniser's terms.
fn grid_builder(
    recogniser: &'static str,
    config: &OccupancyGridConfig,
) -> Result<OccupancyGridBuilder, RecogniserError> {
    OccupancyGridBuilder::new(config.clone()).map_err(|e| match e {
        OccupancyError::BadConfig {
            parameter,
            value,
            expected,
        } => RecogniserError::BadParameter {
            recogniser,
            parameter,
            value,
            expected,
        },
        other => RecogniserError::BadTraining {
            recogniser,
            reason: other.to_string(),
        },
    })
}

/// How far a recognition scan is translated over a stored place, along
/// each axis, by occupancy histogram matching and occupancy-grid matching
/// (see [`crate::sonar::ohm`] for why OHM's default bounds it and
/// [`crate::sonar::grid_matching`] for why grid matching's does not).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum TranslationSearch {
    /// At most `spacing / 2 + lateral_margin` metres along each axis: the
    /// farthest a stop can lie from the nearest place along the route, plus
    /// the lateral offset between laps. The default, with a margin of 0.30 m.
    PlaceOffset {
        /// The lateral offset allowed between a later lap and the first, in
        /// metres, at least 0. Default 0.30 m (a few tens of centimetres, a
        /// wall follower's lap-to-lap spread; two cells of 0.15 m).
        #[serde(default = "default_lateral_margin")]
        lateral_margin: f64,
    },
    /// At most `metres` along each axis.
    Metres {
        /// The bound, in metres, at least 0.
        metres: f64,
    },
    /// Every translation at which the grids overlap, `±(cells − 1)`: the
    /// paper's convolution read literally, and the behaviour of earlier
    /// versions (an alignment with almost no overlap can win).
    WholeGrid,
}

/// The default lateral margin of [`TranslationSearch::PlaceOffset`], in metres.
pub const DEFAULT_LATERAL_MARGIN: f64 = 0.30;

fn default_lateral_margin() -> f64 {
    DEFAULT_LATERAL_MARGIN
}

impl Default for TranslationSearch {
    fn default() -> Self {
        TranslationSearch::PlaceOffset {
            lateral_margin: DEFAULT_LATERAL_MARGIN,
        }
    }
}

impl TranslationSearch {
    /// The bound along each axis, in metres, for places `spacing` metres
    /// apart; infinite for [`TranslationSearch::WholeGrid`].
    pub fn bound_metres(&self, spacing: f64) -> f64 {
        match *self {
            TranslationSearch::PlaceOffset { lateral_margin } => spacing / 2.0 + lateral_margin,
            TranslationSearch::Metres { metres } => metres,
            TranslationSearch::WholeGrid => f64::INFINITY,
        }
    }

    /// The largest translation tried, in whole cells of `cell_size` metres
    /// not beyond [`TranslationSearch::bound_metres`], capped at `cells − 1`.
    pub fn max_cells(&self, spacing: f64, cell_size: f64, cells: usize) -> usize {
        let cap = cells.saturating_sub(1);
        let bound = self.bound_metres(spacing) / cell_size;
        if bound.is_finite() && bound >= 0.0 {
            // 1e-9 absorbs the rounding of e.g. 1.05 / 0.15 = 7.000000000000001.
            ((bound + 1e-9).floor() as usize).min(cap)
        } else {
            cap
        }
    }

    /// Check the margin or bound.
    pub(crate) fn check(&self, recogniser: &'static str) -> Result<(), RecogniserError> {
        let (parameter, value) = match *self {
            TranslationSearch::PlaceOffset { lateral_margin } => {
                ("translation.lateral_margin", lateral_margin)
            }
            TranslationSearch::Metres { metres } => ("translation.metres", metres),
            TranslationSearch::WholeGrid => return Ok(()),
        };
        if value.is_finite() && value >= 0.0 {
            Ok(())
        } else {
            Err(RecogniserError::BadParameter {
                recogniser,
                parameter,
                value,
                expected: "a finite distance >= 0 m",
            })
        }
    }
}

/// What a [`PlaceMatcher`] keeps of each place's grid and how it scores a
/// scan's grid against a place.
pub(crate) trait PlaceFeature {
    /// What is stored of a place.
    type Place;
    /// What is computed once per scan, before it is scored against every place.
    type Query: Default;
    /// A scan's score against a place: the larger, the better the match.
    type Score: Copy + PartialOrd;

    /// The stored form of a place's grid.
    fn place(grid: &OccupancyGrid) -> Self::Place;

    /// Fill `query` from a scan's grid.
    fn query(grid: &OccupancyGrid, query: &mut Self::Query);

    /// The scan's score against `place`, translating by at most `max_shift`
    /// cells along each axis.
    fn score(place: &Self::Place, query: &Self::Query, max_shift: usize) -> Self::Score;

    /// The confidence of the winning `score` against `place`, in [0, 1], on
    /// grids of `cells` × `cells` cells.
    fn confidence(place: &Self::Place, score: Self::Score, cells: usize) -> f64;
}

/// A place recogniser over local occupancy grids (see the module docs): the
/// places of a training run every spacing of travel, each stored as `F`
/// keeps it; a scan's response is the place it scores best against.
#[derive(Clone, Debug)]
pub(crate) struct PlaceMatcher<F: PlaceFeature> {
    recogniser: &'static str,
    builder: OccupancyGridBuilder,
    places: Vec<F::Place>,
    /// The training frame of each place.
    place_frames: Vec<usize>,
    grid: OccupancyGrid,
    scratch: GridScratch,
    query: F::Query,
}

impl<F: PlaceFeature> PlaceMatcher<F> {
    /// A matcher with no places yet, learning one every `spacing` metres
    /// and searching `translation`, for grids of `config`, whose errors
    /// name `recogniser`.
    ///
    /// # Errors
    /// [`RecogniserError::BadParameter`] for a bad spacing, translation
    /// search or grid configuration.
    pub(crate) fn new(
        recogniser: &'static str,
        spacing: f64,
        translation: &TranslationSearch,
        config: &OccupancyGridConfig,
    ) -> Result<Self, RecogniserError> {
        check_spacing(recogniser, spacing)?;
        translation.check(recogniser)?;
        let builder = grid_builder(recogniser, config)?;
        let grid = builder.unknown_grid();
        Ok(Self {
            recogniser,
            builder,
            places: Vec::new(),
            place_frames: Vec::new(),
            grid,
            scratch: GridScratch::default(),
            query: F::Query::default(),
        })
    }

    /// The stored places, numbered as the responses.
    pub(crate) fn places(&self) -> &[F::Place] {
        &self.places
    }

    /// The training frame of each place.
    pub(crate) fn place_frames(&self) -> &[usize] {
        &self.place_frames
    }

    /// The grid builder.
    pub(crate) fn builder(&self) -> &OccupancyGridBuilder {
        &self.builder
    }

    /// Learn the places of `training`, every `spacing` metres of travel. On
    /// an error nothing is kept.
    ///
    /// # Errors
    /// [`RecogniserError::BadParameter`] for a bad spacing;
    /// [`RecogniserError::BadTraining`] for a bad run or a frame whose grid
    /// cannot be built.
    pub(crate) fn learn(
        &mut self,
        training: &TrainingRun,
        spacing: f64,
    ) -> Result<(), RecogniserError> {
        self.places.clear();
        self.place_frames.clear();
        check_spacing(self.recogniser, spacing)?;
        let frames = place_frames(self.recogniser, training, spacing)?;
        let mut places = Vec::with_capacity(frames.len());
        for &i in &frames {
            let observation = &training.frames[i].observation;
            self.build(observation, i, true)?;
            places.push(F::place(&self.grid));
        }
        (self.place_frames, self.places) = (frames, places);
        Ok(())
    }

    /// The place `observation`'s scan scores best against (ties to the
    /// earlier place), translating by at most `max_shift` cells.
    ///
    /// # Errors
    /// [`RecogniserError::NotTrained`] with no places; the errors of a scan
    /// whose grid cannot be built.
    pub(crate) fn respond(
        &mut self,
        observation: &Observation,
        frame: usize,
        max_shift: usize,
    ) -> Result<Response, RecogniserError> {
        if self.places.is_empty() {
            return Err(RecogniserError::NotTrained {
                recogniser: self.recogniser,
            });
        }
        self.build(observation, frame, false)?;
        F::query(&self.grid, &mut self.query);
        let mut best: Option<(usize, F::Score)> = None;
        for (i, place) in self.places.iter().enumerate() {
            let score = F::score(place, &self.query, max_shift);
            if best.is_none_or(|(_, b)| score > b) {
                best = Some((i, score));
            }
        }
        let (winner, score) = best.ok_or(RecogniserError::NotTrained {
            recogniser: self.recogniser,
        })?;
        Ok(Response {
            response: Some(winner),
            location: None,
            confidence: F::confidence(&self.places[winner], score, self.grid.cells()),
            status: Status::Confident,
        })
    }

    /// Build `observation`'s grid into the matcher's own.
    fn build(
        &mut self,
        observation: &Observation,
        frame: usize,
        training: bool,
    ) -> Result<(), RecogniserError> {
        observation_grid(
            self.recogniser,
            &self.builder,
            observation,
            frame,
            training,
            &mut self.grid,
            &mut self.scratch,
        )
    }
}

/// `Tunable` for a recogniser that stores a place every `spacing` metres of
/// travel (nearest neighbour, occupancy-grid matching, occupancy histogram
/// matching): one implementation for the three. The type must have a
/// `parameters` field with a `spacing: f64` in metres, and the module a
/// `NAME` constant.
macro_rules! place_spacing_tunable {
    ($recogniser:ty) => {
        impl $crate::calibration::Tunable for $recogniser {
            fn parameter_name(&self) -> &'static str {
                "place spacing (m)"
            }

            fn parameter(&self) -> f64 {
                self.parameters.spacing
            }

            fn set_parameter(&mut self, v: f64) -> Result<(), $crate::RecogniserError> {
                $crate::sonar::places::check_spacing(NAME, v)?;
                self.parameters.spacing = v;
                Ok(())
            }

            /// From 0 m (every frame a place) to 500 m (longer than the
            /// paper's longest route, 147 m: one place).
            fn parameter_range(&self) -> (f64, f64) {
                (0.0, 500.0)
            }

            fn responses_grow_with_parameter(&self) -> bool {
                false
            }
        }
    };
}
pub(crate) use place_spacing_tunable;

/// `Recogniser` for a grid matcher that delegates to its [`PlaceMatcher`]
/// (occupancy-grid matching, occupancy histogram matching): learn a place
/// every `parameters.spacing` metres, respond with the best place within
/// `parameters.max_shift()` cells, one response per stored place; and the
/// matcher's constructor and accessors. The type must have `matcher` and
/// `parameters` (of the type given second) fields, and the module a `NAME`
/// constant.
macro_rules! place_matcher_recogniser {
    ($recogniser:ty, $parameters:ty) => {
        impl $recogniser {
            /// A matcher with no places yet.
            ///
            /// # Errors
            /// [`crate::RecogniserError::BadParameter`] for a bad spacing or grid configuration.
            pub fn new(parameters: $parameters) -> Result<Self, $crate::RecogniserError> {
                let matcher = $crate::sonar::places::PlaceMatcher::new(
                    NAME,
                    parameters.spacing,
                    &parameters.translation,
                    &parameters.grid,
                )?;
                Ok(Self {
                    parameters,
                    matcher,
                })
            }

            /// The parameters.
            pub fn parameters(&self) -> &$parameters {
                &self.parameters
            }

            /// The training frame index of each stored place.
            pub fn place_frames(&self) -> &[usize] {
                self.matcher.place_frames()
            }

            /// The grid builder.
            pub fn builder(&self) -> &$crate::sonar::occupancy::OccupancyGridBuilder {
                self.matcher.builder()
            }
        }

        impl $crate::recogniser::Recogniser for $recogniser {
            fn name(&self) -> &'static str {
                NAME
            }

            fn learn(
                &mut self,
                training: &$crate::observation::TrainingRun,
            ) -> Result<(), $crate::RecogniserError> {
                self.matcher.learn(training, self.parameters.spacing)
            }

            fn respond(
                &mut self,
                observation: &$crate::observation::Observation,
                frame: usize,
            ) -> Result<$crate::recogniser::Response, $crate::RecogniserError> {
                let max_shift = self.parameters.max_shift();
                self.matcher.respond(observation, frame, max_shift)
            }

            fn response_count(&self) -> usize {
                self.matcher.places().len()
            }
        }
    };
}
pub(crate) use place_matcher_recogniser;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sonar::input::rooms::run_through_rooms;

    #[test]
    fn places_every_spacing_of_true_travel() {
        // Frames every 0.5 m from 0 m: with 1.5 m spacing, frames 0, 3, 6, ...
        // (three 0.5 m steps make 1.5 m only within the slack).
        let run = run_through_rooms(&[(6.0, 3.0), (4.0, 2.0)], 0.5);
        assert_eq!(
            place_frames("test", &run, 1.5).unwrap(),
            [0, 3, 6, 9, 12, 15]
        );
        assert_eq!(
            place_frames("test", &run, 0.0).unwrap().len(),
            run.frames.len()
        );
        assert_eq!(place_frames("test", &run, 500.0).unwrap(), [0]);
        // Irregular steps: a place when at least the spacing past the last place.
        let mut run = run.clone();
        let travelled = [0.0, 1.0, 1.4, 1.6, 2.0, 3.0, 3.2];
        run.frames.truncate(travelled.len());
        for (f, t) in run.frames.iter_mut().zip(travelled) {
            f.truth.travelled = t;
        }
        assert_eq!(place_frames("test", &run, 1.5).unwrap(), [0, 3, 6]);
        // Exactly the spacing less the slack counts; less than that does not.
        run.frames.truncate(2);
        run.frames[1].truth.travelled = 1.5 - SPACING_SLACK;
        assert_eq!(place_frames("test", &run, 1.5).unwrap(), [0, 1]);
        run.frames[1].truth.travelled = 1.5 - 2.0 * SPACING_SLACK;
        assert_eq!(place_frames("test", &run, 1.5).unwrap(), [0]);
    }

    #[test]
    fn bad_runs_and_spacings_are_errors() {
        assert!(matches!(
            place_frames("test", &TrainingRun::default(), 1.5),
            Err(RecogniserError::BadTraining { .. })
        ));
        let mut run = run_through_rooms(&[(4.0, 3.0)], 0.5);
        run.frames[2].truth.travelled = 0.1;
        assert!(matches!(
            place_frames("test", &run, 1.5),
            Err(RecogniserError::BadTraining { .. })
        ));
        run.frames[2].truth.travelled = f64::NAN;
        assert!(matches!(
            place_frames("test", &run, 1.5),
            Err(RecogniserError::BadTraining { .. })
        ));
        for bad in [-0.5, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                check_spacing("test", bad),
                Err(RecogniserError::BadParameter {
                    parameter: "spacing",
                    ..
                })
            ));
        }
    }
}
