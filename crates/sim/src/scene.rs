//! The world as a rapier3d physics scene, and the robot body moving in it.
//!
//! - Walls: each straight piece of a wall polyline becomes a fixed cuboid
//!   of the wall's thickness and height, extended by half the thickness at
//!   the plan's joints (its polyline's corners, and its ends on another
//!   wall's vertex), with the doorways set in it cut out. The pieces, their
//!   joints and where each doorway cuts them are the world's
//!   [`worlds::plan::Plan`], the one the route tracer, the sensors' ray-cast
//!   geometry and the floor-plan picture use.
//! - Doors: each doorway gets a door-leaf cuboid filling the gap, enabled
//!   while the door is closed and disabled while it is open (as
//!   [`WorldState::doors_open`] says); for a wall-following drive, each
//!   doorway the doorway rule passes by also gets a steering bridge
//!   ([`Scene::bridge_doorways`]).
//! - The robot's body is set upright again whenever it leans
//!   ([`MAX_TILT`]; rapier's rotation locks leak).
//! - Furniture: fixed cuboids and upright cylinders, raised by their
//!   elevation (a board hung above the robot's body never touches it).
//! - Door frames and skirting are not in the scene: they stand out 1.5–2
//!   cm from a wall's face, far less than the room the robot keeps.
//! - People: kinematic bodies (upright cylinders) moved each step to where
//!   [`WorldState::people`] puts them. They never push the robot (their
//!   solver groups are empty): a scripted person walks its path whatever
//!   the robot does, so one overtaking the robot from behind, which a real
//!   pedestrian would step round, would otherwise shove it off its route
//!   with a kinematic body's unbounded force (it shoved `ulrich-office`'s
//!   `corridor-follow` drive past the lab door the trace enters). The robot
//!   still stops for anyone ahead ([`Scene::ahead_clearance`], the robot
//!   module's "People"), and the sensors see people as before.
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
use worlds::{Shape, ValidPlan, World};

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

/// The most the robot's axis may lean from the vertical before
/// [`Scene::step`] sets it upright again, in radians (1 mrad: the body's top,
/// 0.4 m above its centre, then moves 0.4 mm).
pub const MAX_TILT: f64 = 1e-3;

/// The physics scene of one world: static building, moving people and doors,
/// and the robot.
pub struct Scene {
    physics: PhysicsWorld,
    /// The fixed body every static collider hangs on.
    ground: RigidBodyHandle,
    robot: RigidBodyHandle,
    /// Door-leaf collider of each door, indexed like `world.doors`.
    door_leaves: Vec<ColliderHandle>,
    /// The steering bridge of each door a wall follower passes by (see
    /// [`Scene::bridge_doorways`]), indexed like `world.doors`.
    bridges: Vec<Option<ColliderHandle>>,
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

impl Scene {
    /// Build the scene of the world `valid` is the plan of
    /// ([`World::valid_plan`](worlds::World::valid_plan)), with the robot
    /// at `start`: the world has been validated (every size finite and
    /// positive, every door placed), so nothing is checked again here.
    /// `body` is a checked configuration's ([`crate::config::check`]).
    ///
    /// Errors: fewer than 8 steering range sensors
    /// ([`SimError::InvalidGeometry`]).
    pub(crate) fn new(
        valid: &ValidPlan<'_>,
        body: &RobotBody,
        start: Pose2,
    ) -> Result<Self, SimError> {
        let (world, plan) = (valid.world(), valid.plan());
        if body.range_count < 8 {
            return Err(SimError::InvalidGeometry {
                entity: "robot".into(),
                quantity: "range_count",
                value: body.range_count as f64,
                expected: "at least 8 range sensors",
            });
        }

        let mut physics = PhysicsWorld {
            gravity: Vector::ZERO,
            ..PhysicsWorld::default()
        };
        physics.integration_parameters.dt = 1.0 / 20.0;

        let ground = physics.insert_body(RigidBodyBuilder::fixed());
        // Which segment each door sits in, where its doorway cuts it, and
        // which wall ends are joints: the world's one plan.
        let along = |piece: &worlds::plan::WallPiece, t: f64| {
            [
                piece.a[0] + piece.direction[0] * t,
                piece.a[1] + piece.direction[1] * t,
            ]
        };
        for piece in &plan.pieces {
            let wall = &world.walls[piece.wall];
            let gaps = piece
                .doors
                .iter()
                .filter_map(|&d| plan.doorway(d).map(|site| (site.start, site.end)))
                .collect();
            // Extend each piece by half the thickness at the plan's joints
            // (its own polyline's corners and its ends on another wall's
            // vertex) so the pieces meeting there close without a notch,
            // as the sensors' geometry does.
            let half = wall.thickness / 2.0;
            let (corner_start, corner_end) = (piece.joint_start, piece.joint_end);
            for (t0, t1) in cut_gaps(piece.length, gaps) {
                let ext0 = if corner_start && t0 <= 0.0 { half } else { 0.0 };
                let ext1 = if corner_end && t1 >= piece.length {
                    half
                } else {
                    0.0
                };
                let collider = segment_cuboid(
                    along(piece, t0 - ext0),
                    along(piece, t1 + ext1),
                    wall.thickness,
                    wall.height,
                );
                physics.insert_collider(collider, Some(ground));
            }
        }
        let mut door_leaves = Vec::with_capacity(world.doors.len());
        for (d, door) in world.doors.iter().enumerate() {
            let site = valid.doorway(d);
            let piece = &plan.pieces[site.piece];
            let wall = &world.walls[site.wall];
            let leaf = segment_cuboid(
                along(piece, site.start),
                along(piece, site.end),
                wall.thickness,
                wall.height,
            )
            .enabled(!door.open);
            door_leaves.push(physics.insert_collider(leaf, Some(ground)));
        }
        for item in &world.furniture {
            let collider = match &item.shape {
                Shape::Box {
                    centre,
                    size,
                    rotation_deg,
                } => ColliderBuilder::cuboid(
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
                .friction_combine_rule(CoefficientCombineRule::Min),
                Shape::Cylinder { centre, radius } => upright_cylinder(*radius, item.height)
                    .translation(Vector::new(
                        centre[0] as f32,
                        centre[1] as f32,
                        (item.elevation + item.height / 2.0) as f32,
                    )),
            };
            physics.insert_collider(collider, Some(ground));
        }
        let initial = WorldState::at(world, 0.0);
        let mut people = Vec::with_capacity(world.people.len());
        for (p, person) in world.people.iter().enumerate() {
            let at = initial.people[p];
            let (handle, _) = physics.insert(
                RigidBodyBuilder::kinematic_position_based().translation(Vector::new(
                    at[0] as f32,
                    at[1] as f32,
                    (person.height / 2.0) as f32,
                )),
                // Seen by every query, pushing nothing (module docs).
                upright_cylinder(person.radius, person.height)
                    .solver_groups(InteractionGroups::none()),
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
            ground,
            robot,
            door_leaves,
            bridges: vec![None; world.doors.len()],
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

    /// Make every doorway that a wall follower keeping `distance` metres
    /// from the nearest surface passes by (the doorway rule,
    /// [`worlds::plan::Doorway::passed_by`]) read as closed to the steering
    /// range sensors while its door is open: a sensor collider filling the
    /// doorway, which [`Scene::ranges`] sees and nothing collides with (nor
    /// does [`Scene::ahead_clearance`] see it). So the follower passes by
    /// the doorways the planned trace ([`worlds::route::obstacles_for`])
    /// passes by, whatever its readings make of the jambs, and enters the
    /// others. Doorways are the valid world's plan's.
    pub fn bridge_doorways(&mut self, valid: &ValidPlan<'_>, distance: f64) {
        let (world, plan) = (valid.world(), valid.plan());
        let open = WorldState::at(world, 0.0).doors_open;
        for (d, bridge) in self.bridges.iter_mut().enumerate() {
            let site = valid.doorway(d);
            if !site.passed_by(distance) {
                continue;
            }
            let piece = &plan.pieces[site.piece];
            let wall = &world.walls[site.wall];
            let at = |t: f64| {
                [
                    piece.a[0] + piece.direction[0] * t,
                    piece.a[1] + piece.direction[1] * t,
                ]
            };
            let collider =
                segment_cuboid(at(site.start), at(site.end), wall.thickness, wall.height)
                    .sensor(true)
                    .enabled(open.get(d).copied().unwrap_or(false));
            let ground = self.ground;
            *bridge = Some(self.physics.insert_collider(collider, Some(ground)));
        }
    }

    /// Doors and people as `state` has them: door leaves enabled while
    /// closed (steering bridges while open), people moved (kinematically, over the next step) to their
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
            if let Some(collider) = self
                .bridges
                .get(d)
                .copied()
                .flatten()
                .and_then(|h| self.physics.colliders.get_mut(h))
                && collider.is_enabled() != open
            {
                collider.set_enabled(open);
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

    /// Advance the physics by one time step, and set the robot upright
    /// again if it has tipped over by more than [`MAX_TILT`].
    pub fn step(&mut self) {
        self.physics.step();
        self.keep_upright();
    }

    /// Set the robot's body upright (its rotation a pure turn about z, no
    /// angular velocity about x or y) when its axis leans more than
    /// [`MAX_TILT`] from the vertical.
    ///
    /// Rapier's locks on the body's rotations about x and y (set by
    /// `enabled_rotations`) do not hold exactly: a lean of 1e-9 rad left by
    /// rounding grows by itself, about a hundredfold every 400 s of
    /// driving, so that after an hour the 0.8 m tall body lies nearly on
    /// its side, touches walls it is far from, and sticks (`duckett-c`,
    /// seeds 2 and 3, four laps: in the print bay at t = 3300 s). Below the
    /// bound the body is left alone, so the drive's bits are those of the
    /// physics as it was wherever the lean stays small.
    fn keep_upright(&mut self) {
        let Some(body) = self.physics.bodies.get_mut(self.robot) else {
            return;
        };
        let up = *body.rotation() * Vector::Z;
        if f64::from(up.x).hypot(f64::from(up.y)) <= MAX_TILT {
            return;
        }
        let forward = *body.rotation() * Vector::X;
        let heading = forward.y.atan2(forward.x);
        body.set_rotation(Rotation::from_rotation_z(heading), false);
        let w = body.angvel();
        body.set_angvel(Vector::new(0.0, 0.0, w.z), false);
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
        let filter = QueryFilter::default()
            .exclude_sensors()
            .exclude_rigid_body(self.robot);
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
    fn a_person_walking_into_the_standing_robot_does_not_shove_it() {
        // A person walks along y = 2 through the robot, which stands still
        // at (3, 2.1): the person's path overlaps the robot's body for a
        // second. Before people's solver groups were emptied, the kinematic
        // person pushed the robot 0.95 m away.
        let world = worlds::World::from_toml_str(
            r##"
            name = "overtake"
            [[materials]]
            name = "paint"
            colour = "#c8c8b4"
            [[walls]]
            points = [[0, 0], [8, 0], [8, 4], [0, 4]]
            closed = true
            material = "paint"
            [[rooms]]
            name = "room"
            polygon = [[0, 0], [8, 0], [8, 4], [0, 4]]
            floor = "paint"
            ceiling = "paint"
            [[people]]
            name = "walker"
            path = [[1, 2], [7, 2]]
            speed = 1.2
            clothing = "#2e6e3e"
            [[routes]]
            kind = "waypoints"
            name = "stay"
            points = [[3, 2.1], [5, 2.1]]
            "##,
            "overtake.toml",
        )
        .expect("parses");
        let valid = world.valid_plan().expect("valid");
        let start = Pose2::new(3.0, 2.1, 0.0);
        let mut scene = Scene::new(&valid, &RobotBody::default(), start).expect("builds");
        for step in 0..100 {
            scene.apply_state(&world, &WorldState::at(&world, step as f64 * scene.dt()));
            scene.drive(0.0, 0.0);
            scene.step();
        }
        let pose = scene.robot_pose();
        let moved = (pose.x - start.x).hypot(pose.y - start.y);
        assert!(
            moved < 1e-3,
            "the robot moved {moved} m to ({}, {})",
            pose.x,
            pose.y
        );
    }
}
