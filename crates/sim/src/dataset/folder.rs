//! Writing the plain folder (layout in the module docs of `dataset`).

use super::{DatasetError, Manifest};
use crate::record::Recording;
use rayon::prelude::*;
use std::fs;
use std::path::{Path, PathBuf};

/// Whether a frame has a ring and a donut PNG (written already).
type WrittenImages = (bool, bool);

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
    let mut out = Vec::new();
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

/// The temporary sibling `.NAME.KIND-PID` of `dir`.
pub(crate) fn sibling(dir: &Path, kind: &str) -> PathBuf {
    let name = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "dataset".into());
    let parent = dir
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    parent.join(format!(".{name}.{kind}-{}", std::process::id()))
}

fn write(path: PathBuf, bytes: &[u8]) -> Result<(), DatasetError> {
    fs::write(&path, bytes).map_err(DatasetError::io(path))
}

fn csv_writer(path: &Path) -> Result<csv::Writer<fs::File>, DatasetError> {
    let file = fs::File::create(path).map_err(DatasetError::io(path))?;
    Ok(csv::Writer::from_writer(file))
}

fn csv_err(path: &Path) -> impl Fn(csv::Error) -> DatasetError + '_ {
    move |e| DatasetError::Csv {
        file: path.to_path_buf(),
        line: e.position().map_or(0, |p| p.line()),
        message: e.to_string(),
    }
}

impl Recording {
    /// Write the recording as a plain folder at `dir`, atomically (see the
    /// module docs of [`crate::dataset`]). Returns nothing; the same
    /// recording always gives the same bytes.
    pub fn write_folder(&self, dir: impl AsRef<Path>) -> Result<(), DatasetError> {
        let dir = dir.as_ref();
        if dir.exists() {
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
        let tmp = sibling(dir, "partial");
        if tmp.exists() {
            fs::remove_dir_all(&tmp).map_err(DatasetError::io(&tmp))?;
        }
        let result = self.write_contents(&tmp);
        if let Err(e) = result {
            let _ = fs::remove_dir_all(&tmp);
            return Err(e);
        }
        if dir.exists() {
            let old = sibling(dir, "old");
            fs::rename(dir, &old).map_err(DatasetError::io(dir))?;
            fs::rename(&tmp, dir).map_err(DatasetError::io(dir))?;
            fs::remove_dir_all(&old).map_err(DatasetError::io(&old))?;
        } else {
            fs::rename(&tmp, dir).map_err(DatasetError::io(dir))?;
        }
        Ok(())
    }

    fn write_contents(&self, dir: &Path) -> Result<(), DatasetError> {
        fs::create_dir_all(dir.join("rings")).map_err(DatasetError::io(dir.join("rings")))?;
        fs::create_dir_all(dir.join("donuts")).map_err(DatasetError::io(dir.join("donuts")))?;

        // Images, encoded and written in parallel (each file depends on its
        // frame only, so the bytes are the same on any number of threads),
        // beside the tables (one writer each, in frame order).
        let (images, tables) = rayon::join(|| self.write_images(dir), || self.write_tables(dir));
        images?;
        tables?;

        let world_file = match &self.world {
            Some(world) => {
                let text = toml::to_string(world).map_err(|e| DatasetError::Parse {
                    file: dir.join("world.toml"),
                    message: e.to_string(),
                })?;
                write(dir.join("world.toml"), text.as_bytes())?;
                Some("world.toml".to_string())
            }
            None => None,
        };
        let manifest = Manifest {
            software: "placebench".into(),
            version: env!("CARGO_PKG_VERSION").into(),
            seed: self.config.as_ref().map(|c| c.seed),
            route: self.route.clone(),
            frames: self.frames.len(),
            world: world_file,
            config: self.config.clone(),
            locations: self.locations.names.clone(),
            adjacency: self.locations.adjacency.clone(),
        };
        let json = serde_json::to_string_pretty(&manifest).map_err(|e| DatasetError::Parse {
            file: dir.join("manifest.json"),
            message: e.to_string(),
        })?;
        write(dir.join("manifest.json"), format!("{json}\n").as_bytes())?;
        Ok(())
    }

    /// The ring and donut PNGs of every frame, in parallel.
    fn write_images(&self, dir: &Path) -> Result<(), DatasetError> {
        let _: Vec<WrittenImages> = self
            .frames
            .par_iter()
            .zip(self.extras.par_iter())
            .enumerate()
            .map(|(i, (frame, extra))| {
                let err = |kind: &str, e: png::EncodingError| DatasetError::Image {
                    file: dir.join(kind).join(format!("{i:06}.png")),
                    message: e.to_string(),
                };
                let ring = match &frame.observation.ring {
                    Some(r) => {
                        let data: Vec<u8> = r.pixels.iter().flatten().copied().collect();
                        let bytes = encode_png(r.width, r.height, false, &data)
                            .map_err(|e| err("rings", e))?;
                        write(dir.join("rings").join(format!("{i:06}.png")), &bytes)?;
                        true
                    }
                    None => false,
                };
                let donut = match &extra.donut {
                    Some(d) => {
                        let data: Vec<u8> = d
                            .pixels
                            .iter()
                            .zip(&d.mask)
                            .flat_map(|(p, &m)| [p[0], p[1], p[2], if m { 255 } else { 0 }])
                            .collect();
                        let bytes = encode_png(d.size, d.size, true, &data)
                            .map_err(|e| err("donuts", e))?;
                        write(dir.join("donuts").join(format!("{i:06}.png")), &bytes)?;
                        true
                    }
                    None => false,
                };
                Ok((ring, donut))
            })
            .collect::<Result<_, DatasetError>>()?;
        Ok(())
    }

    /// `frames.csv`, `groundtruth.txt`, `sonar.csv` and `laser.csv`.
    fn write_tables(&self, dir: &Path) -> Result<(), DatasetError> {
        let frames_path = dir.join("frames.csv");
        let mut frames_csv = csv_writer(&frames_path)?;
        let e = csv_err(&frames_path);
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
            .map_err(&e)?;
        let mut tum = String::from("# timestamp tx ty tz qx qy qz qw\n");
        for (i, (frame, extra)) in self.frames.iter().zip(&self.extras).enumerate() {
            // Written by `write_images` exactly when present.
            let ring_name = frame
                .observation
                .ring
                .is_some()
                .then(|| format!("rings/{i:06}.png"));
            let donut_name = extra.donut.is_some().then(|| format!("donuts/{i:06}.png"));
            let o = &frame.observation;
            let t = &frame.truth;
            frames_csv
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
                .map_err(&e)?;
            let h = t.pose.heading / 2.0;
            tum.push_str(&format!(
                "{} {} {} 0 0 0 {} {}\n",
                num(o.time),
                num(t.pose.x),
                num(t.pose.y),
                num(h.sin()),
                num(h.cos())
            ));
        }
        frames_csv.flush().map_err(DatasetError::io(&frames_path))?;
        write(dir.join("groundtruth.txt"), tum.as_bytes())?;

        let sonar_path = dir.join("sonar.csv");
        let mut sonar = csv_writer(&sonar_path)?;
        let e = csv_err(&sonar_path);
        sonar
            .write_record(["frame", "reading", "bearing", "range", "max_range"])
            .map_err(&e)?;
        for (i, frame) in self.frames.iter().enumerate() {
            if let Some(scan) = &frame.observation.sonar {
                let (i, max_range) = (i.to_string(), num(scan.max_range));
                for (k, r) in scan.readings.iter().enumerate() {
                    sonar
                        .write_record([
                            i.as_str(),
                            &k.to_string(),
                            &num(r.bearing),
                            &r.range.map(num).unwrap_or_default(),
                            &max_range,
                        ])
                        .map_err(&e)?;
                }
            }
        }
        sonar.flush().map_err(DatasetError::io(&sonar_path))?;

        let laser_path = dir.join("laser.csv");
        let mut laser = csv_writer(&laser_path)?;
        let e = csv_err(&laser_path);
        laser
            .write_record([
                "frame",
                "beam",
                "angle_min",
                "angle_increment",
                "range",
                "max_range",
            ])
            .map_err(&e)?;
        for (i, frame) in self.frames.iter().enumerate() {
            if let Some(scan) = &frame.observation.laser {
                let i = i.to_string();
                let angle_min = num(scan.angle_min);
                let angle_increment = num(scan.angle_increment);
                let max_range = num(scan.max_range);
                for (k, r) in scan.ranges.iter().enumerate() {
                    laser
                        .write_record([
                            i.as_str(),
                            &k.to_string(),
                            &angle_min,
                            &angle_increment,
                            &r.map(num).unwrap_or_default(),
                            &max_range,
                        ])
                        .map_err(&e)?;
                }
            }
        }
        laser.flush().map_err(DatasetError::io(&laser_path))?;
        Ok(())
    }
}
