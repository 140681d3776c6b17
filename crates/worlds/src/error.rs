//! What can go wrong reading, validating and tracing a world.
//!
//! Three layers, each with its own type:
//! - [`WorldError`]: reading a file (I/O, syntax with file, line and column)
//!   and looking things up by name;
//! - [`ValidationErrors`]: every [`ValidationError`] found in a world that
//!   parsed, collected in one pass (validation never stops at the first);
//! - [`TraceError`]: why a route could not be traced in the plan.
//!
//! Messages name the entity ([`Entity`], shown as `wall 7`,
//! `door "kitchen-hall"`) and the offending value.

use std::fmt;
use std::path::PathBuf;

use crate::model::{Point, Side};
use crate::ranges::{Num, Range};

/// A thing in a world, as messages name it.
///
/// Walls have no names, so they are numbered by their position in the
/// file's `walls` list, counting from 0 (`wall 0` is the first `[[walls]]`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Entity {
    /// The world as a whole.
    World,
    /// A material, by name.
    Material(String),
    /// A wall, by its index in `walls` (from 0).
    Wall(usize),
    /// A door, by name.
    Door(String),
    /// A piece of furniture, by name.
    Furniture(String),
    /// A room, by name.
    Room(String),
    /// The ambient light.
    Ambient,
    /// A point light, by name.
    Light(String),
    /// A window, by name.
    Window(String),
    /// The daylight.
    Daylight,
    /// A person, by name.
    Person(String),
    /// A route, by name.
    Route(String),
    /// The location grid.
    Grid,
}

impl fmt::Display for Entity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Entity::World => write!(f, "world"),
            Entity::Material(name) => write!(f, "material {name:?}"),
            Entity::Wall(index) => write!(f, "wall {index}"),
            Entity::Door(name) => write!(f, "door {name:?}"),
            Entity::Furniture(name) => write!(f, "furniture {name:?}"),
            Entity::Room(name) => write!(f, "room {name:?}"),
            Entity::Ambient => write!(f, "ambient light"),
            Entity::Light(name) => write!(f, "light {name:?}"),
            Entity::Window(name) => write!(f, "window {name:?}"),
            Entity::Daylight => write!(f, "daylight"),
            Entity::Person(name) => write!(f, "person {name:?}"),
            Entity::Route(name) => write!(f, "route {name:?}"),
            Entity::Grid => write!(f, "location grid"),
        }
    }
}

/// A point written as `[x, y]` with millimetre precision (coordinates
/// beyond a million kilometres in scientific notation).
pub(crate) struct P(pub Point);

impl fmt::Display for P {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let coordinate = |v: f64| {
            if v.abs() < 1e9 || !v.is_finite() {
                format!("{v:.3}")
            } else {
                format!("{v:e}")
            }
        };
        write!(f, "[{}, {}]", coordinate(self.0[0]), coordinate(self.0[1]))
    }
}

fn side_name(side: &Side) -> &'static str {
    match side {
        Side::Left => "left",
        Side::Right => "right",
    }
}

/// One thing wrong with a world that parsed. Each variant names the entity
/// and carries the offending value.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ValidationError {
    /// The world has no rooms, so there are no places.
    #[error("world: there are no rooms (a world needs at least one [[rooms]] entry)")]
    NoRooms,
    /// The world has no routes, so the robot has nothing to drive.
    #[error(
        "world: there are no routes (a world needs at least one [[routes]] entry for the robot to drive)"
    )]
    NoRoutes,
    /// A material name that no `[[materials]]` entry defines.
    #[error(
        "{entity}: {field} {name:?} is not a defined material{}",
        known_list(known)
    )]
    UnknownMaterial {
        /// Who refers to it.
        entity: Entity,
        /// Which field (`material`, `floor`, `ceiling`).
        field: &'static str,
        /// The name given.
        name: String,
        /// The materials the world does define.
        known: Vec<String>,
    },
    /// Two entities of one kind share a name.
    #[error(
        "{entity}: the name is used twice among the {kind} (entries {first} and {second}, counting from 0)"
    )]
    DuplicateName {
        /// The second entity with the name.
        entity: Entity,
        /// Which list (`materials`, `doors`, ...).
        kind: &'static str,
        /// Index of the first entry with the name.
        first: usize,
        /// Index of the second.
        second: usize,
    },
    /// A polygon or polyline with too few points.
    #[error("{entity}: {field} has {count} point(s), at least {min} needed")]
    TooFewPoints {
        /// Whose polyline.
        entity: Entity,
        /// Which field.
        field: &'static str,
        /// How many points it has.
        count: usize,
        /// How many it needs.
        min: usize,
    },
    /// A number that is NaN or infinite.
    #[error("{entity}: {field} is {value}, not a finite number (allowed: {range})")]
    NotFinite {
        /// Whose number.
        entity: Entity,
        /// Which field, e.g. `thickness` or `points[2].x`.
        field: String,
        /// The value.
        value: f64,
        /// The range allowed.
        range: Range,
    },
    /// A number outside its allowed range.
    #[error("{entity}: {field} is {}, outside the allowed range {range}", Num(*value))]
    OutOfRange {
        /// Whose number.
        entity: Entity,
        /// Which field.
        field: String,
        /// The value.
        value: f64,
        /// The range allowed.
        range: Range,
    },
    /// Two consecutive points of a polyline coincide.
    #[error("{entity}: {field}[{index}] at {} repeats the point before it (a segment of zero length)", P(*point))]
    ZeroLengthSegment {
        /// Whose polyline.
        entity: Entity,
        /// Which field.
        field: &'static str,
        /// Index of the repeated point.
        index: usize,
        /// The point.
        point: Point,
    },
    /// Schedule events out of time order.
    #[error(
        "{entity}: schedule[{index}] at {} s comes before the event before it ({} s)", Num(*time), Num(*previous)
    )]
    ScheduleOutOfOrder {
        /// Whose schedule.
        entity: Entity,
        /// Index of the event out of order.
        index: usize,
        /// Its time, in seconds.
        time: f64,
        /// The previous event's time, in seconds.
        previous: f64,
    },
    /// A door whose centre is not on any wall.
    #[error("{}: centre {} is {distance:.3} m from the centre line of the nearest wall{}, more than half its thickness ({tolerance:.3} m)", Entity::Door(door.clone()), P(*centre), nearest_wall(*wall))]
    DoorNotOnWall {
        /// The door's name.
        door: String,
        /// Its centre, in metres.
        centre: Point,
        /// Index of the nearest wall, if there are walls.
        wall: Option<usize>,
        /// Distance from the centre to that wall's centre line, in metres.
        distance: f64,
        /// The most it may be (half the wall's thickness plus 1 cm), in metres.
        tolerance: f64,
    },
    /// A window whose centre lies on no wall's face.
    #[error("{}: centre {} is {distance:.3} m from the face of the nearest wall{}, more than {tol} m: a window must lie in a wall", Entity::Window(window.clone()), P(*centre), nearest_wall(*wall), tol = crate::validate::WINDOW_TOLERANCE)]
    WindowNotInWall {
        /// The window's name.
        window: String,
        /// Its centre, in metres.
        centre: Point,
        /// Index of the nearest wall, if there are walls.
        wall: Option<usize>,
        /// Distance from the centre to that wall's nearest face, in metres.
        distance: f64,
    },
    /// A window on a wall's face that does not fit in the wall: facing
    /// askew, wider than the wall's segment or taller than the wall.
    #[error("{}: {field} {value:.3} does not fit in wall {wall} (the most it may be there is {limit:.3})", Entity::Window(window.clone()))]
    WindowMisfit {
        /// The window's name.
        window: String,
        /// Index of the wall it lies on.
        wall: usize,
        /// What does not fit: `facing_deg` (the value is how many degrees
        /// it is off square to the wall), `width` (metres), `sill + height`
        /// (metres).
        field: &'static str,
        /// The offending value.
        value: f64,
        /// The most it may be: degrees off square for `facing_deg`, else
        /// metres.
        limit: f64,
    },
    /// A doorway that runs past the end of the wall segment it is set in.
    #[error("{}: a doorway {width:.3} m wide centred {along:.3} m along segment {segment} of wall {wall} runs past that segment's ends (it is {segment_length:.3} m long)", Entity::Door(door.clone()))]
    DoorPastWallEnd {
        /// The door's name.
        door: String,
        /// Its width, in metres.
        width: f64,
        /// The wall it is set in.
        wall: usize,
        /// Which segment of that wall (from 0).
        segment: usize,
        /// Distance of the door's centre from the segment's start, in metres.
        along: f64,
        /// Length of the segment, in metres.
        segment_length: f64,
    },
    /// A room polygon whose edges cross or that has no area.
    #[error("{entity}: the polygon crosses itself, folds back or has no area")]
    PolygonNotSimple {
        /// The room.
        entity: Entity,
    },
    /// Two rooms whose floors overlap (sharing an edge is fine).
    #[error("{} and {}: the floors overlap by {area:.3} m²", Entity::Room(first.clone()), Entity::Room(second.clone()))]
    RoomsOverlap {
        /// One room's name.
        first: String,
        /// The other's.
        second: String,
        /// The area of the overlap, in square metres.
        area: f64,
    },
    /// A route that starts inside a wall.
    #[error("{}: {what} {} is inside wall {wall}", Entity::Route(route.clone()), P(*position))]
    StartInsideWall {
        /// The route's name.
        route: String,
        /// `start` or `waypoint 0`.
        what: &'static str,
        /// The start position, in metres.
        position: Point,
        /// The wall.
        wall: usize,
    },
    /// A route that starts inside a piece of furniture.
    #[error("{}: {what} {} is inside {}", Entity::Route(route.clone()), P(*position), Entity::Furniture(furniture.clone()))]
    StartInsideFurniture {
        /// The route's name.
        route: String,
        /// `start` or `waypoint 0`.
        what: &'static str,
        /// The start position, in metres.
        position: Point,
        /// The furniture's name.
        furniture: String,
    },
    /// A wall-following route with nothing to follow near its start.
    #[error("{}: no wall or furniture on the {} within {reach:.3} m of the start {} (the following distance {distance} m plus a margin of {margin} m){}", Entity::Route(route.clone()), side_name(side), P(*position), nearest_on_side(*nearest))]
    NoWallToFollow {
        /// The route's name.
        route: String,
        /// The side it follows.
        side: Side,
        /// Its start, in metres.
        position: Point,
        /// Its following distance, in metres.
        distance: f64,
        /// The margin allowed beyond it, in metres.
        margin: f64,
        /// `distance + margin`, in metres.
        reach: f64,
        /// Distance to the nearest surface on that side, if any, in metres.
        nearest: Option<f64>,
    },
    /// A leg of a route or a person's path that passes through something solid.
    #[error("{entity}: leg {leg} from {} to {} passes through {obstacle}", P(*from), P(*to))]
    LegBlocked {
        /// The route or person.
        entity: Entity,
        /// Index of the leg (leg `i` runs from point `i` to point `i + 1`, the
        /// last closing back to point 0 for routes and loops).
        leg: usize,
        /// Where the leg starts, in metres.
        from: Point,
        /// Where it ends, in metres.
        to: Point,
        /// What it passes through: a wall, a closed door or furniture.
        obstacle: Entity,
    },
    /// A wall-following route whose trace failed.
    #[error("{}: cannot be followed: {reason}", Entity::Route(route.clone()))]
    RouteNotTraceable {
        /// The route's name.
        route: String,
        /// Why.
        reason: TraceError,
    },
    /// A light or a person outside every room.
    #[error("{entity}: {what} {} is outside every room", P(*position))]
    OutsideRooms {
        /// The light or person.
        entity: Entity,
        /// `position` or `path[3]`.
        what: String,
        /// The point, in metres.
        position: Point,
    },
    /// A door that is open at some time and has no room on one side: the
    /// robot would drive out of the world through it.
    #[error(
        "{}: it is open at {open_at} s but leads outside the world: no room at {} beyond it (give it a room behind it, or keep it closed)",
        Entity::Door(door.clone()),
        P(*outside)
    )]
    DoorOpensOutside {
        /// The door's name.
        door: String,
        /// A point just beyond the doorway that is in no room, in metres.
        outside: Point,
        /// The first time it is open, in seconds.
        open_at: f64,
    },
}

/// Something in a world that is allowed but likely a mistake
/// ([`World::validation_warnings`](crate::World::validation_warnings)).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ValidationWarning {
    /// A door that is always closed in the file but has no room on one
    /// side: a perturbation that opens it lets a route leave the world.
    #[error(
        "{}: it is closed, but leads outside the world (no room at {} beyond it): a route could leave through it if it were opened (a door perturbation)",
        Entity::Door(door.clone()),
        P(*outside)
    )]
    DoorClosedOntoOutside {
        /// The door's name.
        door: String,
        /// A point just beyond the doorway that is in no room, in metres.
        outside: Point,
    },
}

fn known_list(known: &[String]) -> String {
    if known.is_empty() {
        " (the world defines no materials)".to_string()
    } else {
        format!(" (defined: {})", known.join(", "))
    }
}

fn nearest_wall(wall: Option<usize>) -> String {
    wall.map(|w| format!(" (wall {w})")).unwrap_or_default()
}

fn nearest_on_side(nearest: Option<f64>) -> String {
    match nearest {
        Some(d) => format!("; the nearest surface on that side is {d:.3} m away"),
        None => "; there is no surface on that side at all".to_string(),
    }
}

/// Every problem found in one world, in the order validation found them.
#[derive(Clone, Debug, PartialEq)]
pub struct ValidationErrors {
    /// Where the world came from (a file path or `built-in NAME`), when known.
    pub source: Option<String>,
    /// The world's name.
    pub world: String,
    /// The problems; never empty.
    pub errors: Vec<ValidationError>,
}

impl fmt::Display for ValidationErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "world {:?}", self.world)?;
        if let Some(source) = &self.source {
            write!(f, " ({source})")?;
        }
        let n = self.errors.len();
        write!(f, " has {n} error{}:", if n == 1 { "" } else { "s" })?;
        for error in &self.errors {
            write!(f, "\n  - {error}")?;
        }
        Ok(())
    }
}

impl std::error::Error for ValidationErrors {}

/// Errors reading a world or looking something up in it.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum WorldError {
    /// The file could not be read.
    #[error("cannot read {}: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error (in the message, not a separate cause, so it is
        /// printed once).
        error: std::io::Error,
    },
    /// The file name does not end in `.toml` or `.json`.
    #[error("cannot tell the format of {}: the name must end in .toml or .json", path.display())]
    UnknownExtension {
        /// The file.
        path: PathBuf,
    },
    /// The text is not valid TOML or JSON, or does not match the world format.
    #[error("{file}:{line}:{column}: {format} error: {message}")]
    Syntax {
        /// The file (or other source name) the text came from.
        file: String,
        /// `TOML` or `JSON`.
        format: &'static str,
        /// Line, counting from 1.
        line: usize,
        /// Column in characters, counting from 1.
        column: usize,
        /// What the parser said.
        message: String,
    },
    /// The world parsed but is not valid.
    #[error(transparent)]
    Invalid(#[from] ValidationErrors),
    /// No room has this name.
    #[error("room {name:?} is not in the world (rooms: {})", known.join(", "))]
    UnknownRoom {
        /// The name asked for.
        name: String,
        /// The rooms there are.
        known: Vec<String>,
    },
    /// No route has this name.
    #[error("route {name:?} is not in the world (routes: {})", known.join(", "))]
    UnknownRoute {
        /// The name asked for.
        name: String,
        /// The routes there are.
        known: Vec<String>,
    },
    /// The world could not be written as TOML.
    #[error("cannot write world {world:?} as TOML: {message}")]
    Serialize {
        /// The world's name.
        world: String,
        /// What the serialiser said.
        message: String,
    },
}

/// Why a route could not be traced in the plan.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TraceError {
    /// Nothing on the followed side near the start.
    #[error("no surface on the {} within {reach:.3} m of the start {}", side_name(side), P(*start))]
    NothingToFollow {
        /// The side followed.
        side: Side,
        /// The start, in metres.
        start: Point,
        /// How far was searched, in metres.
        reach: f64,
    },
    /// The start lies inside a wall, door leaf or furniture.
    #[error("the start {} is inside {obstacle}", P(*start))]
    StartInsideObstacle {
        /// The start, in metres.
        start: Point,
        /// What it is inside.
        obstacle: Entity,
    },
    /// No point near the start keeps the following distance from every
    /// surface: the space is narrower than twice the distance.
    #[error("no point near {} is {distance} m from every surface (the passage is narrower than twice the following distance)", P(*near))]
    NoRoom {
        /// Where the trace tried to begin, in metres.
        near: Point,
        /// The following distance, in metres.
        distance: f64,
    },
    /// The trace did not come back to its start within the length limit.
    #[error("the wall-following trace did not return to its start within {limit:.1} m (traced {length:.1} m in {steps} steps, ending at {})", P(*end))]
    NotClosed {
        /// Length traced, in metres.
        length: f64,
        /// The limit, in metres.
        limit: f64,
        /// Steps taken.
        steps: usize,
        /// Where it stopped, in metres.
        end: Point,
    },
    /// The route is not a wall-following route (or has bad numbers) and
    /// cannot be traced this way.
    #[error("the route has a non-finite or non-positive number ({what})")]
    BadNumbers {
        /// Which number.
        what: &'static str,
    },
}
