//! What a robot senses at one stop, and what is known of where it was.
//!
//! The simulator (`sim`) and the loaders of recorded datasets write these
//! types; the recognisers (`perception`) read them. They stand in a crate of
//! their own so that the data flows one way — worlds → sim → perception →
//! scenarios — and a change to a recogniser does not rebuild the simulator
//! (a recogniser edit rebuilt `perception`, then `sim` for 29 s of its 74 s
//! workspace rebuild when `sim` depended on all of `perception`).
//! `perception` re-exports every item, so `perception::Frame` and
//! `perception::observation::Frame` still name them.
//!
//! [`dispatch`] holds the one switch (`PLACEBENCH_PORTABLE`) that sends
//! every crate's vector code down its portable path.
//!
//! ```
//! use observations::{Pose2, Ring};
//! let ring = Ring::filled(360, 40, [200, 30, 30]);
//! assert_eq!(ring.pixel(10, 5), [200, 30, 30]);
//! assert_eq!(Pose2::new(0.0, 0.0, 0.0).distance_to(&Pose2::new(3.0, 4.0, 0.0)), 5.0);
//! ```

#![forbid(unsafe_code)]

pub mod dispatch;
mod frame;

pub use frame::{
    Frame, GroundTruth, LaserScan, Locations, Observation, Pose2, Ring, SonarReading, SonarScan,
    TrainingRun,
};
