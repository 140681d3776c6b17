//! The simulator's error type, shared by every module of the crate.

use thiserror::Error;
use worlds::ranges::Num;

/// A point written as `[x, y]` with millimetre precision.
struct P([f64; 2]);

impl std::fmt::Display for P {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "[{:.3}, {:.3}]", self.0[0], self.0[1])
    }
}

/// Everything that can go wrong while turning a world into a scene, sensing
/// it or perturbing it. Each variant carries the offending value and the
/// entity (or configuration field) it came from.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SimError {
    /// The world does not validate ([`worlds::World::valid_plan`]): every
    /// problem, each naming its entity and value. A drive validates its
    /// world once, before it builds anything from it.
    #[error("{0}")]
    InvalidWorld(Box<worlds::ValidationErrors>),
    /// A geometric quantity of an entity is not finite or out of range.
    #[error("{entity}: {quantity} = {} is invalid ({expected})", Num(*value))]
    InvalidGeometry {
        /// The entity, e.g. `wall 2` or `furniture "sofa"`.
        entity: String,
        /// Which quantity, e.g. `thickness`.
        quantity: &'static str,
        /// The offending value.
        value: f64,
        /// What was expected, e.g. `a finite number > 0`.
        expected: &'static str,
    },
    /// A sensor configuration value is out of range.
    #[error("sensor configuration {field} = {} is invalid ({expected})", Num(*value))]
    InvalidConfig {
        /// The field's path, e.g. `camera.width`.
        field: &'static str,
        /// The offending value.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    /// A perturbation names an entity the world does not have.
    #[error("perturbation {perturbation} names {kind} {name:?}, which the world does not have")]
    UnknownEntity {
        /// Which perturbation, e.g. `light_level`.
        perturbation: &'static str,
        /// The kind of entity, e.g. `light`.
        kind: &'static str,
        /// The name given.
        name: String,
    },
    /// A perturbation changes a sensor that is switched off.
    #[error("perturbation {perturbation} changes the {sensor}, which is switched off")]
    SensorOff {
        /// Which perturbation.
        perturbation: &'static str,
        /// Which sensor.
        sensor: &'static str,
    },
    /// A perturbation's parameter is out of range.
    #[error("perturbation {perturbation}: {field} = {} is invalid ({expected})", Num(*value))]
    InvalidPerturbation {
        /// Which perturbation.
        perturbation: &'static str,
        /// Which parameter.
        field: &'static str,
        /// The offending value.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    /// The robot made no progress for too long.
    #[error(
        "the robot is stuck at [{x:.3}, {y:.3}] m at t = {time:.2} s: it moved {moved:.3} m in the last {window} s, less than robot.stuck_distance = {threshold} m{}",
        blocked_by.as_ref().map(|p| format!(" (person {p:?} stood in its way)")).unwrap_or_default()
    )]
    RobotStuck {
        /// Where it was, x in metres.
        x: f64,
        /// Where it was, y in metres.
        y: f64,
        /// Simulated time, in seconds.
        time: f64,
        /// How far it moved during the window, in metres.
        moved: f64,
        /// The window, in seconds (`robot.stuck_window`).
        window: f64,
        /// The least it had to move in the window, in metres (`robot.stuck_distance`).
        threshold: f64,
        /// The person who stopped it, when one stood in its path during the
        /// window and it gave way.
        blocked_by: Option<String>,
    },
    /// The run used up its budget of simulated time before finishing its laps.
    #[error(
        "route {route:?} did not finish {laps} lap(s) within its budget of {budget:.0} s of simulated time ({steps} steps of {dt} s; robot at [{x:.3}, {y:.3}] m, {laps_done} lap(s) done)"
    )]
    RunTooLong {
        /// The route's name.
        route: String,
        /// Laps asked for.
        laps: u32,
        /// Laps finished.
        laps_done: u32,
        /// The budget, in seconds of simulated time.
        budget: f64,
        /// The budget in physics steps.
        steps: u64,
        /// The step, in seconds.
        dt: f64,
        /// Where the robot was, x in metres.
        x: f64,
        /// Where the robot was, y in metres.
        y: f64,
    },
    /// A run whose budget would exceed the most any run may take.
    #[error(
        "route {route:?}: {laps} lap(s) of {lap_length:.1} m would need a budget of up to {steps} physics steps of {dt} s, more than the {max} a run may take (fewer laps, or a larger robot.dt)"
    )]
    RunTooLarge {
        /// The route's name.
        route: String,
        /// Laps asked for.
        laps: u32,
        /// The planned length of a lap, in metres.
        lap_length: f64,
        /// The budget the run would need, in steps.
        steps: u64,
        /// The step, in seconds.
        dt: f64,
        /// The most steps a run may take.
        max: u64,
    },
    /// A lap grew far longer than planned: the robot has left its route.
    #[error(transparent)]
    LapOffPlan(Box<OffPlan>),
    /// A lap closed far shorter than planned.
    #[error(
        "route {route:?}: lap {lap} closed after {driven:.1} m, less than the {shortest:.1} m a lap planned at {planned:.1} m must be"
    )]
    LapTooShort {
        /// The route's name.
        route: String,
        /// The lap, counting from 1.
        lap: u32,
        /// Its length, in metres.
        driven: f64,
        /// The planned length, in metres.
        planned: f64,
        /// The shortest it may be, in metres.
        shortest: f64,
    },
    /// A route that cannot be traced in the plan (the same check as
    /// validation's: the message is the same).
    #[error("route {route:?}: cannot be followed: {reason}")]
    RouteNotTraceable {
        /// The route's name.
        route: String,
        /// Why.
        reason: worlds::TraceError,
    },
    /// The world has no routes.
    #[error(
        "world {world:?} has no routes (a world needs at least one [[routes]] entry for the robot to drive)"
    )]
    NoRoutes {
        /// The world's name.
        world: String,
    },
    /// The configuration names a route the world does not have.
    #[error("world {world:?} has no route {route:?} (routes: {available})")]
    UnknownRoute {
        /// The world's name.
        world: String,
        /// The route asked for.
        route: String,
        /// The routes the world has, comma-separated.
        available: String,
    },
    /// A number of the simulation configuration outside its range in the
    /// configuration's schema ([`crate::config`]).
    #[error("configuration: {field} = {} is outside the allowed range {} ..= {} (schema/sim-config.schema.json)", Num(*value), Num(*min), Num(*max))]
    ConfigOutOfRange {
        /// The field's path, e.g. `robot.dt`.
        field: String,
        /// The value (NaN for a number that is not finite).
        value: f64,
        /// The least allowed.
        min: f64,
        /// The most allowed.
        max: f64,
    },
    /// A simulation or route parameter is out of range.
    #[error("{field} = {} is invalid ({expected})", Num(*value))]
    InvalidParameter {
        /// The parameter, e.g. `route "loop" distance`.
        field: String,
        /// The offending value.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    /// Writing or reading a dataset failed.
    #[error(transparent)]
    Dataset(#[from] crate::dataset::DatasetError),
    /// A waypoint route whose leg passes through a door that is closed at
    /// the start (for instance closed by a perturbation): the robot could
    /// not drive it.
    #[error(
        "route {route:?}: leg {leg} from [{:.3}, {:.3}] to [{:.3}, {:.3}] m passes through door {door:?}, which is closed (open it, or drive a route that does not pass it)",
        from[0], from[1], to[0], to[1]
    )]
    RouteThroughClosedDoor {
        /// The route's name.
        route: String,
        /// The leg, from 0 (leg `i` runs from waypoint `i` to the next).
        leg: usize,
        /// Where the leg starts, `[x, y]` in metres.
        from: [f64; 2],
        /// Where it ends, `[x, y]` in metres.
        to: [f64; 2],
        /// The door's name.
        door: String,
    },
}

/// Where a lap that left its route was: [`SimError::LapOffPlan`].
#[derive(Debug, Error)]
#[error(
    "route {route:?}: lap {lap} is {driven:.1} m long, more than the {longest:.1} m a lap planned at {planned:.1} m may be: the robot has left its route ({}; the robot is at {} m)",
    match next {
        Some((k, at, along)) => format!("it passed {passed} of the lap's {checkpoints} checkpoints in order; the next, checkpoint {} at {} m, {along:.1} m along the planned lap, is not reached", k + 1, P(*at)),
        None => format!("it passed all {checkpoints} of the lap's checkpoints but has not come back to the start at {} m", P(*start)),
    },
    P(*robot)
)]
pub struct OffPlan {
    /// The route's name.
    pub route: String,
    /// The lap, counting from 1.
    pub lap: u32,
    /// How far the robot has driven in this lap, in metres.
    pub driven: f64,
    /// The planned lap's length, in metres.
    pub planned: f64,
    /// The longest the lap may be, in metres.
    pub longest: f64,
    /// Checkpoints passed in order.
    pub passed: usize,
    /// Checkpoints the lap must pass.
    pub checkpoints: usize,
    /// The next checkpoint to pass, if any is left: its index among the
    /// plan's checkpoints (from 0), where it is (`[x, y]` in metres) and
    /// its distance along the planned lap (metres).
    pub next: Option<(usize, [f64; 2], f64)>,
    /// The start, `[x, y]` in metres.
    pub start: [f64; 2],
    /// Where the robot is, `[x, y]` in metres.
    pub robot: [f64; 2],
}
