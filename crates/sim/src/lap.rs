//! When a lap is closed: the planned lap, its checkpoints, and the check
//! that the robot drives what was planned.
//!
//! A lap's plan is the route traced in the plan ([`worlds::route::trace`],
//! with the doors as they are when the lap begins): its length and, for a
//! wall-following route, checkpoints every [`CHECKPOINT_SPACING`] metres
//! along it. The [`LapTracker`] closes a lap only when the robot has passed
//! every checkpoint farther than twice [`RobotConfig::lap_radius`] from the
//! start (come within `lap_radius` of it) in order, beginning with the
//! lowest-numbered one it comes near and going on round the lap in the
//! plan's order (so a robot that leaves a room by the start for the end of
//! its lap, where the trace went in first, drives the same lap in another
//! order), and then comes back to the start: within `lap_radius` of the start
//! position, heading within 60 degrees of the start heading, at its closest
//! approach (the first step at which the distance to the start grows
//! again). Returning near the start early (having wandered into a room next
//! to it, say) closes nothing. A waypoint route's lap closes when its
//! follower reaches the first waypoint again after the others, in order.
//!
//! A lap must also be about as long as planned: a lap that grows longer
//! than [`LAP_LENGTH_TOLERANCE`] more than planned (plus
//! [`LAP_LENGTH_SLACK`]) stops the run with [`SimError::LapOffPlan`],
//! naming the checkpoint the robot has not reached; one that closes more
//! than that tolerance short stops it with [`SimError::LapTooShort`]. Both
//! say the lap, the driven and the planned lengths.
//!
//! ```
//! # use sim::lap::{LapPlan, LapTracker};
//! let world = worlds::builtin::get("duckett-a").unwrap();
//! let route = &world.routes[0];
//! let plan = LapPlan::new(&world, route, 0.0).unwrap();
//! // The trace of duckett-a's perimeter is 53 m; a checkpoint every metre.
//! assert!((plan.length - 53.1).abs() < 0.2, "{}", plan.length);
//! assert_eq!(plan.checkpoints.len(), 52);
//! ```

use crate::SimError;
use crate::error::OffPlan;
use crate::robot::{RobotConfig, wrap_angle};
use observations::Pose2;
use worlds::{Route, World};

/// Distance between checkpoints along a wall-following lap's trace, in
/// metres. With checkpoints passed within [`RobotConfig::lap_radius`]
/// (0.75 m by default), a robot that leaves out more than about 1.5 m of
/// the planned lap misses one.
pub const CHECKPOINT_SPACING: f64 = 1.0;

/// How much longer (or shorter) than planned a lap may be, as a fraction of
/// the planned length (0.2: 20 %). The robot's laps on the built-in worlds
/// are within 1 % of their traces on wall-following routes and within 6 %
/// on waypoint routes (which cut their corners within the waypoint
/// tolerance); a lap that differs by a fifth has left its route.
pub const LAP_LENGTH_TOLERANCE: f64 = 0.2;

/// Metres added to the tolerance of every lap, so that very short laps
/// (a few metres) are not held to centimetres.
pub const LAP_LENGTH_SLACK: f64 = 2.0;

/// One lap of a route as planned.
#[derive(Clone, Debug, PartialEq)]
pub struct LapPlan {
    /// The route's name.
    pub route: String,
    /// Length of the planned lap, in metres.
    pub length: f64,
    /// The planned lap as a polyline, `[x, y]` in metres.
    pub path: Vec<[f64; 2]>,
    /// The points to pass in order, `[x, y]` in metres, with their distance
    /// along the lap in metres; empty for a waypoint route (its follower
    /// visits the waypoints in order itself).
    pub checkpoints: Vec<([f64; 2], f64)>,
}

impl LapPlan {
    /// The plan of a lap of `route` in `world` beginning at `time` seconds
    /// (doors as they are then).
    ///
    /// Errors: [`SimError::RouteNotTraceable`] with the tracer's reason.
    pub fn new(world: &World, route: &Route, time: f64) -> Result<Self, SimError> {
        let trace = if world.doors.iter().any(|d| !d.schedule.is_empty()) {
            let mut at = world.clone();
            for door in &mut at.doors {
                door.open = door.is_open_at(time);
                door.schedule.clear();
            }
            worlds::route::trace(&at, route)
        } else {
            worlds::route::trace(world, route)
        }
        .map_err(|reason| SimError::RouteNotTraceable {
            route: route.name().to_string(),
            reason,
        })?;
        let checkpoints = match route {
            Route::WallFollow { .. } => checkpoints(&trace.path, CHECKPOINT_SPACING),
            Route::Waypoints { .. } => Vec::new(),
        };
        Ok(Self {
            route: route.name().to_string(),
            length: trace.lap_length,
            path: trace.path,
            checkpoints,
        })
    }

    /// The longest a lap may grow before it is off plan, in metres.
    pub fn longest(&self) -> f64 {
        self.length * (1.0 + LAP_LENGTH_TOLERANCE) + LAP_LENGTH_SLACK
    }

    /// The shortest a closed lap may be, in metres.
    pub fn shortest(&self) -> f64 {
        (self.length * (1.0 - LAP_LENGTH_TOLERANCE) - LAP_LENGTH_SLACK).max(0.0)
    }
}

/// Points every `spacing` metres along `path` (from `spacing` on, stopping
/// short of the last `spacing`), each with its distance along the path.
fn checkpoints(path: &[[f64; 2]], spacing: f64) -> Vec<([f64; 2], f64)> {
    let total: f64 = path
        .windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum();
    let mut out = Vec::new();
    let mut along = 0.0;
    let mut next = spacing;
    for w in path.windows(2) {
        let (a, b) = (w[0], w[1]);
        let length = (b[0] - a[0]).hypot(b[1] - a[1]);
        while length > 0.0 && next <= along + length && next <= total - spacing {
            let t = (next - along) / length;
            out.push(([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])], next));
            next += spacing;
        }
        along += length;
    }
    out
}

/// The indices of the checkpoints of `plan` farther than twice `radius`
/// from `start`.
fn required(plan: &LapPlan, start: Pose2, radius: f64) -> Vec<usize> {
    let far = |p: [f64; 2]| (p[0] - start.x).hypot(p[1] - start.y) > 2.0 * radius;
    (0..plan.checkpoints.len())
        .filter(|&k| far(plan.checkpoints[k].0))
        .collect()
}

/// Counts laps against their plan (see the module docs for the rule).
#[derive(Clone, Debug)]
pub struct LapTracker {
    plan: LapPlan,
    start: Pose2,
    radius: f64,
    /// Laps closed so far.
    laps: u32,
    /// The checkpoints a lap must pass (indices into the plan's): those
    /// more than twice `radius` from the start (the rest are passed by
    /// closing at the start).
    required: Vec<usize>,
    /// Position in `required` of the first checkpoint passed in this lap,
    /// once one is.
    first: Option<usize>,
    /// Required checkpoints passed in this lap, in order from `first`.
    passed: usize,
    /// Total travel when the lap began, in metres.
    lap_start_travel: f64,
    left_start: bool,
    previous_distance: f64,
}

impl LapTracker {
    /// A tracker of laps of `plan` starting at `start`.
    pub fn new(plan: LapPlan, start: Pose2, config: &RobotConfig) -> Self {
        let radius = config.lap_radius;
        let required = required(&plan, start, radius);
        Self {
            plan,
            start,
            radius,
            laps: 0,
            required,
            first: None,
            passed: 0,
            lap_start_travel: 0.0,
            left_start: false,
            previous_distance: 0.0,
        }
    }

    /// The plan of the current lap.
    pub fn plan(&self) -> &LapPlan {
        &self.plan
    }

    /// Use `plan` from the next lap on (a replanned lap: doors changed).
    pub fn replan(&mut self, plan: LapPlan) {
        self.required = required(&plan, self.start, self.radius);
        self.plan = plan;
    }

    /// Update with the pose after a step, the total distance travelled
    /// (metres) and, for a waypoint route, whether its follower just
    /// reached the first waypoint again. `Ok(Some(length))` when this step
    /// closed a lap of `length` metres.
    ///
    /// Errors: [`SimError::LapOffPlan`] once the lap is longer than
    /// [`LapPlan::longest`]; [`SimError::LapTooShort`] when it closes
    /// shorter than [`LapPlan::shortest`].
    pub fn update(
        &mut self,
        pose: Pose2,
        travelled: f64,
        waypoints_closed: Option<bool>,
    ) -> Result<Option<f64>, SimError> {
        let lap_travel = travelled - self.lap_start_travel;
        let n = self.required.len();
        let checkpoints = &self.plan.checkpoints;
        let near = |k: usize| {
            let point = checkpoints[k].0;
            (point[0] - pose.x).hypot(point[1] - pose.y) <= self.radius
        };
        let d = pose.distance_to(&self.start);
        if d > 2.0 * self.radius {
            self.left_start = true;
        }
        // The lap's first checkpoint: the lowest-numbered one near the robot.
        if self.first.is_none() {
            self.first = self.required.iter().position(|&k| near(k));
            self.passed = usize::from(self.first.is_some());
        }
        while let Some(first) = self.first
            && self.passed < n
            && near(self.required[(first + self.passed) % n])
        {
            self.passed += 1;
        }
        let closing = match waypoints_closed {
            Some(closed) => closed,
            None => {
                let heading_ok =
                    wrap_angle(pose.heading - self.start.heading).abs() <= 60f64.to_radians();
                let covered = self.passed == n;
                covered
                    && self.left_start
                    && d <= self.radius
                    && heading_ok
                    && d > self.previous_distance
            }
        };
        self.previous_distance = d;
        if closing {
            if lap_travel < self.plan.shortest() {
                return Err(SimError::LapTooShort {
                    route: self.plan.route.clone(),
                    lap: self.laps + 1,
                    driven: lap_travel,
                    planned: self.plan.length,
                    shortest: self.plan.shortest(),
                });
            }
            self.laps += 1;
            self.first = None;
            self.passed = 0;
            self.lap_start_travel = travelled;
            self.left_start = false;
            return Ok(Some(lap_travel));
        }
        if lap_travel > self.plan.longest() {
            let next = (self.passed < n).then(|| {
                let k = self.required[(self.first.unwrap_or(0) + self.passed) % n];
                let (at, along) = self.plan.checkpoints[k];
                (k, at, along)
            });
            return Err(SimError::LapOffPlan(Box::new(OffPlan {
                route: self.plan.route.clone(),
                lap: self.laps + 1,
                driven: lap_travel,
                planned: self.plan.length,
                longest: self.plan.longest(),
                passed: self.passed,
                checkpoints: n,
                next,
                start: [self.start.x, self.start.y],
                robot: [pose.x, pose.y],
            })));
        }
        Ok(None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A plan round a 4 x 2 m rectangle (12 m), starting at the origin.
    fn rectangle_plan() -> LapPlan {
        let path = vec![[0.0, 0.0], [4.0, 0.0], [4.0, 2.0], [0.0, 2.0], [0.0, 0.0]];
        LapPlan {
            route: "r".into(),
            length: 12.0,
            checkpoints: checkpoints(&path, 1.0),
            path,
        }
    }

    #[test]
    fn checkpoints_every_metre_by_hand() {
        let plan = rectangle_plan();
        // 1 .. 11 m along the 12 m lap: 11 checkpoints; at 5 m the point is
        // 1 m up the east side, at 7 m 1 m west of the north-east corner.
        assert_eq!(plan.checkpoints.len(), 11);
        assert_eq!(plan.checkpoints[0], ([1.0, 0.0], 1.0));
        assert_eq!(plan.checkpoints[4], ([4.0, 1.0], 5.0));
        assert_eq!(plan.checkpoints[6], ([3.0, 2.0], 7.0));
        assert_eq!(plan.checkpoints[10], ([0.0, 1.0], 11.0));
    }

    /// Drive `points` (poses heading along each leg) through `tracker` in
    /// steps of 1 cm, starting with `travelled`; the lap lengths closed.
    fn drive(
        tracker: &mut LapTracker,
        points: &[[f64; 2]],
        travelled: &mut f64,
    ) -> Result<Vec<f64>, SimError> {
        let mut closed = Vec::new();
        for w in points.windows(2) {
            let (a, b) = (w[0], w[1]);
            let length = (b[0] - a[0]).hypot(b[1] - a[1]);
            let heading = (b[1] - a[1]).atan2(b[0] - a[0]);
            let steps = (length / 0.01).round() as usize;
            for k in 1..=steps {
                let t = k as f64 / steps as f64;
                let pose = Pose2::new(a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), heading);
                *travelled += length / steps as f64;
                if let Some(lap) = tracker.update(pose, *travelled, None)? {
                    closed.push(lap);
                }
            }
        }
        Ok(closed)
    }

    /// Laps closed along `points` by a fresh tracker of
    /// [`rectangle_plan`] starting at the origin heading east.
    fn round_rectangle(points: &[[f64; 2]]) -> Result<Vec<f64>, SimError> {
        let config = RobotConfig::default();
        let mut tracker = LapTracker::new(rectangle_plan(), Pose2::new(0.0, 0.0, 0.0), &config);
        drive(&mut tracker, points, &mut 0.0)
    }

    #[test]
    fn a_lap_closes_after_every_checkpoint_and_not_on_an_early_return() {
        let config = RobotConfig::default();
        // A 10 x 2 m rectangle: 24 m, 23 checkpoints, at most 30.8 m a lap.
        let path = vec![[0.0, 0.0], [10.0, 0.0], [10.0, 2.0], [0.0, 2.0], [0.0, 0.0]];
        let plan = LapPlan {
            route: "r".into(),
            length: 24.0,
            checkpoints: checkpoints(&path, 1.0),
            path,
        };
        assert_eq!(plan.checkpoints.len(), 23);
        let mut tracker = LapTracker::new(plan, Pose2::new(0.0, 0.0, 0.0), &config);
        let mut travelled = 0.0;
        // Out 2 m east and back round a loop that passes the start heading
        // east again (as a robot that went into a room next to the start
        // and came out): 6.2 m, far enough from the start and heading right,
        // but checkpoints 3 .. 23 are not passed: no lap.
        let early = drive(
            &mut tracker,
            &[
                [0.0, 0.0],
                [2.0, 0.0],
                [2.0, 0.5],
                [-0.6, 0.5],
                [-0.6, 0.0],
                [0.0, 0.0],
            ],
            &mut travelled,
        )
        .unwrap();
        assert_eq!(early, Vec::<f64>::new());
        // Then the whole rectangle: it closes one step past the start.
        let laps = drive(
            &mut tracker,
            &[
                [0.0, 0.0],
                [10.0, 0.0],
                [10.0, 2.0],
                [0.0, 2.0],
                [0.0, 0.0],
                [0.5, 0.0],
            ],
            &mut travelled,
        )
        .unwrap();
        // 6.2 (the excursion) + 24 + 0.01 (the step past the start).
        assert_eq!(laps.len(), 1, "{laps:?}");
        assert!((laps[0] - 30.21).abs() < 0.02, "{laps:?}");
    }

    #[test]
    fn a_lap_may_begin_at_any_checkpoint_and_go_round_in_order() {
        // First 1 m north to the last checkpoint (0, 1) and back (not yet
        // away from the start: nothing counts), then round: one lap of
        // 1 + 1 + 12 + 0.01 m.
        let laps = round_rectangle(&[
            [0.0, 0.0],
            [0.0, 1.0],
            [0.0, 0.0],
            [4.0, 0.0],
            [4.0, 2.0],
            [0.0, 2.0],
            [0.0, 0.0],
            [0.5, 0.0],
        ])
        .unwrap();
        assert_eq!(laps.len(), 1, "{laps:?}");
        assert!((laps[0] - 14.01).abs() < 0.02, "{laps:?}");
        // Going round the other way passes them out of order: no lap.
        let laps = round_rectangle(&[
            [0.0, 0.0],
            [0.0, 2.0],
            [4.0, 2.0],
            [4.0, 0.0],
            [0.0, 0.0],
            [0.0, 0.5],
        ])
        .unwrap();
        assert_eq!(laps, Vec::<f64>::new());
    }

    #[test]
    fn a_lap_far_longer_than_planned_names_the_checkpoint_missed() {
        // Along the south side to (4, 0), then back and forth there: the
        // checkpoint 1 m up the east side (5 m along) is never reached.
        // 12 x 1.2 + 2 = 16.4 m is the longest a lap may be.
        let error = round_rectangle(&[
            [0.0, 0.0],
            [4.0, 0.0],
            [2.0, 0.0],
            [4.0, 0.0],
            [2.0, 0.0],
            [4.0, 0.0],
            [2.0, 0.0],
            [4.0, 0.0],
            [2.0, 0.0],
            [4.0, 0.0],
        ])
        .unwrap_err();
        match error {
            SimError::LapOffPlan(off) => {
                let OffPlan {
                    lap,
                    driven,
                    passed,
                    next,
                    ..
                } = *off;
                assert_eq!(lap, 1);
                assert!(driven > 16.4 && driven < 16.42, "{driven}");
                // Those at 2, 3 and 4 m passed (the last at the corner; the
                // one at 1 m, like the one at 11 m, is within 1.5 m of the
                // start, and closing there passes it).
                assert_eq!(passed, 3);
                assert_eq!(next, Some((4, [4.0, 1.0], 5.0)));
            }
            other => panic!("{other}"),
        }
        let message = SimError::LapOffPlan(Box::new(OffPlan {
            route: "r".into(),
            lap: 1,
            driven: 16.41,
            planned: 12.0,
            longest: 16.4,
            passed: 3,
            checkpoints: 9,
            next: Some((4, [4.0, 1.0], 5.0)),
            start: [0.0, 0.0],
            robot: [4.0, 0.0],
        }))
        .to_string();
        for part in [
            "lap 1",
            "16.4 m",
            "12.0 m",
            "3 of the lap's 9",
            "checkpoint 5 at [4.000, 1.000]",
            "5.0 m along",
        ] {
            assert!(message.contains(part), "{message:?} lacks {part:?}");
        }
    }
}
