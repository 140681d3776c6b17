//! Routes traced in the plan: pure geometry, no physics.
//!
//! - [`Route::Waypoints`]: the closed polyline through the waypoints.
//! - [`Route::WallFollow`]: a kinematic wall tracer. The plan's solid parts
//!   at time 0 ([`obstacles_at_start`]) define a distance field `D(p)`: the
//!   distance from `p` to the nearest surface. The robot's centre keeps
//!   `D = distance`, so the trace is that level set: straight lines
//!   `distance` off each wall, a sharp turn at an inside corner, an arc of
//!   radius `distance` round an outside corner (a wall's end, a door jamb),
//!   and into an open doorway on the followed side when the doorway is at
//!   least twice `distance` plus the wall's thickness wide; a narrower one
//!   is bridged and passed by ([`obstacles_for`]: the doorway rule of
//!   [`crate::plan`], the one the simulator's wall follower steers by).
//!
//! The tracer starts at the start pose, moves to the level set of the
//! nearest surface on the chosen side, then steps along the level set
//! (`step` metres, then a Newton projection back onto it) with the surface
//! on the chosen hand, until it passes its first point again heading the
//! same way: one lap. It stops with [`TraceError::NotClosed`] if the lap
//! grows longer than the perimeter of every obstacle offset by `distance`
//! (no closed level set can be longer) times 1.5 plus 10 m, or runs out of
//! steps. Its length error is below a few millimetres per inside corner at
//! the default step.
//!
//! ```
//! # use worlds::route::trace;
//! let world = worlds::World::from_toml_str(r##"
//!     name = "box"
//!     [[materials]]
//!     name = "paint"
//!     colour = "#c8c8b4"
//!     [[walls]]
//!     points = [[0, 0], [4, 0], [4, 3], [0, 3]]
//!     closed = true
//!     thickness = 0.1
//!     material = "paint"
//!     [[rooms]]
//!     name = "room"
//!     polygon = [[0, 0], [4, 0], [4, 3], [0, 3]]
//!     floor = "paint"
//!     ceiling = "paint"
//!     [[routes]]
//!     kind = "wall_follow"
//!     name = "lap"
//!     start = { position = [2, 0.5], heading_deg = 0 }
//!     side = "right"
//!     distance = 0.45
//! "##, "box.toml").unwrap();
//! let lap = trace(&world, &world.routes[0]).unwrap();
//! // The walls' inner faces are 0.05 m in; 0.45 m further is a 3 x 2 m
//! // rectangle: 10 m round.
//! assert!((lap.lap_length - 10.0).abs() < 0.01, "{}", lap.lap_length);
//! ```

use std::f64::consts::PI;

use crate::error::{Entity, TraceError};
use crate::geometry::{
    add, closest_point_on_segment, distance, dot, normalize, perp, polyline_length, rectangle,
    scale, sub,
};
use crate::model::{Door, Point, Route, Shape, Side, World};
use crate::plan::Plan;
use std::borrow::Borrow;

/// A solid part of the plan: every point within `radius` of the segment
/// `a`–`b` (a capsule). Walls are their centre line with half their
/// thickness; a closed door's leaf the same; a box's edges have radius 0; a
/// cylinder is a zero-length segment at its centre with its radius.
///
/// Walls are modelled as capsules, so their ends are round rather than
/// square: the difference is at most half a wall's thickness at an outside
/// corner.
#[derive(Clone, Debug, PartialEq)]
pub struct Obstacle {
    /// One end of the centre line, in metres.
    pub a: Point,
    /// The other end, in metres.
    pub b: Point,
    /// Half the thickness, in metres.
    pub radius: f64,
    /// What it is part of.
    pub owner: Entity,
}

impl Obstacle {
    /// Distance from `p` to the obstacle's surface, in metres (negative
    /// inside a wall or cylinder), and the nearest point of its centre line.
    pub fn surface_distance(&self, p: Point) -> (f64, Point) {
        let (q, _) = closest_point_on_segment(p, self.a, self.b);
        (distance(p, q) - self.radius, q)
    }

    /// [`Obstacle::surface_distance`]'s distance by a square root instead
    /// of `hypot` (several times faster), and a bound on how far the two
    /// can differ: `|rough − exact| ≤ bound`. The tracer uses it to skip
    /// obstacles that cannot be the one it looks for and computes the
    /// exact distance of the rest, so no result changes by a bit.
    ///
    /// The bound: `√(dx² + dy²)` is within 1.5 ε of the true length `s`
    /// (two products and a sum, each rounded by ε/2, halved by the root,
    /// and the root's own rounding), `hypot` within ε, and subtracting the
    /// radius rounds each by ε/2 of the larger, so 4 ε (s + radius) covers
    /// the difference; 8 ε leaves room, and 1e-150 m covers squares that
    /// underflow.
    #[inline]
    fn rough_surface_distance(&self, p: Point) -> (f64, f64) {
        let (q, _) = closest_point_on_segment(p, self.a, self.b);
        let d = sub(p, q);
        let s = (d[0] * d[0] + d[1] * d[1]).sqrt();
        (
            s - self.radius,
            8.0 * f64::EPSILON * (s + self.radius) + 1e-150,
        )
    }
}

impl Door {
    /// Whether the door is open at `time` seconds: its `open` state changed
    /// by every schedule event at or before `time`.
    pub fn is_open_at(&self, time: f64) -> bool {
        self.schedule
            .iter()
            .filter(|event| event.time <= time)
            .fold(self.open, |_, event| event.open)
    }
}

/// The solid parts of the plan at time 0: wall segments with the doorways of
/// open doors cut out, closed doors' leaves, and furniture outlines.
///
/// The walls and doorways are the world's [`Plan`] (the one rule every
/// stage builds its walls by); doors that cannot be placed are left out
/// here (validation reports them).
pub fn obstacles_at_start(world: &World) -> Vec<Obstacle> {
    obstacles(world, None)
}

/// [`obstacles_at_start`] as a wall follower keeping `distance` metres from
/// the nearest surface meets them: each open doorway it passes by under the
/// doorway rule ([`crate::plan::Doorway::passed_by`]) is bridged by a leaf
/// (owned by its door), as though the door were closed.
pub fn obstacles_for(world: &World, distance: f64) -> Vec<Obstacle> {
    obstacles(world, Some(distance))
}

fn obstacles(world: &World, following: Option<f64>) -> Vec<Obstacle> {
    let plan = Plan::lenient(world);
    let mut obstacles = Vec::new();
    for piece in &plan.pieces {
        let radius = world.walls[piece.wall].thickness / 2.0;
        let (a, b, length) = (piece.a, piece.b, piece.length);
        let along = |t: f64| add(a, scale(sub(b, a), t / length));
        let w = piece.wall;
        let mut from = 0.0;
        for &d in &piece.doors {
            let (Some(site), door) = (plan.doorway(d), &world.doors[d]) else {
                continue;
            };
            let (start, end) = (site.start, site.end);
            if start > from {
                obstacles.push(Obstacle {
                    a: along(from),
                    b: along(start),
                    radius,
                    owner: Entity::Wall(w),
                });
            }
            let bridged = following.is_some_and(|d| site.passed_by(d));
            if (!door.is_open_at(0.0) || bridged) && end > start {
                obstacles.push(Obstacle {
                    a: along(start),
                    b: along(end),
                    radius,
                    owner: Entity::Door(door.name.clone()),
                });
            }
            from = f64::max(from, end);
        }
        if from < length {
            obstacles.push(Obstacle {
                a: along(from),
                b,
                radius,
                owner: Entity::Wall(w),
            });
        }
    }
    for piece in &world.furniture {
        let owner = Entity::Furniture(piece.name.clone());
        match piece.shape {
            Shape::Box {
                centre,
                size,
                rotation_deg,
            } => {
                let corners = rectangle(centre, size, rotation_deg.to_radians());
                for i in 0..4 {
                    obstacles.push(Obstacle {
                        a: corners[i],
                        b: corners[(i + 1) % 4],
                        radius: 0.0,
                        owner: owner.clone(),
                    });
                }
            }
            Shape::Cylinder { centre, radius } => obstacles.push(Obstacle {
                a: centre,
                b: centre,
                radius,
                owner,
            }),
        }
    }
    obstacles
}

/// The segments of a wall polyline, `(point i, point i + 1)`, plus the
/// closing one when `closed`.
pub fn wall_segments(points: &[Point], closed: bool) -> impl Iterator<Item = (Point, Point)> + '_ {
    let n = points.len();
    let count = match (closed, n) {
        (_, 0 | 1) => 0,
        (true, 2) => 1,
        (true, _) => n,
        (false, _) => n - 1,
    };
    (0..count).map(move |i| (points[i], points[(i + 1) % n]))
}

/// How the wall tracer steps. Defaults suit rooms and corridors of metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TraceParameters {
    /// Length of one step along the level set, in metres (default 0.02);
    /// never more than a fifth of the following distance.
    pub step: f64,
    /// How much farther than the following distance the followed surface
    /// may be from the start, in metres (default 0.5): the robot first
    /// closes in on it.
    pub margin: f64,
    /// The most steps taken before giving up (default 2,000,000).
    pub max_steps: usize,
}

impl Default for TraceParameters {
    fn default() -> Self {
        Self {
            step: 0.02,
            margin: 0.5,
            max_steps: 2_000_000,
        }
    }
}

/// One lap of a route in the plan.
#[derive(Clone, Debug, PartialEq)]
pub struct RouteTrace {
    /// The lap as a polyline, `[x, y]` in metres, from the start back to it
    /// (the last point equals the first).
    pub path: Vec<Point>,
    /// Length of one lap, in metres.
    pub lap_length: f64,
    /// Laps the route drives.
    pub laps: u32,
}

impl RouteTrace {
    /// The whole route's length, `laps × lap_length`, in metres.
    pub fn total_length(&self) -> f64 {
        self.lap_length * f64::from(self.laps)
    }
}

/// Trace one lap of `route` in `world` with the default [`TraceParameters`].
pub fn trace(world: &World, route: &Route) -> Result<RouteTrace, TraceError> {
    trace_with(world, route, &TraceParameters::default())
}

/// Trace one lap of `route` in `world`.
pub fn trace_with(
    world: &World,
    route: &Route,
    parameters: &TraceParameters,
) -> Result<RouteTrace, TraceError> {
    match route {
        Route::Waypoints { points, laps, .. } => {
            let mut path = points.clone();
            if let Some(first) = points.first() {
                path.push(*first);
            }
            Ok(RouteTrace {
                lap_length: polyline_length(&path, false),
                path,
                laps: *laps,
            })
        }
        Route::WallFollow {
            start,
            side,
            distance,
            laps,
            ..
        } => {
            let obstacles = obstacles_for(world, *distance);
            let heading = start.heading_deg.to_radians();
            let path = follow(
                &obstacles,
                start.position,
                heading,
                *side,
                *distance,
                parameters,
            )?;
            Ok(RouteTrace {
                lap_length: polyline_length(&path, false),
                path,
                laps: *laps,
            })
        }
    }
}

/// The nearest surface to `p`: its distance (metres), the nearest point of
/// its centre line, and its index (the first of equals).
///
/// Exactly the minimum of [`Obstacle::surface_distance`] over `obstacles`,
/// found faster: a first pass takes every obstacle's rough distance
/// ([`Obstacle::rough_surface_distance`]); only those whose rough distance
/// is within both bounds of the least can be the nearest, and only their
/// exact distances are computed (the first obstacle's always, as the
/// search over all of them starts from it).
fn nearest<O: Borrow<Obstacle>>(obstacles: &[O], p: Point) -> Option<(f64, Point, usize)> {
    let (mut least, mut least_bound) = (f64::INFINITY, 0.0);
    for obstacle in obstacles {
        let (d, bound) = obstacle.borrow().rough_surface_distance(p);
        if d < least {
            (least, least_bound) = (d, bound);
        }
    }
    let mut best: Option<(f64, Point, usize)> = None;
    for (i, obstacle) in obstacles.iter().enumerate() {
        let obstacle = obstacle.borrow();
        if i > 0 {
            let (d, bound) = obstacle.rough_surface_distance(p);
            // Only a rough distance beyond the least by both bounds rules
            // an obstacle out (a NaN one is looked at, as the search over
            // all of them would).
            if d > least + least_bound + bound {
                continue;
            }
        }
        let (d, q) = obstacle.surface_distance(p);
        if best.is_none_or(|(bd, _, _)| d < bd) {
            best = Some((d, q, i));
        }
    }
    best
}

/// Whether `obstacle`'s exact surface distance from `p` is at most `limit`,
/// computing it only when its rough distance cannot say.
#[inline]
fn within(obstacle: &Obstacle, p: Point, limit: f64) -> bool {
    let (d, bound) = obstacle.rough_surface_distance(p);
    if d + bound <= limit {
        true
    } else if d - bound > limit {
        false
    } else {
        obstacle.surface_distance(p).0 <= limit
    }
}

/// The nearest surface to `p` lying on the `side` of a robot at `p` facing
/// `heading` radians: in the open half-plane on that hand. Returns its
/// distance in metres and the point of its centre line.
pub fn nearest_on_side(
    obstacles: &[Obstacle],
    p: Point,
    heading: f64,
    side: Side,
) -> Option<(f64, Point, usize)> {
    let forward = [heading.cos(), heading.sin()];
    let hand = match side {
        Side::Left => perp(forward),
        Side::Right => scale(perp(forward), -1.0),
    };
    let mut best: Option<(f64, Point, usize)> = None;
    for (i, obstacle) in obstacles.iter().enumerate() {
        // The part of the centre line with dot(x - p, hand) >= 0.
        let fa = dot(sub(obstacle.a, p), hand);
        let fb = dot(sub(obstacle.b, p), hand);
        let (ta, tb) = match (fa >= 0.0, fb >= 0.0) {
            (false, false) => continue,
            (true, true) => (0.0, 1.0),
            (true, false) => (0.0, fa / (fa - fb)),
            (false, true) => (fa / (fa - fb), 1.0),
        };
        let ab = sub(obstacle.b, obstacle.a);
        let a = add(obstacle.a, scale(ab, ta));
        let b = add(obstacle.a, scale(ab, tb));
        let (q, _) = closest_point_on_segment(p, a, b);
        if dot(sub(q, p), hand) <= 0.0 {
            continue; // only touches the dividing line
        }
        let d = (distance(p, q) - obstacle.radius).max(0.0);
        if best.is_none_or(|(bd, _, _)| d < bd) {
            best = Some((d, q, i));
        }
    }
    best
}

/// Move `p` onto the level set `D = target` by Newton steps along the
/// distance field's gradient; `None` if it does not settle.
fn project<O: Borrow<Obstacle>>(
    obstacles: &[O],
    mut p: Point,
    target: f64,
    iterations: usize,
) -> Option<Point> {
    for _ in 0..iterations {
        let (d, q, _) = nearest(obstacles, p)?;
        let error = target - d;
        if error.abs() < 1e-9 {
            return Some(p);
        }
        let gradient = normalize(sub(p, q))?;
        p = add(p, scale(gradient, error));
    }
    let (d, _, _) = nearest(obstacles, p)?;
    ((target - d).abs() < 1e-6).then_some(p)
}

/// The obstacles that can be the nearest to some point within `radius` of
/// `centre`: those within the nearest one's distance plus `2 radius`.
fn near_obstacles(obstacles: &[Obstacle], centre: Point, radius: f64) -> Vec<&Obstacle> {
    let Some((nearest_distance, _, _)) = nearest(obstacles, centre) else {
        return Vec::new();
    };
    let limit = nearest_distance + 2.0 * radius;
    obstacles
        .iter()
        .filter(|o| within(o, centre, limit))
        .collect()
}

/// The direction along the level set through `p` with the surface on the
/// hand given by `sign` (+1 left, -1 right).
///
/// Every surface within 1 µm of the nearest is active. At an inside corner
/// two are, and going on along the first would cut into the second: each
/// active surface's tangent is scored by the worst rate at which it closes
/// in on any active surface, and the best is taken (so the trace turns onto
/// the second wall).
fn tangent<O: Borrow<Obstacle>>(obstacles: &[O], p: Point, sign: f64) -> Option<Point> {
    let (nearest_distance, _, _) = nearest(obstacles, p)?;
    let limit = nearest_distance + 1e-6;
    let gradients: Vec<Point> = obstacles
        .iter()
        .map(Borrow::borrow)
        .filter(|o| within(o, p, limit))
        .filter_map(|o| normalize(sub(p, o.surface_distance(p).1)))
        .collect();
    gradients
        .iter()
        .map(|g| scale(perp(*g), sign))
        .map(|t| {
            let worst = gradients
                .iter()
                .map(|g| dot(t, *g))
                .fold(f64::INFINITY, f64::min);
            (worst, t)
        })
        .max_by(|x, y| x.0.total_cmp(&y.0))
        .map(|(_, t)| t)
}

/// The wall tracer: one lap of the level set `D = distance` with the surface
/// on `side`, from the point of it nearest the start.
fn follow(
    obstacles: &[Obstacle],
    start: Point,
    heading: f64,
    side: Side,
    following: f64,
    parameters: &TraceParameters,
) -> Result<Vec<Point>, TraceError> {
    let finite = start[0].is_finite() && start[1].is_finite() && heading.is_finite();
    if !finite {
        return Err(TraceError::BadNumbers { what: "start" });
    }
    if !(following.is_finite() && following > 0.0) {
        return Err(TraceError::BadNumbers { what: "distance" });
    }
    if !(parameters.step.is_finite() && parameters.step > 0.0) {
        return Err(TraceError::BadNumbers { what: "step" });
    }
    let reach = following + parameters.margin;
    if let Some((d, _, i)) = nearest(obstacles, start)
        && d < 0.0
    {
        return Err(TraceError::StartInsideObstacle {
            start,
            obstacle: obstacles[i].owner.clone(),
        });
    }
    let nothing = TraceError::NothingToFollow { side, start, reach };
    let Some((d, q, i)) = nearest_on_side(obstacles, start, heading, side) else {
        return Err(nothing);
    };
    if d > reach {
        return Err(nothing);
    }
    let away = normalize(sub(start, q)).ok_or(TraceError::StartInsideObstacle {
        start,
        obstacle: obstacles[i].owner.clone(),
    })?;
    let guess = add(q, scale(away, obstacles[i].radius + following));
    let no_room = TraceError::NoRoom {
        near: guess,
        distance: following,
    };
    let first = project(obstacles, guess, following, 50).ok_or(no_room.clone())?;

    let step = parameters.step.min(following / 5.0);
    let sign = match side {
        Side::Left => 1.0,
        Side::Right => -1.0,
    };
    let first_heading = tangent(obstacles, first, sign).ok_or(no_room.clone())?;

    let perimeter: f64 = obstacles
        .iter()
        .map(|o| 2.0 * distance(o.a, o.b) + 2.0 * PI * (o.radius + following))
        .sum();
    let limit = 1.5 * perimeter + 10.0;
    let max_steps = parameters
        .max_steps
        .min((limit / step * 4.0).ceil().min(usize::MAX as f64) as usize);

    let mut path = vec![first];
    let mut length = 0.0;
    let mut p = first;
    let mut left_start = false;
    // Only obstacles that can be nearest to a point within RADIUS of
    // `centre` are searched: if D(centre) is the distance to the nearest,
    // any point q within RADIUS has D(q) <= D(centre) + RADIUS, and an
    // obstacle farther than D(centre) + 2 RADIUS from the centre is farther
    // than that from q. The list is rebuilt when the trace has moved a
    // quarter of RADIUS, so every point a step looks at stays within RADIUS.
    const RADIUS: f64 = 1.0;
    let mut centre = first;
    let mut local = near_obstacles(obstacles, centre, RADIUS);
    for steps in 0..max_steps {
        if distance(p, centre) > RADIUS / 4.0 {
            centre = p;
            local = near_obstacles(obstacles, centre, RADIUS);
        }
        let heading = tangent(&local, p, sign).ok_or(no_room.clone())?;
        let ahead = add(p, scale(heading, step));
        // If the projection fails (a tight spot), keep the unprojected step;
        // the next one corrects it.
        let next = project(&local, ahead, following, 8).unwrap_or(ahead);
        length += distance(p, next);
        if !left_start && distance(next, first) > 3.0 * step {
            left_start = true;
        }
        if left_start
            && crate::geometry::point_segment_distance(first, p, next) <= step
            && dot(heading, first_heading) > 0.0
        {
            path.push(first);
            return Ok(path);
        }
        path.push(next);
        p = next;
        if length > limit {
            return Err(TraceError::NotClosed {
                length,
                limit,
                steps: steps + 1,
                end: p,
            });
        }
    }
    Err(TraceError::NotClosed {
        length,
        limit,
        steps: max_steps,
        end: p,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{DoorEvent, StartPose};

    fn world(extra: &str) -> World {
        let text = format!(
            r##"
            name = "t"
            [[materials]]
            name = "m"
            colour = "#808080"
            [[rooms]]
            name = "r"
            polygon = [[0, 0], [10, 0], [10, 10], [0, 10]]
            floor = "m"
            ceiling = "m"
            {extra}
            "##
        );
        World::from_toml_str(&text, "test").unwrap()
    }

    fn follow_route(side: Side, x: f64, y: f64, heading: f64, d: f64) -> Route {
        Route::WallFollow {
            name: "r".into(),
            start: StartPose {
                position: [x, y],
                heading_deg: heading,
            },
            side,
            distance: d,
            laps: 2,
        }
    }

    #[test]
    fn rectangle_lap_left_and_right() {
        // Walls of thickness 0.2 round a 6 x 4 m box: inner faces 0.1 m in;
        // at 0.4 m more the level set is a (6 - 1) x (4 - 1) = 5 x 3 m
        // rectangle, 16 m round.
        let w = world(
            r#"[[walls]]
            points = [[0, 0], [6, 0], [6, 4], [0, 4]]
            closed = true
            thickness = 0.2
            material = "m""#,
        );
        for (side, heading) in [(Side::Right, 0.0), (Side::Left, 180.0)] {
            let lap = trace(&w, &follow_route(side, 3.0, 0.7, heading, 0.4)).unwrap();
            assert!(
                (lap.lap_length - 16.0).abs() < 0.01,
                "{side:?}: {}",
                lap.lap_length
            );
            assert_eq!(lap.path.first(), lap.path.last());
            assert!((lap.total_length() - 32.0).abs() < 0.02);
            // Every point keeps 0.4 m from the faces: inside the 5 x 3 box.
            for p in &lap.path {
                assert!(p[0] > 0.5 - 1e-6 && p[0] < 5.5 + 1e-6 && p[1] > 0.5 - 1e-6);
            }
        }
    }

    #[test]
    fn right_hand_runs_counter_clockwise_inside_a_room() {
        // With the wall on the right inside a room, the robot goes round
        // counter-clockwise: starting on the south wall it heads east.
        let w = world(
            r#"[[walls]]
            points = [[0, 0], [6, 0], [6, 4], [0, 4]]
            closed = true
            material = "m""#,
        );
        let lap = trace(&w, &follow_route(Side::Right, 3.0, 0.5, 0.0, 0.5)).unwrap();
        assert!(lap.path[10][0] > lap.path[0][0]);
        // Signed area of the lap is positive: counter-clockwise.
        assert!(crate::geometry::signed_area(&lap.path) > 0.0);
    }

    #[test]
    fn open_doorway_leads_round_the_jamb() {
        // Two 4 x 4 rooms side by side with a 2 m doorway in the middle wall
        // (x = 4, y 1..3). Right-hand following from the left room's south
        // wall goes through the doorway into the right room and back: the
        // lap is the offset of the dumbbell outline. Thin walls (0.02 m), d =
        // 0.5: the outer rectangle offset is 8 - 1.02 by 4 - 1.02; the middle
        // wall's two stubs (y 0..1 and 3..4) each cut a notch. Closed, the
        // door keeps the robot in the left room: a 2.98 x 2.98 square.
        let doors = |open: bool| {
            format!(
                r#"[[walls]]
                points = [[0, 0], [8, 0], [8, 4], [0, 4]]
                closed = true
                thickness = 0.02
                material = "m"
                [[walls]]
                points = [[4, 0], [4, 4]]
                thickness = 0.02
                material = "m"
                [[doors]]
                name = "d"
                centre = [4, 2]
                width = 2
                open = {open}
                material = "m""#
            )
        };
        let closed = trace(
            &world(&doors(false)),
            &follow_route(Side::Right, 2.0, 0.5, 0.0, 0.5),
        )
        .unwrap();
        assert!(
            (closed.lap_length - 4.0 * 2.98).abs() < 0.02,
            "{}",
            closed.lap_length
        );
        let open = trace(
            &world(&doors(true)),
            &follow_route(Side::Right, 2.0, 0.5, 0.0, 0.5),
        )
        .unwrap();
        // The lap reaches into the right room.
        assert!(open.path.iter().any(|p| p[0] > 6.0));
        // Length by hand: outer offset rectangle 6.98 x 2.98 = 19.92 m, less
        // what the two stubs take out. Each stub (a capsule of radius 0.51
        // round x = 4, y from the wall to 1) replaces 1.02 m of the straight
        // line along the outer wall by two legs up to the jamb's arc: going
        // in from y = 0.51 to the jamb centre height y = 1, 0.49 m up each
        // side, plus a half circle of radius 0.51 round the jamb end, minus
        // the 1.02 m of straight line it replaces:
        // 2 * 0.49 + pi * 0.51 - 1.02 = 1.5622 m per stub.
        let expected = 19.92 + 2.0 * (2.0 * 0.49 + PI * 0.51 - 1.02);
        assert!(
            (open.lap_length - expected).abs() < 0.03,
            "{} vs {expected}",
            open.lap_length
        );
    }

    #[test]
    fn scheduled_door_state_at_time_zero() {
        let door = Door {
            name: "d".into(),
            centre: [0.0, 0.0],
            width: 1.0,
            open: true,
            schedule: vec![
                DoorEvent {
                    time: 0.0,
                    open: false,
                },
                DoorEvent {
                    time: 5.0,
                    open: true,
                },
            ],
            material: "m".into(),
            frame: None,
        };
        assert!(!door.is_open_at(0.0));
        assert!(!door.is_open_at(4.9));
        assert!(door.is_open_at(5.0));
    }

    #[test]
    fn errors_instead_of_loops() {
        let w = world(
            r#"[[walls]]
            points = [[0, 0], [6, 0], [6, 4], [0, 4]]
            closed = true
            material = "m""#,
        );
        // Nothing on the left within 0.5 + 0.5 m when facing east at (3, 2).
        let error = trace(&w, &follow_route(Side::Left, 3.0, 2.0, 0.0, 0.5)).unwrap_err();
        assert!(
            matches!(error, TraceError::NothingToFollow { .. }),
            "{error}"
        );
        // A corridor 0.8 m wide cannot keep 0.5 m from both walls.
        let narrow = world(
            r#"[[walls]]
            points = [[0, 0], [6, 0], [6, 0.8], [0, 0.8]]
            closed = true
            thickness = 0.02
            material = "m""#,
        );
        let error = trace(&narrow, &follow_route(Side::Right, 3.0, 0.4, 0.0, 0.5)).unwrap_err();
        assert!(matches!(error, TraceError::NoRoom { .. }), "{error}");
        // A step budget that is too small gives NotClosed.
        let error = trace_with(
            &w,
            &follow_route(Side::Right, 3.0, 0.5, 0.0, 0.5),
            &TraceParameters {
                max_steps: 10,
                ..TraceParameters::default()
            },
        )
        .unwrap_err();
        assert!(
            matches!(error, TraceError::NotClosed { steps: 10, .. }),
            "{error}"
        );
    }

    #[test]
    fn waypoints_close_their_loop() {
        let w = world("");
        let route = Route::Waypoints {
            name: "w".into(),
            points: vec![[1.0, 1.0], [4.0, 1.0], [4.0, 5.0]],
            laps: 1,
        };
        // 3 + 4 + 5 (the 3-4-5 triangle) = 12 m.
        let lap = trace(&w, &route).unwrap();
        assert!((lap.lap_length - 12.0).abs() < 1e-12);
        assert_eq!(lap.path.len(), 4);
    }
}
