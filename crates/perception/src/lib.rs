//! Place recognition over panoramic colour rings and sonar scans.
//!
//! `perception` holds every recogniser from the three papers, behind one
//! interface, [`Recogniser`]. They read the observation types of the
//! `observations` crate ([`Observation`], [`Ring`], [`SonarScan`],
//! [`LaserScan`], [`Frame`]; re-exported here): learn from a labelled
//! [`TrainingRun`], then [`Recogniser::respond`] to each test observation. It
//! knows nothing of the simulator, so it runs on real recorded data too.
//!
//! The modules follow the design:
//! - [`observation`] and [`recogniser`]: what the recognisers take and give;
//! - [`colour`]: colour spaces, histograms, entropy-constrained clustering,
//!   the self-organising map, and the two colour papers' recognisers
//!   ([`UlrichClassifier`], [`SomRecogniser`]);
//! - [`sonar`]: sonar input vectors, occupancy grids, places, and Duckett &
//!   Nehmzow's six recognisers;
//! - [`metrics`]: U(L|R) and Werner et al.'s evaluation of a map in the world;
//! - [`calibration`]: tuning a recogniser to a requested number of responses;
//! - [`kernels`]: the hand-written vector code, behind one dispatch point
//!   (`PLACEBENCH_PORTABLE=1` forces the portable code).
//!
//! Every public item is also here at the root (`perception::OhmParameters`),
//! and the modules of earlier versions keep their paths
//! (`perception::histogram`, `perception::ohm`, …).
//!
//! ```
//! use perception::{Pose2, Ring};
//! let ring = Ring::filled(360, 40, [200, 30, 30]);
//! assert_eq!(ring.pixel(10, 5), [200, 30, 30]);
//! assert_eq!(Pose2::new(0.0, 0.0, 0.0).distance_to(&Pose2::new(3.0, 4.0, 0.0)), 5.0);
//! ```

pub mod calibration;
pub mod colour;
pub mod kernels;
pub mod metrics;
pub mod observation;
pub mod recogniser;
pub mod sonar;

// The module paths of earlier versions.
pub use colour::{dissimilarity, ecvq, histogram, som, ulrich, werner};
pub use metrics::uncertainty;
pub use sonar::input as sonar_input;
pub use sonar::{art2, gcs, grid_matching, nearest_neighbour, occupancy, ohm, rce};

pub use calibration::{Calibration, CalibrationError, CalibrationOptions, Tunable, calibrate};
pub use colour::dissimilarity::{Dissimilarity, DissimilarityError};
pub use colour::ecvq::{
    EcvqColourSpace, EcvqError, EcvqHistogram, EcvqParameters, EntropyConstrainedClustering,
    LambdaChoice, LambdaSearch,
};
pub use colour::reciprocals::Reciprocals;
pub use colour::som::{SelfOrganisingMap, SomError, SomParameters, Winner};
pub use colour::ulrich::{
    BandThresholdReport, ThresholdSource, ThresholdVotes, UlrichClassifier, UlrichParameters,
};
pub use colour::werner::{SomFeature, SomRecogniser, SomRecogniserParameters};
pub use metrics::map_evaluation::{
    NeuronEvaluation, NeuronPosition, PlanarPosition, WernerError, WernerEvaluation,
    WernerParameters, evaluate_map,
};
pub use metrics::uncertainty::{
    ContingencyTable, Uncertainty, UncertaintyError, uncertainty_coefficient,
};
pub use observation::{
    Frame, GroundTruth, LaserScan, Locations, Observation, Pose2, Ring, SonarReading, SonarScan,
    TrainingRun,
};
pub use recogniser::{Recogniser, RecogniserError, Response, Status};
pub use sonar::art2::{Art2, Art2Learning, Art2Parameters};
pub use sonar::gcs::{GcsParameters, GrowingCellStructures};
pub use sonar::grid_matching::{
    GridMatch, GridMatchingParameters, OccupancyGridMatcher, grid_match_score, hill_climb,
};
pub use sonar::input::{SonarInputError, sonar_input_vector};
pub use sonar::nearest_neighbour::{NearestNeighbourClassifier, NearestNeighbourParameters};
pub use sonar::occupancy::{
    CellState, GridScratch, NoEcho, OccupancyError, OccupancyGrid, OccupancyGridBuilder,
    OccupancyGridConfig,
};
pub use sonar::ohm::{
    AxisHistogram, OccupancyHistogramMatcher, OccupancyHistograms, OhmParameters, PaddedHistogram,
    PlaceMatch, histogram_match, padded_histogram_match,
};
pub use sonar::places::TranslationSearch;
pub use sonar::rce::{RceClassifier, RceParameters};
