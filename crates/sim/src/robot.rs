//! The robot's controllers: wall following from its own range readings,
//! driving through waypoints, and the lap counter.
//!
//! # Wall following
//! [`WallFollower`] steers from the robot's own ring of range sensors
//! ([`Scene::ranges`](crate::scene::Scene::ranges)), not from the world's
//! geometry. Each step it takes the nearest echo among the sensors on the
//! followed side and ahead (bearings from straight behind round to 30 degrees
//! past the nose on the other side), refines it into the foot of the
//! perpendicular onto the line through that echo and its nearer neighbour's
//! (exact for a flat wall), and steers along the tangent there, corrected
//! toward or away from the wall in proportion to the distance error. One rule
//! then does everything a wall follower must:
//! - along a wall, the nearest point is abeam and the tangent is the wall;
//! - at an inner corner the wall ahead becomes nearest once it is `distance`
//!   away, and the tangent turns the robot away from it;
//! - at an outer corner or a doorway's jamb the nearest point is the corner,
//!   which the robot circles at `distance` until the next wall is abeam, so
//!   it turns round wall ends and into open doorways on the followed side;
//! - with nothing in range on that side it drives an arc toward it.
//!
//! # People
//! People walk their paths whatever the robot does (their bodies are
//! kinematic), so the robot gives way. Each step [`travel_before_person`]
//! sweeps the robot's footprint straight ahead and finds how far it can go
//! before it comes within [`RobotConfig::person_margin`] of touching a
//! person in its path (footprints are circles in the plan; exact).
//! [`give_way`] then slows the
//! robot within 0.5 m of that travel and stops it within 0.1 m, for both
//! controllers, so the robot waits while someone crosses its path and drives
//! on once they have passed. It never drives into a person; a person whose
//! own path runs straight into the waiting robot still pushes it, as a
//! kinematic body does (give people paths that cross routes rather than run
//! down them, as the built-in worlds do).
//!
//! # Lap-to-lap variation
//! A real robot does not retrace its laps: its wheels slip and its motors
//! do not quite do what they are told, it steers by noisy range readings,
//! and it is put down by hand at the start. [`MotionNoise`] gives the
//! robot each of these ([`LapVariation`], every one a standard deviation,
//! switched off at 0), all drawn from one stream seeded by the run's seed:
//! - the forward speed is the command times `1 + e_v`, and the turn rate the
//!   command plus `e_w` times the speed over the cruising speed (a wheel
//!   slips only while it turns), where `e_v` and `e_w` are first-order
//!   Gauss–Markov processes (`e <- e a + sigma sqrt(1 - a^2) n`, `a =
//!   exp(-dt / correlation_time)`, `n` standard normal), so they wander
//!   with the given standard deviation and correlation time;
//! - each steering range reading has Gaussian noise added;
//! - the start pose is offset by a Gaussian in x, y and heading, each cut
//!   off at three standard deviations (so a start 0.5 m from a wall stays
//!   clear of it).
//!
//! The normals are drawn every step whatever the parameters (two for the
//! motion, one per range reading), so switching one part off leaves the
//! others' draws as they were.
//!
//! # Laps
//! A lap ends ([`LapCounter`]) when the robot, having travelled at least
//! [`RobotConfig::lap_min_travel`] since the lap began and been at least
//! twice [`RobotConfig::lap_radius`] from the start, comes back within
//! `lap_radius` of the start position heading within 60 degrees of the
//! start heading, at its closest approach (the first step at which the
//! distance to the start grows again). Laps are therefore the same length on
//! a repeated loop, the first included.
//!
//! [`crate::record()`] counts laps with [`crate::lap::LapTracker`], which
//! applies the same rule only once the robot has passed every checkpoint of
//! the planned lap in order, and checks the lap's length against the plan.

use crate::SimError;
use observations::Pose2;
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI, TAU};
use worlds::Side;

use crate::scene::RobotBody;

/// How the robot moves and when a lap or a run ends. `Default` is a Nomad
/// 200-like robot at a walking-pace speed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct RobotConfig {
    /// The body and its steering range sensors.
    pub body: RobotBody,
    /// Cruising speed, in metres per second (default 0.4).
    #[schemars(range(min = 0.05, max = 2.0))]
    pub speed: f64,
    /// Largest turn rate, in radians per second (default 1.2).
    #[schemars(range(min = 0.1, max = 10.0))]
    pub max_turn_rate: f64,
    /// Physics and control time step, in seconds (default 0.05, 20 Hz).
    #[schemars(range(min = 0.001, max = 0.2))]
    pub dt: f64,
    /// Heading correction per metre of distance error from the wall, in
    /// radians per metre (default 2.0).
    #[schemars(range(min = 0.01, max = 100.0))]
    pub distance_gain: f64,
    /// Largest heading correction toward or away from the wall, in radians
    /// (default 1.0, about 57 degrees; at most 1.6, a
    /// little over a right angle).
    #[schemars(range(min = 0.01, max = 1.6))]
    pub max_correction: f64,
    /// Turn rate per radian of heading error, in 1/s (default 3.0).
    #[schemars(range(min = 0.01, max = 100.0))]
    pub heading_gain: f64,
    /// How near the start position a lap closes, in metres (default 0.75).
    #[schemars(range(min = 0.1, max = 10.0))]
    pub lap_radius: f64,
    /// Least travel before a lap can close, in metres (default 4).
    #[schemars(range(min = 0.0, max = 1000.0))]
    pub lap_min_travel: f64,
    /// A run fails when the robot moves less than `stuck_distance` metres in
    /// `stuck_window` seconds (default 20 s).
    #[schemars(range(min = 1.0, max = 3600.0))]
    pub stuck_window: f64,
    /// See `stuck_window`, in metres (default 0.05).
    #[schemars(range(min = 0.001, max = 10.0))]
    pub stuck_distance: f64,
    /// How near a waypoint counts as reaching it, in metres (default 0.15).
    #[schemars(range(min = 0.01, max = 5.0))]
    pub waypoint_tolerance: f64,
    /// Room the robot leaves a person standing in its path, in metres of
    /// travel before it would touch them (default 0.4; see the module docs,
    /// "People").
    #[schemars(range(min = 0.0, max = 5.0))]
    pub person_margin: f64,
    /// What makes one lap differ from the next (see the module docs,
    /// "Lap-to-lap variation"); [`LapVariation::none`] switches it off.
    pub variation: LapVariation,
}

/// What makes a real robot's laps differ: slip and actuator noise in its
/// motion, noise in the range readings it steers by, and where it is put
/// down at the start. Every part is a standard deviation; 0 switches it off.
///
/// The defaults are a choice, made for what they give, not from a paper
/// (Duckett & Nehmzow give no figure for their robot's laps): a lateral
/// spread of the test laps' stops about the first lap's path of about 5 cm
/// in the median and a few tens of centimetres at the corners and doorways
/// and out in the open (reported per built-in world by `cargo run --release
/// -p sim --example realism`), from disturbances of the size a synchro-drive
/// robot on an office floor shows: its speed 3 % off the command, its turn
/// rate off by 0.05 rad/s (3 degrees a second), each wandering over about
/// a second; its steering ranges 2 cm in error (the sonar's range noise);
/// and put down within about 10 cm and 3 degrees of its start; and its
/// steering readings as stale as a Nomad 200's sonar ring makes them (each
/// re-read every 0.6 s).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct LapVariation {
    /// Relative error of the forward speed against the command, the
    /// standard deviation of a Gauss–Markov process (default 0.03).
    #[schemars(range(min = 0.0, max = 0.5))]
    pub speed_noise: f64,
    /// Error of the turn rate while driving, in radians per second at
    /// cruising speed (in proportion to the speed, none standing still), the
    /// standard deviation of a Gauss–Markov process (default 0.05).
    #[schemars(range(min = 0.0, max = 2.0))]
    pub turn_rate_noise: f64,
    /// Correlation time of both motion errors, in seconds (default 1.0).
    #[schemars(range(min = 0.01, max = 1000.0))]
    pub correlation_time: f64,
    /// Standard deviation of Gaussian noise on each steering range
    /// reading, in metres (default 0.02).
    #[schemars(range(min = 0.0, max = 1.0))]
    pub range_noise: f64,
    /// Time between two readings of one steering range sensor, in seconds
    /// (default 0.6; 0: every reading fresh every step). The sensors are
    /// read in turn round the ring, so between its readings a sensor
    /// reports what it read last: a Nomad 200 fires its 16 sonars one after
    /// another, each waiting for the echo of its 6.5 m range (2 x 6.5 /
    /// 343.2 = 38 ms), so a full ring takes 0.6 s.
    #[schemars(range(min = 0.0, max = 10.0))]
    pub range_period: f64,
    /// Standard deviation of the start position's offset along each axis,
    /// in metres (default 0.07, so about 10 cm from the route's start).
    #[schemars(range(min = 0.0, max = 2.0))]
    pub start_position_sigma: f64,
    /// Standard deviation of the start heading's offset, in degrees
    /// (default 3).
    #[schemars(range(min = 0.0, max = 45.0))]
    pub start_heading_sigma_deg: f64,
}

impl Default for LapVariation {
    fn default() -> Self {
        Self {
            speed_noise: 0.03,
            turn_rate_noise: 0.05,
            correlation_time: 1.0,
            range_noise: 0.02,
            range_period: 0.6,
            start_position_sigma: 0.07,
            start_heading_sigma_deg: 3.0,
        }
    }
}

impl LapVariation {
    /// No variation: the robot moves exactly as commanded from the exact
    /// start, steering by exact ranges, so its laps retrace each other.
    pub fn none() -> Self {
        Self {
            speed_noise: 0.0,
            turn_rate_noise: 0.0,
            correlation_time: 1.0,
            range_noise: 0.0,
            range_period: 0.0,
            start_position_sigma: 0.0,
            start_heading_sigma_deg: 0.0,
        }
    }
}

impl Default for RobotConfig {
    fn default() -> Self {
        Self {
            body: RobotBody::default(),
            speed: 0.4,
            max_turn_rate: 1.2,
            dt: 0.05,
            distance_gain: 2.0,
            max_correction: 1.0,
            heading_gain: 3.0,
            lap_radius: 0.75,
            lap_min_travel: 4.0,
            stuck_window: 20.0,
            stuck_distance: 0.05,
            waypoint_tolerance: 0.15,
            person_margin: 0.4,
            variation: LapVariation::default(),
        }
    }
}

impl RobotConfig {
    /// Check every parameter is finite and in range.
    pub fn validate(&self) -> Result<(), SimError> {
        let positive = [
            ("robot.speed", self.speed),
            ("robot.max_turn_rate", self.max_turn_rate),
            ("robot.dt", self.dt),
            ("robot.distance_gain", self.distance_gain),
            ("robot.max_correction", self.max_correction),
            ("robot.heading_gain", self.heading_gain),
            ("robot.lap_radius", self.lap_radius),
            ("robot.stuck_window", self.stuck_window),
            ("robot.stuck_distance", self.stuck_distance),
            ("robot.waypoint_tolerance", self.waypoint_tolerance),
        ];
        for (field, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(SimError::InvalidParameter {
                    field: field.into(),
                    value,
                    expected: "a finite number > 0",
                });
            }
        }
        let v = &self.variation;
        for (field, value) in [
            ("robot.lap_min_travel", self.lap_min_travel),
            ("robot.person_margin", self.person_margin),
            ("robot.variation.speed_noise", v.speed_noise),
            ("robot.variation.turn_rate_noise", v.turn_rate_noise),
            ("robot.variation.range_noise", v.range_noise),
            ("robot.variation.range_period", v.range_period),
            (
                "robot.variation.start_position_sigma",
                v.start_position_sigma,
            ),
            (
                "robot.variation.start_heading_sigma_deg",
                v.start_heading_sigma_deg,
            ),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(SimError::InvalidParameter {
                    field: field.into(),
                    value,
                    expected: "a finite number >= 0",
                });
            }
        }
        if !(v.correlation_time.is_finite() && v.correlation_time > 0.0) {
            return Err(SimError::InvalidParameter {
                field: "robot.variation.correlation_time".into(),
                value: v.correlation_time,
                expected: "a finite time > 0 s",
            });
        }
        if self.dt > 0.2 {
            return Err(SimError::InvalidParameter {
                field: "robot.dt".into(),
                value: self.dt,
                expected: "at most 0.2 s, so a step moves the robot far less than a wall's thickness",
            });
        }
        Ok(())
    }
}

/// An angle wrapped into (-pi, pi], in radians.
pub fn wrap_angle(a: f64) -> f64 {
    let w = (a + PI).rem_euclid(TAU) - PI;
    if w <= -PI { w + TAU } else { w }
}

/// A speed and turn-rate command: metres per second forward, radians per
/// second counter-clockwise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Command {
    /// Forward speed, in metres per second.
    pub speed: f64,
    /// Turn rate, in radians per second, counter-clockwise.
    pub turn_rate: f64,
}

/// Follows a wall on one side at a set distance from its own range readings.
///
/// It keeps the bearing of the wall point it steered by last (in the robot's
/// frame), so that it holds on to one wall point while another is not
/// clearly nearer (see [`WallFollower::command`]).
#[derive(Clone, Debug)]
pub struct WallFollower {
    side: Side,
    distance: f64,
    config: RobotConfig,
    /// Bearing of the echo steered by at the last command, in radians.
    tracked: std::cell::Cell<Option<f64>>,
}

/// How much nearer, in metres, another echo must be than the one the
/// follower holds on to before it switches (see [`WallFollower::command`]).
pub const SWITCH_MARGIN: f64 = 0.05;

/// How far from its last bearing, in radians, the echo held on to is looked
/// for (15 degrees; a step turns the robot at most `max_turn_rate * dt`,
/// 3.4 degrees by default).
const TRACK_WINDOW: f64 = 0.26;

/// The widest angle, in radians, that a gap bridged by the follower may
/// span as the robot sees it (100 degrees; see `WallFollower::bridge`). A
/// gap narrower than twice the following distance, passed at that
/// distance, spans less than 90 degrees; a wider angle is a gap round the
/// robot, not beside it.
const MAX_BRIDGE_ANGLE: f64 = 1.745;

/// The nearest wall point the follower steers by: its bearing (radians
/// from the heading, counter-clockwise) and distance (metres).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallEstimate {
    /// Bearing of the foot of the perpendicular, in radians from the heading.
    pub bearing: f64,
    /// Distance to the wall, in metres.
    pub distance: f64,
}

impl WallFollower {
    /// A follower of the wall on `side` at `distance` metres (robot centre
    /// to wall surface). The distance must exceed the body's radius by at least 5 cm.
    pub fn new(side: Side, distance: f64, config: &RobotConfig) -> Result<Self, SimError> {
        if !(distance.is_finite() && distance >= config.body.radius + 0.05) {
            return Err(SimError::InvalidParameter {
                field: "route distance".into(),
                value: distance,
                expected: "a finite distance at least 5 cm more than the robot's radius",
            });
        }
        Ok(Self {
            side,
            distance,
            config: config.clone(),
            tracked: std::cell::Cell::new(None),
        })
    }

    /// The wall point to steer by, from range readings `ranges[i]` at bearing
    /// `i * 2 pi / n` (as [`Scene::ranges`](crate::scene::Scene::ranges) gives):
    /// from the nearest echo on the followed side.
    pub fn estimate(&self, ranges: &[Option<f64>]) -> Option<WallEstimate> {
        self.estimate_from(ranges, None).map(|(e, _)| e)
    }

    /// [`WallFollower::estimate`] from the echo nearest `held` (a bearing,
    /// radians) within [`TRACK_WINDOW`], unless another is nearer by more
    /// than [`SWITCH_MARGIN`]; also the bearing of the echo used.
    fn estimate_from(
        &self,
        ranges: &[Option<f64>],
        held: Option<f64>,
    ) -> Option<(WallEstimate, f64)> {
        let n = ranges.len();
        if n == 0 {
            return None;
        }
        let bearing = |i: usize| wrap_angle(i as f64 * TAU / n as f64);
        let on_side = |b: f64| match self.side {
            Side::Right => b <= 30f64.to_radians(),
            Side::Left => b >= -30f64.to_radians(),
        };
        let mut best: Option<(usize, f64)> = None;
        let mut kept: Option<(usize, f64)> = None;
        for (i, r) in ranges.iter().enumerate() {
            if let Some(r) = *r
                && on_side(bearing(i))
            {
                if best.is_none_or(|(_, b)| r < b) {
                    best = Some((i, r));
                }
                if held.is_some_and(|h| wrap_angle(bearing(i) - h).abs() <= TRACK_WINDOW)
                    && kept.is_none_or(|(_, k)| r < k)
                {
                    kept = Some((i, r));
                }
            }
        }
        // Hold on to the echo while nothing is clearly nearer, or while it is
        // still about the following distance away and nothing comes within
        // the following distance.
        let m = SWITCH_MARGIN;
        let (i, r) = match (best, kept) {
            (Some(b), Some(k))
                if k.1 <= b.1 + m
                    || (k.1 <= self.distance + 2.0 * m && b.1 >= self.distance - m) =>
            {
                k
            }
            (b, _) => b?,
        };
        let wall = self.refine(ranges, i, r)?;
        let wall = self.bridge(ranges, &on_side, wall).unwrap_or(wall);
        Some((wall, bearing(i)))
    }

    /// The nearest point, if nearer than `wall`, of a gap narrower than
    /// twice the following distance between two echoes on the followed
    /// side: the segment between echoes `a` and `b` less than `2 distance`
    /// apart with a reading between them (in bearing) that sees through,
    /// none or farther than the farther of the two by more than `2
    /// distance`. A follower keeping its distance from the nearest surface
    /// cannot pass through such a gap (its level set bridges it, as
    /// [`worlds::route`]'s trace does), so the gap is steered by as a wall:
    /// the robot drives straight past a narrow doorway rather than circling
    /// its near jamb into it. Only gaps spanning at most 100 degrees as the
    /// robot sees them and at least half the following distance away are
    /// bridged: anything else is a gap round the robot, not beside it. An inner corner is never bridged: every
    /// reading between two echoes on its faces less than `2 distance` apart
    /// is nearer than the farther by less than `2 distance`.
    fn bridge(
        &self,
        ranges: &[Option<f64>],
        on_side: &dyn Fn(f64) -> bool,
        wall: WallEstimate,
    ) -> Option<WallEstimate> {
        let n = ranges.len();
        let span = 2.0 * self.distance;
        let bearing = |i: usize| wrap_angle(i as f64 * TAU / n as f64);
        // Echoes near enough to matter, in bearing order round the followed
        // side (from straight behind), with their points.
        let start = (0..n)
            .find(|&i| !on_side(bearing(i)))
            .map_or(0, |i| (i + 1) % n);
        let order: Vec<usize> = (0..n)
            .map(|k| (start + k) % n)
            .filter(|&i| on_side(bearing(i)))
            .collect();
        let near: Vec<(usize, f64)> = order
            .iter()
            .enumerate()
            .filter_map(|(pos, &i)| {
                ranges[i]
                    .filter(|&r| r <= wall.distance + span)
                    .map(|_| (pos, ranges[i].unwrap_or(f64::INFINITY)))
            })
            .collect();
        let point = |i: usize, r: f64| (r * bearing(i).cos(), r * bearing(i).sin());
        let mut best: Option<WallEstimate> = None;
        for (x, &(pa, ra)) in near.iter().enumerate() {
            for &(pb, rb) in &near[x + 1..] {
                // Neighbours have nothing between them; a pair more than
                // 150 degrees apart would bridge round the robot itself.
                if pb == pa + 1 || (pb - pa) as f64 * TAU / n as f64 > MAX_BRIDGE_ANGLE {
                    continue;
                }
                let (a, b) = (point(order[pa], ra), point(order[pb], rb));
                let (ex, ey) = (b.0 - a.0, b.1 - a.1);
                let len2 = ex * ex + ey * ey;
                if len2 >= span * span || len2 < 1e-12 {
                    continue;
                }
                let through = ra.max(rb) + span;
                let gap = order[pa + 1..pb]
                    .iter()
                    .any(|&k| ranges[k].is_none_or(|r| r > through));
                if !gap {
                    continue;
                }
                let t = (-(a.0 * ex + a.1 * ey) / len2).clamp(0.0, 1.0);
                let foot = (a.0 + t * ex, a.1 + t * ey);
                let d = foot.0.hypot(foot.1);
                // A gap the robot is in (nearer than half its distance) is
                // not one it passes.
                if d < wall.distance
                    && d >= 0.5 * self.distance
                    && best.is_none_or(|w| d < w.distance)
                {
                    best = Some(WallEstimate {
                        bearing: foot.1.atan2(foot.0),
                        distance: d,
                    });
                }
            }
        }
        best
    }

    /// The foot of the perpendicular onto the line through echo `i` (range
    /// `r`) and its nearer neighbour, or the echo itself.
    fn refine(&self, ranges: &[Option<f64>], i: usize, r: f64) -> Option<WallEstimate> {
        let n = ranges.len();
        let bearing = |i: usize| wrap_angle(i as f64 * TAU / n as f64);
        let point = |k: usize, r: f64| {
            let b = bearing(k);
            (r * b.cos(), r * b.sin())
        };
        let neighbour = [(i + n - 1) % n, (i + 1) % n]
            .into_iter()
            .filter_map(|k| ranges[k].map(|rk| (k, rk)))
            .min_by(|a, b| a.1.total_cmp(&b.1));
        let raw = WallEstimate {
            bearing: bearing(i),
            distance: r,
        };
        let Some((k, rk)) = neighbour else {
            return Some(raw);
        };
        let (p, q) = (point(i, r), point(k, rk));
        let (ex, ey) = (q.0 - p.0, q.1 - p.1);
        let len2 = ex * ex + ey * ey;
        if len2 < 1e-12 {
            return Some(raw);
        }
        // Foot of the perpendicular from the robot (origin) onto line p-q.
        let t = -(p.0 * ex + p.1 * ey) / len2;
        let foot = (p.0 + t * ex, p.1 + t * ey);
        let d = foot.0.hypot(foot.1);
        // Only trust the line when the foot lies near the two echoes (a flat
        // wall); at a corner the chord's foot can fall far away.
        if !(-1.0..=2.0).contains(&t) || d < 1e-9 {
            return Some(raw);
        }
        Some(WallEstimate {
            bearing: foot.1.atan2(foot.0),
            distance: d,
        })
    }

    /// The command for the next step, from the current range readings of
    /// the building and the clearance ahead (metres from the robot's centre
    /// to the nearest thing of any kind, people included, within 0.5 rad of
    /// the heading): it slows within 0.5 m of clearance and waits within 0.1 m.
    ///
    /// The wall point is that of [`WallFollower::estimate`], except that
    /// the follower holds on to the echo it steered by at the last command
    /// (the nearest within 15 degrees of its bearing) until another is
    /// nearer by more than [`SWITCH_MARGIN`]. Without that hysteresis a
    /// doorway narrower than twice the following distance stops the robot:
    /// its two jambs are equally near, and the nearer of the two flips with
    /// every small turn, so the robot turns back and forth on the spot.
    pub fn command(&self, ranges: &[Option<f64>], ahead: f64) -> Command {
        let c = &self.config;
        let toward = match self.side {
            Side::Right => -1.0,
            Side::Left => 1.0,
        };
        let found = self.estimate_from(ranges, self.tracked.get());
        self.tracked.set(found.map(|(_, b)| b));
        let Some((wall, _)) = found else {
            // Nothing on the followed side: arc toward it at radius `distance`.
            let speed = 0.5 * c.speed;
            return Command {
                speed,
                turn_rate: (toward * speed / self.distance)
                    .clamp(-c.max_turn_rate, c.max_turn_rate),
            };
        };
        let correction = (c.distance_gain * (wall.distance - self.distance))
            .clamp(-c.max_correction, c.max_correction);
        // Tangent: the bearing of the wall point turned a right angle away
        // from the followed side; corrected toward the wall when too far.
        let desired = wall.bearing - toward * FRAC_PI_2 + toward * correction;
        let error = wrap_angle(desired);
        let turn_rate = (c.heading_gain * error).clamp(-c.max_turn_rate, c.max_turn_rate);
        // Turn (almost) in place until the heading is within 0.7 rad of
        // the tangent, so a corner turn does not carry the robot into the wall.
        let mut speed = c.speed * (1.0 - error.abs() / 0.7).max(0.0);
        // Slow down when anything is close ahead.
        speed = give_way(speed, ahead - c.body.radius, c);
        Command { speed, turn_rate }
    }
}

/// `speed` limited for `clearance` metres of free travel ahead: unchanged
/// beyond 0.5 m, in proportion to the clearance (at full speed `c.speed`,
/// 0.5 m) below it, and zero within 0.1 m. In metres per second.
pub fn give_way(speed: f64, clearance: f64, c: &RobotConfig) -> f64 {
    if clearance < 0.1 {
        0.0
    } else if clearance < 0.5 {
        speed.min(c.speed * clearance / 0.5)
    } else {
        speed
    }
}

/// How far the robot at `pose`, with a body of `radius` metres, can drive
/// straight ahead before it comes within `margin` metres of touching one of
/// `people` (each a centre and a radius, in metres) standing in its path:
/// the distance of travel, in metres, at least 0; infinite when nobody is
/// in the way. Only people the straight path would touch count: someone
/// beside the robot or behind it is not in its way, and stopping there
/// would only leave the robot standing in theirs.
///
/// The footprint touches a person when the centre path `p + t u` comes
/// within `R = radius + person radius` of their centre `c`: with
/// `a = (c - p) . u` along the heading and `b = |(c - p) x u|` across it,
/// at `t = a - sqrt(R^2 - b^2)` if `a > 0` and `b < R`; the robot may
/// travel `t - margin` of it.
pub fn travel_before_person(
    pose: Pose2,
    radius: f64,
    people: &[([f64; 2], f64)],
    margin: f64,
) -> f64 {
    let (ux, uy) = (pose.heading.cos(), pose.heading.sin());
    let mut best = f64::INFINITY;
    for &(centre, person_radius) in people {
        let (dx, dy) = (centre[0] - pose.x, centre[1] - pose.y);
        let reach = radius + person_radius;
        let along = dx * ux + dy * uy;
        let across = (dx * uy - dy * ux).abs();
        if along > 0.0 && across < reach {
            let touch = along - (reach * reach - across * across).sqrt();
            best = best.min((touch - margin).max(0.0));
        }
    }
    best
}

/// Drives to each waypoint in turn, the list closing back to its first point.
#[derive(Clone, Debug)]
pub struct WaypointFollower {
    points: Vec<[f64; 2]>,
    next: usize,
    config: RobotConfig,
}

impl WaypointFollower {
    /// A follower of `points` (at least two, all finite), starting at the
    /// first and heading for the second.
    pub fn new(points: &[[f64; 2]], config: &RobotConfig) -> Result<Self, SimError> {
        if points.len() < 2 {
            return Err(SimError::InvalidParameter {
                field: "route waypoints count".into(),
                value: points.len() as f64,
                expected: "at least two waypoints",
            });
        }
        for (i, p) in points.iter().enumerate() {
            for v in p {
                if !v.is_finite() {
                    return Err(SimError::InvalidParameter {
                        field: format!("route waypoint {i}"),
                        value: *v,
                        expected: "a finite coordinate",
                    });
                }
            }
        }
        Ok(Self {
            points: points.to_vec(),
            next: 1,
            config: config.clone(),
        })
    }

    /// The waypoint being driven to.
    pub fn target(&self) -> [f64; 2] {
        self.points[self.next]
    }

    /// The command for the next step from the true pose; also whether a
    /// waypoint was just reached and whether it was the first (closing a lap).
    pub fn command(&mut self, pose: Pose2) -> (Command, bool) {
        let c = &self.config;
        let mut closed = false;
        let mut target = self.points[self.next];
        if (target[0] - pose.x).hypot(target[1] - pose.y) <= c.waypoint_tolerance {
            closed = self.next == 0;
            self.next = (self.next + 1) % self.points.len();
            target = self.points[self.next];
        }
        let (dx, dy) = (target[0] - pose.x, target[1] - pose.y);
        let error = wrap_angle(dy.atan2(dx) - pose.heading);
        let turn_rate = (c.heading_gain * error).clamp(-c.max_turn_rate, c.max_turn_rate);
        let speed = if error.abs() > 0.5 {
            0.0
        } else {
            // Slow down on the last half metre so the tolerance is not overshot.
            c.speed * error.cos() * (dx.hypot(dy) / 0.5).clamp(0.2, 1.0)
        };
        (Command { speed, turn_rate }, closed)
    }
}

/// The lap-to-lap variation of one run (module docs, "Lap-to-lap
/// variation"): its random stream and the state of its motion errors.
#[derive(Clone, Debug)]
pub struct MotionNoise {
    variation: LapVariation,
    cruise: f64,
    /// `exp(-dt / correlation_time)` and `sqrt(1 - a^2)`.
    decay: (f64, f64),
    speed_error: f64,
    turn_error: f64,
    rng: rand_chacha::ChaCha8Rng,
    dt: f64,
    /// The steering readings as last read, and how many sensors' turns
    /// have come round since the start (fractional).
    held: Vec<Option<f64>>,
    turns: f64,
}

impl MotionNoise {
    /// The variation `config` asks for, stepping at `config.dt`, drawing from `seed`.
    pub fn new(config: &RobotConfig, seed: u64) -> Self {
        use rand::SeedableRng;
        let a = (-config.dt / config.variation.correlation_time).exp();
        Self {
            variation: config.variation.clone(),
            cruise: config.speed,
            decay: (a, (1.0 - a * a).max(0.0).sqrt()),
            speed_error: 0.0,
            turn_error: 0.0,
            rng: rand_chacha::ChaCha8Rng::seed_from_u64(seed),
            dt: config.dt,
            held: Vec::new(),
            turns: 0.0,
        }
    }

    /// Where the robot is put down, for a route that starts at `start`:
    /// offset by the start-pose noise, each part cut off at three standard
    /// deviations. Draws three normals.
    pub fn start(&mut self, start: Pose2) -> Pose2 {
        let v = &self.variation;
        let mut cut = |sigma: f64| {
            let n = crate::sensors::gaussian(&mut self.rng).clamp(-3.0, 3.0);
            sigma * n
        };
        let (dx, dy) = (cut(v.start_position_sigma), cut(v.start_position_sigma));
        let dh = cut(v.start_heading_sigma_deg.to_radians());
        if dx == 0.0 && dy == 0.0 && dh == 0.0 {
            return start;
        }
        Pose2::new(start.x + dx, start.y + dy, wrap_angle(start.heading + dh))
    }

    /// The motion the robot makes for `command` this step. Draws two normals.
    pub fn motion(&mut self, command: Command) -> Command {
        let (a, b) = self.decay;
        let nv = crate::sensors::gaussian(&mut self.rng);
        let nw = crate::sensors::gaussian(&mut self.rng);
        let v = &self.variation;
        self.speed_error = self.speed_error * a + v.speed_noise * b * nv;
        self.turn_error = self.turn_error * a + v.turn_rate_noise * b * nw;
        if v.speed_noise == 0.0 && v.turn_rate_noise == 0.0 {
            return command;
        }
        Command {
            speed: command.speed * (1.0 + self.speed_error),
            turn_rate: command.turn_rate + self.turn_error * command.speed / self.cruise,
        }
    }

    /// `ranges` with the steering range noise, in place. Draws one normal
    /// per reading.
    ///
    /// With a `range_period`, only the sensors whose turn has come since
    /// the last step (`n dt / range_period` of the `n`, in order round the
    /// ring) report what they read now; the others report what they read last.
    pub fn ranges(&mut self, ranges: &mut [Option<f64>]) {
        let sigma = self.variation.range_noise;
        for r in ranges.iter_mut() {
            let n = crate::sensors::gaussian(&mut self.rng);
            if let Some(r) = r
                && sigma > 0.0
            {
                *r = (*r + sigma * n).max(0.0);
            }
        }
        let period = self.variation.range_period;
        if period <= 0.0 || ranges.is_empty() {
            return;
        }
        let n = ranges.len();
        if self.held.len() != n {
            // The first reading of the run: every sensor read once.
            self.held = ranges.to_vec();
            return;
        }
        let before = self.turns.floor() as usize;
        self.turns += n as f64 * self.dt / period;
        let after = self.turns.floor() as usize;
        for k in before..after.min(before + n) {
            self.held[k % n] = ranges[k % n];
        }
        ranges.copy_from_slice(&self.held);
    }
}

/// Counts laps of a wall-following run (see the module docs for the rule).
#[derive(Clone, Debug)]
pub struct LapCounter {
    start: Pose2,
    radius: f64,
    min_travel: f64,
    lap_start_travel: f64,
    left_start: bool,
    previous_distance: f64,
}

impl LapCounter {
    /// A counter for laps starting at `start`.
    pub fn new(start: Pose2, config: &RobotConfig) -> Self {
        Self {
            start,
            radius: config.lap_radius,
            min_travel: config.lap_min_travel,
            lap_start_travel: 0.0,
            left_start: false,
            previous_distance: 0.0,
        }
    }

    /// Update with the pose after a step and the total distance travelled
    /// (metres); true when that step closed a lap.
    pub fn update(&mut self, pose: Pose2, travelled: f64) -> bool {
        let d = pose.distance_to(&self.start);
        if d > 2.0 * self.radius {
            self.left_start = true;
        }
        let heading_ok = wrap_angle(pose.heading - self.start.heading).abs() <= 60f64.to_radians();
        let closing = self.left_start
            && travelled - self.lap_start_travel >= self.min_travel
            && d <= self.radius
            && heading_ok
            && d > self.previous_distance;
        self.previous_distance = d;
        if closing {
            self.lap_start_travel = travelled;
            self.left_start = false;
        }
        closing
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Ranges of a ring of `n` sensors at the origin facing +x, next to an
    /// infinite wall y = -d (on the right).
    fn wall_on_right(n: usize, d: f64) -> Vec<Option<f64>> {
        (0..n)
            .map(|i| {
                let b = i as f64 * TAU / n as f64;
                // Ray (cos b, sin b) meets y = -d where sin b < 0 at t = d / -sin b.
                (b.sin() < -1e-9)
                    .then(|| d / -b.sin())
                    .filter(|&r| r <= 5.0)
            })
            .collect()
    }

    #[test]
    fn wrap_angle_lands_in_the_half_open_interval() {
        assert!((wrap_angle(3.0 * PI / 2.0) - (-FRAC_PI_2)).abs() < 1e-12);
        assert_eq!(wrap_angle(PI), PI);
        assert_eq!(wrap_angle(-PI), PI);
        assert!((wrap_angle(0.1 - TAU) - 0.1).abs() < 1e-12);
    }

    #[test]
    fn estimate_finds_a_flat_wall_exactly() {
        let config = RobotConfig::default();
        let follower = WallFollower::new(Side::Right, 0.6, &config).unwrap();
        // Wall 0.8 m to the right: foot of the perpendicular at bearing -90 deg, 0.8 m.
        let est = follower.estimate(&wall_on_right(72, 0.8)).unwrap();
        assert!((est.distance - 0.8).abs() < 1e-9, "{est:?}");
        assert!((est.bearing + FRAC_PI_2).abs() < 1e-9, "{est:?}");
    }

    #[test]
    fn follower_holds_course_at_distance_and_turns_toward_a_far_wall() {
        let config = RobotConfig::default();
        let follower = WallFollower::new(Side::Right, 0.6, &config).unwrap();
        let at = follower.command(&wall_on_right(72, 0.6), f64::INFINITY);
        assert!(
            at.turn_rate.abs() < 1e-6 && (at.speed - 0.4).abs() < 1e-6,
            "{at:?}"
        );
        // 0.2 m too far: correction 2.0 * 0.2 = 0.4 rad toward the wall
        // (clockwise), turn rate 3 * -0.4 = -1.2 rad/s (the clamp).
        let far = follower.command(&wall_on_right(72, 0.8), f64::INFINITY);
        assert!((far.turn_rate + 1.2).abs() < 1e-6, "{far:?}");
        // 0.1 m too near: 0.2 rad away, 3 * 0.2 = 0.6 rad/s counter-clockwise.
        let near = follower.command(&wall_on_right(72, 0.5), f64::INFINITY);
        assert!((near.turn_rate - 0.6).abs() < 1e-6, "{near:?}");
    }

    #[test]
    fn follower_distance_must_clear_the_body() {
        let config = RobotConfig::default();
        assert!(matches!(
            WallFollower::new(Side::Left, 0.3, &config),
            Err(SimError::InvalidParameter { .. })
        ));
    }

    #[test]
    fn travel_before_person_by_hand() {
        let me = Pose2::new(0.0, 0.0, 0.0);
        let r = 0.25;
        // Person at (2, 0.3): contact radius 0.27 + 0.25 = 0.52, 2 m along
        // and 0.3 m across, so contact after 2 - sqrt(0.52^2 - 0.3^2) =
        // 2 - sqrt(0.1804) = 1.5752649 m; 0.4 m short of that, 1.1752649 m.
        let t = travel_before_person(me, 0.27, &[([2.0, 0.3], r)], 0.4);
        assert!((t - 1.175_264_9).abs() < 1e-6, "{t}");
        // The same turned a right angle: heading +y, person at (-0.3, 2).
        let up = Pose2::new(0.0, 0.0, FRAC_PI_2);
        let t = travel_before_person(up, 0.27, &[([-0.3, 2.0], r)], 0.4);
        assert!((t - 1.175_264_9).abs() < 1e-6, "{t}");
        // 0.6 m across (more than 0.52) is beside the path; behind is not in it.
        let beside = travel_before_person(me, 0.27, &[([2.0, 0.6], r)], 0.4);
        let behind = travel_before_person(me, 0.27, &[([-0.6, 0.0], r)], 0.4);
        assert_eq!((beside, behind), (f64::INFINITY, f64::INFINITY));
        // 0.6 m dead ahead: contact after 0.08 m, within the margin: no travel.
        assert_eq!(travel_before_person(me, 0.27, &[([0.6, 0.0], r)], 0.4), 0.0);
        // The nearest of several wins; nobody at all is no limit.
        let two = [([2.0, 0.6], r), ([3.0, 0.0], r), ([2.0, 0.3], r)];
        assert!((travel_before_person(me, 0.27, &two, 0.4) - 1.175_264_9).abs() < 1e-6);
        assert_eq!(travel_before_person(me, 0.27, &[], 0.4), f64::INFINITY);
    }

    #[test]
    fn give_way_slows_in_proportion_and_stops() {
        let c = RobotConfig::default(); // speed 0.4 m/s
        assert_eq!(give_way(0.4, 0.6, &c), 0.4);
        // 0.25 m of clearance: 0.4 * 0.25 / 0.5 = 0.2 m/s.
        assert!((give_way(0.4, 0.25, &c) - 0.2).abs() < 1e-12);
        // A slower command is not raised.
        assert_eq!(give_way(0.1, 0.25, &c), 0.1);
        assert_eq!(give_way(0.4, 0.05, &c), 0.0);
    }

    #[test]
    fn lap_counter_closes_at_closest_approach_only_after_leaving() {
        let config = RobotConfig::default();
        let mut laps = LapCounter::new(Pose2::new(0.0, 0.0, 0.0), &config);
        // Circle of radius 2 m about (0, 2), counter-clockwise from the origin:
        // the lap is 4 pi = 12.57 m; it closes one step after passing the start.
        let steps = 400;
        let mut closed_at = None;
        for k in 1..=steps + 10 {
            let a = k as f64 * TAU / steps as f64;
            let pose = Pose2::new(2.0 * a.sin(), 2.0 - 2.0 * a.cos(), wrap_angle(a));
            let travelled = 2.0 * a;
            if laps.update(pose, travelled) {
                closed_at = Some(k);
                break;
            }
        }
        assert_eq!(closed_at, Some(steps + 1));
    }
}
