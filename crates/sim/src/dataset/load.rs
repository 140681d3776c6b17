//! Reading the plain folder back, strictly: every file checked against the
//! manifest and against each other before anything is trusted.

use super::folder::digest;
use super::{DatasetError, Manifest, SensorSizes};
use crate::record::{FrameExtras, Recording, room_locations};
use crate::sensors::Donut;
use observations::{
    Frame, GroundTruth, LaserScan, Locations, Observation, Pose2, Ring, SonarReading, SonarScan,
};
use std::collections::BTreeMap;
use std::fs;
use std::path::{Component, Path, PathBuf};

/// The largest image file read, in bytes (64 MiB).
pub const MAX_IMAGE_BYTES: u64 = 64 << 20;
/// The largest side of an image in a dataset without a manifest that
/// states its sizes, in pixels.
pub const MAX_IMAGE_SIDE: usize = 8192;
/// The most pixels of an image in a dataset without a manifest that
/// states its sizes (16 million: a 4096 x 4096 donut).
pub const MAX_IMAGE_PIXELS: usize = 1 << 24;
/// The largest table or text file read, in bytes (4 GiB).
pub const MAX_TABLE_BYTES: u64 = 4 << 30;
/// How far outside the world's walls and rooms a pose may be, in metres
/// (a doorway's depth, a wall's thickness).
pub const POSE_MARGIN: f64 = 1.0;

/// Where a dataset's files come from: a folder on disk ([`Recording::load`])
/// or files in memory ([`Recording::load_files`], what the fuzz target and
/// tests feed). Names are relative, `/`-separated (`rings/000001.png`).
pub trait DatasetFiles {
    /// How `name` is shown in messages (its path).
    fn describe(&self, name: &str) -> PathBuf;
    /// The bytes of `name`, or `None` when there is no such file. A file
    /// larger than `max_bytes` is an error, refused before it is read.
    fn read(&self, name: &str, max_bytes: u64) -> Result<Option<Vec<u8>>, DatasetError>;
}

/// A dataset folder on disk.
struct Folder<'a>(&'a Path);

impl DatasetFiles for Folder<'_> {
    fn describe(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    fn read(&self, name: &str, max_bytes: u64) -> Result<Option<Vec<u8>>, DatasetError> {
        let path = self.0.join(name);
        let Ok(meta) = fs::metadata(&path) else {
            return Ok(None);
        };
        if !meta.is_file() {
            return Ok(None);
        }
        // A symbolic link may not lead out of the folder.
        if let (Ok(real), Ok(root)) = (path.canonicalize(), self.0.canonicalize())
            && !real.starts_with(&root)
        {
            return Err(DatasetError::Parse {
                file: path,
                message: format!("leads out of the dataset folder (to {})", real.display()),
            });
        }
        if meta.len() > max_bytes {
            return Err(DatasetError::Parse {
                file: path,
                message: format!("is {} bytes, more than the {max_bytes} read", meta.len()),
            });
        }
        fs::read(&path).map(Some).map_err(DatasetError::io(path))
    }
}

/// A dataset's files held in memory, by name.
impl DatasetFiles for BTreeMap<String, Vec<u8>> {
    fn describe(&self, name: &str) -> PathBuf {
        PathBuf::from(name)
    }

    fn read(&self, name: &str, max_bytes: u64) -> Result<Option<Vec<u8>>, DatasetError> {
        match self.get(name) {
            Some(bytes) if bytes.len() as u64 > max_bytes => Err(DatasetError::Parse {
                file: name.into(),
                message: format!("is {} bytes, more than the {max_bytes} read", bytes.len()),
            }),
            other => Ok(other.cloned()),
        }
    }
}

/// One CSV file being read: its path and column positions.
struct Table {
    file: PathBuf,
    columns: BTreeMap<String, usize>,
    rows: Vec<(u64, csv::StringRecord)>,
}

impl Table {
    /// The table `name`; `None` when there is no such file.
    fn read(
        files: &dyn DatasetFiles,
        name: &str,
        required: &[&str],
    ) -> Result<Option<Self>, DatasetError> {
        let file = files.describe(name);
        let Some(bytes) = files.read(name, MAX_TABLE_BYTES)? else {
            return Ok(None);
        };
        let mut reader = csv::Reader::from_reader(bytes.as_slice());
        let headers = reader.headers().map_err(|e| DatasetError::Csv {
            file: file.clone(),
            line: 1,
            message: e.to_string(),
        })?;
        let columns: BTreeMap<String, usize> = headers
            .iter()
            .enumerate()
            .map(|(i, h)| (h.trim().to_string(), i))
            .collect();
        for name in required {
            if !columns.contains_key(*name) {
                return Err(DatasetError::Csv {
                    file,
                    line: 1,
                    message: format!("the header has no column {name:?}"),
                });
            }
        }
        let mut rows = Vec::new();
        for record in reader.records() {
            let record = record.map_err(|e| DatasetError::Csv {
                file: file.clone(),
                line: e.position().map_or(0, |p| p.line()),
                message: match e.kind() {
                    csv::ErrorKind::UnequalLengths {
                        expected_len, len, ..
                    } => format!(
                        "the row has {len} fields where the header has {expected_len} (a truncated or damaged row)"
                    ),
                    _ => e.to_string(),
                },
            })?;
            let line = record.position().map_or(0, |p| p.line());
            rows.push((line, record));
        }
        Ok(Some(Self {
            file,
            columns,
            rows,
        }))
    }

    fn text<'r>(&self, row: &'r csv::StringRecord, column: &str) -> Option<&'r str> {
        self.columns
            .get(column)
            .and_then(|&i| row.get(i))
            .map(str::trim)
    }

    fn field_err(
        &self,
        line: u64,
        column: &str,
        value: &str,
        problem: impl Into<String>,
    ) -> DatasetError {
        DatasetError::Field {
            file: self.file.clone(),
            line,
            column: column.into(),
            value: value.into(),
            problem: problem.into(),
        }
    }

    /// A finite number; required.
    fn finite(
        &self,
        line: u64,
        row: &csv::StringRecord,
        column: &str,
    ) -> Result<f64, DatasetError> {
        let text = self.text(row, column).unwrap_or_default();
        let v: f64 = text
            .parse()
            .map_err(|_| self.field_err(line, column, text, "is not a number"))?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.field_err(line, column, text, "is not a finite number"))
        }
    }

    /// A finite number within `lo ..= hi`; required.
    fn within(
        &self,
        line: u64,
        row: &csv::StringRecord,
        column: &str,
        lo: f64,
        hi: f64,
        what: &str,
    ) -> Result<f64, DatasetError> {
        let v = self.finite(line, row, column)?;
        if (lo..=hi).contains(&v) {
            Ok(v)
        } else {
            let text = self.text(row, column).unwrap_or_default();
            Err(self.field_err(line, column, text, format!("is outside {what}")))
        }
    }

    /// A finite number, or `None` for an empty field.
    fn optional(
        &self,
        line: u64,
        row: &csv::StringRecord,
        column: &str,
    ) -> Result<Option<f64>, DatasetError> {
        match self.text(row, column) {
            None | Some("") => Ok(None),
            Some(_) => self.finite(line, row, column).map(Some),
        }
    }

    fn integer<T: std::str::FromStr>(
        &self,
        line: u64,
        row: &csv::StringRecord,
        column: &str,
    ) -> Result<T, DatasetError> {
        let text = self.text(row, column).unwrap_or_default();
        text.parse()
            .map_err(|_| self.field_err(line, column, text, "is not a whole number in range"))
    }
}

/// Whether `name` is a relative path of plain names (no `..`, no root, no
/// drive, no `\`): a path that stays inside the dataset folder.
fn stays_inside(name: &str) -> bool {
    !name.is_empty()
        && !name.contains('\\')
        && Path::new(name)
            .components()
            .all(|c| matches!(c, Component::Normal(_)))
}

/// What an image must be: exactly `[width, height]`, or (unknown) within
/// the global caps.
#[derive(Clone, Copy)]
enum Expect {
    Exactly([usize; 2]),
    AtMost,
}

/// Decode a PNG after checking its header's size against `expect`, so a
/// 100-byte file that claims 100,000 x 100,000 pixels allocates nothing.
fn decode_png(
    file: &Path,
    bytes: Vec<u8>,
    expect: Expect,
    what: &str,
) -> Result<(usize, usize, png::ColorType, Vec<u8>), DatasetError> {
    let err = |m: String| DatasetError::Image {
        file: file.to_path_buf(),
        message: m,
    };
    let limit = match expect {
        Expect::Exactly([w, h]) => (w * h * 4) as u64 + (1 << 16),
        Expect::AtMost => (MAX_IMAGE_PIXELS * 4) as u64,
    };
    let check_size = |w: usize, h: usize| match expect {
        Expect::Exactly([ew, eh]) if [w, h] != [ew, eh] => Err(err(format!(
            "the header says {w} x {h} pixels; {what} is {ew} x {eh} (manifest.json)"
        ))),
        Expect::AtMost
            if w > MAX_IMAGE_SIDE
                || h > MAX_IMAGE_SIDE
                || w.saturating_mul(h) > MAX_IMAGE_PIXELS =>
        {
            Err(err(format!(
                "the header says {w} x {h} pixels, more than an image of a dataset may be ({MAX_IMAGE_SIDE} a side, {MAX_IMAGE_PIXELS} in all)"
            )))
        }
        _ => Ok(()),
    };
    // The size from the header (the first chunk, IHDR, by the PNG
    // standard), read before the decoder is given the bytes.
    if let Some((w, h)) = header_size(&bytes) {
        check_size(w, h)?;
    }
    let decoder = png::Decoder::new_with_limits(
        std::io::Cursor::new(bytes),
        png::Limits {
            bytes: limit as usize,
        },
    );
    let mut reader = decoder.read_info().map_err(|e| err(e.to_string()))?;
    let (w, h) = {
        let info = reader.info();
        (info.width as usize, info.height as usize)
    };
    check_size(w, h)?;
    if w == 0 || h == 0 {
        return Err(err(format!(
            "the header says {w} x {h} pixels: an empty image"
        )));
    }
    let size = reader
        .output_buffer_size()
        .filter(|&s| s as u64 <= limit)
        .ok_or_else(|| err("the image is too large".into()))?;
    let mut buf = vec![0; size];
    let info = reader
        .next_frame(&mut buf)
        .map_err(|e| err(e.to_string()))?;
    if info.bit_depth != png::BitDepth::Eight {
        return Err(err(format!("bit depth {:?}, expected 8", info.bit_depth)));
    }
    buf.truncate(info.buffer_size());
    Ok((w, h, info.color_type, buf))
}

/// The width and height a PNG's header states, when `bytes` begin with the
/// PNG signature and an IHDR chunk.
fn header_size(bytes: &[u8]) -> Option<(usize, usize)> {
    let signature = b"\x89PNG\r\n\x1a\n";
    if bytes.len() < 24 || &bytes[..8] != signature || &bytes[12..16] != b"IHDR" {
        return None;
    }
    let word =
        |at: usize| u32::from_be_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]]);
    Some((word(16) as usize, word(20) as usize))
}

/// The file an image column names, checked to stay inside the folder and
/// to exist.
fn image_bytes(
    files: &dyn DatasetFiles,
    table: &Table,
    line: u64,
    column: &str,
    name: &str,
) -> Result<(PathBuf, Vec<u8>), DatasetError> {
    if !stays_inside(name) {
        return Err(table.field_err(
            line,
            column,
            name,
            "leads out of the dataset folder (an image path must be relative, without `..`)",
        ));
    }
    let path = files.describe(name);
    match files.read(name, MAX_IMAGE_BYTES)? {
        Some(bytes) => Ok((path, bytes)),
        None => Err(DatasetError::Missing {
            file: path,
            context: Some(format!(
                "named by {} line {line}, column {column:?}",
                table.file.display()
            )),
        }),
    }
}

fn load_ring(path: &Path, bytes: Vec<u8>, expect: Expect) -> Result<Ring, DatasetError> {
    let (width, height, colour, data) = decode_png(path, bytes, expect, "a ring")?;
    let pixels = match colour {
        png::ColorType::Rgb => data.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
        png::ColorType::Rgba => data.chunks_exact(4).map(|c| [c[0], c[1], c[2]]).collect(),
        other => {
            return Err(DatasetError::Image {
                file: path.to_path_buf(),
                message: format!("colour type {other:?}, expected RGB or RGBA"),
            });
        }
    };
    Ok(Ring {
        width,
        height,
        pixels,
    })
}

fn load_donut(path: &Path, bytes: Vec<u8>, expect: Expect) -> Result<Donut, DatasetError> {
    let (width, height, colour, data) = decode_png(path, bytes, expect, "a donut")?;
    if width != height || colour != png::ColorType::Rgba {
        return Err(DatasetError::Image {
            file: path.to_path_buf(),
            message: format!("{width} x {height} {colour:?}: a donut is a square RGBA image"),
        });
    }
    let pixels = data.chunks_exact(4).map(|c| [c[0], c[1], c[2]]).collect();
    let mask = data.chunks_exact(4).map(|c| c[3] != 0).collect();
    Ok(Donut {
        size: width,
        pixels,
        mask,
    })
}

/// The box poses must lie in: the world's walls and rooms widened by
/// [`POSE_MARGIN`], or every coordinate the world format allows.
fn pose_bounds(world: Option<&worlds::World>) -> ([f64; 2], [f64; 2]) {
    let corners = world.into_iter().flat_map(|w| {
        w.walls
            .iter()
            .flat_map(|wall| wall.points.iter().copied())
            .chain(w.rooms.iter().flat_map(|r| r.polygon.iter().copied()))
    });
    match worlds::geometry::bounding_box(corners) {
        Some((lo, hi)) => (
            [lo[0] - POSE_MARGIN, lo[1] - POSE_MARGIN],
            [hi[0] + POSE_MARGIN, hi[1] + POSE_MARGIN],
        ),
        None => {
            let m = worlds::MAX_COORDINATE;
            ([-m, -m], [m, m])
        }
    }
}

/// How many readings each frame's scan has, as the dataset says.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Rows {
    /// Exactly this many for every frame (0: the sensor is absent).
    Each(usize),
    /// Not stated (data without a manifest that says): any count, the
    /// same for every frame that has a scan.
    Unknown,
}

/// The sizes the manifest states, explicitly or through its configuration.
fn stated_sizes(manifest: &Manifest) -> Option<SensorSizes> {
    if let Some(sizes) = &manifest.sensors {
        return Some(sizes.clone());
    }
    let sensors = &manifest.config.as_ref()?.sensors;
    Some(SensorSizes {
        ring: sensors.camera.as_ref().map(|c| [c.width, c.height]),
        donut: sensors
            .camera
            .as_ref()
            .and_then(|c| c.donut.as_ref().map(|d| d.size)),
        sonar_readings: sensors.sonar.as_ref().map(|s| s.transducers * s.sets),
        // The beam count follows from the field of view and resolution in
        // the laser's own rounding: taken from the first frame instead.
        laser_beams: None,
    })
}

impl Recording {
    /// Read a plain-folder dataset (ours, or a real robot's in the same
    /// layout): [`Recording::load_files`] on the folder `dir`.
    pub fn load(dir: impl AsRef<Path>) -> Result<Recording, DatasetError> {
        let dir = dir.as_ref();
        if !dir.is_dir() {
            return Err(DatasetError::Missing {
                file: dir.to_path_buf(),
                context: Some("the dataset folder".into()),
            });
        }
        Recording::load_files(&Folder(dir))
    }

    /// Read a dataset from `files`, checking everything before trusting it.
    ///
    /// `frames.csv` is required with at least the columns `time, x, y,
    /// heading`, or, for a dataset labelled with rooms only, `time` and a
    /// `room` or `location` label on every row and no `x`, `y` columns (its
    /// poses load as NaN, its distance travelled from the `travelled` or
    /// odometry columns; [`Recording::has_positions`] tells); odometry columns default to nothing only by being absent
    /// as a whole (then the odometry is the true pose, for data that has
    /// none) and `compass` likewise falls back to the true heading.
    /// `sonar.csv`, `laser.csv`, `manifest.json` and `world.toml` are
    /// optional. Refused, each naming the file, the row (the line, the
    /// header being line 1) and the value:
    /// - a manifest whose frame count is not the number of rows of
    ///   `frames.csv`, whose world file is not a plain name in the folder,
    ///   or whose adjacency names a location it does not have;
    /// - a world file that is not the one the manifest names (another
    ///   world's name, or other bytes than its fingerprint), or that does
    ///   not validate;
    /// - frames out of order; times negative or decreasing; distances
    ///   travelled negative or decreasing; laps decreasing; poses not
    ///   finite or outside the world's walls and rooms (by more than
    ///   `POSE_MARGIN`); a location index beyond the locations; a
    ///   location-grid cell that is not the pose's cell in the world's grid;
    ///   a room the world does not have;
    /// - image paths that leave the folder (absolute, `..`, or a symbolic
    ///   link out), missing images, and images whose PNG header states
    ///   another size than the manifest (checked before decoding: nothing
    ///   is allocated for a header's claim) or, without a manifest, more
    ///   than `MAX_IMAGE_SIDE` a side or `MAX_IMAGE_PIXELS`, or another
    ///   size than the first image's;
    /// - sonar and laser rows that are not each frame's whole scan in order:
    ///   with a manifest that states the sensors, exactly its count for
    ///   every frame (a sensor it states absent has no rows); without, the
    ///   same count for every frame that has a scan; rows of a frame that
    ///   does not exist; non-finite values; ranges beyond the maximum.
    pub fn load_files(files: &dyn DatasetFiles) -> Result<Recording, DatasetError> {
        let manifest_path = files.describe("manifest.json");
        let manifest: Option<Manifest> = match files.read("manifest.json", MAX_TABLE_BYTES)? {
            Some(bytes) => {
                Some(
                    serde_json::from_slice(&bytes).map_err(|e| DatasetError::Parse {
                        file: manifest_path.clone(),
                        message: e.to_string(),
                    })?,
                )
            }
            None => None,
        };
        let parse_err = |message: String| DatasetError::Parse {
            file: manifest_path.clone(),
            message,
        };
        let world_name = match manifest.as_ref().and_then(|m| m.world.clone()) {
            Some(name) => {
                let plain = stays_inside(&name) && !name.contains('/');
                if !plain {
                    return Err(parse_err(format!(
                        "\"world\": {name:?} is not the name of a file in the dataset folder"
                    )));
                }
                name
            }
            None => "world.toml".to_string(),
        };
        let world_path = files.describe(&world_name);
        let world: Option<worlds::World> = match files.read(&world_name, MAX_TABLE_BYTES)? {
            Some(bytes) => {
                let text = String::from_utf8(bytes.clone()).map_err(|_| DatasetError::Parse {
                    file: world_path.clone(),
                    message: "is not UTF-8 text".into(),
                })?;
                let world = worlds::World::from_toml_str(&text, &world_path.display().to_string())
                    .map_err(|e| DatasetError::Parse {
                        file: world_path.clone(),
                        message: e.to_string(),
                    })?;
                if let Some(m) = &manifest {
                    if let Some(named) = &m.world_name
                        && *named != world.name
                    {
                        return Err(DatasetError::Parse {
                            file: world_path.clone(),
                            message: format!(
                                "holds world {:?}, but manifest.json says the recording was made in world {named:?}",
                                world.name
                            ),
                        });
                    }
                    if let Some(expected) = &m.world_digest {
                        let found = digest(&bytes);
                        if found != *expected {
                            return Err(DatasetError::Parse {
                                file: world_path.clone(),
                                message: format!(
                                    "its fingerprint is {found}, not the {expected} manifest.json records: it is not the world the recording was made in"
                                ),
                            });
                        }
                    }
                }
                world.validate().map_err(|e| DatasetError::Parse {
                    file: world_path.clone(),
                    message: e.to_string(),
                })?;
                Some(world)
            }
            None if manifest.as_ref().is_some_and(|m| m.world.is_some()) => {
                return Err(DatasetError::Missing {
                    file: world_path,
                    context: Some("named by manifest.json".into()),
                });
            }
            None => None,
        };
        let sizes = manifest.as_ref().and_then(stated_sizes);
        let (lo, hi) = pose_bounds(world.as_ref());

        let Some(table) = Table::read(files, "frames.csv", &["time"])? else {
            return Err(DatasetError::Missing {
                file: files.describe("frames.csv"),
                context: None,
            });
        };
        // Positions are all there (x, y and heading columns) or not at all
        // (neither x nor y: a dataset labelled with rooms only, scored on
        // rooms; its poses are NaN, see `Recording::has_positions`).
        let positions = match (
            table.columns.contains_key("x"),
            table.columns.contains_key("y"),
        ) {
            (true, true) => {
                if !table.columns.contains_key("heading") {
                    return Err(DatasetError::Csv {
                        file: table.file.clone(),
                        line: 1,
                        message:
                            "has x and y columns but no heading column (a pose is x, y and heading)"
                                .into(),
                    });
                }
                true
            }
            (false, false) => false,
            (has_x, _) => {
                return Err(DatasetError::Csv {
                    file: table.file.clone(),
                    line: 1,
                    message: format!(
                        "has a{} column but no {} column: positions need both (or neither, for a dataset labelled with rooms only)",
                        if has_x { "n x" } else { " y" },
                        if has_x { "y" } else { "x" }
                    ),
                });
            }
        };
        if let Some(m) = &manifest
            && m.frames != table.rows.len()
        {
            return Err(DatasetError::Csv {
                file: table.file.clone(),
                line: table.rows.last().map_or(1, |(line, _)| *line),
                message: format!(
                    "has {} frame row(s), but manifest.json says the dataset has {} frames (a truncated or padded table)",
                    table.rows.len(),
                    m.frames
                ),
            });
        }
        let has_odometry = ["odom_x", "odom_y", "odom_heading"]
            .iter()
            .all(|c| table.columns.contains_key(*c));
        let ring_expect =
            |first: Option<[usize; 2]>| match (sizes.as_ref().and_then(|s| s.ring), first) {
                (Some(size), _) | (None, Some(size)) => Expect::Exactly(size),
                (None, None) => Expect::AtMost,
            };
        let mut first_ring: Option<[usize; 2]> = None;
        let mut first_donut: Option<usize> = None;
        let mut frames = Vec::with_capacity(table.rows.len());
        let mut extras = Vec::with_capacity(table.rows.len());
        let mut travelled = 0.0;
        let mut previous: Option<(Pose2, f64, f64, u32)> = None;
        let bounds_text = format!(
            "the world's bounds x {:.2} ..= {:.2} m, y {:.2} ..= {:.2} m",
            lo[0], hi[0], lo[1], hi[1]
        );
        for (index, (line, row)) in table.rows.iter().enumerate() {
            let line = *line;
            if let Some(text) = table.text(row, "frame") {
                let n: usize = table.integer(line, row, "frame")?;
                if n != index {
                    return Err(table.field_err(
                        line,
                        "frame",
                        text,
                        "is out of order (frames are numbered 0, 1, 2, ... in file order)",
                    ));
                }
            }
            let time = table.within(line, row, "time", 0.0, f64::MAX, "0 s and on")?;
            let pose = if positions {
                Pose2::new(
                    table.within(line, row, "x", lo[0], hi[0], &bounds_text)?,
                    table.within(line, row, "y", lo[1], hi[1], &bounds_text)?,
                    table.within(line, row, "heading", -10.0, 10.0, "-10 ..= 10 rad")?,
                )
            } else {
                let labelled = ["room", "location"]
                    .iter()
                    .any(|c| table.text(row, c).is_some_and(|t| !t.is_empty()));
                if !labelled {
                    return Err(table.field_err(
                        line,
                        "room",
                        "",
                        "is empty, and the dataset has no positions (no x, y columns): a frame needs a room or location label to be scored",
                    ));
                }
                let heading = match table.optional(line, row, "heading")? {
                    Some(_) => table.within(line, row, "heading", -10.0, 10.0, "-10 ..= 10 rad")?,
                    None => f64::NAN,
                };
                Pose2::new(f64::NAN, f64::NAN, heading)
            };
            let odometry = if has_odometry {
                let far = 1e6;
                Pose2::new(
                    table.within(line, row, "odom_x", -far, far, "±1e6 m")?,
                    table.within(line, row, "odom_y", -far, far, "±1e6 m")?,
                    table.within(line, row, "odom_heading", -10.0, 10.0, "-10 ..= 10 rad")?,
                )
            } else {
                pose
            };
            let compass = match table.optional(line, row, "compass")? {
                Some(_) => table.within(line, row, "compass", -10.0, 10.0, "-10 ..= 10 rad")?,
                None => pose.heading,
            };
            // Without positions, the distance travelled is the column's or
            // the odometry's (NaN when neither is there).
            let step_pose = if positions { pose } else { odometry };
            travelled += previous.map_or(0.0, |(p, ..)| p.distance_to(&step_pose));
            let travelled_here = match table.optional(line, row, "travelled")? {
                Some(_) => table.within(line, row, "travelled", 0.0, f64::MAX, "0 m and on")?,
                None => travelled,
            };
            let lap = match table.text(row, "lap") {
                None | Some("") => 0,
                Some(_) => table.integer(line, row, "lap")?,
            };
            if let Some((_, time_before, travelled_before, lap_before)) = previous {
                let text = |c: &str| table.text(row, c).unwrap_or_default().to_string();
                if time < time_before {
                    return Err(table.field_err(
                        line,
                        "time",
                        &text("time"),
                        format!("comes before the frame before it ({time_before} s): times must not decrease"),
                    ));
                }
                if travelled_here < travelled_before {
                    return Err(table.field_err(
                        line,
                        "travelled",
                        &text("travelled"),
                        format!("is less than the frame before it ({travelled_before} m): the distance travelled must not decrease"),
                    ));
                }
                if lap < lap_before {
                    return Err(table.field_err(
                        line,
                        "lap",
                        &text("lap"),
                        format!("is less than the frame before it ({lap_before}): laps must not decrease"),
                    ));
                }
            }
            previous = Some((step_pose, time, travelled_here, lap));
            let ring = match table.text(row, "ring") {
                None | Some("") => None,
                Some(name) => {
                    let (path, bytes) = image_bytes(files, &table, line, "ring", name)?;
                    let ring = load_ring(&path, bytes, ring_expect(first_ring))?;
                    first_ring.get_or_insert([ring.width, ring.height]);
                    Some(ring)
                }
            };
            let donut = match table.text(row, "donut") {
                None | Some("") => None,
                Some(name) => {
                    let (path, bytes) = image_bytes(files, &table, line, "donut", name)?;
                    let side = sizes.as_ref().and_then(|s| s.donut).or(first_donut);
                    let expect = side.map_or(Expect::AtMost, |s| Expect::Exactly([s, s]));
                    let donut = load_donut(&path, bytes, expect)?;
                    first_donut.get_or_insert(donut.size);
                    Some(donut)
                }
            };
            let room = table
                .text(row, "room")
                .filter(|r| !r.is_empty())
                .map(String::from);
            if let (Some(w), Some(r)) = (&world, &room)
                && !w.rooms.iter().any(|x| x.name == *r)
            {
                return Err(table.field_err(
                    line,
                    "room",
                    r,
                    format!("is not a room of world {:?}", w.name),
                ));
            }
            let location = match table.text(row, "location") {
                None | Some("") => None,
                Some(_) => Some(table.integer::<usize>(line, row, "location")?),
            };
            let cell = match (table.text(row, "cell_i"), table.text(row, "cell_j")) {
                (Some(i), Some(j)) if !i.is_empty() && !j.is_empty() => {
                    let cell = (
                        table.integer(line, row, "cell_i")?,
                        table.integer(line, row, "cell_j")?,
                    );
                    if let Some(w) = &world
                        && positions
                    {
                        let expected = w.grid.cell_of([pose.x, pose.y]);
                        if cell != expected {
                            return Err(table.field_err(
                                line,
                                "cell_i",
                                &format!("{},{}", cell.0, cell.1),
                                format!(
                                    "is not the location-grid cell of the pose [{}, {}]: that is ({}, {}) in the world's grid",
                                    pose.x, pose.y, expected.0, expected.1
                                ),
                            ));
                        }
                    }
                    cell
                }
                // No position, no cell: such a dataset is scored on rooms only.
                _ if !positions => (0, 0),
                _ => world
                    .as_ref()
                    .map(|w| w.grid.cell_of([pose.x, pose.y]))
                    .unwrap_or_else(|| worlds::LocationGrid::default().cell_of([pose.x, pose.y])),
            };
            frames.push(Frame {
                observation: Observation {
                    time,
                    odometry,
                    compass,
                    ring,
                    sonar: None,
                    laser: None,
                },
                truth: GroundTruth {
                    pose,
                    location: location.unwrap_or(usize::MAX),
                    travelled: travelled_here,
                },
            });
            extras.push(FrameExtras {
                room,
                cell,
                lap,
                donut,
            });
            // Frames were checked against the lines the rows came from.
            let _ = line;
        }

        let sonar_rows = match sizes.as_ref() {
            Some(s) => Rows::Each(s.sonar_readings.unwrap_or(0)),
            None => Rows::Unknown,
        };
        read_sonar(files, &mut frames, sonar_rows, manifest.is_some())?;
        let laser_rows = match sizes.as_ref() {
            Some(s) if manifest.as_ref().is_some_and(|m| m.sensors.is_some()) => {
                Rows::Each(s.laser_beams.unwrap_or(0))
            }
            Some(_)
                if manifest
                    .as_ref()
                    .and_then(|m| m.config.as_ref())
                    .is_some_and(|c| c.sensors.laser.is_none()) =>
            {
                Rows::Each(0)
            }
            _ => Rows::Unknown,
        };
        let laser_required = manifest.is_some() && laser_rows != Rows::Each(0);
        read_laser(files, &mut frames, laser_rows, laser_required)?;

        // Locations: the manifest's, else the world's rooms, else the room
        // names in order of first appearance.
        let names: Vec<String> = match (&manifest, &world) {
            (Some(m), _) if !m.locations.is_empty() => m.locations.clone(),
            (_, Some(w)) => w.rooms.iter().map(|r| r.name.clone()).collect(),
            _ => {
                let mut names: Vec<String> = Vec::new();
                for e in &extras {
                    if let Some(r) = &e.room
                        && !names.contains(r)
                    {
                        names.push(r.clone());
                    }
                }
                names
            }
        };
        for (k, (frame, extra)) in frames.iter_mut().zip(&extras).enumerate() {
            if frame.truth.location == usize::MAX {
                frame.truth.location = extra
                    .room
                    .as_ref()
                    .and_then(|r| names.iter().position(|n| n == r))
                    .unwrap_or(0);
            } else if frame.truth.location >= names.len().max(1) {
                let line = table.rows[k].0;
                return Err(table.field_err(
                    line,
                    "location",
                    &frame.truth.location.to_string(),
                    format!(
                        "is not one of the {} locations (0 ..= {})",
                        names.len(),
                        names.len().saturating_sub(1)
                    ),
                ));
            }
        }
        let locations = match &manifest {
            Some(m) if !m.locations.is_empty() => {
                if let Some(&(a, b)) = m
                    .adjacency
                    .iter()
                    .find(|&&(a, b)| a >= names.len() || b >= names.len())
                {
                    return Err(parse_err(format!(
                        "\"adjacency\": ({a}, {b}) names a location beyond the {} there are",
                        names.len()
                    )));
                }
                Locations {
                    names,
                    adjacency: m.adjacency.clone(),
                }
            }
            _ => {
                let mut l = match &world {
                    Some(w) => room_locations(w, &frames),
                    None => Locations::default(),
                };
                l.names = names;
                l
            }
        };
        Ok(Recording {
            world,
            config: manifest.as_ref().and_then(|m| m.config.clone()),
            route: manifest.map(|m| m.route).unwrap_or_default(),
            frames,
            extras,
            locations,
        })
    }
}

/// Group a scan table's rows by frame, checking they come in frame order,
/// each frame's readings numbered `0, 1, ...` in `index_column`, with the
/// count `rows` says. Calls `row` for each row with its frame.
fn scan_rows(
    table: &Table,
    frames: usize,
    index_column: &str,
    rows: Rows,
    what: &str,
    mut row: impl FnMut(usize, u64, &csv::StringRecord) -> Result<(), DatasetError>,
) -> Result<(), DatasetError> {
    let mut counts = vec![0usize; frames];
    let mut last_frame: Option<usize> = None;
    let mut first_count: Option<usize> = None;
    let check_count = |f: usize, count: usize, line: u64, first: &mut Option<usize>| {
        let expected = match rows {
            Rows::Each(n) => Some(n),
            Rows::Unknown => *first,
        };
        match expected {
            Some(n) if count != n => Err(table.field_err(
                line,
                "frame",
                &f.to_string(),
                format!("has {count} {what} row(s), not the {n} every frame has (a truncated or damaged table)"),
            )),
            _ => {
                first.get_or_insert(count);
                Ok(())
            }
        }
    };
    let mut last_line = 1;
    for (line, record) in &table.rows {
        let line = *line;
        last_line = line;
        let text = table.text(record, "frame").unwrap_or_default();
        let f: usize = table.integer(line, record, "frame")?;
        if f >= frames {
            return Err(table.field_err(
                line,
                "frame",
                text,
                format!("names no frame of frames.csv (it has {frames})"),
            ));
        }
        match last_frame {
            Some(l) if f < l => {
                return Err(table.field_err(
                    line,
                    "frame",
                    text,
                    "comes after a later frame's rows (rows must be in frame order)",
                ));
            }
            Some(l) if f > l => check_count(l, counts[l], line, &mut first_count)?,
            _ => {}
        }
        last_frame = Some(f);
        let k: usize = table.integer(line, record, index_column)?;
        if k != counts[f] {
            return Err(table.field_err(
                line,
                index_column,
                table.text(record, index_column).unwrap_or_default(),
                format!(
                    "is out of order: frame {f}'s next {what} row is number {}",
                    counts[f]
                ),
            ));
        }
        counts[f] += 1;
        row(f, line, record)?;
    }
    if let Some(l) = last_frame {
        check_count(l, counts[l], last_line, &mut first_count)?;
    }
    if let Rows::Each(n) = rows
        && n > 0
        && let Some(missing) = counts.iter().position(|&c| c == 0)
    {
        return Err(DatasetError::Csv {
            file: table.file.clone(),
            line: last_line,
            message: format!(
                "has no rows for frame {missing} (and maybe others): every frame has {n} {what} rows (a truncated table?)"
            ),
        });
    }
    Ok(())
}

/// The table `name` of one sensor's rows (`sensor`: `sonar` or `laser`),
/// if the dataset has it: refused when missing though `required` (the
/// manifest says every frame has a `sensor` scan), or present with rows
/// though the manifest says every frame has none (`rows` is
/// `Rows::Each(0)`).
fn sensor_table(
    files: &dyn DatasetFiles,
    name: &str,
    columns: &[&str],
    rows: Rows,
    required: bool,
    sensor: &str,
) -> Result<Option<Table>, DatasetError> {
    let Some(table) = Table::read(files, name, columns)? else {
        if required {
            return Err(DatasetError::Missing {
                file: files.describe(name),
                context: Some(format!(
                    "manifest.json says every frame has a {sensor} scan"
                )),
            });
        }
        return Ok(None);
    };
    if rows == Rows::Each(0)
        && let Some((line, _)) = table.rows.first()
    {
        return Err(DatasetError::Csv {
            file: table.file.clone(),
            line: *line,
            message: format!("has rows, but manifest.json says the dataset has no {sensor}"),
        });
    }
    Ok(Some(table))
}

fn read_sonar(
    files: &dyn DatasetFiles,
    frames: &mut [Frame],
    rows: Rows,
    manifest: bool,
) -> Result<(), DatasetError> {
    let required = manifest && rows != Rows::Each(0) && rows != Rows::Unknown;
    let Some(table) = sensor_table(
        files,
        "sonar.csv",
        &["frame", "reading", "bearing", "range", "max_range"],
        rows,
        required,
        "sonar",
    )?
    else {
        return Ok(());
    };
    let n = frames.len();
    scan_rows(&table, n, "reading", rows, "sonar", |f, line, record| {
        let max_range = table.within(
            line,
            record,
            "max_range",
            f64::MIN_POSITIVE,
            1e4,
            "0 ..= 1e4 m",
        )?;
        let scan = frames[f]
            .observation
            .sonar
            .get_or_insert_with(|| SonarScan {
                readings: Vec::new(),
                max_range,
            });
        if scan.max_range != max_range {
            return Err(table.field_err(
                line,
                "max_range",
                table.text(record, "max_range").unwrap_or_default(),
                format!("differs from the frame's first row ({} m)", scan.max_range),
            ));
        }
        let range = match table.optional(line, record, "range")? {
            Some(_) => Some(table.within(
                line,
                record,
                "range",
                0.0,
                max_range,
                "0 m ..= the maximum range",
            )?),
            None => None,
        };
        scan.readings.push(SonarReading {
            bearing: table.within(line, record, "bearing", -10.0, 10.0, "-10 ..= 10 rad")?,
            range,
        });
        Ok(())
    })
}

fn read_laser(
    files: &dyn DatasetFiles,
    frames: &mut [Frame],
    rows: Rows,
    required: bool,
) -> Result<(), DatasetError> {
    let Some(table) = sensor_table(
        files,
        "laser.csv",
        &[
            "frame",
            "angle_min",
            "angle_increment",
            "range",
            "max_range",
        ],
        rows,
        required,
        "laser",
    )?
    else {
        return Ok(());
    };
    let n = frames.len();
    // `beam` numbers the rows when the table has it; else they count in order.
    let index = if table.columns.contains_key("beam") {
        "beam"
    } else {
        ""
    };
    let mut implicit = vec![0usize; n];
    let mut body = |f: usize, line: u64, record: &csv::StringRecord| {
        let (angle_min, angle_increment, max_range) = (
            table.within(line, record, "angle_min", -10.0, 10.0, "-10 ..= 10 rad")?,
            table.within(line, record, "angle_increment", -1.0, 1.0, "-1 ..= 1 rad")?,
            table.within(
                line,
                record,
                "max_range",
                f64::MIN_POSITIVE,
                1e4,
                "0 ..= 1e4 m",
            )?,
        );
        let scan = frames[f]
            .observation
            .laser
            .get_or_insert_with(|| LaserScan {
                angle_min,
                angle_increment,
                max_range,
                ranges: Vec::new(),
            });
        if (scan.angle_min, scan.angle_increment, scan.max_range)
            != (angle_min, angle_increment, max_range)
        {
            return Err(table.field_err(
                line,
                "angle_min",
                table.text(record, "angle_min").unwrap_or_default(),
                "and its angle_increment and max_range must be those of the frame's first row",
            ));
        }
        let range = match table.optional(line, record, "range")? {
            Some(_) => Some(table.within(
                line,
                record,
                "range",
                0.0,
                max_range,
                "0 m ..= the maximum range",
            )?),
            None => None,
        };
        scan.ranges.push(range);
        Ok(())
    };
    if index.is_empty() {
        for (line, record) in &table.rows {
            let f: usize = table.integer(*line, record, "frame")?;
            if f >= n {
                return Err(table.field_err(
                    *line,
                    "frame",
                    table.text(record, "frame").unwrap_or_default(),
                    format!("names no frame of frames.csv (it has {n})"),
                ));
            }
            implicit[f] += 1;
            body(f, *line, record)?;
        }
        Ok(())
    } else {
        scan_rows(&table, n, index, rows, "laser", body)
    }
}
