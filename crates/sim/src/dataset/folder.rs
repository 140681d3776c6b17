//! Writing the plain folder (layout in the module docs of `dataset`), frame
//! by frame: [`FolderWriter`] keeps only its open files, so a run streams
//! to disk however long it is.

use super::target::{Target, remove_partial};
use super::{DatasetError, Manifest, SensorSizes};
use crate::record::{FrameExtras, Recording, SimConfig};
use observations::{Frame, Locations};
use rayon::prelude::*;
use std::fs;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// A number in Rust's shortest round-tripping form.
pub(crate) fn num(v: f64) -> String {
    format!("{v}")
}

/// An RGB or RGBA buffer as PNG: the `Up` filter and fdeflate's
/// ultra-fast deflate (`Compression::Fastest`; `Fast` tries all five filters
/// on every row, about a third slower here). The bytes are deterministic.
pub(crate) fn encode_png(
    width: usize,
    height: usize,
    rgba: bool,
    data: &[u8],
) -> Result<Vec<u8>, png::EncodingError> {
    // Room for the whole image up front: no reallocation while it grows.
    let mut out = Vec::with_capacity(data.len() + 1024);
    {
        let mut encoder = png::Encoder::new(&mut out, width as u32, height as u32);
        encoder.set_color(if rgba {
            png::ColorType::Rgba
        } else {
            png::ColorType::Rgb
        });
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_compression(png::Compression::Fastest);
        let mut writer = encoder.write_header()?;
        writer.write_image_data(data)?;
        writer.finish()?;
    }
    Ok(out)
}

pub(crate) fn write(path: PathBuf, bytes: &[u8]) -> Result<(), DatasetError> {
    fs::write(&path, bytes).map_err(DatasetError::io(path))
}

pub(crate) fn csv_writer(path: &Path) -> Result<csv::Writer<fs::File>, DatasetError> {
    let file = fs::File::create(path).map_err(DatasetError::io(path))?;
    Ok(csv::Writer::from_writer(file))
}

pub(crate) fn csv_err(path: &Path) -> impl Fn(csv::Error) -> DatasetError + '_ {
    move |e| DatasetError::Csv {
        file: path.to_path_buf(),
        line: e.position().map_or(0, |p| p.line()),
        message: e.to_string(),
    }
}

/// Batches of more frames than this have their images encoded on every
/// core.
const PARALLEL_FROM: usize = 4;

/// The FNV-1a 64-bit hash of `bytes`, as `fnv1a64:` and 16 hex digits: the
/// manifest's fingerprint of the world file (not cryptographic; it tells a
/// world file swapped or edited by mistake).
pub(crate) fn digest(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("fnv1a64:{h:016x}")
}

/// The plain folder of one run being written: frames go in as they come
/// (images and table rows), the world file and the manifest at
/// [`FolderWriter::finish`], which renames the folder into place. Dropped
/// unfinished, it removes what it wrote.
pub struct FolderWriter {
    target: Option<Target>,
    partial: PathBuf,
    frames_csv: csv::Writer<fs::File>,
    tum: BufWriter<fs::File>,
    sonar: csv::Writer<fs::File>,
    laser: csv::Writer<fs::File>,
    written: usize,
    sizes: SensorSizes,
}

impl FolderWriter {
    /// Start writing the dataset folder `dir`: lock the name, remove stale
    /// partial folders of dead runs under it, create the partial folder
    /// `.NAME.partial-PID` beside it with the tables' headers.
    ///
    /// Errors: `dir` exists and is not a dataset (holds no
    /// `manifest.json`) or is not a folder; another process is writing it;
    /// any I/O error, naming the file.
    pub fn create(dir: impl AsRef<Path>) -> Result<Self, DatasetError> {
        let dir = dir.as_ref();
        if dir.exists() {
            if !dir.is_dir() {
                return Err(DatasetError::NotADataset {
                    dir: dir.to_path_buf(),
                });
            }
            let empty = fs::read_dir(dir)
                .map_err(DatasetError::io(dir))?
                .next()
                .is_none();
            if !empty && !dir.join("manifest.json").is_file() {
                return Err(DatasetError::NotADataset {
                    dir: dir.to_path_buf(),
                });
            }
        }
        let target = Target::claim(dir)?;
        let tmp = target.partial().to_path_buf();
        // From here on, a failure removes what was made (the name still locked).
        match Self::open(&tmp) {
            Ok((frames_csv, tum, sonar, laser)) => Ok(Self {
                target: Some(target),
                partial: tmp,
                frames_csv,
                tum,
                sonar,
                laser,
                written: 0,
                sizes: SensorSizes::default(),
            }),
            Err(e) => {
                remove_partial(&tmp);
                Err(e)
            }
        }
    }

    /// The partial folder's subfolders and tables, headers written.
    #[allow(clippy::type_complexity)]
    fn open(
        tmp: &Path,
    ) -> Result<
        (
            csv::Writer<fs::File>,
            BufWriter<fs::File>,
            csv::Writer<fs::File>,
            csv::Writer<fs::File>,
        ),
        DatasetError,
    > {
        fs::create_dir_all(tmp.join("rings")).map_err(DatasetError::io(tmp.join("rings")))?;
        fs::create_dir_all(tmp.join("donuts")).map_err(DatasetError::io(tmp.join("donuts")))?;

        let frames_path = tmp.join("frames.csv");
        let mut frames_csv = csv_writer(&frames_path)?;
        frames_csv
            .write_record([
                "frame",
                "time",
                "x",
                "y",
                "heading",
                "odom_x",
                "odom_y",
                "odom_heading",
                "compass",
                "travelled",
                "lap",
                "room",
                "location",
                "cell_i",
                "cell_j",
                "ring",
                "donut",
            ])
            .map_err(csv_err(&frames_path))?;
        let tum_path = tmp.join("groundtruth.txt");
        let mut tum =
            BufWriter::new(fs::File::create(&tum_path).map_err(DatasetError::io(&tum_path))?);
        tum.write_all(b"# timestamp tx ty tz qx qy qz qw\n")
            .map_err(DatasetError::io(&tum_path))?;
        let sonar_path = tmp.join("sonar.csv");
        let mut sonar = csv_writer(&sonar_path)?;
        sonar
            .write_record(["frame", "reading", "bearing", "range", "max_range"])
            .map_err(csv_err(&sonar_path))?;
        let laser_path = tmp.join("laser.csv");
        let mut laser = csv_writer(&laser_path)?;
        laser
            .write_record([
                "frame",
                "beam",
                "angle_min",
                "angle_increment",
                "range",
                "max_range",
            ])
            .map_err(csv_err(&laser_path))?;
        Ok((frames_csv, tum, sonar, laser))
    }

    fn tmp(&self) -> &Path {
        &self.partial
    }

    /// Frames `first ..` (the next ones: `first` must be the number written
    /// so far), their images encoded in parallel (each file depends on its
    /// frame only, so the bytes are the same on any number of threads),
    /// their table rows in order.
    pub fn frames(
        &mut self,
        first: usize,
        frames: &[Frame],
        extras: &[FrameExtras],
    ) -> Result<(), DatasetError> {
        assert_eq!(first, self.written, "frames are written in order");
        assert_eq!(frames.len(), extras.len());
        for (frame, extra) in frames.iter().zip(extras) {
            self.sizes.note(frame, extra);
        }
        let dir = self.tmp().to_path_buf();
        if frames.len() > PARALLEL_FROM {
            frames
                .par_iter()
                .zip(extras.par_iter())
                .enumerate()
                .try_for_each(|(k, (frame, extra))| write_images(&dir, first + k, frame, extra))?;
        } else {
            // The few frames a run hands on while it drives: encoded here,
            // so their buffers are not spread over every thread's heap.
            for (k, (frame, extra)) in frames.iter().zip(extras).enumerate() {
                write_images(&dir, first + k, frame, extra)?;
            }
        }
        for (k, (frame, extra)) in frames.iter().zip(extras).enumerate() {
            self.rows(first + k, frame, extra)?;
        }
        self.written += frames.len();
        Ok(())
    }

    /// Frame `i`'s rows in `frames.csv`, `groundtruth.txt`, `sonar.csv` and `laser.csv`.
    fn rows(&mut self, i: usize, frame: &Frame, extra: &FrameExtras) -> Result<(), DatasetError> {
        let dir = self.tmp().to_path_buf();
        let frames_path = dir.join("frames.csv");
        // Written by `write_images` exactly when present.
        let ring_name = frame
            .observation
            .ring
            .is_some()
            .then(|| format!("rings/{i:06}.png"));
        let donut_name = extra.donut.is_some().then(|| format!("donuts/{i:06}.png"));
        let o = &frame.observation;
        let t = &frame.truth;
        self.frames_csv
            .write_record([
                i.to_string(),
                num(o.time),
                num(t.pose.x),
                num(t.pose.y),
                num(t.pose.heading),
                num(o.odometry.x),
                num(o.odometry.y),
                num(o.odometry.heading),
                num(o.compass),
                num(t.travelled),
                extra.lap.to_string(),
                extra.room.clone().unwrap_or_default(),
                t.location.to_string(),
                extra.cell.0.to_string(),
                extra.cell.1.to_string(),
                ring_name.unwrap_or_default(),
                donut_name.unwrap_or_default(),
            ])
            .map_err(csv_err(&frames_path))?;
        let h = t.pose.heading / 2.0;
        writeln!(
            self.tum,
            "{} {} {} 0 0 0 {} {}",
            num(o.time),
            num(t.pose.x),
            num(t.pose.y),
            num(h.sin()),
            num(h.cos())
        )
        .map_err(DatasetError::io(dir.join("groundtruth.txt")))?;
        if let Some(scan) = &frame.observation.sonar {
            let sonar_path = dir.join("sonar.csv");
            let (i, max_range) = (i.to_string(), num(scan.max_range));
            for (k, r) in scan.readings.iter().enumerate() {
                self.sonar
                    .write_record([
                        i.as_str(),
                        &k.to_string(),
                        &num(r.bearing),
                        &r.range.map(num).unwrap_or_default(),
                        &max_range,
                    ])
                    .map_err(csv_err(&sonar_path))?;
            }
        }
        if let Some(scan) = &frame.observation.laser {
            let laser_path = dir.join("laser.csv");
            let i = i.to_string();
            let angle_min = num(scan.angle_min);
            let angle_increment = num(scan.angle_increment);
            let max_range = num(scan.max_range);
            for (k, r) in scan.ranges.iter().enumerate() {
                self.laser
                    .write_record([
                        i.as_str(),
                        &k.to_string(),
                        &angle_min,
                        &angle_increment,
                        &r.map(num).unwrap_or_default(),
                        &max_range,
                    ])
                    .map_err(csv_err(&laser_path))?;
            }
        }
        Ok(())
    }

    /// Write `world.toml` (when the world is known) and `manifest.json`,
    /// flush everything and rename the folder into place (replacing a
    /// dataset there). `route`, `locations` and `config` are the run's.
    pub fn finish(
        mut self,
        world: Option<&worlds::World>,
        config: Option<&SimConfig>,
        route: &str,
        locations: &Locations,
    ) -> Result<(), DatasetError> {
        let dir = self.tmp().to_path_buf();
        self.frames_csv
            .flush()
            .map_err(DatasetError::io(dir.join("frames.csv")))?;
        self.tum
            .flush()
            .map_err(DatasetError::io(dir.join("groundtruth.txt")))?;
        self.sonar
            .flush()
            .map_err(DatasetError::io(dir.join("sonar.csv")))?;
        self.laser
            .flush()
            .map_err(DatasetError::io(dir.join("laser.csv")))?;
        let (world_file, world_name, world_digest) = match world {
            Some(world) => {
                let text = toml::to_string(world).map_err(|e| DatasetError::Parse {
                    file: dir.join("world.toml"),
                    message: e.to_string(),
                })?;
                write(dir.join("world.toml"), text.as_bytes())?;
                (
                    Some("world.toml".to_string()),
                    Some(world.name.clone()),
                    Some(digest(text.as_bytes())),
                )
            }
            None => (None, None, None),
        };
        let manifest = Manifest {
            software: "placebench".into(),
            version: env!("CARGO_PKG_VERSION").into(),
            seed: config.map(|c| c.seed),
            route: route.to_string(),
            frames: self.written,
            world: world_file,
            world_name,
            world_digest,
            sensors: Some(self.sizes.clone()),
            config: config.cloned(),
            locations: locations.names.clone(),
            adjacency: locations.adjacency.clone(),
        };
        let json = serde_json::to_string_pretty(&manifest).map_err(|e| DatasetError::Parse {
            file: dir.join("manifest.json"),
            message: e.to_string(),
        })?;
        write(dir.join("manifest.json"), format!("{json}\n").as_bytes())?;
        let target = self.target.take().expect("claimed until finished");
        target.commit()
    }
}

impl Drop for FolderWriter {
    /// An unfinished folder (the run failed) is removed.
    fn drop(&mut self) {
        // Still claimed: not finished (or the rename failed).
        if self.target.is_some() || self.partial.exists() {
            remove_partial(&self.partial);
        }
    }
}

/// Frame `i`'s ring and donut PNGs, when it has them.
fn write_images(
    dir: &Path,
    i: usize,
    frame: &Frame,
    extra: &FrameExtras,
) -> Result<(), DatasetError> {
    let err = |kind: &str, e: png::EncodingError| DatasetError::Image {
        file: dir.join(kind).join(format!("{i:06}.png")),
        message: e.to_string(),
    };
    if let Some(r) = &frame.observation.ring {
        let data: Vec<u8> = r.pixels.iter().flatten().copied().collect();
        let bytes = encode_png(r.width, r.height, false, &data).map_err(|e| err("rings", e))?;
        write(dir.join("rings").join(format!("{i:06}.png")), &bytes)?;
    }
    if let Some(d) = &extra.donut {
        let data: Vec<u8> = d
            .pixels
            .iter()
            .zip(&d.mask)
            .flat_map(|(p, &m)| [p[0], p[1], p[2], if m { 255 } else { 0 }])
            .collect();
        let bytes = encode_png(d.size, d.size, true, &data).map_err(|e| err("donuts", e))?;
        write(dir.join("donuts").join(format!("{i:06}.png")), &bytes)?;
    }
    Ok(())
}

impl Recording {
    /// Write the recording as a plain folder at `dir`, atomically (see the
    /// module docs of [`crate::dataset`]). The same recording always gives
    /// the same bytes, and the same as [`crate::dataset::DatasetWriter`]
    /// streaming the run that made it.
    pub fn write_folder(&self, dir: impl AsRef<Path>) -> Result<(), DatasetError> {
        let mut writer = FolderWriter::create(dir)?;
        writer.frames(0, &self.frames, &self.extras)?;
        writer.finish(
            self.world.as_ref(),
            self.config.as_ref(),
            &self.route,
            &self.locations,
        )
    }
}
