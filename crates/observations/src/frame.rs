//! What a robot senses at one stop, and what is known of where it was.
//!
//! These types are produced by the simulator (`sim`) and by loaders of real
//! recordings; the recognisers consume them. They carry no knowledge of how
//! they were made.

use serde::{Deserialize, Serialize};

/// A pose in the plane.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose2 {
    /// Position along the world x axis, in metres.
    pub x: f64,
    /// Position along the world y axis, in metres.
    pub y: f64,
    /// Heading, in radians, counter-clockwise from the world x axis, in (-pi, pi].
    pub heading: f64,
}

impl Pose2 {
    /// A pose from its position in metres and heading in radians.
    pub fn new(x: f64, y: f64, heading: f64) -> Self {
        Self { x, y, heading }
    }

    /// Euclidean distance between the two positions, in metres.
    pub fn distance_to(&self, other: &Pose2) -> f64 {
        (self.x - other.x).hypot(self.y - other.y)
    }
}

/// An unwarped panoramic colour image: azimuth by elevation, sRGB, 8 bits per channel.
///
/// Column `c` looks along azimuth `c * 360 / width` degrees, counter-clockwise
/// from the robot's heading; row 0 is the highest elevation, the last row the
/// lowest (floor). Pixels are stored row-major as `[r, g, b]` triples.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Ring {
    /// Number of azimuth columns.
    pub width: usize,
    /// Number of elevation rows.
    pub height: usize,
    /// `width * height` pixels, row-major, `[r, g, b]`.
    pub pixels: Vec<[u8; 3]>,
}

impl Ring {
    /// A ring of the given size filled with one colour.
    pub fn filled(width: usize, height: usize, colour: [u8; 3]) -> Self {
        Self {
            width,
            height,
            pixels: vec![colour; width * height],
        }
    }

    /// The pixel at column `column` (azimuth) and row `row` (elevation).
    pub fn pixel(&self, column: usize, row: usize) -> [u8; 3] {
        self.pixels[row * self.width + column]
    }
}

/// One sonar reading: a bearing and the range of the first echo, if any.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SonarReading {
    /// Bearing of the transducer's axis, in radians counter-clockwise from the
    /// world x axis (the turret is compass-stabilised, so scans are
    /// compass-aligned, not robot-relative).
    pub bearing: f64,
    /// Range of the first echo, in metres; `None` when no echo came back
    /// within the maximum range.
    pub range: Option<f64>,
}

/// A full sonar scan taken at one stop: Duckett & Nehmzow's robot gives 144
/// readings (9 turret positions of 16 transducers, 2.5 degrees apart).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SonarScan {
    /// The readings, in increasing bearing.
    pub readings: Vec<SonarReading>,
    /// The sonar's maximum range, in metres (6.5 m on the Nomad 200's
    /// Polaroid transducers); readings without an echo stand for at least this.
    pub max_range: f64,
}

impl SonarScan {
    /// The ranges as a vector, with `max_range` in place of a missing echo, in metres.
    pub fn ranges_or_max(&self) -> Vec<f64> {
        self.readings
            .iter()
            .map(|r| r.range.unwrap_or(self.max_range))
            .collect()
    }
}

/// A planar laser scan, robot-relative.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LaserScan {
    /// Angle of the first beam, in radians counter-clockwise from the robot's heading.
    pub angle_min: f64,
    /// Angle between consecutive beams, in radians.
    pub angle_increment: f64,
    /// Maximum range, in metres.
    pub max_range: f64,
    /// One range per beam, in metres; `None` for no return within `max_range`.
    pub ranges: Vec<Option<f64>>,
}

/// What the robot senses at one stop: everything a recogniser may look at.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Observation {
    /// Time since the start of the run, in seconds.
    pub time: f64,
    /// The pose odometry believes, with its drift, in metres and radians.
    pub odometry: Pose2,
    /// The compass heading, in radians counter-clockwise from the world x axis, with noise.
    pub compass: f64,
    /// The panoramic colour ring, when the camera was on.
    pub ring: Option<Ring>,
    /// The sonar scan, when the sonar was on.
    pub sonar: Option<SonarScan>,
    /// The laser scan, when the laser was on.
    pub laser: Option<LaserScan>,
}

/// Where the robot really was: known in simulation, surveyed for real data.
/// Recognisers see it only while learning; scoring uses it on test runs.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct GroundTruth {
    /// The true pose, in metres and radians.
    pub pose: Pose2,
    /// The location (place) label used for scoring: a room or a grid cell,
    /// as the scenario chose. Indexes [`Locations`].
    pub location: usize,
    /// Distance travelled since the start of the run, in metres.
    pub travelled: f64,
}

/// One stop of a run: what was sensed and where it really was.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    /// What the robot sensed.
    pub observation: Observation,
    /// Where it really was.
    pub truth: GroundTruth,
}

/// The set of locations (places) of a run and which are adjacent.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Locations {
    /// Human-readable names, indexed by location number.
    pub names: Vec<String>,
    /// Pairs of adjacent locations (each pair once, either order).
    pub adjacency: Vec<(usize, usize)>,
}

impl Locations {
    /// The neighbours of `location`, without itself, in increasing order.
    pub fn neighbours(&self, location: usize) -> Vec<usize> {
        let mut out: Vec<usize> = self
            .adjacency
            .iter()
            .filter_map(|&(a, b)| {
                if a == location {
                    Some(b)
                } else if b == location {
                    Some(a)
                } else {
                    None
                }
            })
            .filter(|&n| n != location)
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }
}

/// A labelled run a recogniser learns from.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TrainingRun {
    /// The frames, in the order they were taken.
    pub frames: Vec<Frame>,
    /// The locations the frames' `truth.location` index.
    pub locations: Locations,
}
