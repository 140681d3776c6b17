//! The recording loop: drive the robot through the physics scene, stop (or
//! tick) to take frames, sense every frame and hand it on.
//!
//! [`record`] runs in two overlapping phases:
//! 1. **Driving**, sequential ([`Drive`]): the physics scene steps at
//!    [`RobotConfig::dt`]; each step the world's state
//!    ([`WorldState::at`]) moves doors and people, the controller steers
//!    from the robot's range readings and gives way to people
//!    ([`crate::robot`], "People"), odometry integrates the true motion
//!    with its drift, the robot's motion and steering ranges carry the
//!    lap-to-lap variation ([`crate::robot`], "Lap-to-lap variation"), and
//!    a stop is taken every
//!    [`FrameSchedule::StopAndScan::spacing`] metres of travel (Duckett &
//!    Nehmzow, section "Experiments": "stopping the wall-following robot
//!    every 0.50 m") or every `1 / hz` seconds ([`FrameSchedule::FixedRate`],
//!    Ulrich & Nourbakhsh section 3: "a rate of 1 Hz"). Laps are counted
//!    against the route's plan ([`crate::lap`]): a lap closes only once the
//!    robot has covered its route, and a lap far longer or shorter than
//!    planned is an error.
//! 2. **Sensing** ([`BackgroundSensing`]): each stop's sensors are captured
//!    on another core while the robot drives on, with a seed derived from
//!    the run seed and the frame index only, so the result is the same bits
//!    on any number of threads; what is left when the drive ends is sensed
//!    on every core. Frames go to a [`FrameSink`] in order as soon as they
//!    are sensed: [`simulate`] keeps them in a [`Recording`];
//!    [`crate::dataset::DatasetWriter`] streams them to disk, so memory
//!    stays flat however many laps a run drives.
//!
//! Every run has a budget, fixed before it starts ([`Budget`]): simulated
//! time and physics steps enough for its laps at their longest allowed
//! length at cruising speed, twice over, plus the pauses at the stops and a
//! minute; a run that would need more than [`MAX_RUN_STEPS`] steps is
//! refused before it starts. [`drive`] runs the driving alone (no sensors):
//! what `placebench world check` and the world generators use to show that
//! a route can be driven.

use crate::lap::{LapPlan, LapTracker};
use crate::robot::{
    Command, MotionNoise, RobotConfig, WallFollower, WaypointFollower, give_way,
    travel_before_person,
};
use crate::scene::Scene;
use crate::sensors::background::{BackgroundSensing, Job, Sensed};
use crate::sensors::{Captured, Donut, OdometryModel, SensorConfig, SensorSuite};
use crate::{SimError, WorldState};
use observations::{Frame, GroundTruth, Locations, Observation, Pose2};
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use std::sync::Arc;
use worlds::{Route, Shape, ValidPlan, World};

/// When frames are taken.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum FrameSchedule {
    /// Stop every `spacing` metres of travel and stand still for `pause`
    /// seconds while the sensors scan (Duckett & Nehmzow's robot stopped
    /// every 0.5 m to turn its sonar turret).
    StopAndScan {
        /// Travel between stops, in metres (default 0.5).
        #[schemars(range(min = 0.05, max = 100.0))]
        spacing: f64,
        /// Time stood still at each stop, in seconds (default 1.0; the paper
        /// gives no figure: a choice).
        #[schemars(range(min = 0.0, max = 60.0))]
        pause: f64,
    },
    /// Take a frame every `1 / hz` seconds without stopping (Ulrich &
    /// Nourbakhsh captured at 1 Hz).
    FixedRate {
        /// Frames per second (default 1.0; at most one a physics step is taken).
        #[schemars(range(min = 0.01, max = 100.0))]
        hz: f64,
    },
}

impl Default for FrameSchedule {
    fn default() -> Self {
        FrameSchedule::StopAndScan {
            spacing: 0.5,
            pause: 1.0,
        }
    }
}

/// Everything a run depends on besides the world. `Default`: stop-and-scan
/// every 0.5 m, the default sensors, seed 0, the route's own laps, the
/// world's first route, a Nomad 200-like robot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct SimConfig {
    /// When frames are taken.
    pub frames: FrameSchedule,
    /// The sensors and their faults.
    pub sensors: SensorConfig,
    /// The seed every random choice of the run flows from.
    #[schemars(range(min = 0, max = u64::MAX))]
    pub seed: u64,
    /// Laps to drive; `None` takes the route's own count.
    #[schemars(range(min = 1, max = worlds::ranges::MAX_LAPS))]
    pub laps: Option<u32>,
    /// The route's name; `None` takes the world's first route.
    pub route: Option<String>,
    /// The robot's body, speed and controller.
    pub robot: RobotConfig,
}

/// Which phase a progress report is from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// Driving: `done` is metres travelled, `total` the planned length of
    /// the run's laps in metres (a lap may be up to
    /// [`crate::lap::LAP_LENGTH_TOLERANCE`] longer, so `done` may pass it).
    Driving,
    /// Sensing what is left when the drive ends: `done` and `total` are
    /// frames; `done` reaches `total`.
    Sensing,
}

/// A progress report from [`simulate`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Progress {
    /// The phase.
    pub stage: Stage,
    /// Work done, in the stage's unit.
    pub done: u64,
    /// Work expected, in the stage's unit (an estimate while driving).
    pub total: u64,
}

/// What a frame carries besides the [`observations::Frame`].
#[derive(Clone, Debug, PartialEq)]
pub struct FrameExtras {
    /// The room the true position lies in; `None` when outside every room polygon.
    pub room: Option<String>,
    /// The location-grid cell `(column, row)` of the true position.
    pub cell: (i64, i64),
    /// Laps finished before this frame (0 during the first lap).
    pub lap: u32,
    /// The catadioptric donut image, when the camera made one.
    pub donut: Option<Donut>,
}

/// A recorded run: frames with ground truth, their extras, and what made them.
///
/// `truth.location` of each frame indexes [`Recording::locations`]: the
/// world's rooms in file order; a frame outside every room polygon (for
/// instance in a doorway) takes the room whose boundary is nearest.
#[derive(Clone, Debug, PartialEq)]
pub struct Recording {
    /// The world, when known (a real robot's dataset may have none).
    pub world: Option<World>,
    /// The configuration, when known.
    pub config: Option<SimConfig>,
    /// The route's name.
    pub route: String,
    /// The frames, in the order taken.
    pub frames: Vec<Frame>,
    /// One entry per frame.
    pub extras: Vec<FrameExtras>,
    /// The location names `truth.location` indexes, and which are adjacent.
    pub locations: Locations,
}

impl Recording {
    /// Whether every frame has a true position. A dataset labelled with
    /// rooms only (its `frames.csv` has no `x`, `y` columns) loads with NaN
    /// positions; it can be scored on rooms, not on cells.
    pub fn has_positions(&self) -> bool {
        self.frames
            .iter()
            .all(|f| f.truth.pose.x.is_finite() && f.truth.pose.y.is_finite())
    }

    /// The true positions of the frames, `[x, y]` in metres, in order: the
    /// stops to mark over a plan, and (joined) the driven path
    /// (`worlds::render::RenderOptions { path, stops, .. }`).
    pub fn stops(&self) -> Vec<[f64; 2]> {
        self.frames
            .iter()
            .map(|f| [f.truth.pose.x, f.truth.pose.y])
            .collect()
    }
}

/// A stop taken while driving, before sensing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stop {
    /// Simulated time, in seconds.
    pub time: f64,
    /// The true pose (metres, radians).
    pub pose: Pose2,
    /// The odometry's pose estimate (metres, radians).
    pub odometry: Pose2,
    /// Distance travelled since the start, in metres.
    pub travelled: f64,
    /// Laps finished before the stop.
    pub lap: u32,
}

/// A 64-bit mix (SplitMix64's finaliser): derives independent seeds from
/// the run seed, so frame `i`'s noise depends on `(seed, i)` alone.
pub fn mix_seed(seed: u64, stream: u64) -> u64 {
    let mut z = seed ^ stream.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of frame `index`'s sensor noise.
pub fn frame_seed(seed: u64, index: usize) -> u64 {
    mix_seed(seed, 1 + index as u64)
}

/// The seed of the odometry model's noise.
pub fn odometry_seed(seed: u64) -> u64 {
    mix_seed(seed ^ 0x0D0_3E7E, 0)
}

/// The seed of the robot's lap-to-lap variation ([`MotionNoise`]).
pub fn motion_seed(seed: u64) -> u64 {
    mix_seed(seed ^ 0x4D07_10E5, 0)
}

// The plan geometry is the worlds crate's: one implementation for the
// validator, the renderer and the simulator.
pub use worlds::geometry::{distance_to_polygon_boundary as distance_to_polygon, point_in_polygon};
pub use worlds::topology::room_at;

/// The room containing `p`, else the room whose boundary is nearest; `None`
/// only when the world has no rooms.
pub fn nearest_room(world: &World, p: [f64; 2]) -> Option<usize> {
    room_at(world, p).or_else(|| {
        world
            .rooms
            .iter()
            .enumerate()
            .map(|(i, r)| (i, distance_to_polygon(p, &r.polygon)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(i, _)| i)
    })
}

/// An estimate of one lap's length of a route, in metres: for waypoints the
/// closed polyline's length; for wall following the length of every wall
/// face (both sides of every wall segment) and furniture outline plus a
/// turn of radius `distance` round each of them: an upper bound for a
/// follower that visits each face at most once a lap.
pub fn route_length_estimate(world: &World, route: &Route) -> f64 {
    match route {
        Route::Waypoints { points, .. } => {
            let n = points.len();
            (0..n)
                .map(|i| {
                    let (a, b) = (points[i], points[(i + 1) % n]);
                    (b[0] - a[0]).hypot(b[1] - a[1])
                })
                .sum()
        }
        Route::WallFollow { distance, .. } => {
            let walls: f64 = world
                .walls
                .iter()
                .map(|w| {
                    let mut pts = w.points.clone();
                    if w.closed && pts.len() > 2 {
                        pts.push(pts[0]);
                    }
                    pts.windows(2)
                        .map(|s| 2.0 * (s[1][0] - s[0][0]).hypot(s[1][1] - s[0][1]))
                        .sum::<f64>()
                        + std::f64::consts::TAU * distance * pts.len() as f64
                })
                .sum();
            let furniture: f64 = world
                .furniture
                .iter()
                .map(|f| match &f.shape {
                    Shape::Box { size, .. } => 2.0 * (size[0] + size[1]),
                    Shape::Cylinder { radius, .. } => std::f64::consts::TAU * radius,
                } + std::f64::consts::TAU * distance)
                .sum();
            (walls + furniture).max(1.0)
        }
    }
}

fn check_schedule(schedule: &FrameSchedule) -> Result<(), SimError> {
    let bad = |field: &str, value: f64, expected: &'static str| {
        Err(SimError::InvalidParameter {
            field: field.into(),
            value,
            expected,
        })
    };
    match *schedule {
        FrameSchedule::StopAndScan { spacing, pause } => {
            if !(spacing.is_finite() && spacing > 0.0) {
                return bad("frames.spacing", spacing, "a finite distance > 0 m");
            }
            if !(pause.is_finite() && pause >= 0.0) {
                return bad("frames.pause", pause, "a finite time >= 0 s");
            }
        }
        FrameSchedule::FixedRate { hz } => {
            if !(hz.is_finite() && hz > 0.0) {
                return bad("frames.hz", hz, "a finite rate > 0 Hz");
            }
        }
    }
    Ok(())
}

/// Refuse a waypoint route with a leg (the list closing back to its first
/// point) through the leaf of a door closed at time 0: the robot would stop
/// at the door and the run would fail as stuck.
fn check_legs_past_doors(world: &World, route: &str, points: &[[f64; 2]]) -> Result<(), SimError> {
    let leaves: Vec<_> = worlds::route::obstacles_at_start(world)
        .into_iter()
        .filter(|o| matches!(o.owner, worlds::Entity::Door(_)))
        .collect();
    let n = points.len();
    for leg in 0..n {
        let (from, to) = (points[leg], points[(leg + 1) % n]);
        for o in &leaves {
            if worlds::geometry::segment_distance(from, to, o.a, o.b) < o.radius - 1e-9 {
                let worlds::Entity::Door(door) = &o.owner else {
                    continue;
                };
                return Err(SimError::RouteThroughClosedDoor {
                    route: route.to_string(),
                    leg,
                    from,
                    to,
                    door: door.clone(),
                });
            }
        }
    }
    Ok(())
}

/// The route `config` asks for, from `world`.
///
/// Errors: [`SimError::NoRoutes`] when the world has none,
/// [`SimError::UnknownRoute`] when it has none by the name asked for.
pub fn select_route<'w>(world: &'w World, config: &SimConfig) -> Result<&'w Route, SimError> {
    if world.routes.is_empty() {
        return Err(SimError::NoRoutes {
            world: world.name.clone(),
        });
    }
    let Some(name) = &config.route else {
        return Ok(&world.routes[0]);
    };
    world
        .routes
        .iter()
        .find(|r| r.name() == name)
        .ok_or_else(|| SimError::UnknownRoute {
            world: world.name.clone(),
            route: name.clone(),
            available: world
                .routes
                .iter()
                .map(|r| format!("{:?}", r.name()))
                .collect::<Vec<_>>()
                .join(", "),
        })
}

/// The most physics steps any run may take (at about 30,000 steps a
/// second, half an hour of driving).
pub const MAX_RUN_STEPS: u64 = 50_000_000;

/// A run's budget, fixed before it starts: twice the time its laps take at
/// cruising speed at their longest allowed length
/// ([`crate::lap::LapPlan::longest`]), plus the pauses at the stops that
/// length implies, plus a minute.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Budget {
    /// Simulated time, in seconds.
    pub time: f64,
    /// Physics steps: `time / dt`, rounded up.
    pub steps: u64,
}

impl Budget {
    fn new(
        route: &Route,
        plan: &LapPlan,
        laps: u32,
        config: &SimConfig,
        dt: f64,
    ) -> Result<Self, SimError> {
        let longest = plan.longest() * f64::from(laps);
        let pauses = match config.frames {
            FrameSchedule::StopAndScan { spacing, pause } => {
                (longest / spacing + f64::from(laps) + 1.0) * pause
            }
            FrameSchedule::FixedRate { .. } => 0.0,
        };
        let time = 2.0 * longest / config.robot.speed + pauses + 60.0;
        let steps = (time / dt).ceil();
        if steps.is_nan() || steps > MAX_RUN_STEPS as f64 {
            return Err(SimError::RunTooLarge {
                route: route.name().to_string(),
                laps,
                lap_length: plan.length,
                steps: steps.min(u64::MAX as f64) as u64,
                dt,
                max: MAX_RUN_STEPS,
            });
        }
        Ok(Self {
            time,
            steps: steps as u64,
        })
    }
}

enum Controller {
    Wall(WallFollower),
    Waypoints(WaypointFollower),
}

/// What a drive did: its laps against their plan, its time and steps.
#[derive(Clone, Debug, PartialEq)]
pub struct DriveReport {
    /// The route's name.
    pub route: String,
    /// The planned length of a lap (the route's trace), in metres.
    pub planned: f64,
    /// The driven length of each lap, in metres.
    pub laps: Vec<f64>,
    /// Stops (frames) taken.
    pub stops: usize,
    /// Simulated time at the end, in seconds.
    pub time: f64,
    /// Physics steps taken.
    pub steps: u64,
    /// The run's budget.
    pub budget: Budget,
}

/// The driving of one run, a physics step at a time: the robot, its
/// controller, the laps against their plan, the stops, the budget.
pub struct Drive<'w> {
    /// The world's plan, validated once: the scene and the sensors build
    /// from it, and it holds the world.
    valid: ValidPlan<'w>,
    config: &'w SimConfig,
    route: &'w Route,
    laps: u32,
    controller: Controller,
    tracker: LapTracker,
    /// The lap-to-lap variation of the motion and the steering ranges.
    noise: MotionNoise,
    scene: Scene,
    dt: f64,
    budget: Budget,
    pose: Pose2,
    odometry: OdometryModel,
    odometry_pose: Pose2,
    travelled: f64,
    laps_done: u32,
    lap_lengths: Vec<f64>,
    pause_left: f64,
    next_stop: f64,
    check_time: f64,
    check_pos: Pose2,
    /// The person last seen in the robot's path and when, for a stuck
    /// robot's message.
    blocked_by: Option<(usize, f64)>,
    step: u64,
    stops: usize,
    people: Vec<([f64; 2], f64)>,
    /// The index in `world.people` of each of `people` (those present).
    people_ids: Vec<usize>,
    finished: bool,
}

impl<'w> Drive<'w> {
    /// Set up the drive of `world`'s route as `config` says: check the
    /// configuration, trace the route's plan, fix the budget, build the
    /// physics scene. Returns the drive and its first stop (at time 0).
    ///
    /// Errors: bad parameters, no such route, a world that does not
    /// validate ([`SimError::InvalidWorld`], checked once here and nowhere
    /// after), a route that cannot be traced, a run over
    /// [`MAX_RUN_STEPS`].
    pub fn new(world: &'w World, config: &'w SimConfig) -> Result<(Self, Stop), SimError> {
        // Every number within its range in the configuration's schema.
        crate::config::check(config)?;
        config.robot.validate()?;
        check_schedule(&config.frames)?;
        let route = select_route(world, config)?;
        // The one gate: everything below builds from a valid world's plan.
        let valid = world
            .valid_plan()
            .map_err(|errors| SimError::InvalidWorld(Box::new(errors)))?;
        let laps = config.laps.unwrap_or_else(|| route.laps());
        if !worlds::ranges::LAPS.contains(f64::from(laps)) {
            return Err(SimError::InvalidParameter {
                field: "laps".into(),
                value: f64::from(laps),
                expected: "1 ..= 100 laps",
            });
        }
        let robot = &config.robot;
        let start = match route {
            Route::WallFollow { start, .. } => Pose2::new(
                start.position[0],
                start.position[1],
                crate::robot::wrap_angle(start.heading_deg.to_radians()),
            ),
            Route::Waypoints { points, .. } => {
                let (a, b) = match points.as_slice() {
                    [a, b, ..] => (*a, *b),
                    _ => {
                        return Err(SimError::InvalidParameter {
                            field: format!("route {:?} waypoints count", route.name()),
                            value: points.len() as f64,
                            expected: "at least two waypoints",
                        });
                    }
                };
                Pose2::new(a[0], a[1], (b[1] - a[1]).atan2(b[0] - a[0]))
            }
        };
        if let Route::Waypoints { points, .. } = route {
            check_legs_past_doors(world, route.name(), points)?;
        }
        let controller = match route {
            Route::WallFollow { side, distance, .. } => {
                Controller::Wall(WallFollower::new(*side, *distance, robot)?)
            }
            Route::Waypoints { points, .. } => {
                Controller::Waypoints(WaypointFollower::new(points, robot)?)
            }
        };
        let plan = LapPlan::new(world, route, 0.0)?;
        // The robot is put down near the route's start; its laps are
        // tracked from the route's start all the same.
        let mut noise = MotionNoise::new(robot, motion_seed(config.seed));
        let mut scene = Scene::new(&valid, &robot.body, noise.start(start))?;
        scene.set_dt(robot.dt);
        if let Route::WallFollow { distance, .. } = route {
            // The follower passes by the doorways the plan's trace passes by.
            scene.bridge_doorways(&valid, *distance);
        }
        let dt = scene.dt();
        let budget = Budget::new(route, &plan, laps, config, dt)?;
        let tracker = LapTracker::new(plan, start, robot);
        let pose = scene.robot_pose();
        let odometry =
            OdometryModel::new(&config.sensors.odometry, pose, odometry_seed(config.seed));
        let first = Stop {
            time: 0.0,
            pose,
            odometry: pose,
            travelled: 0.0,
            lap: 0,
        };
        let drive = Self {
            valid,
            config,
            route,
            laps,
            controller,
            tracker,
            noise,
            scene,
            dt,
            budget,
            pose,
            odometry,
            odometry_pose: pose,
            travelled: 0.0,
            laps_done: 0,
            lap_lengths: Vec::new(),
            pause_left: match config.frames {
                FrameSchedule::StopAndScan { pause, .. } => pause,
                FrameSchedule::FixedRate { .. } => 0.0,
            },
            next_stop: match config.frames {
                FrameSchedule::StopAndScan { spacing, .. } => spacing,
                FrameSchedule::FixedRate { hz } => 1.0 / hz,
            },
            check_time: 0.0,
            check_pos: pose,
            blocked_by: None,
            step: 0,
            stops: 1,
            people: Vec::with_capacity(world.people.len()),
            people_ids: Vec::with_capacity(world.people.len()),
            finished: false,
        };
        Ok((drive, first))
    }

    /// The world's validated plan, the drive's scene was built from (and
    /// the sensors build from).
    pub fn valid_plan(&self) -> &ValidPlan<'w> {
        &self.valid
    }

    /// The route driven.
    pub fn route(&self) -> &'w Route {
        self.route
    }

    /// The laps the run drives.
    pub fn laps(&self) -> u32 {
        self.laps
    }

    /// The run's budget.
    pub fn budget(&self) -> Budget {
        self.budget
    }

    /// The planned length of the whole run, in metres.
    pub fn planned_length(&self) -> f64 {
        self.tracker.plan().length * f64::from(self.laps)
    }

    /// Metres travelled so far.
    pub fn travelled(&self) -> f64 {
        self.travelled
    }

    /// Whether the last lap has closed.
    pub fn finished(&self) -> bool {
        self.finished
    }

    /// One physics step; the stop taken, if one was.
    ///
    /// Errors: the robot stuck ([`SimError::RobotStuck`], with where and
    /// when), a lap off its plan ([`SimError::LapOffPlan`],
    /// [`SimError::LapTooShort`]), the budget spent
    /// ([`SimError::RunTooLong`]).
    pub fn step(&mut self) -> Result<Option<Stop>, SimError> {
        let (world, config, robot) = (self.valid.world(), self.config, &self.config.robot);
        let dt = self.dt;
        let time = self.step as f64 * dt;
        if self.step >= self.budget.steps {
            return Err(SimError::RunTooLong {
                route: self.route.name().to_string(),
                laps: self.laps,
                laps_done: self.laps_done,
                budget: self.budget.time,
                steps: self.budget.steps,
                dt,
                x: self.pose.x,
                y: self.pose.y,
            });
        }
        let state = WorldState::at(world, time);
        self.scene.apply_state(world, &state);
        self.people.clear();
        self.people_ids.clear();
        for (i, (&centre, person)) in state.people.iter().zip(&world.people).enumerate() {
            if state.people_present[i] {
                self.people.push((centre, person.radius));
                self.people_ids.push(i);
            }
        }
        let mut waypoints_closed = None;
        let command = match &mut self.controller {
            Controller::Wall(follower) => {
                let mut ranges = self.scene.ranges();
                self.noise.ranges(&mut ranges);
                follower.command(&ranges, self.scene.ahead_clearance(0.5))
            }
            Controller::Waypoints(follower) => {
                let (command, lap) = follower.command(self.pose);
                waypoints_closed = Some(lap);
                command
            }
        };
        let command = if self.pause_left > 0.0 {
            Command {
                speed: 0.0,
                turn_rate: 0.0,
            }
        } else {
            // Give way to anyone in the robot's path (robot module docs, "People").
            let pose = self.pose;
            let travel =
                travel_before_person(pose, robot.body.radius, &self.people, robot.person_margin);
            let speed = give_way(command.speed, travel, robot);
            if speed < command.speed {
                // Who: the person whose own travel limit is the least.
                let who = (0..self.people.len()).min_by(|&a, &b| {
                    let limit = |i: usize| {
                        travel_before_person(
                            pose,
                            robot.body.radius,
                            &self.people[i..=i],
                            robot.person_margin,
                        )
                    };
                    limit(a).total_cmp(&limit(b))
                });
                self.blocked_by = who.map(|i| (self.people_ids[i], time));
            }
            Command { speed, ..command }
        };
        // What the wheels make of the command (robot module docs,
        // "Lap-to-lap variation").
        let command = self.noise.motion(command);
        self.scene.drive(command.speed, command.turn_rate);
        self.scene.step();
        self.step += 1;
        let time = self.step as f64 * dt;
        if self.pause_left > 0.0 {
            self.pause_left -= dt;
        }
        let new_pose = self.scene.robot_pose();
        self.travelled += self.pose.distance_to(&new_pose);
        self.odometry_pose = self.odometry.step(self.pose, new_pose);
        self.pose = new_pose;
        let closed = match self
            .tracker
            .update(self.pose, self.travelled, waypoints_closed)?
        {
            Some(length) => {
                self.lap_lengths.push(length);
                self.laps_done += 1;
                if self.laps_done < self.laps && world.doors.iter().any(|d| !d.schedule.is_empty())
                {
                    self.tracker.replan(LapPlan::new(world, self.route, time)?);
                }
                true
            }
            None => false,
        };
        let take = match config.frames {
            FrameSchedule::StopAndScan { .. } => self.travelled >= self.next_stop,
            FrameSchedule::FixedRate { .. } => time >= self.next_stop - 1e-9,
        };
        let mut stop = None;
        if take || closed && self.laps_done == self.laps {
            if take {
                stop = Some(Stop {
                    time,
                    pose: self.pose,
                    odometry: self.odometry_pose,
                    travelled: self.travelled,
                    lap: self.laps_done.min(self.laps),
                });
                self.stops += 1;
            }
            match config.frames {
                FrameSchedule::StopAndScan { spacing, pause } => {
                    while self.next_stop <= self.travelled {
                        self.next_stop += spacing;
                    }
                    self.pause_left = pause;
                }
                FrameSchedule::FixedRate { hz } => {
                    while self.next_stop <= time + 1e-9 {
                        self.next_stop += 1.0 / hz;
                    }
                }
            }
        }
        if self.laps_done >= self.laps {
            self.finished = true;
            return Ok(stop);
        }
        if time - self.check_time >= robot.stuck_window {
            let moved = self.pose.distance_to(&self.check_pos);
            if moved < robot.stuck_distance {
                let blocked_by = self
                    .blocked_by
                    .filter(|&(_, when)| when >= self.check_time)
                    .map(|(i, _)| world.people[i].name.clone());
                return Err(SimError::RobotStuck {
                    x: self.pose.x,
                    y: self.pose.y,
                    time,
                    moved,
                    window: robot.stuck_window,
                    threshold: robot.stuck_distance,
                    blocked_by,
                });
            }
            self.check_time = time;
            self.check_pos = self.pose;
        }
        Ok(stop)
    }

    /// What the drive did so far.
    pub fn report(&self) -> DriveReport {
        DriveReport {
            route: self.route.name().to_string(),
            planned: self.tracker.plan().length,
            laps: self.lap_lengths.clone(),
            stops: self.stops,
            time: self.step as f64 * self.dt,
            steps: self.step,
            budget: self.budget,
        }
    }
}

/// Drive `world`'s route as `config` says, without sensing: the laps, their
/// lengths against the plan, the time and steps taken. Fails exactly where
/// [`simulate`] would (the sensors are never built, so a bad sensor
/// configuration is not noticed here). What `placebench world check` runs.
pub fn drive(world: &World, config: &SimConfig) -> Result<DriveReport, SimError> {
    let (mut drive, _) = Drive::new(world, config)?;
    while !drive.finished() {
        drive.step()?;
    }
    Ok(drive.report())
}

/// Where a run's frames go, in order, as soon as they are sensed.
pub trait FrameSink {
    /// Frames `first .. first + batch.len()` of the run, in order.
    fn frames(&mut self, first: usize, batch: Vec<(Frame, FrameExtras)>) -> Result<(), SimError>;
}

/// The most stops [`record`] lets wait for sensing before the robot waits
/// for it (about 0.3 MB a frame with the default sensors).
pub const MAX_IN_FLIGHT: usize = 8;

/// The frames of a run, kept in memory (what [`simulate`] returns).
#[derive(Default)]
struct Keep {
    frames: Vec<Frame>,
    extras: Vec<FrameExtras>,
}

impl FrameSink for Keep {
    fn frames(&mut self, _first: usize, batch: Vec<(Frame, FrameExtras)>) -> Result<(), SimError> {
        for (frame, extras) in batch {
            self.frames.push(frame);
            self.extras.push(extras);
        }
        Ok(())
    }
}

/// What a recorded run was, besides its frames.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSummary {
    /// The route's name.
    pub route: String,
    /// How many frames were handed to the sink.
    pub frames: usize,
    /// The location names the frames' `truth.location` index, and which are
    /// adjacent ([`room_locations`]).
    pub locations: Locations,
    /// The drive.
    pub drive: DriveReport,
}

/// Stops on their way to becoming frames: the stops not yet sensed, the
/// next index the sink expects, and the location transitions seen.
struct Frames<'a> {
    world: &'a World,
    /// The sensors, to develop rings with the camera's automatic controls.
    suite: Arc<SensorSuite>,
    /// The camera's automatic controls, as the frames so far left them.
    controls: Option<crate::sensors::CameraControls>,
    stops: std::collections::VecDeque<(usize, Stop)>,
    next: usize,
    previous_location: Option<usize>,
    adjacency: BTreeSet<(usize, usize)>,
}

impl Frames<'_> {
    /// Hand `sensed` (in index order, continuing from `next`) to `sink` as frames.
    fn emit(
        &mut self,
        sensed: Vec<(usize, Sensed)>,
        sink: &mut dyn FrameSink,
    ) -> Result<(), SimError> {
        if sensed.is_empty() {
            return Ok(());
        }
        let first = self.next;
        let mut batch = Vec::with_capacity(sensed.len());
        for (index, (mut captured, raw)) in sensed {
            let (stop_index, stop) = self
                .stops
                .pop_front()
                .expect("every sensed frame was a stop taken");
            assert_eq!(
                (index, stop_index),
                (self.next, self.next),
                "frames are sensed in order"
            );
            self.next += 1;
            // Frames arrive in order: the camera's controls follow the run.
            if let (Some(raw), Some(controls)) = (raw, self.controls.as_mut()) {
                self.suite.develop(&mut captured, &raw, controls, stop.time);
            }
            let (frame, extras) = frame_of(self.world, &stop, captured);
            let location = frame.truth.location;
            if let Some(before) = self.previous_location
                && before != location
            {
                self.adjacency
                    .insert((before.min(location), before.max(location)));
            }
            self.previous_location = Some(location);
            batch.push((frame, extras));
        }
        sink.frames(first, batch)
    }
}

/// The frame of a stop and what was sensed there.
fn frame_of(world: &World, stop: &Stop, sensed: Captured) -> (Frame, FrameExtras) {
    let p = [stop.pose.x, stop.pose.y];
    let frame = Frame {
        observation: Observation {
            time: stop.time,
            odometry: stop.odometry,
            compass: sensed.compass,
            ring: sensed.ring,
            sonar: sensed.sonar,
            laser: sensed.laser,
        },
        truth: GroundTruth {
            pose: stop.pose,
            location: nearest_room(world, p).unwrap_or(0),
            travelled: stop.travelled,
        },
    };
    let extras = FrameExtras {
        room: room_at(world, p).map(|i| world.rooms[i].name.clone()),
        cell: world.grid.cell_of(p),
        lap: stop.lap,
        donut: sensed.donut,
    };
    (frame, extras)
}

/// Drive `world`'s route as `config` says, sense every stop and hand the
/// frames to `sink` in order while the robot drives on (memory does not
/// grow with the length of the run: at most 256 sensed frames are held at
/// once, besides the queue of stops still to sense, a few dozen bytes
/// each).
///
/// `progress` is called now and then from the calling thread.
///
/// Errors: an unknown route, bad parameters, a route that cannot be
/// traced, a world the scene or the sensors cannot be built from, the
/// robot stuck ([`SimError::RobotStuck`], with where and when), a lap off
/// its plan ([`SimError::LapOffPlan`], [`SimError::LapTooShort`]), a run
/// past its budget ([`SimError::RunTooLong`], [`Budget`]), or the sink's
/// own error.
pub fn record(
    world: &World,
    config: &SimConfig,
    progress: &dyn Fn(Progress),
    sink: &mut dyn FrameSink,
) -> Result<RunSummary, SimError> {
    let (mut drive, first) = Drive::new(world, config)?;
    // Build the sensors first: a bad sensor configuration fails before the drive.
    let suite = SensorSuite::new(drive.valid_plan(), &config.sensors)?;
    // Stops are sensed on another core while the robot drives on.
    let controls = suite.camera_controls();
    let suite = Arc::new(suite);
    let sensing = BackgroundSensing::start(suite.clone(), Arc::new(world.clone()));
    let mut frames = Frames {
        world,
        suite,
        controls,
        stops: Default::default(),
        next: 0,
        previous_location: None,
        adjacency: BTreeSet::new(),
    };
    let mut taken = 0usize;
    let mut take = |stop: Stop, frames: &mut Frames| {
        sensing.push(Job {
            index: taken,
            time: stop.time,
            pose: stop.pose,
            seed: frame_seed(config.seed, taken),
        });
        frames.stops.push_back((taken, stop));
        taken += 1;
    };
    take(first, &mut frames);
    let total_m = drive.planned_length().ceil() as u64;
    let mut last_report = 0u64;
    while !drive.finished() {
        if let Some(stop) = drive.step()? {
            take(stop, &mut frames);
            frames.emit(sensing.take_sensed(), sink)?;
            // The robot waits while more than a few stops wait for sensing:
            // memory stays flat whatever the run's length and the load.
            while frames.stops.len() > MAX_IN_FLIGHT {
                let sensed = sensing.wait_sensed();
                if sensed.is_empty() {
                    break;
                }
                frames.emit(sensed, sink)?;
            }
        }
        let done = drive.travelled() as u64;
        if done > last_report {
            last_report = done;
            progress(Progress {
                stage: Stage::Driving,
                done,
                total: total_m,
            });
        }
    }
    // What is left of the sensing, on every core.
    let total = taken as u64;
    let already = frames.next;
    sensing.finish_each(
        |sensed| frames.emit(sensed, sink),
        |done| {
            progress(Progress {
                stage: Stage::Sensing,
                done: (already + done) as u64,
                total,
            })
        },
    )?;
    let names = world.rooms.iter().map(|r| r.name.clone()).collect();
    Ok(RunSummary {
        route: drive.route().name().to_string(),
        frames: frames.next,
        locations: Locations {
            names,
            adjacency: frames.adjacency.into_iter().collect(),
        },
        drive: drive.report(),
    })
}

/// Drive `world`'s route as `config` says and record every frame in memory.
///
/// `progress` is called now and then from the calling thread. Errors as
/// [`record`]'s.
pub fn simulate(
    world: &World,
    config: &SimConfig,
    progress: &dyn Fn(Progress),
) -> Result<Recording, SimError> {
    let mut keep = Keep::default();
    let summary = record(world, config, progress, &mut keep)?;
    Ok(Recording {
        world: Some(world.clone()),
        config: Some(config.clone()),
        route: summary.route,
        frames: keep.frames,
        extras: keep.extras,
        locations: summary.locations,
    })
}

/// The world's rooms as locations; two rooms are adjacent when consecutive
/// frames lie in them (the transitions the robot drove).
pub fn room_locations(world: &World, frames: &[Frame]) -> Locations {
    let names = world.rooms.iter().map(|r| r.name.clone()).collect();
    let mut adjacency: Vec<(usize, usize)> = frames
        .windows(2)
        .map(|w| (w[0].truth.location, w[1].truth.location))
        .filter(|(a, b)| a != b)
        .map(|(a, b)| (a.min(b), a.max(b)))
        .collect();
    adjacency.sort_unstable();
    adjacency.dedup();
    Locations { names, adjacency }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn point_in_polygon_on_a_square() {
        let square = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];
        assert!(point_in_polygon([1.0, 1.0], &square));
        assert!(!point_in_polygon([3.0, 1.0], &square));
        // (1, 3) is 1 m above the top edge.
        assert!((distance_to_polygon([1.0, 3.0], &square) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn seeds_differ_by_frame_and_by_run() {
        assert_ne!(frame_seed(7, 0), frame_seed(7, 1));
        assert_ne!(frame_seed(7, 0), frame_seed(8, 0));
        // SplitMix64 of 0 with stream 0 is its well-known first output for state 0:
        // z = 0x9E3779B97F4A7C15 mixed = 0xE220A8397B1DCDAF.
        assert_eq!(mix_seed(0, 0), 0xE220_A839_7B1D_CDAF);
    }

    #[test]
    fn waypoint_estimate_is_the_closed_length() {
        let world: World = toml::from_str(r#"name = "w""#).unwrap();
        // A 3 x 4 rectangle: 14 m round.
        let route = Route::Waypoints {
            name: "r".into(),
            points: vec![[0.0, 0.0], [3.0, 0.0], [3.0, 4.0], [0.0, 4.0]],
            laps: 1,
        };
        assert!((route_length_estimate(&world, &route) - 14.0).abs() < 1e-12);
    }
}
