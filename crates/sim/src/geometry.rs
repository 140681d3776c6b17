//! The plan index: the world's walls, doors, furniture and people as 2-D
//! primitives extruded between two heights, and fast 2-D ray casts through
//! them.
//!
//! A placebench world is a floor plan extruded upwards: every solid is a
//! footprint in the plan (a wall's outline, a box, a circle) standing between
//! two heights. A 3-D ray from a sensor therefore meets exactly the solids
//! its 2-D projection meets, at the same horizontal distances; only which
//! heights it passes at differs. So one 2-D cast per azimuth serves every
//! elevation of a camera column, and sonar and laser rays are 2-D already.
//!
//! The index is written here rather than taken from parry3d: a 2-D
//! Amanatides–Woo walk over a uniform grid of a few hundred segments touches
//! a handful of cells of a few segments each, with no 3-D box tests and no
//! tree descent, and returns *every* hit along a ray (what the camera needs,
//! since low furniture occludes only low elevations) in one pass. Through
//! parry3d's 3-D BVH a ring costs one ray per pixel rather than one per
//! column; here it is about an order of magnitude cheaper per ray as well
//! (see `benches/frame.rs`).
//!
//! What the primitives are:
//! - each straight piece of a wall polyline is outlined as a rectangle of the
//!   wall's thickness around its centre line (extended by half the thickness
//!   at joints, so neighbouring pieces close), with each door's gap cut out:
//!   the pieces, their joints and which segment each door's gap is cut from
//!   are the world's [`worlds::plan::Plan`], the one validation, the route
//!   tracer and the floor-plan picture use; the gap is `width` wide,
//!   centred at the foot of the door's `centre` on its segment, and
//!   [`DOOR_HEIGHT`] tall; above it the wall continues as a lintel;
//! - a door leaf fills its gap (full wall thickness, up to [`DOOR_HEIGHT`]),
//!   present only while the door is closed;
//! - a door with a frame (`worlds::DoorFrame`) has a leaf of the frame's
//!   thickness in the middle of the wall's depth, so the jambs show beside
//!   it while it is closed, and architraves: strips `depth` metres deep
//!   standing out from both faces of the wall, `width` wide beside the
//!   opening (up to [`DOOR_HEIGHT`] plus `width`) and above it;
//! - a wall's skirting (`worlds::Skirting`): a strip standing out from both
//!   faces at the foot, broken at doorways and carried round the polyline's
//!   corners;
//! - furniture boxes (four faces) and cylinders (circles), from their
//!   elevation to their elevation plus their height;
//! - people, as circles of their radius and height at their current position.
//!
//! Each primitive carries its height range, material index (into
//! `world.materials`; person `i` has index `world.materials.len() + i`) and a
//! texture coordinate `u`: the distance along the surface, in metres (along a
//! wall from its polyline's first point, round a box from its first corner,
//! round a circle from its +x point counter-clockwise).

use crate::WorldState;
use worlds::{Shape, ValidPlan};

/// Height of every doorway (and door leaf), in metres, clipped to the wall's
/// height. The world format has no door height; 2.0 m is a usual interior door.
pub const DOOR_HEIGHT: f64 = 2.0;

/// Rays shorter than this, in metres, do not hit (so a ray leaving a surface
/// does not hit that surface again).
const EPSILON: f64 = 1e-9;

/// What a primitive belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Owner {
    /// Wall `i` of `world.walls` (its faces, end caps and lintels).
    Wall(usize),
    /// The leaf of door `i` of `world.doors`.
    Door(usize),
    /// Furniture `i` of `world.furniture`.
    Furniture(usize),
    /// Person `i` of `world.people`.
    Person(usize),
}

/// A vertical face: the plan segment `a`–`b` extruded from `z_min` to `z_max`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// One end `[x, y]`, in metres.
    pub a: [f64; 2],
    /// The other end `[x, y]`, in metres.
    pub b: [f64; 2],
    /// Unit normal pointing out of the solid, in the plan.
    pub normal: [f64; 2],
    /// Bottom height, in metres.
    pub z_min: f64,
    /// Top height, in metres.
    pub z_max: f64,
    /// Material index.
    pub material: usize,
    /// Texture coordinate at `a`, in metres; it grows towards `b`.
    pub u0: f64,
    /// What it belongs to.
    pub owner: Owner,
}

/// A vertical cylinder's side: the circle extruded from `z_min` to `z_max`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Circle {
    /// Centre `[x, y]`, in metres.
    pub centre: [f64; 2],
    /// Radius, in metres.
    pub radius: f64,
    /// Bottom height, in metres.
    pub z_min: f64,
    /// Top height, in metres.
    pub z_max: f64,
    /// Material index.
    pub material: usize,
    /// What it belongs to.
    pub owner: Owner,
}

/// Where a 2-D ray meets a primitive.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Distance along the ray (horizontal), in metres.
    pub distance: f64,
    /// The point `[x, y]`, in metres.
    pub point: [f64; 2],
    /// Unit surface normal in the plan, turned to face the ray's origin.
    pub normal: [f64; 2],
    /// Bottom height of the primitive, in metres.
    pub z_min: f64,
    /// Top height of the primitive, in metres.
    pub z_max: f64,
    /// Material index.
    pub material: usize,
    /// Texture coordinate along the surface, in metres.
    pub u: f64,
    /// What was hit.
    pub owner: Owner,
    /// Identity of the primitive (stable within one [`Plan`] and state).
    pub primitive: u32,
    /// Whether the ray leaves the solid here (it met the face from inside:
    /// for a 3-D ray, it entered through the solid's top or bottom).
    pub exiting: bool,
}

impl Hit {
    /// Index of the static segment hit (in [`Plan::segments`]), if it was one.
    pub fn segment_index(&self) -> Option<usize> {
        (self.primitive & CIRCLE_BIT == 0).then_some(self.primitive as usize)
    }

    /// Index of the static circle hit (in [`Plan::circles`]), if it was one.
    pub fn circle_index(&self) -> Option<usize> {
        (self.primitive & (CIRCLE_BIT | PERSON_BIT) == CIRCLE_BIT)
            .then_some((self.primitive & !CIRCLE_BIT) as usize)
    }
}

/// The static plan of a world, indexed for ray casts: everything but people,
/// with every door leaf present (casts skip the leaves of open doors).
#[derive(Clone, Debug)]
pub struct Plan {
    segments: Vec<Segment>,
    /// Length of each segment, metres (`|b - a|`, as a hit needs it).
    lengths: Vec<f64>,
    circles: Vec<Circle>,
    grid: Grid,
    /// `(radius, height, material)` of each person.
    people: Vec<(f64, f64, usize)>,
    /// Largest top height of any static primitive, in metres.
    max_height: f64,
}

/// Primitive ids in the grid: circles have this bit set.
const CIRCLE_BIT: u32 = 1 << 31;
/// People's ids (not in the grid) have both bits set.
const PERSON_BIT: u32 = 1 << 30;

#[derive(Clone, Debug)]
struct Grid {
    origin: [f64; 2],
    cell: f64,
    nx: usize,
    ny: usize,
    /// `starts[c]..starts[c + 1]` indexes `items` for cell `c = iy * nx + ix`.
    starts: Vec<u32>,
    items: Vec<u32>,
}

impl Plan {
    /// The plan of a valid world, from its [`ValidPlan`]: which wall
    /// segment each door sits in, where its doorway cuts it and which wall
    /// ends are joints are the world's one plan, and every size and name
    /// was checked by validation, so nothing is checked again here.
    pub fn new(valid: &ValidPlan<'_>) -> Self {
        let world = valid.world();
        let materials = valid.materials();
        let mut segments = Vec::new();
        let mut circles = Vec::new();

        // Which wall segment each door sits in, and which wall ends are
        // joints: the world's one plan.
        let layout = valid.plan();
        for (w, wall) in world.walls.iter().enumerate() {
            let m = materials.walls[w];
            let pieces = wall_pieces(wall);
            let half = wall.thickness / 2.0;
            let door_h = DOOR_HEIGHT.min(wall.height);
            let mut travelled = 0.0;
            for (k, &(a, b)) in pieces.iter().enumerate() {
                let len = distance(a, b);
                if len <= 0.0 {
                    continue;
                }
                let e = scale(sub(b, a), 1.0 / len);
                let nrm = [-e[1], e[0]];
                // A corner within the polyline, or an end meeting another
                // wall's vertex, is a joint: extended, no end cap.
                let Some(piece) = layout.pieces_of(w).find(|p| p.segment == k) else {
                    continue;
                };
                let (joint_start, joint_end) = (piece.joint_start, piece.joint_end);
                let s_start = if joint_start { -half } else { 0.0 };
                let s_end = if joint_end { len + half } else { len };
                let gaps: Vec<(f64, f64, usize)> = piece
                    .doors
                    .iter()
                    .map(|&d| {
                        let site = valid.doorway(d);
                        (site.start, site.end, d)
                    })
                    .collect();
                let point = |s: f64, side: f64| add(a, add(scale(e, s), scale(nrm, side * half)));
                // The point `s` along the centre line and `off` metres to its left.
                let at = |s: f64, off: f64| add(a, add(scale(e, s), scale(nrm, off)));
                let u_at = |s: f64| travelled + s;
                // The two long faces `off` metres either side of the centre line.
                let faces_at =
                    |s0: f64, s1: f64, off: f64, z: (f64, f64), mat: usize, owner: Owner| {
                        [1.0, -1.0].map(|side| Segment {
                            a: at(s0, side * off),
                            b: at(s1, side * off),
                            normal: scale(nrm, side),
                            z_min: z.0,
                            z_max: z.1,
                            material: mat,
                            u0: u_at(s0),
                            owner,
                        })
                    };
                // A strip `depth` metres deep standing out from both faces
                // over `s0..s1`: its fronts and its ends.
                let strip = |s0: f64, s1: f64, depth: f64, z: (f64, f64), mat: usize| {
                    let mut out = faces_at(s0, s1, half + depth, z, mat, Owner::Wall(w)).to_vec();
                    for side in [1.0, -1.0] {
                        for (s, outward) in [(s0, -1.0), (s1, 1.0)] {
                            out.push(Segment {
                                a: at(s, side * half),
                                b: at(s, side * (half + depth)),
                                normal: scale(e, outward),
                                z_min: z.0,
                                z_max: z.1,
                                material: mat,
                                u0: 0.0,
                                owner: Owner::Wall(w),
                            });
                        }
                    }
                    out
                };
                let face = |s0: f64, s1: f64, z_min: f64, z_max: f64, mat: usize, owner| {
                    faces_at(s0, s1, half, (z_min, z_max), mat, owner)
                };
                // Solid intervals between gaps, full height; lintels and leaves over gaps.
                let mut s = s_start;
                let mut solids = Vec::new();
                for &(g0, g1, d) in &gaps {
                    if g0 > s {
                        solids.push((s, g0));
                    }
                    let door = &world.doors[d];
                    let dm = materials.doors[d];
                    if wall.height > DOOR_HEIGHT + 1e-9 {
                        segments.extend(face(g0, g1, DOOR_HEIGHT, wall.height, m, Owner::Wall(w)));
                    }
                    let leaf = match &door.frame {
                        // A leaf thinner than the wall, in the middle of the opening.
                        Some(frame) if frame.leaf_thickness < wall.thickness => {
                            frame.leaf_thickness / 2.0
                        }
                        _ => half,
                    };
                    segments.extend(faces_at(g0, g1, leaf, (0.0, door_h), dm, Owner::Door(d)));
                    s = s.max(g1);
                }
                if s_end > s {
                    solids.push((s, s_end));
                }
                for &(s0, s1) in &solids {
                    segments.extend(face(s0, s1, 0.0, wall.height, m, Owner::Wall(w)));
                }
                // End caps: at free ends (full height) and at door jambs (door height).
                let cap = |s: f64, outward: f64, z_max: f64| Segment {
                    a: point(s, -1.0),
                    b: point(s, 1.0),
                    normal: scale(e, outward),
                    z_min: 0.0,
                    z_max,
                    material: m,
                    u0: 0.0,
                    owner: Owner::Wall(w),
                };
                if !joint_start {
                    segments.push(cap(s_start, -1.0, wall.height));
                }
                if !joint_end {
                    segments.push(cap(s_end, 1.0, wall.height));
                }
                for &(g0, g1, _) in &gaps {
                    segments.push(cap(g0, 1.0, door_h));
                    segments.push(cap(g1, -1.0, door_h));
                }
                // Door frames and skirting stand out from both faces.
                for &(g0, g1, d) in &gaps {
                    let door = &world.doors[d];
                    let Some(frame) = &door.frame else { continue };
                    let fm = materials.frames[d];
                    let top = (door_h + frame.width).min(wall.height);
                    segments.extend(strip(g0 - frame.width, g0, frame.depth, (0.0, top), fm));
                    segments.extend(strip(g1, g1 + frame.width, frame.depth, (0.0, top), fm));
                    if top > door_h {
                        let off = half + frame.depth;
                        segments.extend(faces_at(g0, g1, off, (door_h, top), fm, Owner::Wall(w)));
                    }
                }
                if let Some(skirting) = &wall.skirting {
                    let sm = materials.skirtings[w];
                    let z = (0.0, skirting.height.min(wall.height));
                    // Carried round corners of the polyline to the outer corner.
                    let reach = half + skirting.depth;
                    let mut s0 = if joint_start { -reach } else { 0.0 };
                    for &(g0, g1, _) in &gaps {
                        if g0 > s0 {
                            segments.extend(strip(s0, g0, skirting.depth, z, sm));
                        }
                        s0 = s0.max(g1);
                    }
                    let end = if joint_end { len + reach } else { len };
                    if end > s0 {
                        segments.extend(strip(s0, end, skirting.depth, z, sm));
                    }
                }
                travelled += len;
            }
        }

        for (f, item) in world.furniture.iter().enumerate() {
            let m = materials.furniture[f];
            match &item.shape {
                Shape::Box {
                    centre,
                    size,
                    rotation_deg,
                } => {
                    let corners = box_corners(*centre, *size, rotation_deg.to_radians());
                    let mut u = 0.0;
                    for i in 0..4 {
                        let (a, b) = (corners[i], corners[(i + 1) % 4]);
                        let e = scale(sub(b, a), 1.0 / distance(a, b));
                        segments.push(Segment {
                            a,
                            b,
                            normal: [e[1], -e[0]],
                            z_min: item.elevation,
                            z_max: item.elevation + item.height,
                            material: m,
                            u0: u,
                            owner: Owner::Furniture(f),
                        });
                        u += distance(a, b);
                    }
                }
                Shape::Cylinder { centre, radius } => {
                    circles.push(Circle {
                        centre: *centre,
                        radius: *radius,
                        z_min: item.elevation,
                        z_max: item.elevation + item.height,
                        material: m,
                        owner: Owner::Furniture(f),
                    });
                }
            }
        }
        let people = (world.people.iter().enumerate())
            .map(|(i, p)| (p.radius, p.height, world.materials.len() + i))
            .collect();
        let max_height = segments
            .iter()
            .map(|s| s.z_max)
            .chain(circles.iter().map(|c| c.z_max))
            .fold(0.0, f64::max);
        let grid = Grid::build(&segments, &circles);
        let lengths = segments
            .iter()
            .map(|s| {
                let e = sub(s.b, s.a);
                e[0].hypot(e[1])
            })
            .collect();
        Self {
            segments,
            lengths,
            circles,
            grid,
            people,
            max_height,
        }
    }

    /// The static vertical faces (walls, door leaves, boxes).
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// The static circles (cylindrical furniture).
    pub fn circles(&self) -> &[Circle] {
        &self.circles
    }

    /// Largest top height of any static primitive, in metres.
    pub fn max_height(&self) -> f64 {
        self.max_height
    }

    /// Diagonal of the box holding every static primitive, in metres: no ray
    /// inside the plan needs to go farther.
    pub fn diameter(&self) -> f64 {
        (self.grid.nx as f64 * self.grid.cell).hypot(self.grid.ny as f64 * self.grid.cell)
    }

    /// The plan as it stands in `state`: door leaves of open doors gone,
    /// people present at their positions (those away left out). `state` must belong to the same world.
    pub fn view<'a>(&'a self, state: &'a WorldState) -> View<'a> {
        let people = self
            .people
            .iter()
            .zip(&state.people)
            .enumerate()
            .filter(|&(i, _)| state.people_present.get(i).copied().unwrap_or(true))
            .map(|(i, (&(radius, height, material), &centre))| Circle {
                centre,
                radius,
                z_min: 0.0,
                z_max: height,
                material,
                owner: Owner::Person(i),
            })
            .collect();
        View {
            plan: self,
            doors_open: &state.doors_open,
            people,
        }
    }

    /// The plan with doors as `doors_open` says (doors past its end count
    /// as open) and nobody in it.
    pub fn view_with_doors<'a>(&'a self, doors_open: &'a [bool]) -> View<'a> {
        View {
            plan: self,
            doors_open,
            people: Vec::new(),
        }
    }

    /// The plan with every door open and nobody in it.
    pub fn empty_view(&self) -> View<'_> {
        View {
            plan: self,
            doors_open: &[],
            people: Vec::new(),
        }
    }
}

/// The plan in one state: what ray casts see. Cheap to make per frame.
#[derive(Clone, Debug)]
pub struct View<'a> {
    plan: &'a Plan,
    /// Door `i` is skipped when `doors_open[i]`; doors past the end count as open.
    doors_open: &'a [bool],
    people: Vec<Circle>,
}

impl View<'_> {
    /// Which doors are open (doors past the end count as open).
    pub fn doors_open(&self) -> &[bool] {
        self.doors_open
    }

    /// The nearest hit along the ray from `origin` in direction `dir` (a unit
    /// vector) within `max_distance` metres among the primitives `accept`
    /// takes, or `None`.
    pub fn cast_first(
        &self,
        origin: [f64; 2],
        dir: [f64; 2],
        max_distance: f64,
        accept: impl Fn(&Hit) -> bool,
    ) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        for (i, c) in self.people.iter().enumerate() {
            if let Some(h) = hit_circle(
                c,
                origin,
                dir,
                max_distance,
                PERSON_BIT | CIRCLE_BIT | i as u32,
            ) && accept(&h)
                && best.is_none_or(|b| h.distance < b.distance)
            {
                best = Some(h);
            }
        }
        self.plan
            .grid
            .walk(origin, dir, max_distance, |items, t_exit| {
                for &id in items {
                    // The best hit so far, met again in a later cell, cannot
                    // replace itself; nothing beyond it can replace it.
                    if best.is_some_and(|b| b.primitive == id) {
                        continue;
                    }
                    let bound = best.map_or(max_distance, |b| b.distance.min(max_distance));
                    if let Some(h) = self.hit_item(id, origin, dir, bound)
                        && best.is_none_or(|b| h.distance < b.distance)
                        && accept(&h)
                    {
                        best = Some(h);
                    }
                }
                best.is_none_or(|b| b.distance > t_exit)
            });
        best
    }

    /// Every hit along the ray within `max_distance` metres, nearest first, up
    /// to and including the first that spans every height from the floor to
    /// `full_height` metres (a hit the camera cannot see past at any
    /// elevation). `out` is cleared first.
    pub fn cast_all(
        &self,
        origin: [f64; 2],
        dir: [f64; 2],
        max_distance: f64,
        full_height: f64,
        out: &mut Vec<Hit>,
    ) {
        out.clear();
        let full = |h: &Hit| h.z_min <= 0.0 && h.z_max >= full_height;
        let mut stop = max_distance;
        for (i, c) in self.people.iter().enumerate() {
            if let Some(h) = hit_circle(
                c,
                origin,
                dir,
                max_distance,
                PERSON_BIT | CIRCLE_BIT | i as u32,
            ) {
                if full(&h) {
                    stop = stop.min(h.distance);
                }
                out.push(h);
            }
        }
        self.plan
            .grid
            .walk(origin, dir, max_distance, |items, t_exit| {
                for &id in items {
                    // A primitive already hit (met again in a later cell)
                    // would give the same hit; `stop <= max_distance`, so the
                    // bound is the same test as `distance <= stop`.
                    if !out.iter().any(|o| o.primitive == id)
                        && let Some(h) = self.hit_item(id, origin, dir, stop)
                    {
                        if full(&h) {
                            stop = h.distance;
                        }
                        out.push(h);
                    }
                }
                stop > t_exit
            });
        out.sort_by(|a, b| a.distance.total_cmp(&b.distance));
        if let Some(k) = out.iter().position(full) {
            out.truncate(k + 1);
        }
    }

    /// Whether the straight line from `a` to `b` crosses no full-height wall
    /// (door leaves, lintels, furniture and people ignored).
    pub fn wall_free(&self, a: [f64; 2], b: [f64; 2]) -> bool {
        let len = distance(a, b);
        if len <= EPSILON {
            return true;
        }
        let dir = scale(sub(b, a), 1.0 / len);
        self.cast_first(a, dir, len - 1e-6, |h| {
            matches!(h.owner, Owner::Wall(_)) && h.z_min <= 0.0
        })
        .is_none()
    }

    #[inline(always)]
    fn hit_item(&self, id: u32, origin: [f64; 2], dir: [f64; 2], max: f64) -> Option<Hit> {
        if id & CIRCLE_BIT != 0 {
            hit_circle(
                &self.plan.circles[(id & !CIRCLE_BIT) as usize],
                origin,
                dir,
                max,
                id,
            )
        } else {
            let s = &self.plan.segments[id as usize];
            if let Owner::Door(d) = s.owner
                && self.doors_open.get(d).copied().unwrap_or(true)
            {
                return None;
            }
            hit_segment(s, self.plan.lengths[id as usize], origin, dir, max, id)
        }
    }
}

/// Where the ray from `p` along `d` meets segment `s` (of length `length`)
/// within `max`.
#[inline(always)]
fn hit_segment(
    s: &Segment,
    length: f64,
    p: [f64; 2],
    d: [f64; 2],
    max: f64,
    id: u32,
) -> Option<Hit> {
    let e = sub(s.b, s.a);
    let denom = cross(d, e);
    if denom.abs() < 1e-15 {
        return None;
    }
    let ap = sub(s.a, p);
    let (t_num, f_num) = (cross(ap, e), cross(ap, d));
    // Behind the ray or beside the segment's start: `t <= 0` or `f < 0`,
    // known from the signs alone (the divisions below would say the same).
    if !(t_num * denom > 0.0 && f_num * denom >= 0.0) {
        return None;
    }
    let t = t_num / denom;
    if !(t > EPSILON && t <= max) {
        return None;
    }
    let f = f_num / denom;
    if !(0.0..=1.0).contains(&f) {
        return None;
    }
    let exiting = dot(s.normal, d) > 0.0;
    let normal = if exiting {
        scale(s.normal, -1.0)
    } else {
        s.normal
    };
    Some(Hit {
        distance: t,
        point: add(p, scale(d, t)),
        normal,
        z_min: s.z_min,
        z_max: s.z_max,
        material: s.material,
        u: s.u0 + f * length,
        owner: s.owner,
        primitive: id,
        exiting,
    })
}

fn hit_circle(c: &Circle, p: [f64; 2], d: [f64; 2], max: f64, id: u32) -> Option<Hit> {
    let m = sub(p, c.centre);
    let b = dot(m, d);
    let cc = dot(m, m) - c.radius * c.radius;
    let disc = b * b - cc;
    if disc < 0.0 {
        return None;
    }
    let sq = disc.sqrt();
    let t = if -b - sq > EPSILON { -b - sq } else { -b + sq };
    if !(t > EPSILON && t <= max) {
        return None;
    }
    let point = add(p, scale(d, t));
    let mut normal = scale(sub(point, c.centre), 1.0 / c.radius);
    let exiting = dot(normal, d) > 0.0;
    if exiting {
        normal = scale(normal, -1.0);
    }
    let angle = (point[1] - c.centre[1])
        .atan2(point[0] - c.centre[0])
        .rem_euclid(std::f64::consts::TAU);
    Some(Hit {
        distance: t,
        point,
        normal,
        z_min: c.z_min,
        z_max: c.z_max,
        material: c.material,
        u: angle * c.radius,
        owner: c.owner,
        primitive: id,
        exiting,
    })
}

impl Grid {
    fn build(segments: &[Segment], circles: &[Circle]) -> Self {
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        let mut grow = |p: [f64; 2]| {
            for i in 0..2 {
                lo[i] = lo[i].min(p[i]);
                hi[i] = hi[i].max(p[i]);
            }
        };
        for s in segments {
            grow(s.a);
            grow(s.b);
        }
        for c in circles {
            grow(sub(c.centre, [c.radius; 2]));
            grow(add(c.centre, [c.radius; 2]));
        }
        if !lo[0].is_finite() {
            lo = [0.0, 0.0];
            hi = [1.0, 1.0];
        }
        let margin = 1e-3;
        let origin = [lo[0] - margin, lo[1] - margin];
        let extent = [hi[0] - lo[0] + 2.0 * margin, hi[1] - lo[1] + 2.0 * margin];
        let n = (segments.len() + circles.len()).max(1) as f64;
        // About two primitives per cell on average, cells 0.25..1 m: a
        // building's small parts (door frames, radiators) crowd at its walls
        // and doors, so a cell wider than a metre holds many of the few
        // primitives a ray there could meet (in duckett-c with its door
        // frames, 1 m cells take 10 % fewer instructions a frame than 2 m
        // ones, counted by callgrind; the same bits either way).
        let cell = (2.0 * extent[0] * extent[1] / n).sqrt().clamp(0.25, 1.0);
        let nx = ((extent[0] / cell).ceil() as usize).max(1);
        let ny = ((extent[1] / cell).ceil() as usize).max(1);
        let mut lists: Vec<Vec<u32>> = vec![Vec::new(); nx * ny];
        let cell_range = |a: f64, b: f64, o: f64, n: usize| {
            let i0 = (((a.min(b) - o) / cell).floor().max(0.0) as usize).min(n - 1);
            let i1 = (((a.max(b) - o) / cell).floor().max(0.0) as usize).min(n - 1);
            i0..=i1
        };
        for (i, s) in segments.iter().enumerate() {
            for iy in cell_range(s.a[1] - 1e-9, s.b[1] + 1e-9, origin[1], ny) {
                for ix in cell_range(s.a[0] - 1e-9, s.b[0] + 1e-9, origin[0], nx) {
                    let c0 = [origin[0] + ix as f64 * cell, origin[1] + iy as f64 * cell];
                    if segment_touches_box(s.a, s.b, c0, add(c0, [cell, cell])) {
                        lists[iy * nx + ix].push(i as u32);
                    }
                }
            }
        }
        for (i, c) in circles.iter().enumerate() {
            for iy in cell_range(
                c.centre[1] - c.radius,
                c.centre[1] + c.radius,
                origin[1],
                ny,
            ) {
                for ix in cell_range(
                    c.centre[0] - c.radius,
                    c.centre[0] + c.radius,
                    origin[0],
                    nx,
                ) {
                    lists[iy * nx + ix].push(CIRCLE_BIT | i as u32);
                }
            }
        }
        let mut starts = Vec::with_capacity(nx * ny + 1);
        let mut items = Vec::new();
        starts.push(0);
        for l in &lists {
            items.extend_from_slice(l);
            starts.push(items.len() as u32);
        }
        Self {
            origin,
            cell,
            nx,
            ny,
            starts,
            items,
        }
    }

    /// Walk the cells the ray crosses within `max`, nearest first, calling
    /// `visit(items, t_exit)` for each; stop when it returns false.
    fn walk(&self, p: [f64; 2], d: [f64; 2], max: f64, mut visit: impl FnMut(&[u32], f64) -> bool) {
        let lo = self.origin;
        let hi = [
            self.origin[0] + self.nx as f64 * self.cell,
            self.origin[1] + self.ny as f64 * self.cell,
        ];
        // Clip the ray to the grid's box.
        let (mut t0, mut t1) = (0.0f64, max);
        for i in 0..2 {
            if d[i].abs() < 1e-300 {
                if p[i] < lo[i] || p[i] > hi[i] {
                    return;
                }
            } else {
                let inv = 1.0 / d[i];
                let (mut a, mut b) = ((lo[i] - p[i]) * inv, (hi[i] - p[i]) * inv);
                if a > b {
                    std::mem::swap(&mut a, &mut b);
                }
                t0 = t0.max(a);
                t1 = t1.min(b);
            }
        }
        if t0 > t1 {
            return;
        }
        let start = add(p, scale(d, t0));
        // `max(0)` then truncation is `floor` then `max(0)` (both give 0 below
        // 0 and for NaN), without a call to `floor` in this baseline build.
        let mut ix = ((((start[0] - lo[0]) / self.cell).max(0.0)) as usize).min(self.nx - 1);
        let mut iy = ((((start[1] - lo[1]) / self.cell).max(0.0)) as usize).min(self.ny - 1);
        let step = |di: f64| if di > 0.0 { 1i64 } else { -1i64 };
        let (sx, sy) = (step(d[0]), step(d[1]));
        let next_boundary =
            |i: usize, s: i64, o: f64| o + (i as f64 + if s > 0 { 1.0 } else { 0.0 }) * self.cell;
        let mut t_max_x = if d[0].abs() < 1e-300 {
            f64::INFINITY
        } else {
            (next_boundary(ix, sx, lo[0]) - p[0]) / d[0]
        };
        let mut t_max_y = if d[1].abs() < 1e-300 {
            f64::INFINITY
        } else {
            (next_boundary(iy, sy, lo[1]) - p[1]) / d[1]
        };
        let dt_x = if d[0].abs() < 1e-300 {
            f64::INFINITY
        } else {
            self.cell / d[0].abs()
        };
        let dt_y = if d[1].abs() < 1e-300 {
            f64::INFINITY
        } else {
            self.cell / d[1].abs()
        };
        loop {
            let c = iy * self.nx + ix;
            let items = &self.items[self.starts[c] as usize..self.starts[c + 1] as usize];
            let t_exit = t_max_x.min(t_max_y).min(t1);
            if !visit(items, t_exit) || t_exit >= t1 {
                return;
            }
            if t_max_x < t_max_y {
                let n = ix as i64 + sx;
                if n < 0 || n >= self.nx as i64 {
                    return;
                }
                ix = n as usize;
                t_max_x += dt_x;
            } else {
                let n = iy as i64 + sy;
                if n < 0 || n >= self.ny as i64 {
                    return;
                }
                iy = n as usize;
                t_max_y += dt_y;
            }
        }
    }
}

/// Whether the segment `a`–`b` touches the closed box `lo`–`hi` (separating axes).
pub(crate) fn segment_touches_box(a: [f64; 2], b: [f64; 2], lo: [f64; 2], hi: [f64; 2]) -> bool {
    for i in 0..2 {
        if a[i].max(b[i]) < lo[i] || a[i].min(b[i]) > hi[i] {
            return false;
        }
    }
    let e = sub(b, a);
    let n = [-e[1], e[0]];
    let corners = [lo, [hi[0], lo[1]], hi, [lo[0], hi[1]]];
    let sides: Vec<f64> = corners.iter().map(|&c| dot(n, sub(c, a))).collect();
    let min = sides.iter().copied().fold(f64::INFINITY, f64::min);
    let max = sides.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let slack = 1e-9 * (1.0 + dot(n, n).sqrt());
    min <= slack && max >= -slack
}

/// A wall's straight pieces, in order.
fn wall_pieces(wall: &worlds::Wall) -> Vec<([f64; 2], [f64; 2])> {
    let mut pieces: Vec<_> = wall.points.windows(2).map(|w| (w[0], w[1])).collect();
    if wall.closed && wall.points.len() > 2 {
        pieces.push((wall.points[wall.points.len() - 1], wall.points[0]));
    }
    pieces
}

/// The corners of a box footprint, counter-clockwise.
fn box_corners(centre: [f64; 2], size: [f64; 2], rotation: f64) -> [[f64; 2]; 4] {
    let (s, c) = rotation.sin_cos();
    let (hx, hy) = (size[0] / 2.0, size[1] / 2.0);
    [[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]]
        .map(|[x, y]| [centre[0] + c * x - s * y, centre[1] + s * x + c * y])
}

pub use crate::rooms::RoomIndex;

/// Even-odd point-in-polygon test (the worlds crate's, shared).
pub use worlds::geometry::point_in_polygon;

// The plan's small vector algebra is the worlds crate's (the same
// formulas, so the same bits), shared with the sensors.
pub(crate) use worlds::geometry::{add, cross, distance, dot, scale, sub};
