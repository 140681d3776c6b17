//! What a robot senses at one stop, and what is known of where it was: the
//! types of the `observations` crate, re-exported at their earlier path.

pub use observations::{
    Frame, GroundTruth, LaserScan, Locations, Observation, Pose2, Ring, SonarReading, SonarScan,
    TrainingRun,
};
