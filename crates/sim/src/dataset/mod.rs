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
//! Writes stream: [`DatasetWriter`] takes each frame as the run senses it
//! (a [`FrameSink`]), so memory stays flat however long the run;
//! [`Recording::write_folder`](crate::Recording::write_folder) writes an
//! in-memory recording through the same code, to the same bytes.
//!
//! Writes are atomic and clean up after themselves (module `target`):
//! everything goes into `.NAME.partial-PID` beside the target, which is
//! renamed into place only when complete and removed on any error; an
//! interrupted run leaves no half-written dataset under the final name, and
//! the next write under that name removes what a killed run left. Two runs
//! never write one name at once (the lock file `.NAME.lock`). An existing
//! target is replaced only when it is empty or is itself a dataset (holds a
//! `manifest.json`).
//!
//! [`Recording::load`](crate::Recording::load) is strict: see its docs for
//! every check, each refusal naming the file, the row and the value.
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
mod target;

pub use folder::FolderWriter;
pub use mcap_out::{McapWriter, TOPICS};
pub use target::write_file_atomically;

use crate::SimError;
use crate::record::{FrameExtras, FrameSink, RunSummary, SimConfig};
use observations::Frame;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// What went wrong writing or reading a dataset; every variant names the file.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum DatasetError {
    /// A file the dataset needs is not there.
    #[error("{}: missing{}", file.display(), context.as_deref().map(|c| format!(" ({c})")).unwrap_or_default())]
    Missing {
        /// The file.
        file: PathBuf,
        /// Which row referred to it, when one did.
        context: Option<String>,
    },
    /// Reading or writing a file failed.
    #[error("{}: {error}", file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// The underlying error (in the message, not a separate cause, so
        /// it is printed once).
        error: std::io::Error,
    },
    /// A CSV file is malformed (e.g. truncated: a row with too few fields).
    #[error("{}: line {line}: {message}", file.display())]
    Csv {
        /// The file.
        file: PathBuf,
        /// The 1-based line (the header is line 1).
        line: u64,
        /// What is wrong.
        message: String,
    },
    /// A field holds a value that cannot be used.
    #[error("{}: line {line}, column {column:?}: {value:?} {problem}", file.display())]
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
        problem: String,
    },
    /// An image cannot be decoded or has the wrong shape.
    #[error("{}: {message}", file.display())]
    Image {
        /// The file.
        file: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A JSON or TOML file cannot be parsed, or holds what cannot be used.
    #[error("{}: {message}", file.display())]
    Parse {
        /// The file.
        file: PathBuf,
        /// The parser's message.
        message: String,
    },
    /// The target exists and is not a dataset: it is not overwritten.
    #[error("{}: exists and is not a placebench dataset (no manifest.json); not overwriting it", dir.display())]
    NotADataset {
        /// The target.
        dir: PathBuf,
    },
    /// Another process is writing the same target.
    #[error("{}: another run is writing it (it holds the lock {}); not writing it twice at once", target.display(), lock.display())]
    Busy {
        /// The target.
        target: PathBuf,
        /// The lock file.
        lock: PathBuf,
    },
    /// A file target that is a folder.
    #[error("{}: is a folder, not a file to write", path.display())]
    IsAFolder {
        /// The path.
        path: PathBuf,
    },
    /// A target path with no file name (`..`, `/`).
    #[error("{}: not a path to write a dataset to (it has no file name)", path.display())]
    NotATarget {
        /// The path.
        path: PathBuf,
    },
    /// The folder and the MCAP file would be one path.
    #[error("{}: the dataset folder and the MCAP file cannot be the same path", path.display())]
    SamePath {
        /// The path.
        path: PathBuf,
    },
}

impl DatasetError {
    pub(crate) fn io(file: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> Self {
        let file = file.into();
        move |error| DatasetError::Io { file, error }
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
    /// The world file in the folder, if any (a plain file name in it).
    pub world: Option<String>,
    /// The name of the world in that file.
    #[serde(default)]
    pub world_name: Option<String>,
    /// The fingerprint of that file's bytes (`fnv1a64:` and 16 hex digits).
    #[serde(default)]
    pub world_digest: Option<String>,
    /// The size of every frame's images and scans; `None` in datasets
    /// written before it was recorded.
    #[serde(default)]
    pub sensors: Option<SensorSizes>,
    /// The simulation configuration, when simulated.
    pub config: Option<crate::record::SimConfig>,
    /// The location names the frames' `location` column indexes.
    pub locations: Vec<String>,
    /// Pairs of adjacent locations.
    pub adjacency: Vec<(usize, usize)>,
}

/// The shape of every frame of a dataset: each frame has exactly these
/// images and scans, and a sensor that is `None` is absent from every frame
/// (its table holds no rows): the explicit "sensor absent" marker.
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSizes {
    /// `[width, height]` of every ring, in pixels.
    pub ring: Option<[usize; 2]>,
    /// The side of every donut image, in pixels.
    pub donut: Option<usize>,
    /// Sonar readings per frame.
    pub sonar_readings: Option<usize>,
    /// Laser beams per frame.
    pub laser_beams: Option<usize>,
}

impl SensorSizes {
    /// Take the sizes of a frame's sensors where none are noted yet.
    pub(crate) fn note(&mut self, frame: &Frame, extra: &FrameExtras) {
        let o = &frame.observation;
        self.ring = self.ring.or(o.ring.as_ref().map(|r| [r.width, r.height]));
        self.donut = self.donut.or(extra.donut.as_ref().map(|d| d.size));
        self.sonar_readings = self
            .sonar_readings
            .or(o.sonar.as_ref().map(|s| s.readings.len()));
        self.laser_beams = self
            .laser_beams
            .or(o.laser.as_ref().map(|l| l.ranges.len()));
    }
}

/// A run's dataset being written as the run goes: the folder and, when
/// asked for, the MCAP file, each frame handed over as soon as it is sensed
/// ([`FrameSink`]). Dropped unfinished (the run failed), it removes its
/// partial folder and file.
///
/// ```no_run
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// let world = worlds::builtin::get("duckett-a").unwrap();
/// let config = sim::SimConfig::default();
/// let mut writer = sim::dataset::DatasetWriter::create("out", Some("out.mcap".as_ref()))?;
/// let summary = sim::record(&world, &config, &|_| {}, &mut writer)?;
/// writer.finish(&world, &config, &summary)?;
/// # Ok(()) }
/// ```
pub struct DatasetWriter {
    folder: FolderWriter,
    mcap: Option<McapWriter>,
}

impl DatasetWriter {
    /// Start writing the dataset folder `dir` and, if given, the MCAP file
    /// `mcap` (see [`FolderWriter::create`], [`McapWriter::create`]).
    pub fn create(dir: impl AsRef<Path>, mcap: Option<&Path>) -> Result<Self, DatasetError> {
        let dir = dir.as_ref();
        if let Some(path) = mcap {
            let same = path == dir
                || path
                    .canonicalize()
                    .ok()
                    .is_some_and(|p| Some(p) == dir.canonicalize().ok());
            if same {
                return Err(DatasetError::SamePath {
                    path: path.to_path_buf(),
                });
            }
            if path.is_dir() {
                return Err(DatasetError::IsAFolder {
                    path: path.to_path_buf(),
                });
            }
        }
        let folder = FolderWriter::create(dir)?;
        let mcap = mcap.map(McapWriter::create).transpose()?;
        Ok(Self { folder, mcap })
    }

    /// Finish both: the folder's world file and manifest, the MCAP file's
    /// summary, each renamed into place.
    pub fn finish(
        self,
        world: &worlds::World,
        config: &SimConfig,
        summary: &RunSummary,
    ) -> Result<(), DatasetError> {
        let Self { folder, mcap } = self;
        folder.finish(
            Some(world),
            Some(config),
            &summary.route,
            &summary.locations,
        )?;
        if let Some(mcap) = mcap {
            mcap.finish()?;
        }
        Ok(())
    }
}

impl FrameSink for DatasetWriter {
    fn frames(&mut self, first: usize, batch: Vec<(Frame, FrameExtras)>) -> Result<(), SimError> {
        let (frames, extras): (Vec<Frame>, Vec<FrameExtras>) = batch.into_iter().unzip();
        self.folder.frames(first, &frames, &extras)?;
        if let Some(mcap) = &mut self.mcap {
            mcap.frames(&frames, &extras)?;
        }
        Ok(())
    }
}
