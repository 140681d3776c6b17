//! Wheel odometry with systematic and random drift.

use observations::Pose2;
use serde::{Deserialize, Serialize};

/// Odometry of a synchro-drive Nomad 200: each motion is split into a turn,
/// a straight move and a turn (the usual odometry motion model), each read
/// with a systematic and a random error.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct OdometryConfig {
    /// Systematic scale error of distance travelled, as a fraction (default
    /// 0.01: odometry reads 1 % long).
    #[schemars(range(min = -0.5, max = 0.5))]
    pub distance_scale_error: f64,
    /// Systematic scale error of turns, as a fraction (default 0.005).
    #[schemars(range(min = -0.5, max = 0.5))]
    pub turn_scale_error: f64,
    /// Systematic heading drift per metre travelled, in radians per metre
    /// (default 0.002).
    #[schemars(range(min = -0.1, max = 0.1))]
    pub heading_bias_per_metre: f64,
    /// Random distance error, standard deviation per square-root metre
    /// travelled, in metres per sqrt(metre) (default 0.01).
    #[schemars(range(min = 0.0, max = 1.0))]
    pub distance_noise: f64,
    /// Random turn error, standard deviation per square-root radian turned, in
    /// radians per sqrt(radian) (default 0.01).
    #[schemars(range(min = 0.0, max = 1.0))]
    pub turn_noise: f64,
}

impl Default for OdometryConfig {
    fn default() -> Self {
        Self {
            distance_scale_error: 0.01,
            turn_scale_error: 0.005,
            heading_bias_per_metre: 0.002,
            distance_noise: 0.01,
            turn_noise: 0.01,
        }
    }
}

/// The odometry of one run: integrates true motions, with drift, into the
/// pose the robot believes.
#[derive(Clone, Debug)]
pub struct OdometryModel {
    config: OdometryConfig,
    pose: Pose2,
    rng: rand_chacha::ChaCha8Rng,
}

impl OdometryModel {
    /// Odometry starting at `start` (odometry starts where the robot truly is),
    /// its random errors drawn from `seed`.
    pub fn new(config: &OdometryConfig, start: Pose2, seed: u64) -> Self {
        use rand::SeedableRng;
        Self {
            config: config.clone(),
            pose: start,
            rng: rand_chacha::ChaCha8Rng::seed_from_u64(seed),
        }
    }

    /// The odometry pose after the robot truly moved from `true_from` to
    /// `true_to` (metres, radians).
    ///
    /// The true motion is split into a turn `rot1` towards the direction of
    /// travel, a straight move `trans` and a final turn `rot2` (no first turn
    /// for a motion of zero length). Odometry reads
    /// - `trans * (1 + distance_scale_error) + distance_noise * sqrt(trans) * g1`,
    /// - each turn `rot * (1 + turn_scale_error) + turn_noise * sqrt(|rot|) * g`
    ///   plus half of `heading_bias_per_metre * trans`,
    ///
    /// `g` standard Gaussians (three drawn per step, always), and integrates
    /// them from its own previous pose.
    pub fn step(&mut self, true_from: Pose2, true_to: Pose2) -> Pose2 {
        let c = &self.config;
        let dx = true_to.x - true_from.x;
        let dy = true_to.y - true_from.y;
        let trans = dx.hypot(dy);
        let rot1 = if trans > 1e-12 {
            super::wrap_angle(dy.atan2(dx) - true_from.heading)
        } else {
            0.0
        };
        let rot2 = super::wrap_angle(true_to.heading - true_from.heading - rot1);
        let (g1, g2, g3) = (
            super::gaussian(&mut self.rng),
            super::gaussian(&mut self.rng),
            super::gaussian(&mut self.rng),
        );
        let bias = c.heading_bias_per_metre * trans / 2.0;
        let trans_m = trans * (1.0 + c.distance_scale_error) + c.distance_noise * trans.sqrt() * g1;
        let rot1_m =
            rot1 * (1.0 + c.turn_scale_error) + c.turn_noise * rot1.abs().sqrt() * g2 + bias;
        let rot2_m =
            rot2 * (1.0 + c.turn_scale_error) + c.turn_noise * rot2.abs().sqrt() * g3 + bias;
        let heading = self.pose.heading + rot1_m;
        self.pose = Pose2 {
            x: self.pose.x + trans_m * heading.cos(),
            y: self.pose.y + trans_m * heading.sin(),
            heading: super::wrap_angle(heading + rot2_m),
        };
        self.pose
    }

    /// The current odometry pose.
    pub fn pose(&self) -> Pose2 {
        self.pose
    }
}
