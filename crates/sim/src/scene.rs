//! The world as a rapier3d physics scene, and the robot body moving in it.
//!
//! - Walls: each straight segment of a wall polyline becomes a fixed cuboid
//!   of the wall's thickness and height, with the gaps of the doors set in it
//!   cut out.
//! - Doors: each doorway gets a door-leaf cuboid filling the gap, enabled
//!   while the door is closed and disabled while it is open (as
//!   [`WorldState::doors_open`] says).
//! - Furniture: fixed cuboids and upright cylinders, raised by their
//!   elevation (a board hung above the robot's body never touches it).
//! - Door frames and skirting are not in the scene: they stand out 1.5–2
//!   cm from a wall's face, far less than the room the robot keeps.
//! - People: kinematic bodies (upright cylinders) moved each step to where
//!   [`WorldState::people`] puts them.
//! - The robot: a dynamic upright cylinder (a Nomad 200 is 0.27 m in
//!   radius) that may only translate in the plan and turn about z, driven by
//!   setting its velocity each step, so contacts stop it at anything solid.
//!
//! The plan frame is z-up (rapier's cylinders are y-aligned, so they are
//! rotated); gravity is zero (nothing falls; the robot's z is locked);
//! friction is 0 with the `Min` combine rule so the robot slides along a
//! wall it grazes instead of sticking to it.

use crate::{SimError, WorldState};
use observations::Pose2;
use rapier3d::prelude::*;
use serde::{Deserialize, Serialize};
use worlds::{Shape, World};

/// The robot's body and drive limits. `Default` is a Nomad 200-like robot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct RobotBody {
    /// Radius of the cylindrical body, in metres (default 0.27, a Nomad 200).
    #[schemars(range(min = 0.05, max = 2.0))]
    pub radius: f64,
    /// Height of the body, in metres (default 0.8).
    #[schemars(range(min = 0.1, max = 3.0))]
    pub height: f64,
    /// Height above the floor of the robot's own ring of range sensors used
    /// for steering, in metres (default 0.2: low enough to see anything the
    /// body can hit).
    #[schemars(range(min = 0.0, max = 3.0))]
    pub range_height: f64,
    /// Maximum range of the steering range sensors, in metres (default 5).
    #[schemars(range(min = 0.5, max = 50.0))]
    pub range_max: f64,
    /// Number of steering range sensors, evenly spaced round the body
    /// (default 72, every 5 degrees).
    #[schemars(range(min = 4, max = 720))]
    pub range_count: usize,
}

impl Default for RobotBody {
    fn default() -> Self {
        Self {
            radius: 0.27,
            height: 0.8,
            range_height: 0.2,
            range_max: 5.0,
            range_count: 72,
        }
    }
}

/// The physics scene of one world: static building, moving people and doors,
/// and the robot.
pub struct Scene {
    physics: PhysicsWorld,
    robot: RigidBodyHandle,
    /// Door-leaf collider of each door, indexed like `world.doors`.
    door_leaves: Vec<ColliderHandle>,
    /// Body of each person, indexed like `world.people`.
    people: Vec<RigidBodyHandle>,
    body: RobotBody,
    /// Unit directions of the steering range sensors in the robot frame
    /// (cos, sin), counter-clockwise from the heading.
    range_dirs: Vec<(f64, f64)>,
    /// The bearing of each of `range_dirs`, `sin.atan2(cos)` in radians
    /// (computed once: it was 8 % of a drive's time).
    range_bearings: Vec<f64>,
}

/// Wall segment pieces a door gap leaves: `(start, end)` distances along the
/// segment, in metres.
fn cut_gaps(length: f64, mut gaps: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    gaps.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut pieces = Vec::new();
    let mut at = 0.0;
    for (start, end) in gaps {
        if start > at {
            pieces.push((at, start));
        }
        at = f64::max(at, end);
    }
    if length > at {
        pieces.push((at, length));
    }
    // Slivers shorter than a millimetre are dropped.
    pieces.retain(|(a, b)| b - a > 1e-3);
    pieces
}

fn check_positive(entity: String, quantity: &'static str, value: f64) -> Result<(), SimError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SimError::InvalidGeometry {
            entity,
            quantity,
            value,
            expected: "a finite number > 0",
        })
    }
}

fn check_finite_point(entity: String, quantity: &'static str, p: [f64; 2]) -> Result<(), SimError> {
    for value in p {
        if !value.is_finite() {
            return Err(SimError::InvalidGeometry {
                entity,
                quantity,
                value,
                expected: "a finite coordinate",
            });
        }
    }
    Ok(())
}

/// A fixed, frictionless cuboid collider `length` long between `a` and
/// `b`, of full `thickness` and `height`, standing on the floor.
fn segment_cuboid(a: [f64; 2], b: [f64; 2], thickness: f64, height: f64) -> ColliderBuilder {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let length = dx.hypot(dy);
    let angle = dy.atan2(dx);
    ColliderBuilder::cuboid(
        (length / 2.0) as f32,
        (thickness / 2.0) as f32,
        (height / 2.0) as f32,
    )
    .translation(Vector::new(
        ((a[0] + b[0]) / 2.0) as f32,
        ((a[1] + b[1]) / 2.0) as f32,
        (height / 2.0) as f32,
    ))
    .rotation(Vector::new(0.0, 0.0, angle as f32))
    .friction(0.0)
    .friction_combine_rule(CoefficientCombineRule::Min)
}

/// An upright (z-aligned) cylinder collider builder standing on the floor.
fn upright_cylinder(radius: f64, height: f64) -> ColliderBuilder {
    ColliderBuilder::cylinder((height / 2.0) as f32, radius as f32)
        .rotation(Vector::new(std::f32::consts::FRAC_PI_2, 0.0, 0.0))
        .friction(0.0)
        .friction_combine_rule(CoefficientCombineRule::Min)
}

/// Where a door lies on a wall segment: the distance of its centre along
/// the segment, if its centre is within half the thickness of the centre line.
fn door_on_segment(centre: [f64; 2], a: [f64; 2], b: [f64; 2], thickness: f64) -> Option<f64> {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let length = dx.hypot(dy);
    if length <= 0.0 {
        return None;
    }
    let (ux, uy) = (dx / length, dy / length);
    let (px, py) = (centre[0] - a[0], centre[1] - a[1]);
    let along = px * ux + py * uy;
    let across = (-px * uy + py * ux).abs();
    let tolerance = thickness / 2.0 + 1e-6;
    (across <= tolerance && along >= -1e-6 && along <= length + 1e-6).then_some(along)
}

impl Scene {
    /// Build the scene of `world` with the robot at `start`.
    ///
    /// Errors: a door whose centre lies on no wall ([`SimError::DoorNotOnWall`]),
    /// a door wider than its segment ([`SimError::DoorDoesNotFit`]), or a
    /// non-finite or non-positive size ([`SimError::InvalidGeometry`]).
    pub fn new(world: &World, body: &RobotBody, start: Pose2) -> Result<Self, SimError> {
        check_positive("robot".into(), "radius", body.radius)?;
        check_positive("robot".into(), "height", body.height)?;
        check_positive("robot".into(), "range_max", body.range_max)?;
        if body.range_count < 8 {
            return Err(SimError::InvalidGeometry {
                entity: "robot".into(),
                quantity: "range_count",
                value: body.range_count as f64,
                expected: "at least 8 range sensors",
            });
        }
        check_finite_point("robot start".into(), "position", [start.x, start.y])?;

        let mut physics = PhysicsWorld {
            gravity: Vector::ZERO,
            ..PhysicsWorld::default()
        };
        physics.integration_parameters.dt = 1.0 / 20.0;

        let ground = physics.insert_body(RigidBodyBuilder::fixed());
        // Which door gaps each wall segment carries.
        let mut door_placed = vec![None; world.doors.len()];
        for (w, wall) in world.walls.iter().enumerate() {
            let entity = || format!("wall {w}");
            check_positive(entity(), "thickness", wall.thickness)?;
            check_positive(entity(), "height", wall.height)?;
            let mut points = wall.points.clone();
            if wall.closed && points.len() > 2 {
                points.push(points[0]);
            }
            for p in &points {
                check_finite_point(entity(), "point", *p)?;
            }
            let segments = points.len().saturating_sub(1);
            for (s, seg) in points.windows(2).enumerate() {
                let (a, b) = (seg[0], seg[1]);
                let length = (b[0] - a[0]).hypot(b[1] - a[1]);
                let mut gaps = Vec::new();
                for (d, door) in world.doors.iter().enumerate() {
                    if door_placed[d].is_some() {
                        continue;
                    }
                    let Some(along) = door_on_segment(door.centre, a, b, wall.thickness) else {
                        continue;
                    };
                    check_positive(format!("door {:?}", door.name), "width", door.width)?;
                    let (g0, g1) = (along - door.width / 2.0, along + door.width / 2.0);
                    if g0 < -1e-6 || g1 > length + 1e-6 {
                        return Err(SimError::DoorDoesNotFit {
                            door: door.name.clone(),
                            width: door.width,
                            wall: w,
                            segment: s,
                            length,
                        });
                    }
                    gaps.push((g0.max(0.0), g1.min(length)));
                    door_placed[d] = Some((a, b, g0.max(0.0), g1.min(length), wall.clone()));
                }
                let (ux, uy) = ((b[0] - a[0]) / length, (b[1] - a[1]) / length);
                let at = |t: f64| [a[0] + ux * t, a[1] + uy * t];
                // Extend each piece by half the thickness at the polyline's
                // corners so consecutive segments meet without a notch.
                for (t0, t1) in cut_gaps(length, gaps.clone()) {
                    let joint0 = wall.closed || s > 0;
                    let joint1 = wall.closed || s + 1 < segments;
                    let half = wall.thickness / 2.0;
                    let ext0 = if joint0 && t0 <= 0.0 { half } else { 0.0 };
                    let ext1 = if joint1 && t1 >= length { half } else { 0.0 };
                    let collider =
                        segment_cuboid(at(t0 - ext0), at(t1 + ext1), wall.thickness, wall.height);
                    physics.insert_collider(collider, Some(ground));
                }
            }
        }
        let mut door_leaves = Vec::with_capacity(world.doors.len());
        for (d, door) in world.doors.iter().enumerate() {
            let Some((a, b, g0, g1, wall)) = door_placed[d].take() else {
                return Err(SimError::DoorNotOnWall {
                    door: door.name.clone(),
                    centre: door.centre,
                });
            };
            let length = (b[0] - a[0]).hypot(b[1] - a[1]);
            let (ux, uy) = ((b[0] - a[0]) / length, (b[1] - a[1]) / length);
            let leaf = segment_cuboid(
                [a[0] + ux * g0, a[1] + uy * g0],
                [a[0] + ux * g1, a[1] + uy * g1],
                wall.thickness,
                wall.height,
            )
            .enabled(!door.open);
            door_leaves.push(physics.insert_collider(leaf, Some(ground)));
        }
        for item in &world.furniture {
            let entity = || format!("furniture {:?}", item.name);
            check_positive(entity(), "height", item.height)?;
            let collider = match &item.shape {
                Shape::Box {
                    centre,
                    size,
                    rotation_deg,
                } => {
                    check_finite_point(entity(), "centre", *centre)?;
                    check_positive(entity(), "size", size[0])?;
                    check_positive(entity(), "size", size[1])?;
                    ColliderBuilder::cuboid(
                        (size[0] / 2.0) as f32,
                        (size[1] / 2.0) as f32,
                        (item.height / 2.0) as f32,
                    )
                    .translation(Vector::new(
                        centre[0] as f32,
                        centre[1] as f32,
                        (item.elevation + item.height / 2.0) as f32,
                    ))
                    .rotation(Vector::new(0.0, 0.0, rotation_deg.to_radians() as f32))
                    .friction(0.0)
                    .friction_combine_rule(CoefficientCombineRule::Min)
                }
                Shape::Cylinder { centre, radius } => {
                    check_finite_point(entity(), "centre", *centre)?;
                    check_positive(entity(), "radius", *radius)?;
                    upright_cylinder(*radius, item.height).translation(Vector::new(
                        centre[0] as f32,
                        centre[1] as f32,
                        (item.elevation + item.height / 2.0) as f32,
                    ))
                }
            };
            physics.insert_collider(collider, Some(ground));
        }
        let initial = WorldState::at(world, 0.0);
        let mut people = Vec::with_capacity(world.people.len());
        for (p, person) in world.people.iter().enumerate() {
            let entity = || format!("person {:?}", person.name);
            check_positive(entity(), "radius", person.radius)?;
            check_positive(entity(), "height", person.height)?;
            let at = initial.people[p];
            let (handle, _) = physics.insert(
                RigidBodyBuilder::kinematic_position_based().translation(Vector::new(
                    at[0] as f32,
                    at[1] as f32,
                    (person.height / 2.0) as f32,
                )),
                upright_cylinder(person.radius, person.height),
            );
            if !initial.people_present[p]
                && let Some(body) = physics.bodies.get_mut(handle)
            {
                body.set_enabled(false);
            }
            people.push(handle);
        }
        let (robot, _) = physics.insert(
            RigidBodyBuilder::dynamic()
                .translation(Vector::new(
                    start.x as f32,
                    start.y as f32,
                    (body.height / 2.0) as f32,
                ))
                .rotation(Vector::new(0.0, 0.0, start.heading as f32))
                .enabled_translations(true, true, false)
                .enabled_rotations(false, false, true)
                .can_sleep(false)
                .ccd_enabled(true),
            upright_cylinder(body.radius, body.height)
                .restitution(0.0)
                .density(100.0),
        );
        let range_dirs: Vec<(f64, f64)> = (0..body.range_count)
            .map(|i| {
                let a = i as f64 * std::f64::consts::TAU / body.range_count as f64;
                (a.cos(), a.sin())
            })
            .collect();
        let range_bearings = range_dirs.iter().map(|&(dc, ds)| ds.atan2(dc)).collect();
        let mut scene = Self {
            physics,
            robot,
            door_leaves,
            people,
            body: body.clone(),
            range_dirs,
            range_bearings,
        };
        // Queries see nothing before the first step (CRATES.md trap 2).
        scene.physics.step();
        Ok(scene)
    }

    /// The physics time step, in seconds.
    pub fn dt(&self) -> f64 {
        f64::from(self.physics.integration_parameters.dt)
    }

    /// Set the physics time step, in seconds.
    pub fn set_dt(&mut self, dt: f64) {
        self.physics.integration_parameters.dt = dt as f32;
    }

    /// Doors and people as `state` has them: door leaves enabled while
    /// closed, people moved (kinematically, over the next step) to their
    /// positions, and those away disabled.
    pub fn apply_state(&mut self, world: &World, state: &WorldState) {
        for (d, &open) in state.doors_open.iter().enumerate() {
            if let Some(collider) = self
                .door_leaves
                .get(d)
                .and_then(|h| self.physics.colliders.get_mut(*h))
                && collider.is_enabled() == open
            {
                collider.set_enabled(!open);
            }
        }
        for (p, at) in state.people.iter().enumerate() {
            let (Some(handle), Some(person)) = (self.people.get(p), world.people.get(p)) else {
                continue;
            };
            let present = state.people_present.get(p).copied().unwrap_or(true);
            if let Some(body) = self.physics.bodies.get_mut(*handle) {
                // A person away has no body in the scene.
                if body.is_enabled() != present {
                    body.set_enabled(present);
                }
                body.set_next_kinematic_translation(Vector::new(
                    at[0] as f32,
                    at[1] as f32,
                    (person.height / 2.0) as f32,
                ));
            }
        }
    }

    /// Command the robot's forward speed (m/s, along its heading) and turn
    /// rate (rad/s, counter-clockwise) for the next step.
    pub fn drive(&mut self, speed: f64, turn_rate: f64) {
        let pose = self.robot_pose();
        if let Some(body) = self.physics.bodies.get_mut(self.robot) {
            body.set_linvel(
                Vector::new(
                    (speed * pose.heading.cos()) as f32,
                    (speed * pose.heading.sin()) as f32,
                    0.0,
                ),
                true,
            );
            body.set_angvel(Vector::new(0.0, 0.0, turn_rate as f32), true);
        }
    }

    /// Advance the physics by one time step.
    pub fn step(&mut self) {
        self.physics.step();
    }

    /// The robot's true pose: position in metres, heading in radians in (-pi, pi].
    pub fn robot_pose(&self) -> Pose2 {
        let Some(body) = self.physics.bodies.get(self.robot) else {
            return Pose2::default();
        };
        let t = body.translation();
        let forward = *body.rotation() * Vector::X;
        Pose2::new(
            f64::from(t.x),
            f64::from(t.y),
            f64::from(forward.y).atan2(f64::from(forward.x)),
        )
    }

    /// The robot body this scene was built with.
    pub fn body(&self) -> &RobotBody {
        &self.body
    }

    /// The robot's own steering range readings of the building: for each
    /// sensor `i` (bearing `i * 360 / range_count` degrees counter-clockwise
    /// from the heading), the distance from the robot's centre to the first
    /// wall, door leaf or piece of furniture along it, in metres, or `None`
    /// beyond `range_max`. People are not in these readings: the robot
    /// follows walls, not the people walking past (see
    /// [`Scene::ahead_clearance`] and [`crate::robot`], "People", for what
    /// stops it).
    pub fn ranges(&self) -> Vec<Option<f64>> {
        let filter = QueryFilter::only_fixed();
        self.cast_ring(filter, |_| true)
    }

    /// The distance to the nearest thing of any kind (people included)
    /// within `half_angle` radians of the heading, from the robot's centre,
    /// in metres; infinite when nothing is within `range_max`.
    pub fn ahead_clearance(&self, half_angle: f64) -> f64 {
        let filter = QueryFilter::default().exclude_rigid_body(self.robot);
        self.cast_ring(filter, |bearing| bearing.abs() <= half_angle)
            .into_iter()
            .flatten()
            .fold(f64::INFINITY, f64::min)
    }

    fn cast_ring(&self, filter: QueryFilter<'_>, wanted: impl Fn(f64) -> bool) -> Vec<Option<f64>> {
        let pose = self.robot_pose();
        let query = self.physics.query_pipeline_with_filter(filter);
        let origin = Vector::new(pose.x as f32, pose.y as f32, self.body.range_height as f32);
        let (c, s) = (pose.heading.cos(), pose.heading.sin());
        self.range_dirs
            .iter()
            .zip(&self.range_bearings)
            .map(|(&(dc, ds), &bearing)| {
                if !wanted(bearing) {
                    return None;
                }
                let (dx, dy) = (c * dc - s * ds, s * dc + c * ds);
                let ray = Ray::new(origin, Vector::new(dx as f32, dy as f32, 0.0));
                query
                    .cast_ray(&ray, self.body.range_max as f32, true)
                    .map(|(_, toi)| f64::from(toi))
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cut_gaps_leaves_the_pieces_between_doors() {
        // A 10 m segment with doors over [2, 3] and [6, 7.5]: pieces [0,2], [3,6], [7.5,10].
        let pieces = cut_gaps(10.0, vec![(6.0, 7.5), (2.0, 3.0)]);
        assert_eq!(pieces, vec![(0.0, 2.0), (3.0, 6.0), (7.5, 10.0)]);
        // A door at the very start leaves one piece.
        assert_eq!(cut_gaps(4.0, vec![(0.0, 1.0)]), vec![(1.0, 4.0)]);
    }

    #[test]
    fn door_on_segment_measures_along_and_across() {
        // Segment (0,0)-(10,0), thickness 0.2: a door at (4, 0.05) lies 4 m along.
        assert_eq!(
            door_on_segment([4.0, 0.05], [0.0, 0.0], [10.0, 0.0], 0.2),
            Some(4.0)
        );
        // 0.3 m off the centre line is more than half the thickness away.
        assert_eq!(
            door_on_segment([4.0, 0.3], [0.0, 0.0], [10.0, 0.0], 0.2),
            None
        );
    }
}
