//! Writing a recording as MCAP with ROS 2 (`ros2msg` + CDR) messages, frame
//! by frame ([`McapWriter`]).

use super::DatasetError;
use super::cdr;
use super::target::{Target, remove_partial};
use crate::record::{FrameExtras, Recording};
use observations::Frame;
use std::collections::BTreeMap;
use std::fs;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// The topics written, in channel order.
pub const TOPICS: [&str; 6] = [
    "/ring",
    "/donut",
    "/sonar",
    "/laser",
    "/ground_truth",
    "/odometry",
];

fn mcap_err(file: &Path) -> impl Fn(mcap::McapError) -> DatasetError + '_ {
    move |e| DatasetError::Parse {
        file: file.to_path_buf(),
        message: e.to_string(),
    }
}

/// A scan's ranges as float32, +inf for no return (REP 117).
fn ranges_f32(ranges: impl Iterator<Item = Option<f64>>) -> Vec<f32> {
    ranges
        .map(|r| r.map_or(f32::INFINITY, |v| v as f32))
        .collect()
}

/// An MCAP file being written a frame at a time into `.NAME.partial-PID`
/// beside its target, renamed into place by [`McapWriter::finish`] and
/// removed if dropped unfinished. Topics: `/ring` and `/donut`
/// (`sensor_msgs/msg/Image`, `rgb8` and `rgba8` with the mask as alpha),
/// `/sonar` (`sensor_msgs/msg/LaserScan` in the compass-aligned frame
/// `sonar`: its bearings are world-frame) and `/laser` (frame `laser`,
/// robot-relative), `/ground_truth` (frame `map`) and `/odometry` (frame
/// `odom`) as `geometry_msgs/msg/PoseStamped`. Log and publish times are
/// the frame times, in nanoseconds.
pub struct McapWriter {
    target: Option<Target>,
    partial: PathBuf,
    out: Option<mcap::Writer<BufWriter<fs::File>>>,
    channels: [u16; 6],
    sequence: [u32; 6],
}

impl McapWriter {
    /// Start writing the MCAP file `path` (locked, stale partials of dead
    /// runs removed).
    ///
    /// Errors: `path` is a folder; another process is writing it; I/O.
    pub fn create(path: impl AsRef<Path>) -> Result<Self, DatasetError> {
        let target = Target::claim_file(path.as_ref())?;
        let partial: PathBuf = target.partial().to_path_buf();
        let result = Self::open(&partial);
        match result {
            Ok((out, channels)) => Ok(Self {
                target: Some(target),
                partial,
                out: Some(out),
                channels,
                sequence: [0; 6],
            }),
            Err(e) => {
                remove_partial(&partial);
                Err(e)
            }
        }
    }

    #[allow(clippy::type_complexity)]
    fn open(path: &Path) -> Result<(mcap::Writer<BufWriter<fs::File>>, [u16; 6]), DatasetError> {
        let file = fs::File::create(path).map_err(DatasetError::io(path))?;
        let e = mcap_err(path);
        let mut out = mcap::Writer::new(BufWriter::new(file)).map_err(&e)?;
        let image = out
            .add_schema(
                "sensor_msgs/msg/Image",
                "ros2msg",
                cdr::image_schema().as_bytes(),
            )
            .map_err(&e)?;
        let scan = out
            .add_schema(
                "sensor_msgs/msg/LaserScan",
                "ros2msg",
                cdr::laser_scan_schema().as_bytes(),
            )
            .map_err(&e)?;
        let pose = out
            .add_schema(
                "geometry_msgs/msg/PoseStamped",
                "ros2msg",
                cdr::pose_stamped_schema().as_bytes(),
            )
            .map_err(&e)?;
        let meta = BTreeMap::new();
        let schemas = [image, image, scan, scan, pose, pose];
        let mut channels = [0u16; 6];
        for (c, topic) in TOPICS.iter().enumerate() {
            channels[c] = out
                .add_channel(schemas[c], topic, "cdr", &meta)
                .map_err(&e)?;
        }
        Ok((out, channels))
    }

    /// The messages of the next frames, in order.
    pub fn frames(&mut self, frames: &[Frame], extras: &[FrameExtras]) -> Result<(), DatasetError> {
        for (frame, extra) in frames.iter().zip(extras) {
            self.frame(frame, extra)?;
        }
        Ok(())
    }

    fn put(&mut self, c: usize, time: f64, data: &[u8]) -> Result<(), DatasetError> {
        let ns = (time.max(0.0) * 1e9).round() as u64;
        let header = mcap::records::MessageHeader {
            channel_id: self.channels[c],
            sequence: self.sequence[c],
            log_time: ns,
            publish_time: ns,
        };
        self.sequence[c] += 1;
        let out = self.out.as_mut().expect("open until finished");
        out.write_to_known_channel(&header, data)
            .map_err(mcap_err(&self.partial))
    }

    fn frame(&mut self, frame: &Frame, extra: &FrameExtras) -> Result<(), DatasetError> {
        let o = &frame.observation;
        let t = o.time;
        if let Some(ring) = &o.ring {
            let data: Vec<u8> = ring.pixels.iter().flatten().copied().collect();
            let msg = cdr::image(t, "camera", ring.width, ring.height, "rgb8", 3, &data);
            self.put(0, t, &msg)?;
        }
        if let Some(donut) = &extra.donut {
            let data: Vec<u8> = donut
                .pixels
                .iter()
                .zip(&donut.mask)
                .flat_map(|(p, &m)| [p[0], p[1], p[2], if m { 255 } else { 0 }])
                .collect();
            let msg = cdr::image(t, "camera", donut.size, donut.size, "rgba8", 4, &data);
            self.put(1, t, &msg)?;
        }
        if let Some(sonar) = &o.sonar {
            let first = sonar.readings.first().map_or(0.0, |r| r.bearing);
            let increment = match sonar.readings.as_slice() {
                [a, b, ..] => b.bearing - a.bearing,
                _ => 0.0,
            };
            let ranges = ranges_f32(sonar.readings.iter().map(|r| r.range));
            let msg = cdr::laser_scan(
                t,
                "sonar",
                &cdr::ScanFields {
                    angle_min: first as f32,
                    angle_increment: increment as f32,
                    range_min: 0.0,
                    range_max: sonar.max_range as f32,
                    ranges: &ranges,
                },
            );
            self.put(2, t, &msg)?;
        }
        if let Some(laser) = &o.laser {
            let ranges = ranges_f32(laser.ranges.iter().copied());
            let msg = cdr::laser_scan(
                t,
                "laser",
                &cdr::ScanFields {
                    angle_min: laser.angle_min as f32,
                    angle_increment: laser.angle_increment as f32,
                    range_min: 0.0,
                    range_max: laser.max_range as f32,
                    ranges: &ranges,
                },
            );
            self.put(3, t, &msg)?;
        }
        let p = frame.truth.pose;
        self.put(4, t, &cdr::pose_stamped(t, "map", p.x, p.y, p.heading))?;
        let q = o.odometry;
        self.put(5, t, &cdr::pose_stamped(t, "odom", q.x, q.y, q.heading))?;
        Ok(())
    }

    /// Finish the file (summary and footer), flush it and rename it into place.
    pub fn finish(mut self) -> Result<(), DatasetError> {
        let out = self.out.as_mut().expect("open until finished");
        out.finish().map_err(mcap_err(&self.partial))?;
        let out = self.out.take().expect("open until finished");
        let mut inner = out.into_inner();
        let flushed = std::io::Write::flush(&mut inner).map_err(DatasetError::io(&self.partial));
        drop(inner);
        if let Err(e) = flushed {
            remove_partial(&self.partial);
            return Err(e);
        }
        let target = self.target.take().expect("claimed until finished");
        target
            .commit()
            .inspect_err(|_| remove_partial(&self.partial))
    }
}

impl Drop for McapWriter {
    /// An unfinished file (the run failed) is removed.
    fn drop(&mut self) {
        if self.target.is_some() {
            self.out = None;
            remove_partial(&self.partial);
        }
    }
}

impl Recording {
    /// Write the recording as an MCAP file at `path`, atomically (see
    /// [`McapWriter`]).
    pub fn write_mcap(&self, path: impl AsRef<Path>) -> Result<(), DatasetError> {
        let mut writer = McapWriter::create(path)?;
        writer.frames(&self.frames, &self.extras)?;
        writer.finish()
    }
}
