//! Small hand-made worlds for the simulator's tests.
#![allow(dead_code)]

use sim::{SensorConfig, SimConfig};
use worlds::World;

const MATERIALS: &str = r##"
[[materials]]
name = "paint"
colour = "#c8c8b4"
[[materials]]
name = "floor"
colour = "#806040"
[[materials]]
name = "wood"
colour = "#8a5a2b"
"##;

fn parse(body: &str) -> World {
    toml::from_str(&format!("name = \"test\"\n{MATERIALS}\n{body}")).expect("test world parses")
}

/// A 6 m x 4 m box room, followed on the right at 0.6 m from (0.6, 2)
/// heading south. The followed path is the room inset by 0.6 m: a 4.8 x
/// 2.8 m rectangle, 15.2 m round (less a little at each corner).
pub fn box_room() -> World {
    let mut w = parse(
        r##"
[[walls]]
points = [[0, 0], [6, 0], [6, 4], [0, 4]]
closed = true
material = "paint"
[[rooms]]
name = "room"
polygon = [[0, 0], [6, 0], [6, 4], [0, 4]]
floor = "floor"
ceiling = "paint"
[[routes]]
kind = "wall_follow"
name = "round"
start = { position = [0.6, 2.0], heading_deg = -90 }
side = "right"
distance = 0.6
"##,
    );
    w.name = "box".into();
    w
}

/// An L-shaped corridor 2 m wide: 10 m along x, 8 m up y, with one convex
/// (outer) corner at (2, 2). Followed on the right at 0.6 m.
pub fn l_corridor() -> World {
    let mut w = parse(
        r##"
[[walls]]
points = [[0, 0], [10, 0], [10, 2], [2, 2], [2, 8], [0, 8]]
closed = true
material = "paint"
[[rooms]]
name = "south"
polygon = [[0, 0], [10, 0], [10, 2], [0, 2]]
floor = "floor"
ceiling = "paint"
[[rooms]]
name = "west"
polygon = [[0, 2], [2, 2], [2, 8], [0, 8]]
floor = "floor"
ceiling = "paint"
[[routes]]
kind = "wall_follow"
name = "round"
start = { position = [0.6, 5.0], heading_deg = -90 }
side = "right"
distance = 0.6
"##,
    );
    w.name = "l-corridor".into();
    w
}

/// Two 5 m x 5 m rooms side by side, joined by an open doorway 1.4 m wide
/// at (5, 2.5) in the partition. Followed on the right at 0.6 m, the robot
/// goes round room A, through the door, round room B and back.
pub fn two_rooms() -> World {
    let mut w = parse(
        r##"
[[walls]]
points = [[0, 0], [10, 0], [10, 5], [0, 5]]
closed = true
material = "paint"
[[walls]]
points = [[5, 0], [5, 5]]
material = "paint"
[[doors]]
name = "middle"
centre = [5, 2.5]
width = 1.4
material = "wood"
[[rooms]]
name = "a"
polygon = [[0, 0], [5, 0], [5, 5], [0, 5]]
floor = "floor"
ceiling = "paint"
[[rooms]]
name = "b"
polygon = [[5, 0], [10, 0], [10, 5], [5, 5]]
floor = "floor"
ceiling = "paint"
[[routes]]
kind = "wall_follow"
name = "round"
start = { position = [0.6, 2.5], heading_deg = -90 }
side = "right"
distance = 0.6
"##,
    );
    w.name = "two-rooms".into();
    w
}

/// A corridor 30 x 3 m with, off its north wall, a round room of radius 3 m
/// (a 32-sided polyline) reached by a 1.2 m door: the wall follower keeps
/// the north wall on its left, so it goes through the door, round the room
/// and back out.
pub fn round_room() -> World {
    let (radius, half_door) = (3.0f64, 0.6f64);
    let rise = (radius * radius - half_door * half_door).sqrt();
    let (cx, cy) = (15.0, 3.0 + rise);
    let a0 = (3.0 - cy).atan2(15.6 - cx);
    let a1 = (3.0 - cy).atan2(14.4 - cx) + std::f64::consts::TAU;
    let n = 32;
    let mut points: Vec<[f64; 2]> = (0..=n)
        .map(|i| {
            let a = a0 + (a1 - a0) * i as f64 / n as f64;
            let mm = |v: f64| (v * 1e4).round() / 1e4;
            [mm(cx + radius * a.cos()), mm(cy + radius * a.sin())]
        })
        .collect();
    points[0] = [15.6, 3.0];
    points[n] = [14.4, 3.0];
    let round: Vec<String> = points
        .iter()
        .map(|q| format!("[{}, {}]", q[0], q[1]))
        .collect();
    let round = round.join(", ");
    let w = parse(&format!(
        r##"
[[walls]]
points = [[0, 0], [30, 0], [30, 3], [0, 3]]
closed = true
thickness = 0.1
material = "paint"
[[walls]]
points = [{round}]
thickness = 0.1
material = "paint"
[[doors]]
name = "round-door"
centre = [15, 3]
width = 1.2
open = true
material = "wood"
[[rooms]]
name = "corridor"
polygon = [[0, 0], [30, 0], [30, 3], [0, 3]]
floor = "floor"
ceiling = "paint"
[[rooms]]
name = "round"
polygon = [{round}]
floor = "floor"
ceiling = "paint"
[[routes]]
kind = "wall_follow"
name = "lap"
start = {{ position = [2, 2.5], heading_deg = 0 }}
side = "left"
distance = 0.45
"##
    ));
    w.validate().expect("valid");
    w
}

/// Sensors off: only the drive is tested.
pub fn drive_only(seed: u64) -> SimConfig {
    SimConfig {
        sensors: SensorConfig {
            camera: None,
            sonar: None,
            laser: None,
            ..SensorConfig::default()
        },
        seed,
        ..SimConfig::default()
    }
}

/// Distance from `p` to the nearest wall centre line of `world`, in metres.
pub fn wall_distance(world: &World, p: [f64; 2]) -> f64 {
    let mut best = f64::INFINITY;
    for wall in &world.walls {
        let mut pts = wall.points.clone();
        if wall.closed {
            pts.push(pts[0]);
        }
        for s in pts.windows(2) {
            let (a, b) = (s[0], s[1]);
            let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
            let t =
                (((p[0] - a[0]) * ex + (p[1] - a[1]) * ey) / (ex * ex + ey * ey)).clamp(0.0, 1.0);
            best = best.min((p[0] - a[0] - t * ex).hypot(p[1] - a[1] - t * ey));
        }
    }
    best
}

/// `world` with what validation asks of every world and a sensor test
/// does not need: a room over the whole plan when it has none, and a
/// waypoint route when it has none (validation's building checks, which
/// the sensors are built behind, ask for at least one of each).
pub fn with_room_and_route(mut world: World) -> World {
    let material = world.materials[0].name.clone();
    let extra: World = toml::from_str(&format!(
        r#"
        name = "extra"
        [[rooms]]
        name = "everywhere"
        polygon = [[-1000, -1000], [1000, -1000], [1000, 1000], [-1000, 1000]]
        floor = "{material}"
        ceiling = "{material}"
        [[routes]]
        kind = "waypoints"
        name = "unused"
        points = [[0, 0], [1, 0]]
        "#
    ))
    .expect("the extra parses");
    if world.rooms.is_empty() {
        world.rooms = extra.rooms;
    }
    if world.routes.is_empty() {
        world.routes = extra.routes;
    }
    world
}

/// The sensors of `world`, given a room and a route if it lacks them
/// ([`with_room_and_route`]), validated as every suite is.
pub fn sensors_of(world: &World, config: &SensorConfig) -> Result<sim::SensorSuite, sim::SimError> {
    sim::SensorSuite::of_world(&with_room_and_route(world.clone()), config)
}
