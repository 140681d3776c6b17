//! Datasets: a [`Recording`](crate::Recording) written to and read from disk.
//!
//! # The plain folder ([`Recording::write_folder`](crate::Recording::write_folder), [`Recording::load`](crate::Recording::load))
//! ```text
//! DIR/
//!   manifest.json     software and version, seed, route, configuration, locations
//!   world.toml        the world the run was made in (absent for real data)
//!   frames.csv        frame,time,x,y,heading,odom_x,odom_y,odom_heading,compass,
//!                     travelled,lap,room,location,cell_i,cell_j,ring,donut
//!   sonar.csv         frame,reading,bearing,range,max_range   (range empty: no echo)
//!   laser.csv         frame,beam,angle_min,angle_increment,range,max_range
//!   groundtruth.txt   TUM format: timestamp tx ty tz qx qy qz qw
//!   rings/NNNNNN.png  the unwarped panoramic rings, RGB
//!   donuts/NNNNNN.png the donut images, RGBA (alpha 0 outside the mask)
//! ```
//! Units: seconds, metres, radians (bearings of sonar readings are
//! world-frame, laser angles robot-relative). Numbers are written in Rust's
//! shortest round-tripping form, so a loaded recording equals the written one
//! bit for bit. Nothing of the wall clock is written: the same recording
//! gives the same bytes.
//!
//! Writes are atomic: everything goes into `.NAME.partial-PID` beside the
//! target, which is renamed into place only when complete; an interrupted
//! run leaves no half-written dataset under the final name. An existing
//! target is replaced only when it is empty or is itself a dataset (holds a
//! `manifest.json`).
//!
//! # MCAP ([`Recording::write_mcap`](crate::Recording::write_mcap))
//! ROS 2 messages (`ros2msg` schemas, CDR encoding) that Foxglove and ROS 2
//! tools open: `/ring` and `/donut` as `sensor_msgs/msg/Image`, `/sonar` and
//! `/laser` as `sensor_msgs/msg/LaserScan`, `/ground_truth` and `/odometry`
//! as `geometry_msgs/msg/PoseStamped`.

pub mod cdr;
mod folder;
mod load;
mod mcap_out;

use std::path::PathBuf;
use thiserror::Error;

/// What went wrong writing or reading a dataset; every variant names the file.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum DatasetError {
    /// A file the dataset needs is not there.
    #[error("{file}: missing{}", context.as_deref().map(|c| format!(" ({c})")).unwrap_or_default())]
    Missing {
        /// The file.
        file: PathBuf,
        /// Which row referred to it, when one did.
        context: Option<String>,
    },
    /// Reading or writing a file failed.
    #[error("{file}: {source}")]
    Io {
        /// The file.
        file: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A CSV file is malformed (e.g. truncated: a row with too few fields).
    #[error("{file}: line {line}: {message}")]
    Csv {
        /// The file.
        file: PathBuf,
        /// The 1-based line (the header is line 1).
        line: u64,
        /// What is wrong.
        message: String,
    },
    /// A field holds a value that cannot be used.
    #[error("{file}: line {line}, column {column:?}: {value:?} {problem}")]
    Field {
        /// The file.
        file: PathBuf,
        /// The 1-based line.
        line: u64,
        /// The column's name.
        column: String,
        /// The text found.
        value: String,
        /// What is wrong with it.
        problem: &'static str,
    },
    /// An image cannot be decoded or has the wrong shape.
    #[error("{file}: {message}")]
    Image {
        /// The file.
        file: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A JSON or TOML file cannot be parsed.
    #[error("{file}: {message}")]
    Parse {
        /// The file.
        file: PathBuf,
        /// The parser's message.
        message: String,
    },
    /// The target exists and is not a dataset: it is not overwritten.
    #[error("{dir}: exists and is not a placebench dataset (no manifest.json); not overwriting it")]
    NotADataset {
        /// The target.
        dir: PathBuf,
    },
}

impl DatasetError {
    pub(crate) fn io(file: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> Self {
        let file = file.into();
        move |source| DatasetError::Io { file, source }
    }
}

/// What `manifest.json` holds.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// The program that wrote the dataset (`placebench`).
    pub software: String,
    /// Its version.
    pub version: String,
    /// The run's seed.
    pub seed: Option<u64>,
    /// The route's name.
    pub route: String,
    /// How many frames.
    pub frames: usize,
    /// The world file in the folder, if any.
    pub world: Option<String>,
    /// The simulation configuration, when simulated.
    pub config: Option<crate::record::SimConfig>,
    /// The location names the frames' `location` column indexes.
    pub locations: Vec<String>,
    /// Pairs of adjacent locations.
    pub adjacency: Vec<(usize, usize)>,
}
