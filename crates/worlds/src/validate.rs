//! Checking that a world that parsed makes sense, before anything runs.
//!
//! [`World::validate`] collects every problem in one pass (it never stops at
//! the first) and reports each as a [`ValidationError`] naming the entity
//! and the offending value. It checks, in order:
//!
//! 1. numbers: every number finite and within its range from
//!    [`crate::ranges`] (the same ranges the JSON Schema states:
//!    coordinates within ±[`MAX_COORDINATE`] m, sizes, heights, speeds,
//!    intensities, levels, times, angles, the following distance, laps,
//!    the cell size, a surface's relief up to [`MAX_RELIEF`] m, skirting
//!    and door-frame sizes, furniture elevation), the range in the
//!    message; schedules in time order;
//! 2. names: materials referred to exist (skirting's and door frames'
//!    included); no two materials, doors, furniture, rooms, lights, people
//!    or routes share a name;
//! 3. shapes: walls and paths have at least two points and no repeated
//!    consecutive point; rooms at least three, are simple polygons with
//!    area, and do not overlap (sharing an edge is fine: overlaps under
//!    [`OVERLAP_TOLERANCE`] m² are ignored); there is at least one room
//!    and at least one route;
//! 4. placement: each door's centre lies on a wall (within half its
//!    thickness plus 1 cm) and its doorway fits in that wall segment; each
//!    light and every point of a person's path is inside some room; no
//!    person's path leg passes through a wall;
//! 5. routes: the start (or first waypoint) is not inside a wall or
//!    furniture; a wall-following route has a surface on its side within
//!    its distance plus [`FOLLOW_MARGIN`] of the start and its trace closes
//!    ([`crate::route::trace`]; run only when nothing else is wrong, since
//!    it needs a sound plan); no waypoint leg passes through a wall, a door
//!    closed at time 0, or furniture;
//! 6. doors: a door open at some time (at time 0 or by its schedule) has a
//!    room on both sides ([`crate::topology::door_rooms`]), so the robot
//!    cannot drive out of the world through it. A door always closed that
//!    leads outside is allowed, with a warning
//!    ([`World::validation_warnings`]): a perturbation opening it would let
//!    a route leave.
//!
//! Placement, routes and doors are checked only when every number is in
//! range.

use std::collections::HashMap;

use crate::error::{Entity, ValidationError, ValidationErrors, ValidationWarning};
use crate::geometry::{
    distance, point_in_polygon, polygon_is_simple, polygon_overlap_area, rectangle,
    segment_distance, signed_area,
};
use crate::model::{Door, Point, Route, Shape, Texture, World};
use crate::plan::{MaterialIndices, ValidPlan};
use crate::ranges::{self, Range};
use crate::route::{Obstacle, nearest_on_side, obstacles_at_start, trace};
use crate::topology::{door_placement, door_rooms, room_at};

/// The largest coordinate accepted, in metres (100 km): far beyond any
/// building, small enough that the geometry stays exact to well under a
/// millimetre.
pub const MAX_COORDINATE: f64 = 1e5;

/// Overlap between room floors below this area, in square metres, is taken
/// for rounding on a shared edge and ignored.
pub const OVERLAP_TOLERANCE: f64 = 1e-6;

/// How much farther than its following distance the followed surface may be
/// from a wall-following route's start, in metres (the robot first closes
/// in on it).
pub const FOLLOW_MARGIN: f64 = 0.5;

impl World {
    /// Check the world; `Err` lists every problem found.
    pub fn validate(&self) -> Result<(), ValidationErrors> {
        let errors = self.validation_errors();
        if errors.is_empty() {
            Ok(())
        } else {
            Err(ValidationErrors {
                source: None,
                world: self.name.clone(),
                errors,
            })
        }
    }

    /// The world's [`ValidPlan`]: its [`Plan`](crate::plan::Plan) and its
    /// material names resolved, once the world is sound as a building:
    /// the one gate the simulator passes a world through before it builds
    /// anything from it. It runs checks 1 to 4 of
    /// [`World::validate`] (numbers, names, shapes, placement), so with
    /// `Ok` every number the plan's stages read is finite and in range
    /// (coordinates, wall thickness and height, door widths, furniture's
    /// and people's sizes), every material named exists and every door
    /// sits in its wall. The routes' and doors' checks (5 and 6) are left
    /// out: a drive meets those itself and says so where it happens (a
    /// perturbation may close a door a route passes through, which
    /// validation refuses and a drive reports as the robot stuck there).
    /// `Err` lists every problem found, as [`World::validate`] does.
    pub fn valid_plan(&self) -> Result<ValidPlan<'_>, ValidationErrors> {
        let (check, _) = self.building_checks();
        // With nothing wrong, placement ran (every number was sound) and
        // built the plan with every door in its wall.
        if check.errors.is_empty()
            && let Some(valid) = check
                .plan
                .and_then(|p| ValidPlan::new(self, p, check.materials))
        {
            return Ok(valid);
        }
        let errors = check.errors;
        Err(ValidationErrors {
            source: None,
            world: self.name.clone(),
            errors,
        })
    }

    /// Checks 1 to 4 run (numbers, names, shapes, placement; placement only
    /// with every number in range), and whether every number was sound.
    fn building_checks(&self) -> (Checker, bool) {
        let mut check = Checker::default();
        check.numbers(self);
        // The geometry is checked only with every number in range: a wall
        // at x = 1e308 makes every placement check report nonsense.
        let numbers_sound = check.errors.is_empty();
        check.names(self);
        check.shapes(self, numbers_sound);
        if numbers_sound {
            check.placement(self);
        }
        (check, numbers_sound)
    }

    /// Every problem found, in the order the checks ran (empty when valid).
    pub fn validation_errors(&self) -> Vec<ValidationError> {
        let (mut check, numbers_sound) = self.building_checks();
        if numbers_sound {
            check.routes(self);
            check.doors_lead_somewhere(self);
        }
        check.errors
    }

    /// Things allowed but likely mistakes, in the order found (empty when
    /// there are none): a door always closed that leads outside the world.
    /// Only meaningful for a world without errors.
    pub fn validation_warnings(&self) -> Vec<ValidationWarning> {
        let mut warnings = Vec::new();
        if !plan_is_finite(self) {
            return warnings;
        }
        for door in &self.doors {
            if first_open(door).is_none()
                && let Some(outside) = outside_beyond(self, door)
            {
                warnings.push(ValidationWarning::DoorClosedOntoOutside {
                    door: door.name.clone(),
                    outside,
                });
            }
        }
        warnings
    }
}

#[derive(Default)]
struct Checker {
    errors: Vec<ValidationError>,
    /// The plan placement built, when the doors fit it.
    plan: Option<crate::plan::Plan>,
    /// Every material name resolved (meaningful only without errors).
    materials: MaterialIndices,
}

impl Checker {
    fn push(&mut self, error: ValidationError) {
        self.errors.push(error);
    }

    /// Finite and within `range`; pushes the error if not.
    fn within(&mut self, entity: &Entity, field: &str, value: f64, range: Range) {
        if !value.is_finite() {
            self.push(ValidationError::NotFinite {
                entity: entity.clone(),
                field: field.to_string(),
                value,
                range,
            });
        } else if !range.contains(value) {
            self.push(ValidationError::OutOfRange {
                entity: entity.clone(),
                field: field.to_string(),
                value,
                range,
            });
        }
    }

    fn point(&mut self, entity: &Entity, field: &str, p: Point) {
        for (axis, value) in ["x", "y"].iter().zip(p) {
            self.within(
                entity,
                &format!("{field}.{axis}"),
                value,
                ranges::COORDINATE,
            );
        }
    }

    fn points(&mut self, entity: &Entity, field: &str, points: &[Point]) {
        for (i, p) in points.iter().enumerate() {
            self.point(entity, &format!("{field}[{i}]"), *p);
        }
    }

    fn schedule(&mut self, entity: &Entity, times: impl Iterator<Item = f64>) {
        let mut previous: Option<f64> = None;
        for (i, time) in times.enumerate() {
            let field = format!("schedule[{i}].time");
            self.within(entity, &field, time, ranges::TIME);
            if let Some(before) = previous
                && time < before
            {
                self.push(ValidationError::ScheduleOutOfOrder {
                    entity: entity.clone(),
                    index: i,
                    time,
                    previous: before,
                });
            }
            previous = Some(time);
        }
    }

    fn numbers(&mut self, world: &World) {
        use ranges::*;
        for material in &world.materials {
            let e = Entity::Material(material.name.clone());
            match material.texture {
                Texture::Plain => {}
                Texture::Stripes { period, width, .. } => {
                    self.within(&e, "texture.period", period, TEXTURE_LENGTH);
                    self.within(&e, "texture.width", width, TEXTURE_LENGTH);
                }
                Texture::Checks { size, .. } => {
                    self.within(&e, "texture.size", size, TEXTURE_LENGTH)
                }
                Texture::Noise {
                    scale, amplitude, ..
                } => {
                    self.within(&e, "texture.scale", scale, TEXTURE_LENGTH);
                    self.within(&e, "texture.amplitude", amplitude, NOISE_AMPLITUDE);
                }
                Texture::Poster {
                    offset,
                    elevation,
                    width,
                    height,
                    ..
                } => {
                    self.within(&e, "texture.offset", offset, POSTER_OFFSET);
                    self.within(&e, "texture.elevation", elevation, POSTER_ELEVATION);
                    self.within(&e, "texture.width", width, TEXTURE_LENGTH);
                    self.within(&e, "texture.height", height, TEXTURE_LENGTH);
                }
            }
            let angle = material.acoustic.critical_angle_deg;
            self.within(&e, "acoustic.critical_angle_deg", angle, CRITICAL_ANGLE_DEG);
            if let Some(relief) = material.acoustic.relief {
                self.within(&e, "acoustic.relief", relief, RELIEF);
            }
        }
        for (i, wall) in world.walls.iter().enumerate() {
            let e = Entity::Wall(i);
            self.points(&e, "points", &wall.points);
            self.within(&e, "thickness", wall.thickness, WALL_THICKNESS);
            self.within(&e, "height", wall.height, WALL_HEIGHT);
            if let Some(skirting) = &wall.skirting {
                self.within(&e, "skirting.height", skirting.height, SKIRTING_HEIGHT);
                self.within(&e, "skirting.depth", skirting.depth, SKIRTING_DEPTH);
            }
        }
        for door in &world.doors {
            let e = Entity::Door(door.name.clone());
            self.point(&e, "centre", door.centre);
            self.within(&e, "width", door.width, DOOR_WIDTH);
            self.schedule(&e, door.schedule.iter().map(|event| event.time));
            if let Some(frame) = &door.frame {
                self.within(&e, "frame.width", frame.width, ARCHITRAVE_WIDTH);
                self.within(&e, "frame.depth", frame.depth, ARCHITRAVE_DEPTH);
                let leaf = frame.leaf_thickness;
                self.within(&e, "frame.leaf_thickness", leaf, LEAF_THICKNESS);
            }
        }
        for piece in &world.furniture {
            let e = Entity::Furniture(piece.name.clone());
            self.within(&e, "height", piece.height, FURNITURE_HEIGHT);
            self.within(&e, "elevation", piece.elevation, FURNITURE_ELEVATION);
            match piece.shape {
                Shape::Box {
                    centre,
                    size,
                    rotation_deg,
                } => {
                    self.point(&e, "shape.centre", centre);
                    self.within(&e, "shape.size[0]", size[0], BOX_SIDE);
                    self.within(&e, "shape.size[1]", size[1], BOX_SIDE);
                    self.within(&e, "shape.rotation_deg", rotation_deg, ANGLE_DEG);
                }
                Shape::Cylinder { centre, radius } => {
                    self.point(&e, "shape.centre", centre);
                    self.within(&e, "shape.radius", radius, CYLINDER_RADIUS);
                }
            }
        }
        for room in &world.rooms {
            let e = Entity::Room(room.name.clone());
            self.points(&e, "polygon", &room.polygon);
            self.within(&e, "ceiling_height", room.ceiling_height, CEILING_HEIGHT);
        }
        let ambient = world.ambient.intensity;
        self.within(&Entity::Ambient, "intensity", ambient, AMBIENT_INTENSITY);
        if let Some(indirect) = &world.ambient.indirect {
            let r = indirect.reflectance;
            self.within(
                &Entity::Ambient,
                "indirect.reflectance",
                r,
                ranges::REFLECTANCE,
            );
        }
        for light in &world.lights {
            let e = Entity::Light(light.name.clone());
            let [x, y, z] = light.position;
            self.point(&e, "position", [x, y]);
            self.within(&e, "position.z", z, LIGHT_HEIGHT);
            self.within(&e, "intensity", light.intensity, LIGHT_INTENSITY);
            self.schedule(&e, light.schedule.iter().map(|event| event.time));
            for (i, event) in light.schedule.iter().enumerate() {
                let field = format!("schedule[{i}].level");
                self.within(&e, &field, event.level, LIGHT_LEVEL);
            }
        }
        for window in &world.windows {
            let e = Entity::Window(window.name.clone());
            self.point(&e, "centre", window.centre);
            self.within(&e, "facing_deg", window.facing_deg, ANGLE_DEG);
            self.within(&e, "width", window.width, ranges::WINDOW_SIZE);
            self.within(&e, "height", window.height, ranges::WINDOW_SIZE);
            self.within(&e, "sill", window.sill, ranges::WINDOW_SILL);
            let gain = ranges::Range {
                min: 0.0,
                max: ranges::WINDOW_GAIN_MAX,
                unit: "",
            };
            self.within(&e, "gain", window.gain, gain);
        }
        if let Some(d) = &world.daylight {
            let e = Entity::Daylight;
            let r = |min, max, unit| ranges::Range { min, max, unit };
            self.within(&e, "hour", d.hour, r(0.0, 24.0, "h"));
            self.within(
                &e,
                "noon_elevation_deg",
                d.noon_elevation_deg,
                r(0.0, 90.0, "deg"),
            );
            self.within(&e, "north_deg", d.north_deg, ANGLE_DEG);
            self.within(&e, "sky", d.sky, r(0.0, ranges::DAYLIGHT_MAX, ""));
            self.within(&e, "sun", d.sun, r(0.0, ranges::DAYLIGHT_MAX, ""));
        }
        for person in &world.people {
            let e = Entity::Person(person.name.clone());
            self.points(&e, "path", &person.path);
            self.within(&e, "speed", person.speed, PERSON_SPEED);
            self.within(&e, "radius", person.radius, PERSON_RADIUS);
            self.within(&e, "height", person.height, PERSON_HEIGHT);
            self.schedule(&e, person.schedule.iter().map(|event| event.time));
        }
        for route in &world.routes {
            let e = Entity::Route(route.name().to_string());
            self.within(&e, "laps", f64::from(route.laps()), LAPS);
            match route {
                Route::WallFollow {
                    start, distance, ..
                } => {
                    self.point(&e, "start.position", start.position);
                    self.within(&e, "start.heading_deg", start.heading_deg, ANGLE_DEG);
                    self.within(&e, "distance", *distance, FOLLOW_DISTANCE);
                }
                Route::Waypoints { points, .. } => self.points(&e, "points", points),
            }
        }
        self.point(&Entity::Grid, "origin", world.grid.origin);
        self.within(&Entity::Grid, "cell_size", world.grid.cell_size, CELL_SIZE);
    }

    fn duplicates<'a>(
        &mut self,
        kind: &'static str,
        names: impl Iterator<Item = &'a str>,
        entity: impl Fn(&str) -> Entity,
    ) {
        let mut first: HashMap<&str, usize> = HashMap::new();
        for (i, name) in names.enumerate() {
            if let Some(&j) = first.get(name) {
                self.push(ValidationError::DuplicateName {
                    entity: entity(name),
                    kind,
                    first: j,
                    second: i,
                });
            } else {
                first.insert(name, i);
            }
        }
    }

    fn names(&mut self, world: &World) {
        let index: HashMap<&str, usize> = world
            .materials
            .iter()
            .enumerate()
            .rev() // a duplicated name resolves to its first (and is reported)
            .map(|(i, m)| (m.name.as_str(), i))
            .collect();
        // The material's index, or the error pushed (and 0: `materials` is
        // handed out only when nothing is wrong).
        let material = |checker: &mut Checker, entity: Entity, field: &'static str, name: &str| {
            index.get(name).copied().unwrap_or_else(|| {
                checker.push(ValidationError::UnknownMaterial {
                    entity,
                    field,
                    name: name.to_string(),
                    known: world.materials.iter().map(|m| m.name.clone()).collect(),
                });
                0
            })
        };
        let mut resolved = MaterialIndices::default();
        for (i, wall) in world.walls.iter().enumerate() {
            let m = material(self, Entity::Wall(i), "material", &wall.material);
            resolved.walls.push(m);
            let skirting = wall.skirting.as_ref().and_then(|s| s.material.as_ref());
            resolved.skirtings.push(match skirting {
                Some(name) => material(self, Entity::Wall(i), "skirting.material", name),
                None => m,
            });
        }
        for door in &world.doors {
            let e = Entity::Door(door.name.clone());
            let m = material(self, e.clone(), "material", &door.material);
            resolved.doors.push(m);
            resolved.frames.push(
                match door.frame.as_ref().and_then(|f| f.material.as_ref()) {
                    Some(name) => material(self, e, "frame.material", name),
                    None => m,
                },
            );
        }
        for piece in &world.furniture {
            let e = Entity::Furniture(piece.name.clone());
            resolved
                .furniture
                .push(material(self, e, "material", &piece.material));
        }
        for room in &world.rooms {
            let e = Entity::Room(room.name.clone());
            resolved
                .floors
                .push(material(self, e.clone(), "floor", &room.floor));
            resolved
                .ceilings
                .push(material(self, e, "ceiling", &room.ceiling));
        }
        self.materials = resolved;
        self.duplicates(
            "materials",
            world.materials.iter().map(|m| m.name.as_str()),
            |n| Entity::Material(n.into()),
        );
        self.duplicates("doors", world.doors.iter().map(|d| d.name.as_str()), |n| {
            Entity::Door(n.into())
        });
        self.duplicates(
            "furniture",
            world.furniture.iter().map(|f| f.name.as_str()),
            |n| Entity::Furniture(n.into()),
        );
        self.duplicates("rooms", world.rooms.iter().map(|r| r.name.as_str()), |n| {
            Entity::Room(n.into())
        });
        self.duplicates(
            "lights",
            world.lights.iter().map(|l| l.name.as_str()),
            |n| Entity::Light(n.into()),
        );
        self.duplicates(
            "windows",
            world.windows.iter().map(|w| w.name.as_str()),
            |n| Entity::Window(n.into()),
        );
        self.duplicates(
            "people",
            world.people.iter().map(|p| p.name.as_str()),
            |n| Entity::Person(n.into()),
        );
        self.duplicates("routes", world.routes.iter().map(|r| r.name()), |n| {
            Entity::Route(n.into())
        });
    }

    fn polyline(&mut self, entity: &Entity, field: &'static str, points: &[Point], min: usize) {
        if points.len() < min {
            self.push(ValidationError::TooFewPoints {
                entity: entity.clone(),
                field,
                count: points.len(),
                min,
            });
        }
        for (i, pair) in points.windows(2).enumerate() {
            if pair[0] == pair[1] {
                self.push(ValidationError::ZeroLengthSegment {
                    entity: entity.clone(),
                    field,
                    index: i + 1,
                    point: pair[1],
                });
            }
        }
    }

    /// Point counts, repeated points, room polygons; their simplicity and
    /// overlaps only when `numbers_sound`.
    fn shapes(&mut self, world: &World, numbers_sound: bool) {
        if world.rooms.is_empty() {
            self.push(ValidationError::NoRooms);
        }
        if world.routes.is_empty() {
            self.push(ValidationError::NoRoutes);
        }
        for (i, wall) in world.walls.iter().enumerate() {
            self.polyline(&Entity::Wall(i), "points", &wall.points, 2);
        }
        for person in &world.people {
            let e = Entity::Person(person.name.clone());
            self.polyline(&e, "path", &person.path, 2);
        }
        for route in &world.routes {
            if let Route::Waypoints { name, points, .. } = route {
                self.polyline(&Entity::Route(name.clone()), "points", points, 2);
            }
        }
        let mut simple = vec![false; world.rooms.len()];
        for (i, room) in world.rooms.iter().enumerate() {
            let e = Entity::Room(room.name.clone());
            if room.polygon.len() < 3 {
                self.push(ValidationError::TooFewPoints {
                    entity: e,
                    field: "polygon",
                    count: room.polygon.len(),
                    min: 3,
                });
                continue;
            }
            if !numbers_sound {
                continue; // numbers out of range are reported; shapes wait
            }
            if polygon_is_simple(&room.polygon) && signed_area(&room.polygon).abs() > 1e-9 {
                simple[i] = true;
            } else {
                self.push(ValidationError::PolygonNotSimple { entity: e });
            }
        }
        for a in 0..world.rooms.len() {
            for b in a + 1..world.rooms.len() {
                if !(simple[a] && simple[b]) {
                    continue;
                }
                let area = polygon_overlap_area(&world.rooms[a].polygon, &world.rooms[b].polygon);
                if area > OVERLAP_TOLERANCE {
                    self.push(ValidationError::RoomsOverlap {
                        first: world.rooms[a].name.clone(),
                        second: world.rooms[b].name.clone(),
                        area,
                    });
                }
            }
        }
    }

    fn placement(&mut self, world: &World) {
        // The one placement rule every stage builds its walls by.
        // (Run only when every number is sound, so every door's is finite.)
        match crate::plan::Plan::new(world) {
            Ok(plan) => self.plan = Some(plan),
            Err(errors) => {
                for error in errors {
                    self.push(error);
                }
            }
        }
        for window in &world.windows {
            if let Err(error) = window_in_wall(world, window) {
                self.push(error);
            }
        }
        if world.rooms.is_empty() {
            return; // every light and person would be reported for nothing
        }
        for light in &world.lights {
            let p = [light.position[0], light.position[1]];
            if p.iter().all(|v| v.is_finite()) && room_at(world, p).is_none() {
                self.push(ValidationError::OutsideRooms {
                    entity: Entity::Light(light.name.clone()),
                    what: "position".into(),
                    position: p,
                });
            }
        }
        let walls = wall_obstacles(world);
        for person in &world.people {
            let e = Entity::Person(person.name.clone());
            for (i, p) in person.path.iter().enumerate() {
                if p.iter().all(|v| v.is_finite()) && room_at(world, *p).is_none() {
                    self.push(ValidationError::OutsideRooms {
                        entity: e.clone(),
                        what: format!("path[{i}]"),
                        position: *p,
                    });
                }
            }
            self.legs(&e, &person.path, person.looped, &walls);
        }
    }

    /// Report every leg of `points` (closing when `closed`) that passes
    /// through one of `obstacles` (inside its radius).
    fn legs(&mut self, entity: &Entity, points: &[Point], closed: bool, obstacles: &[Obstacle]) {
        if !points.iter().flatten().all(|v| v.is_finite()) || points.len() < 2 {
            return;
        }
        let n = points.len();
        let legs = if closed && n > 2 { n } else { n - 1 };
        for leg in 0..legs {
            let (from, to) = (points[leg], points[(leg + 1) % n]);
            let hit = obstacles.iter().find(|o| {
                let d = segment_distance(from, to, o.a, o.b);
                d < o.radius - 1e-9 || (o.radius == 0.0 && d <= 0.0)
            });
            if let Some(o) = hit {
                self.push(ValidationError::LegBlocked {
                    entity: entity.clone(),
                    leg,
                    from,
                    to,
                    obstacle: o.owner.clone(),
                });
            }
        }
    }

    fn routes(&mut self, world: &World) {
        let sound = self.errors.is_empty();
        if !plan_is_finite(world) {
            return; // the numbers are reported; the geometry cannot be checked
        }
        let obstacles = obstacles_at_start(world);
        for route in &world.routes {
            let name = route.name().to_string();
            let (what, start) = match route {
                Route::WallFollow { start, .. } => ("start", start.position),
                Route::Waypoints { points, .. } => match points.first() {
                    Some(p) => ("waypoint 0", *p),
                    None => continue,
                },
            };
            if !start.iter().all(|v| v.is_finite()) {
                continue;
            }
            let inside = self.start_inside(world, &obstacles, &name, what, start);
            match route {
                Route::WallFollow {
                    start: pose,
                    side,
                    distance,
                    ..
                } => {
                    if inside || !(distance.is_finite() && *distance > 0.0) {
                        continue;
                    }
                    let heading = pose.heading_deg.to_radians();
                    if !heading.is_finite() {
                        continue;
                    }
                    let nearest = nearest_on_side(&obstacles, start, heading, *side);
                    let reach = distance + FOLLOW_MARGIN;
                    if nearest.is_none_or(|(d, _, _)| d > reach) {
                        self.push(ValidationError::NoWallToFollow {
                            route: name,
                            side: *side,
                            position: start,
                            distance: *distance,
                            margin: FOLLOW_MARGIN,
                            reach,
                            nearest: nearest.map(|(d, _, _)| d),
                        });
                    } else if sound && let Err(reason) = trace(world, route) {
                        self.push(ValidationError::RouteNotTraceable {
                            route: name,
                            reason,
                        });
                    }
                }
                Route::Waypoints { points, .. } => {
                    self.legs(&Entity::Route(name), points, true, &obstacles);
                }
            }
        }
    }

    /// Report a start inside a wall (outside its doorways) or furniture;
    /// returns whether it was.
    fn start_inside(
        &mut self,
        world: &World,
        obstacles: &[Obstacle],
        route: &str,
        what: &'static str,
        p: Point,
    ) -> bool {
        let wall = obstacles.iter().find_map(|o| match o.owner {
            Entity::Wall(w) if o.surface_distance(p).0 < 0.0 => Some(w),
            _ => None,
        });
        if let Some(wall) = wall {
            self.push(ValidationError::StartInsideWall {
                route: route.to_string(),
                what,
                position: p,
                wall,
            });
            return true;
        }
        for piece in &world.furniture {
            let inside = match piece.shape {
                Shape::Box {
                    centre,
                    size,
                    rotation_deg,
                } => point_in_polygon(p, &rectangle(centre, size, rotation_deg.to_radians())),
                Shape::Cylinder { centre, radius } => distance(p, centre) < radius,
            };
            if inside {
                self.push(ValidationError::StartInsideFurniture {
                    route: route.to_string(),
                    what,
                    position: p,
                    furniture: piece.name.clone(),
                });
                return true;
            }
        }
        false
    }
}

impl Checker {
    /// Every door open at some time has a room on both sides.
    fn doors_lead_somewhere(&mut self, world: &World) {
        if world.rooms.is_empty() || !plan_is_finite(world) {
            return;
        }
        for door in &world.doors {
            if let Some(open_at) = first_open(door)
                && let Some(outside) = outside_beyond(world, door)
            {
                self.push(ValidationError::DoorOpensOutside {
                    door: door.name.clone(),
                    outside,
                    open_at,
                });
            }
        }
    }
}

/// The first time `door` is open, in seconds, if it ever is.
fn first_open(door: &Door) -> Option<f64> {
    if door.open {
        return Some(0.0);
    }
    door.schedule.iter().find(|e| e.open).map(|e| e.time)
}

/// A point just beyond `door`'s doorway (half its wall's thickness plus 5
/// cm from its centre, across the wall) that lies in no room, if one side
/// has none within 1 m ([`door_rooms`]).
fn outside_beyond(world: &World, door: &Door) -> Option<Point> {
    let placement = door_placement(world, door)?;
    let (a, b) = door_rooms(world, door);
    let normal = [-placement.direction[1], placement.direction[0]];
    let reach = placement.half_thickness + 0.05;
    let side = match (a, b) {
        (Some(_), Some(_)) => return None,
        (None, _) => 1.0,
        (Some(_), None) => -1.0,
    };
    Some([
        door.centre[0] + side * normal[0] * reach,
        door.centre[1] + side * normal[1] * reach,
    ])
}

/// The largest relief accepted, in metres (10 cm): far rougher than any
/// building surface (a relief of half a wavelength, 3.5 mm, already
/// scatters almost everything); the top of [`ranges::RELIEF`].
pub const MAX_RELIEF: f64 = 0.1;

/// Whether every number the obstacles are built from is finite.
fn plan_is_finite(world: &World) -> bool {
    let walls = world
        .walls
        .iter()
        .all(|w| w.thickness.is_finite() && w.points.iter().flatten().all(|v| v.is_finite()));
    let doors = world
        .doors
        .iter()
        .all(|d| d.width.is_finite() && d.centre.iter().all(|v| v.is_finite()));
    let furniture = world.furniture.iter().all(|f| match f.shape {
        Shape::Box {
            centre,
            size,
            rotation_deg,
        } => centre
            .iter()
            .chain(&size)
            .chain([&rotation_deg])
            .all(|v| v.is_finite()),
        Shape::Cylinder { centre, radius } => centre.iter().chain([&radius]).all(|v| v.is_finite()),
    });
    walls && doors && furniture
}

/// The walls alone (open and closed doorways both passable), for people's
/// paths: people open doors.
fn wall_obstacles(world: &World) -> Vec<Obstacle> {
    if !plan_is_finite(world) {
        return Vec::new();
    }
    obstacles_at_start(world)
        .into_iter()
        .filter(|o| matches!(o.owner, Entity::Wall(_)))
        .collect()
}

/// How far a window's centre may lie from its wall's face, and its glass
/// run past the wall's segment, in metres (1 cm).
pub const WINDOW_TOLERANCE: f64 = 0.01;

/// How far a window may face from square to its wall, in degrees.
pub const WINDOW_SQUARE_DEG: f64 = 1.0;

/// Whether `window` lies in a wall of `world`: its centre on a face of a
/// wall segment (within [`WINDOW_TOLERANCE`] of the face, the centre line
/// plus or minus half the thickness), facing square out of that face
/// (within [`WINDOW_SQUARE_DEG`]), its glass inside the segment's length
/// and below the wall's top. The error names the window and the value.
fn window_in_wall(world: &World, window: &crate::model::Window) -> Result<(), ValidationError> {
    use crate::geometry::{dot, sub};
    let name = || window.name.clone();
    // The nearest face: (wall, segment, distance from the face, along,
    // segment length, the face's outward normal).
    let mut best: Option<(usize, usize, f64, f64, f64, Point)> = None;
    for (w, wall) in world.walls.iter().enumerate() {
        for (k, (a, b)) in crate::route::wall_segments(&wall.points, wall.closed).enumerate() {
            let d = sub(b, a);
            let length = d[0].hypot(d[1]);
            if length.is_nan() || length <= 0.0 {
                continue;
            }
            let u = [d[0] / length, d[1] / length];
            let rel = sub(window.centre, a);
            let along = dot(rel, u);
            let side = u[0] * rel[1] - u[1] * rel[0];
            let outside = (along.max(0.0) - along) + (along - length).max(0.0);
            let off_face = (side.abs() - wall.thickness / 2.0).abs();
            let distance = off_face.hypot(outside);
            let normal = if side >= 0.0 {
                [-u[1], u[0]]
            } else {
                [u[1], -u[0]]
            };
            if best.is_none_or(|b| distance < b.2) {
                best = Some((w, k, distance, along, length, normal));
            }
        }
    }
    let Some((wall, _, distance, along, length, normal)) = best else {
        return Err(ValidationError::WindowNotInWall {
            window: name(),
            centre: window.centre,
            wall: None,
            distance: f64::INFINITY,
        });
    };
    if distance > WINDOW_TOLERANCE {
        return Err(ValidationError::WindowNotInWall {
            window: name(),
            centre: window.centre,
            wall: Some(wall),
            distance,
        });
    }
    let misfit = |field: &'static str, value: f64, limit: f64| ValidationError::WindowMisfit {
        window: name(),
        wall,
        field,
        value,
        limit,
    };
    let facing = window.facing_deg.to_radians();
    let off_square = dot([facing.cos(), facing.sin()], normal)
        .clamp(-1.0, 1.0)
        .acos()
        .to_degrees();
    if off_square > WINDOW_SQUARE_DEG {
        return Err(misfit(
            "facing_deg, degrees off square,",
            off_square,
            WINDOW_SQUARE_DEG,
        ));
    }
    let half = window.width / 2.0;
    let past = (half - along).max(along + half - length);
    if past > WINDOW_TOLERANCE {
        let room = 2.0 * along.min(length - along).max(0.0);
        return Err(misfit("width", window.width, room));
    }
    let top = window.sill + window.height;
    let height = world.walls[wall].height;
    if top > height + WINDOW_TOLERANCE {
        return Err(misfit("sill + height", top, height));
    }
    Ok(())
}
