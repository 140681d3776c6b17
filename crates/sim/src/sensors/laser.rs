//! The planar laser range finder (Werner, Sitte & Maire's data set had one).

use super::gaussian;
use crate::geometry::View;
use observations::{LaserScan, Pose2};
use rand::Rng;
use serde::{Deserialize, Serialize};

/// A planar laser scanner of the SICK LMS kind, looking forward.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct LaserConfig {
    /// Field of view, centred on the heading, in degrees (default 180).
    #[schemars(range(min = 0.0, max = 360.0))]
    pub field_of_view_deg: f64,
    /// Angle between beams, in degrees (default 1).
    #[schemars(range(min = 0.01, max = 90.0))]
    pub resolution_deg: f64,
    /// Maximum range, in metres (default 10).
    #[schemars(range(min = 0.1, max = 100.0))]
    pub max_range: f64,
    /// Height of the scan plane above the floor, in metres (default 0.3).
    #[schemars(range(min = 0.0, max = 3.0))]
    pub mount_height: f64,
    /// Standard deviation of Gaussian range noise, in metres (default 0.01; 0
    /// switches it off).
    #[schemars(range(min = 0.0, max = 1.0))]
    pub range_noise_sigma: f64,
}

impl Default for LaserConfig {
    fn default() -> Self {
        Self {
            field_of_view_deg: 180.0,
            resolution_deg: 1.0,
            max_range: 10.0,
            mount_height: 0.3,
            range_noise_sigma: 0.01,
        }
    }
}

/// One scan at `pose`: beams from `-field_of_view / 2` to `+field_of_view / 2`
/// relative to the heading (counter-clockwise positive), `resolution_deg`
/// apart (a full 360 degree field has no duplicate last beam). Each beam is
/// the distance from the robot's centre to the first surface spanning the
/// scan plane's height, plus Gaussian noise of `range_noise_sigma` metres
/// (one draw per beam, always made), floored at 0; beyond `max_range`, no return.
pub(crate) fn scan(
    config: &LaserConfig,
    view: &View<'_>,
    pose: Pose2,
    rng: &mut impl Rng,
) -> LaserScan {
    let fov = config.field_of_view_deg.to_radians();
    let inc = config.resolution_deg.to_radians();
    let mut n = (config.field_of_view_deg / config.resolution_deg + 1e-9).floor() as usize + 1;
    if config.field_of_view_deg >= 360.0 - 1e-9 && n > 1 {
        n -= 1;
    }
    let angle_min = -fov / 2.0;
    let origin = [pose.x, pose.y];
    let h = config.mount_height;
    let ranges = (0..n)
        .map(|i| {
            let a = pose.heading + angle_min + i as f64 * inc;
            let g = gaussian(rng);
            let hit = view.cast_first(origin, [a.cos(), a.sin()], config.max_range, |hit| {
                hit.z_min <= h && hit.z_max >= h
            })?;
            let r = if config.range_noise_sigma > 0.0 {
                (hit.distance + config.range_noise_sigma * g).max(0.0)
            } else {
                hit.distance
            };
            (r <= config.max_range).then_some(r)
        })
        .collect();
    LaserScan {
        angle_min,
        angle_increment: inc,
        max_range: config.max_range,
        ranges,
    }
}
