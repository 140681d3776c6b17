//! The walls as every stage builds them: which wall segment each door sits
//! in, where its doorway cuts that segment, and which wall ends are joints
//! (extended at corners) and which are free ends.
//!
//! One rule, decided here: validation, the route tracer
//! ([`crate::route::obstacles_at_start`]), the floor-plan picture
//! ([`crate::render`]) and the simulator's physics scene and sensor
//! geometry take their walls from a [`Plan`], so a doorway the robot
//! drives through is the doorway the sensors see and the trace and the
//! picture show, and the walls' ends are extended at the same joints in
//! the physics scene and the sensors' geometry.
//!
//! - **A door's segment** is the wall segment nearest its centre
//!   ([`crate::topology::door_placement`]); the centre must lie within half
//!   the wall's thickness plus [`DOOR_TOLERANCE`] of that segment's centre
//!   line, and the doorway (`width` wide, centred at the foot of the centre
//!   on the segment) must fit inside the segment.
//! - **The doorway** cuts the interval `[along − width/2, along + width/2]`
//!   (metres from the segment's start) out of the segment, for the wall's
//!   full thickness.
//! - **Joints.** A segment's end is a joint when the wall's polyline goes on
//!   from it (a corner within the polyline, or any end of a closed wall), or
//!   when another wall has a vertex there (within [`JOINT_TOLERANCE`]): the
//!   stages that build walls as rectangles extend them by half the
//!   thickness there, so the pieces meeting at a corner close without a
//!   notch. Other ends are free ends: a wall stops square at its end point.
//!
//! - **The doorway rule.** A wall follower keeping `distance` metres from
//!   the nearest surface enters an open doorway at least
//!   `2 distance + thickness` wide and passes by a narrower one as though
//!   its door were closed ([`Doorway::passed_by`]). The route tracer
//!   ([`crate::route::obstacles_for`]) bridges a passed doorway with a
//!   leaf; the simulator's wall follower steers by range readings in which
//!   a passed doorway reads as closed. Why the wall's thickness: the tracer
//!   models walls as capsules, whose round ends reach half the thickness
//!   into the opening, so its level set enters at exactly this width; a
//!   follower of square jambs, steering by echoes, would enter from `2
//!   distance`, and between the two the trace and the drive used to
//!   disagree. One rule for both closes that band.
//!
//! A plan is built from a world whose numbers are sound; [`Plan::new`]
//! reports the placement errors [`crate::World::validate`] reports (it runs
//! this same code), so a valid world always has a plan.
//! [`crate::World::valid_plan`] is the gate the simulator uses: a
//! [`ValidPlan`], the plan of a world that passed validation's building
//! checks with every material name resolved, after which no stage checks a
//! size, a name or a placement again. Only validation makes one, so a stage
//! that takes a `&ValidPlan` cannot be handed an unchecked world.

use crate::error::ValidationError;
use crate::geometry::{distance, dot, scale, sub};
use crate::model::{Point, World};
use crate::route::wall_segments;
pub use crate::topology::DOOR_TOLERANCE;
use crate::topology::door_placement;

/// How close another wall's vertex must be to a segment's end for the end
/// to count as a joint, in metres (1 mm).
pub const JOINT_TOLERANCE: f64 = 1e-3;

/// How far a doorway may run past its segment's ends before it does not
/// fit, in metres (rounding only).
const FIT_SLACK: f64 = 1e-9;

/// The walls of a world cut for its doors: every straight piece of every
/// wall, and where each door sits.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// Every wall segment of non-zero length, wall by wall, each wall's in
    /// polyline order (a closed wall's closing segment last).
    pub pieces: Vec<WallPiece>,
    /// Where each door sits, indexed like `world.doors`: `None` only in a
    /// [`Plan::lenient`] plan, for a door that cannot be placed.
    pub doorways: Vec<Option<Doorway>>,
}

/// One straight segment of a wall's polyline.
#[derive(Clone, Debug, PartialEq)]
pub struct WallPiece {
    /// Index of the wall in `world.walls`.
    pub wall: usize,
    /// Index of the segment in the wall (segment `i` runs from point `i`).
    pub segment: usize,
    /// The segment's start on the wall's centre line, in metres.
    pub a: Point,
    /// The segment's end, in metres.
    pub b: Point,
    /// Its length, in metres (always > 0).
    pub length: f64,
    /// The unit vector from `a` to `b`.
    pub direction: Point,
    /// Whether the start is a joint (see the module docs).
    pub joint_start: bool,
    /// Whether the end is a joint.
    pub joint_end: bool,
    /// The wall's length before this segment, in metres: the texture
    /// coordinate of `a` along the wall.
    pub travelled: f64,
    /// Indices (into `world.doors` and [`Plan::doorways`]) of the doors cut
    /// from this segment, by where their doorway starts.
    pub doors: Vec<usize>,
}

/// Where a door sits in its wall.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Doorway {
    /// Index of the wall in `world.walls`.
    pub wall: usize,
    /// Index of the segment in the wall.
    pub segment: usize,
    /// Index of the segment's piece in [`Plan::pieces`].
    pub piece: usize,
    /// The distance along the segment of the foot of the door's centre, in
    /// metres from the segment's start: `(c − a) · u` for the centre `c`,
    /// the segment's start `a` and unit direction `u`.
    pub along: f64,
    /// Where the doorway starts along the segment, in metres (≥ 0).
    pub start: f64,
    /// Where it ends, in metres (≤ the segment's length).
    pub end: f64,
    /// The segment's unit direction.
    pub direction: Point,
    /// Half the wall's thickness, in metres.
    pub half_thickness: f64,
}

/// How much narrower than the doorway rule's threshold a doorway must be
/// to be passed by, in metres (see [`Doorway::passed_by`]).
pub const DOORWAY_TOLERANCE: f64 = 1e-9;

impl Doorway {
    /// The doorway's width, in metres (`end − start`).
    pub fn width(&self) -> f64 {
        self.end - self.start
    }

    /// The doorway rule (module docs): whether a wall follower keeping
    /// `distance` metres from the nearest surface passes this doorway by
    /// when its door is open, rather than entering it: when the doorway is
    /// narrower than `2 distance` plus the wall's thickness. A doorway as
    /// wide as that to within a nanometre is entered: its width is the
    /// difference of two rounded positions along the wall, so "as wide as"
    /// must not depend on where along the wall the door stands (a 1.2 m
    /// door centred 5.5 m along measures 1.1999999999999993 m).
    pub fn passed_by(&self, distance: f64) -> bool {
        self.width() < 2.0 * (distance + self.half_thickness) - DOORWAY_TOLERANCE
    }
}

impl Plan {
    /// The plan of `world`: fails with every door that lies on no wall or
    /// does not fit in its segment ([`ValidationError::DoorNotOnWall`],
    /// [`ValidationError::DoorPastWallEnd`]), as validation reports them.
    pub fn new(world: &World) -> Result<Self, Vec<ValidationError>> {
        let (plan, errors) = Self::build(world);
        if errors.is_empty() {
            Ok(plan)
        } else {
            Err(errors)
        }
    }

    /// The plan of `world` whether or not its doors are placed well: a door
    /// off its wall or past its segment's end is cut from its nearest
    /// segment all the same (clamped to the segment), and only a door with
    /// no wall segment at all is left out (`None`). What the floor-plan
    /// picture draws for a world that need not be valid, and what the route
    /// tracer's obstacles use (so validation reports a misplaced door once,
    /// not again as every route leg it blocks).
    pub fn lenient(world: &World) -> Self {
        Self::build(world).0
    }

    /// Where door `door` (an index into `world.doors`) sits, if placed.
    pub fn doorway(&self, door: usize) -> Option<&Doorway> {
        self.doorways.get(door).and_then(Option::as_ref)
    }

    fn build(world: &World) -> (Self, Vec<ValidationError>) {
        let (sites, errors): (Vec<_>, Vec<_>) = place_doors(world).into_iter().unzip();
        (
            assemble(world, &sites),
            errors.into_iter().flatten().collect(),
        )
    }

    /// The pieces of wall `wall`, in polyline order.
    pub fn pieces_of(&self, wall: usize) -> impl Iterator<Item = &WallPiece> + '_ {
        self.pieces.iter().filter(move |p| p.wall == wall)
    }
}

/// A world that passed validation's building checks (numbers, names,
/// shapes, placement), with its [`Plan`], every door's [`Doorway`] and
/// every material name resolved to its index in `world.materials`: what
/// [`crate::World::valid_plan`] gives. Its fields are private and only
/// validation builds one, so holding one is the proof that the world was
/// checked: every number finite and in range, every name known, every door
/// in its wall.
#[derive(Clone, Debug)]
pub struct ValidPlan<'w> {
    world: &'w World,
    plan: Plan,
    doorways: Vec<Doorway>,
    materials: MaterialIndices,
}

/// Each material a valid world's entities name, as an index into
/// `world.materials`, resolved once by validation's name check.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct MaterialIndices {
    /// Each wall's material, indexed like `world.walls`.
    pub walls: Vec<usize>,
    /// Each wall's skirting material (the skirting's own, else the wall's),
    /// indexed like `world.walls`.
    pub skirtings: Vec<usize>,
    /// Each door's material, indexed like `world.doors`.
    pub doors: Vec<usize>,
    /// Each door's frame material (the frame's own, else the door's),
    /// indexed like `world.doors`.
    pub frames: Vec<usize>,
    /// Each furniture piece's material, indexed like `world.furniture`.
    pub furniture: Vec<usize>,
    /// Each room's floor material, indexed like `world.rooms`.
    pub floors: Vec<usize>,
    /// Each room's ceiling material, indexed like `world.rooms`.
    pub ceilings: Vec<usize>,
}

impl<'w> ValidPlan<'w> {
    /// Validation's checks passed: `plan` is `world`'s plan and `materials`
    /// its names resolved. `None` only if a door has no doorway, which
    /// [`Plan::new`] never leaves without an error.
    pub(crate) fn new(world: &'w World, plan: Plan, materials: MaterialIndices) -> Option<Self> {
        let doorways = plan.doorways.iter().copied().collect::<Option<Vec<_>>>()?;
        Some(Self {
            world,
            plan,
            doorways,
            materials,
        })
    }

    /// The world that was validated.
    pub fn world(&self) -> &'w World {
        self.world
    }

    /// Its walls cut for their doors.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// Where door `door` (an index into `world.doors`) sits: every door of
    /// a valid world has its doorway.
    pub fn doorway(&self, door: usize) -> &Doorway {
        &self.doorways[door]
    }

    /// Every material name, resolved.
    pub fn materials(&self) -> &MaterialIndices {
        &self.materials
    }
}

/// Each door's site by the one rule (its nearest segment, the doorway
/// clamped to it), and the validation error when it is not well placed.
/// Doors with a non-finite centre or width, or no wall segment at all, have
/// no site.
fn place_doors(world: &World) -> Vec<(Option<Doorway>, Option<ValidationError>)> {
    world
        .doors
        .iter()
        .map(|door| {
            let not_on_wall = |wall, distance, tolerance| ValidationError::DoorNotOnWall {
                door: door.name.clone(),
                centre: door.centre,
                wall,
                distance,
                tolerance,
            };
            let placement = (door.centre.iter().all(|v| v.is_finite()) && door.width.is_finite())
                .then(|| door_placement(world, door))
                .flatten();
            let Some(p) = placement else {
                return (None, Some(not_on_wall(None, f64::INFINITY, DOOR_TOLERANCE)));
            };
            let half = door.width / 2.0;
            let (a, _) = wall_segments(&world.walls[p.wall].points, world.walls[p.wall].closed)
                .nth(p.segment)
                .unwrap_or(([0.0; 2], [0.0; 2]));
            let along = dot(sub(door.centre, a), p.direction);
            let error = if !p.on_wall() {
                Some(not_on_wall(
                    Some(p.wall),
                    p.offset,
                    p.half_thickness + DOOR_TOLERANCE,
                ))
            } else if along - half < -FIT_SLACK || along + half > p.segment_length + FIT_SLACK {
                Some(ValidationError::DoorPastWallEnd {
                    door: door.name.clone(),
                    width: door.width,
                    wall: p.wall,
                    segment: p.segment,
                    along,
                    segment_length: p.segment_length,
                })
            } else {
                None
            };
            let site = Doorway {
                wall: p.wall,
                segment: p.segment,
                piece: usize::MAX, // set by `assemble`
                along,
                start: (along - half).clamp(0.0, p.segment_length),
                end: (along + half).clamp(0.0, p.segment_length),
                direction: p.direction,
                half_thickness: p.half_thickness,
            };
            (Some(site), error)
        })
        .collect()
}

/// The pieces of every wall with the placed doors cut from them.
fn assemble(world: &World, sites: &[Option<Doorway>]) -> Plan {
    let mut pieces = Vec::new();
    let mut doorways: Vec<Option<Doorway>> = sites.to_vec();
    for (w, wall) in world.walls.iter().enumerate() {
        let segments: Vec<(Point, Point)> = wall_segments(&wall.points, wall.closed).collect();
        let n = segments.len();
        let mut travelled = 0.0;
        for (k, &(a, b)) in segments.iter().enumerate() {
            let length = distance(a, b);
            if length.is_nan() || length <= 0.0 {
                continue;
            }
            let mut doors: Vec<usize> = doorways
                .iter()
                .enumerate()
                .filter_map(|(d, s)| s.filter(|s| s.wall == w && s.segment == k).map(|_| d))
                .collect();
            doors.sort_by(|&x, &y| {
                let (x, y) = (
                    doorways[x].map_or(0.0, |s| s.start),
                    doorways[y].map_or(0.0, |s| s.start),
                );
                x.total_cmp(&y)
            });
            for &d in &doors {
                if let Some(site) = doorways[d].as_mut() {
                    site.piece = pieces.len();
                }
            }
            pieces.push(WallPiece {
                wall: w,
                segment: k,
                a,
                b,
                length,
                direction: scale(sub(b, a), 1.0 / length),
                joint_start: k > 0 || wall.closed || meets_other_wall(world, w, a),
                joint_end: k + 1 < n || wall.closed || meets_other_wall(world, w, b),
                travelled,
                doors,
            });
            travelled += length;
        }
    }
    Plan { pieces, doorways }
}

/// Whether some wall other than `wall` has a vertex at `point` (within
/// [`JOINT_TOLERANCE`]).
fn meets_other_wall(world: &World, wall: usize, point: Point) -> bool {
    world.walls.iter().enumerate().any(|(i, w)| {
        i != wall
            && w.points
                .iter()
                .any(|&p| distance(p, point) < JOINT_TOLERANCE)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn world(walls_and_doors: &str) -> World {
        World::from_toml_str(
            &format!(
                r##"
                name = "plan"
                [[materials]]
                name = "paint"
                colour = "#c8c8b4"
                {walls_and_doors}
                [[rooms]]
                name = "room"
                polygon = [[0, 0], [10, 0], [10, 4], [0, 4]]
                floor = "paint"
                ceiling = "paint"
                "##
            ),
            "plan.toml",
        )
        .unwrap()
    }

    fn wall(points: &str, closed: bool) -> String {
        format!(
            "[[walls]]\npoints = {points}\nclosed = {closed}\nthickness = 0.2\nmaterial = \"paint\"\n"
        )
    }

    fn door(name: &str, centre: &str, width: f64) -> String {
        format!(
            "[[doors]]\nname = \"{name}\"\ncentre = {centre}\nwidth = {width}\nmaterial = \"paint\"\n"
        )
    }

    #[test]
    fn a_door_sits_in_the_nearest_segment_not_the_first_within_reach() {
        // Two walls 0.08 m apart, both within reach (0.1 + 0.01 m) of a door
        // at y = 0.07: it is 0.07 m from wall 0's centre line and 0.01 m
        // from wall 1's, so it sits in wall 1 (the rule the simulator used
        // to follow took wall 0, the first within reach).
        let w = world(&format!(
            "{}{}{}",
            wall("[[0, 0], [10, 0]]", false),
            wall("[[0, 0.08], [10, 0.08]]", false),
            door("d", "[4, 0.07]", 1.0)
        ));
        let plan = Plan::new(&w).unwrap();
        let site = plan.doorway(0).unwrap();
        assert_eq!((site.wall, site.segment, site.piece), (1, 0, 1));
        // By hand: 4 m along, the doorway 3.5 .. 4.5 m.
        assert_eq!((site.along, site.start, site.end), (4.0, 3.5, 4.5));
        assert_eq!(plan.pieces[1].doors, vec![0]);
        assert!(plan.pieces[0].doors.is_empty());
    }

    #[test]
    fn the_doorway_rule_passes_doorways_narrower_than_twice_the_distance_plus_the_wall() {
        // Walls 0.2 m thick, following at 0.5 m: the threshold is
        // 2 x 0.5 + 0.2 = 1.2 m. A 0.9 m and a 1.1 m doorway are passed by,
        // a 1.2 m and a 1.4 m one entered.
        let w = world(&format!(
            "{}{}{}{}{}",
            wall("[[0, 0], [10, 0]]", false),
            door("a", "[1, 0]", 0.9),
            door("b", "[3, 0]", 1.1),
            door("c", "[5.5, 0]", 1.2),
            door("d", "[8, 0]", 1.4)
        ));
        let plan = Plan::new(&w).unwrap();
        let passed: Vec<bool> = (0..4)
            .map(|d| plan.doorway(d).unwrap().passed_by(0.5))
            .collect();
        assert_eq!(passed, vec![true, true, false, false]);
        assert!((plan.doorway(3).unwrap().width() - 1.4).abs() < 1e-12);
    }

    #[test]
    fn joints_are_polyline_corners_closed_walls_and_other_walls_vertices() {
        // Wall 0 runs (0,0)-(4,0)-(4,3); wall 1 starts at wall 0's end
        // (4,3) and runs to (8,3); wall 2 is a closed square.
        let w = world(&format!(
            "{}{}{}",
            wall("[[0, 0], [4, 0], [4, 3]]", false),
            wall("[[4, 3], [8, 3]]", false),
            wall("[[6, 0], [7, 0], [7, 1], [6, 1]]", true)
        ));
        let plan = Plan::new(&w).unwrap();
        let joints: Vec<(usize, usize, bool, bool)> = plan
            .pieces
            .iter()
            .map(|p| (p.wall, p.segment, p.joint_start, p.joint_end))
            .collect();
        assert_eq!(
            joints,
            vec![
                (0, 0, false, true), // a free end at (0, 0), the corner at (4, 0)
                (0, 1, true, true),  // the corner, then wall 1's vertex (4, 3)
                (1, 0, true, false), // wall 0's vertex, then a free end
                (2, 0, true, true),
                (2, 1, true, true),
                (2, 2, true, true),
                (2, 3, true, true), // the closing segment
            ]
        );
        // Texture coordinates run on along each wall: 0, 4 m; 0; 0, 1, 2, 3 m.
        let travelled: Vec<f64> = plan.pieces.iter().map(|p| p.travelled).collect();
        assert_eq!(travelled, vec![0.0, 4.0, 0.0, 0.0, 1.0, 2.0, 3.0]);
    }

    #[test]
    fn doors_off_a_wall_or_past_its_end_are_refused_and_cut_when_lenient() {
        // "off": 0.3 m from the wall (reach 0.11 m); "past": 1 m wide,
        // centred 0.2 m from the segment's end; "fine": in the middle.
        let w = world(&format!(
            "{}{}{}{}",
            wall("[[0, 0], [10, 0]]", false),
            door("off", "[4, 0.3]", 1.0),
            door("past", "[9.8, 0]", 1.0),
            door("fine", "[5, 0]", 1.0)
        ));
        let errors = Plan::new(&w).unwrap_err();
        assert_eq!(errors.len(), 2, "{errors:?}");
        assert!(matches!(
            &errors[0],
            ValidationError::DoorNotOnWall { door, wall: Some(0), distance, .. }
                if door == "off" && (distance - 0.3).abs() < 1e-12
        ));
        assert!(matches!(
            &errors[1],
            ValidationError::DoorPastWallEnd { door, along, segment_length, .. }
                if door == "past" && (along - 9.8).abs() < 1e-12 && *segment_length == 10.0
        ));
        // Lenient, each is cut from its nearest segment, clamped to it.
        let lenient = Plan::lenient(&w);
        let cut = |d| lenient.doorway(d).map(|s| (s.start, s.end));
        assert_eq!(cut(0), Some((3.5, 4.5)));
        assert_eq!(cut(1), Some((9.3, 10.0)));
        assert_eq!(cut(2), Some((4.5, 5.5)));
        assert_eq!(lenient.pieces[0].doors, vec![0, 2, 1]);
        // No walls: no site.
        let bare = world(&door("d", "[1, 1]", 1.0));
        assert!(Plan::lenient(&bare).doorway(0).is_none());
        assert!(Plan::new(&bare).is_err());
    }
}
