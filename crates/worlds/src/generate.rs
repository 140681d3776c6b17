//! Seeded world generators.
//!
//! - [`aliasing`]: a corridor with a row of rooms off it and a dial, `alike`,
//!   from 0 (every room distinct in colour, texture and geometry) to 1 (every
//!   room identical in colour and geometry): the perceptual-aliasing stress
//!   test DESIGN.md asks for.
//! - [`office`]: a random office floor of a given size: a corridor down the
//!   middle, offices either side, doors, furniture, lights and a wall-following
//!   route.
//!
//! Every random choice flows from the seed through a [`ChaCha8Rng`], in a
//! fixed order, so the same parameters give the same world, bit for bit.
//!
//! ```
//! let world = worlds::generate::aliasing(4, 1.0, 3).unwrap();
//! assert!(world.validate().is_ok());
//! assert!(worlds::generate::aliasing(4, 1.5, 3).is_err());
//! ```

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use thiserror::Error;

use crate::model::{
    Ambient, Door, Furniture, Light, LocationGrid, Material, Point, Room, Route, Shape, Side, Srgb,
    StartPose, StripeDirection, Texture, Wall, World,
};
use crate::ranges::Num;

/// Why a generator refused its parameters or could not make a world.
/// Parameters are named as the generator's arguments are (`width`,
/// `depth`, `rooms`, `alike`), which are also the flags of
/// `placebench world generate`.
#[derive(Debug, Error, PartialEq)]
#[non_exhaustive]
pub enum GenerateError {
    /// `alike` was outside `[0, 1]` (or NaN).
    #[error("alike = {0} is outside 0 ..= 1 (0: every room distinct, 1: every room identical)")]
    AlikeOutOfRange(f64),
    /// The aliasing world needs at least one room.
    #[error("rooms = 0: at least 1 room is needed")]
    NoRooms,
    /// Too many rooms for one corridor.
    #[error("rooms = {rooms} is more than the {max} one corridor takes")]
    TooManyRooms {
        /// Rooms asked for.
        rooms: usize,
        /// The most allowed.
        max: usize,
    },
    /// A floor size was not a finite number.
    #[error("{name} = {value} is not a finite number of metres")]
    NotFinite {
        /// Which parameter (`width` or `depth`).
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// The office floor is too small for a corridor with offices on both sides.
    #[error("{name} = {} m is too small for an office floor: at least {min} m", Num(*value))]
    FloorTooSmall {
        /// Which parameter (`width` or `depth`).
        name: &'static str,
        /// Its value, in metres.
        value: f64,
        /// The least allowed, in metres.
        min: f64,
    },
    /// The office floor is larger than the generator supports.
    #[error("{name} = {} m is too large for an office floor: at most {max} m", Num(*value))]
    FloorTooLarge {
        /// Which parameter (`width` or `depth`).
        name: &'static str,
        /// Its value, in metres.
        value: f64,
        /// The most allowed, in metres.
        max: f64,
    },
    /// No layout of [`MAX_ATTEMPTS`] could be driven: each failed a check.
    #[error("no {generator} layout of {attempts} tried can be driven; the last failed: {reason}")]
    NotDrivable {
        /// `office` or `aliasing`.
        generator: &'static str,
        /// Layouts tried.
        attempts: u32,
        /// Why the last one failed.
        reason: String,
    },
}

/// How many layouts a generator tries before it gives up: the first from
/// the seed itself, the others from seeds derived from it.
pub const MAX_ATTEMPTS: u32 = 8;

/// The seed of layout `attempt` (0: `seed` itself).
fn attempt_seed(seed: u64, attempt: u32) -> u64 {
    if attempt == 0 {
        return seed;
    }
    // SplitMix64's finaliser of the pair: independent of the first layout.
    let mut z = seed ^ u64::from(attempt).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Try layouts `0, 1, ...` of `build` until one passes the plan check and
/// `check`, at most [`MAX_ATTEMPTS`].
fn first_drivable(
    generator: &'static str,
    mut build: impl FnMut(u32) -> World,
    expected: impl Fn(&World) -> Vec<usize>,
    check: &mut dyn FnMut(&World) -> Result<(), String>,
) -> Result<World, GenerateError> {
    let mut reason = String::new();
    for attempt in 0..MAX_ATTEMPTS {
        let world = build(attempt);
        match plan_check(&world, &expected(&world)).and_then(|()| check(&world)) {
            Ok(()) => return Ok(world),
            Err(why) => reason = why,
        }
    }
    Err(GenerateError::NotDrivable {
        generator,
        attempts: MAX_ATTEMPTS,
        reason,
    })
}

/// The check every generated world passes in the plan: it validates (so
/// its routes trace), and the first route's trace passes through each of
/// the rooms `expected` (by index).
fn plan_check(world: &World, expected: &[usize]) -> Result<(), String> {
    world.validate().map_err(|e| e.to_string())?;
    let route = &world.routes[0];
    let lap =
        crate::route::trace(world, route).map_err(|e| format!("route {:?}: {e}", route.name()))?;
    let visited = crate::topology::rooms_along(world, &lap.path);
    match expected.iter().find(|r| !visited.contains(r)) {
        Some(&missed) => Err(format!(
            "route {:?}: its trace does not enter room {:?}, whose door is open",
            route.name(),
            world.rooms[missed].name
        )),
        None => Ok(()),
    }
}

/// The most rooms [`aliasing`] builds along one corridor.
pub const MAX_ALIASING_ROOMS: usize = 200;
/// Width of the aliasing world's corridor, in metres.
pub const ALIASING_CORRIDOR_WIDTH: f64 = 2.4;
/// Width of every doorway in the aliasing world, in metres: wide enough
/// (more than twice the route's 0.5 m following distance plus a wall) for the
/// wall follower to enter each room.
pub const ALIASING_DOOR_WIDTH: f64 = 1.4;
/// Smallest office floor [`office`] builds, `[width, depth]` in metres.
pub const OFFICE_MIN_SIZE: [f64; 2] = [8.0, 10.0];
/// Width of an open office door, in metres (from, to): more than twice the
/// follower's 0.5 m plus the wall's 0.15 m, with room to spare.
pub const OFFICE_OPEN_DOOR: [f64; 2] = [1.3, 1.5];
/// An office desk's size, `[width, depth]` in metres.
pub const OFFICE_DESK: [f64; 2] = [1.4, 0.7];
/// Largest office floor [`office`] builds, `[width, depth]` in metres.
pub const OFFICE_MAX_SIZE: [f64; 2] = [400.0, 60.0];

const WALL_THICKNESS: f64 = 0.15;
const FOLLOW_DISTANCE: f64 = 0.5;

/// The least free gap, in metres, between a piece of furniture and a wall
/// (or a doorway's jamb and the next wall) that the wall follower is meant
/// to drive through or round: more than twice the following distance, with
/// room to spare. A gap between the robot's width (0.54 m) and twice the
/// following distance (1.0 m) is one the robot can squeeze into while the
/// plan's trace passes it by (or the other way round): the generators
/// never make one. Narrower gaps are left only where no robot fits (under
/// 0.2 m: furniture set against a wall).
pub const MIN_PASSAGE: f64 = 2.0 * FOLLOW_DISTANCE + 0.3;

/// How far a wall-following route's start is from every open doorway in
/// the wall it follows, in metres.
const START_CLEARANCE: f64 = 1.0;

/// The gap, in metres, left between furniture set against a wall and the
/// wall's face: too narrow for anything to enter.
const FLUSH_GAP: f64 = 0.1;

/// One room's look and shape, before blending. Every texture kind's
/// parameters are drawn, whichever kind is used, so blending is the same
/// arithmetic whatever the kinds.
#[derive(Clone, Debug)]
struct RoomDraw {
    /// Wall colour, sRGB channels 0..255.
    wall: [f64; 3],
    /// Floor colour, sRGB channels 0..255.
    floor: [f64; 3],
    /// The texture's second colour, sRGB channels 0..255.
    pattern: [f64; 3],
    /// Furniture colour, sRGB channels 0..255.
    furniture: [f64; 3],
    /// Index into [`TEXTURE_KINDS`].
    kind: usize,
    /// Stripe period (m), stripe width as a fraction of it, check size (m),
    /// noise scale (m), noise amplitude, poster offset fraction, poster width (m), poster height (m).
    texture: [f64; 8],
    /// Noise seed.
    noise_seed: u64,
    /// Room width along the corridor and depth away from it, in metres.
    size: [f64; 2],
    /// Door centre, as a fraction of the room's width.
    door: f64,
    /// Furniture centre as fractions of the room's width and depth, and its size in metres.
    furniture_box: [f64; 4],
}

const TEXTURE_KINDS: [&str; 5] = ["plain", "stripes", "checks", "noise", "poster"];

fn hsv(h: f64, s: f64, v: f64) -> [f64; 3] {
    let h = h.rem_euclid(1.0) * 6.0;
    let c = v * s;
    let x = c * (1.0 - ((h % 2.0) - 1.0).abs());
    let (r, g, b) = match h as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = v - c;
    [(r + m) * 255.0, (g + m) * 255.0, (b + m) * 255.0]
}

/// A draw whose colours have hues `hue` (walls) and `hue + 0.5` (floors),
/// sizes given; the rest random.
fn draw_room(rng: &mut ChaCha8Rng, hue: f64, size: [f64; 2], kind: usize) -> RoomDraw {
    RoomDraw {
        wall: hsv(hue, rng.random_range(0.3..0.6), rng.random_range(0.65..0.9)),
        floor: hsv(
            hue + 0.5,
            rng.random_range(0.3..0.7),
            rng.random_range(0.35..0.65),
        ),
        pattern: hsv(
            hue + 0.25,
            rng.random_range(0.4..0.8),
            rng.random_range(0.3..0.6),
        ),
        furniture: hsv(
            hue + 0.7,
            rng.random_range(0.2..0.6),
            rng.random_range(0.25..0.6),
        ),
        kind,
        texture: [
            rng.random_range(0.3..1.5),
            rng.random_range(0.2..0.6),
            rng.random_range(0.1..0.5),
            rng.random_range(0.1..0.6),
            rng.random_range(0.05..0.25),
            rng.random_range(0.1..0.5),
            rng.random_range(0.6..1.6),
            rng.random_range(0.5..1.2),
        ],
        noise_seed: rng.random_range(0..1_000_000),
        size,
        door: rng.random_range(0.3..0.7),
        furniture_box: [
            rng.random_range(0.4..0.6),
            rng.random_range(0.45..0.6),
            rng.random_range(0.6..1.0),
            rng.random_range(0.4..0.7),
        ],
    }
}

fn lerp(a: f64, b: f64, t: f64) -> f64 {
    a + (b - a) * t
}

fn lerp3(a: [f64; 3], b: [f64; 3], t: f64) -> [f64; 3] {
    [
        lerp(a[0], b[0], t),
        lerp(a[1], b[1], t),
        lerp(a[2], b[2], t),
    ]
}

fn srgb(c: [f64; 3]) -> Srgb {
    let channel = |v: f64| v.round().clamp(0.0, 255.0) as u8;
    Srgb::new(channel(c[0]), channel(c[1]), channel(c[2]))
}

/// Round to a millimetre, so files read back exactly what was written.
fn mm(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

/// The blend of the template `t` and room `p` at dial `alike`: continuous
/// properties `t + (1 - alike) (p - t)`; the texture kind and noise seed are
/// the template's when `pick < alike`, else the room's own.
fn blend(t: &RoomDraw, p: &RoomDraw, alike: f64, pick: f64) -> RoomDraw {
    let own = 1.0 - alike;
    let take_template = pick < alike;
    let mut texture = [0.0; 8];
    for (k, value) in texture.iter_mut().enumerate() {
        *value = lerp(t.texture[k], p.texture[k], own);
    }
    let mut furniture_box = [0.0; 4];
    for (k, value) in furniture_box.iter_mut().enumerate() {
        *value = lerp(t.furniture_box[k], p.furniture_box[k], own);
    }
    RoomDraw {
        wall: lerp3(t.wall, p.wall, own),
        floor: lerp3(t.floor, p.floor, own),
        pattern: lerp3(t.pattern, p.pattern, own),
        furniture: lerp3(t.furniture, p.furniture, own),
        kind: if take_template { t.kind } else { p.kind },
        texture,
        noise_seed: if take_template {
            t.noise_seed
        } else {
            p.noise_seed
        },
        size: [
            lerp(t.size[0], p.size[0], own),
            lerp(t.size[1], p.size[1], own),
        ],
        door: lerp(t.door, p.door, own),
        furniture_box,
    }
}

fn texture_of(draw: &RoomDraw) -> Texture {
    let [
        period,
        fraction,
        check,
        scale,
        amplitude,
        offset,
        width,
        height,
    ] = draw.texture.map(mm);
    let colour = srgb(draw.pattern);
    match TEXTURE_KINDS[draw.kind % TEXTURE_KINDS.len()] {
        "stripes" => Texture::Stripes {
            period,
            width: mm(period * fraction),
            colour,
            direction: StripeDirection::Vertical,
        },
        "checks" => Texture::Checks {
            size: check,
            colour,
        },
        "noise" => Texture::Noise {
            scale,
            amplitude,
            seed: draw.noise_seed,
        },
        "poster" => Texture::Poster {
            offset: mm(offset * draw.size[0]),
            elevation: 1.0,
            width,
            height,
            colour,
        },
        _ => Texture::Plain,
    }
}

fn material(name: String, colour: Srgb, texture: Texture) -> Material {
    Material {
        name,
        colour,
        texture,
        acoustic: Default::default(),
    }
}

fn wall(points: Vec<Point>, material: &str) -> Wall {
    Wall {
        points,
        closed: false,
        thickness: WALL_THICKNESS,
        height: 2.5,
        material: material.to_string(),
        skirting: None,
    }
}

fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<Point> {
    vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
}

fn light(name: String, at: Point, intensity: f64) -> Light {
    Light {
        name,
        position: [mm(at[0]), mm(at[1]), 2.4],
        colour: Srgb::new(255, 246, 232),
        intensity,
        schedule: Vec::new(),
    }
}

/// A corridor of `rooms` rooms with a dial `alike` from 0 to 1 for how alike
/// they are.
///
/// The corridor runs east along y = 0..2.4 m; the rooms stand side by side
/// north of it, each entered by an open 1.4 m door from the corridor, each
/// with its own wall material (on all four of its walls), floor material, a
/// table standing free near its middle (at least [`MIN_PASSAGE`] from every
/// wall) and a light. The corridor is plain and
/// split into one place per room in front of each door.
///
/// How the dial works, exactly:
/// 1. From the seed, draw a *template* room `T` (hues, sizes 4–7 m, texture
///    kind and parameters, door position, furniture), then for each room `i`
///    its *own* draw `P_i`. The own draws are made distinct on purpose: wall
///    hues evenly spaced round the colour wheel (`h0 + i / rooms`), widths and
///    depths from shuffled evenly spaced values in 4–7 m, texture kinds
///    cycling through plain, stripes, checks, noise and poster (after the
///    first five rooms, through the four that have parameters, so no two
///    rooms are plain), the other parameters random. Each room also draws `pick_i`, uniform in `[0, 1)`.
/// 2. Room `i` is the blend `T + (1 - alike) (P_i - T)` of every continuous
///    property: colour channels (sRGB, 0–255, rounded to integers), sizes
///    and positions (rounded to millimetres), texture parameters. Its
///    texture kind and noise seed are `T`'s when `pick_i < alike`, else its
///    own.
///
/// So at `alike = 1` every room is `T` (identical up to translation along the
/// corridor); at `alike = 0` every room is its own distinct `P_i`; in between
/// the difference between two rooms' continuous properties is `(1 - alike)`
/// times what it is at 0 for the same seed, and a fraction of about `alike`
/// of the rooms share the template's texture kind.
///
/// Routes: a wall follower (0.5 m, the corridor's south wall on its right)
/// that goes into every room and out again, and a waypoint tour along the
/// corridor into each room's middle and back. The grid is the default 6 m.
///
/// Correct by construction: every doorway is wide enough for the follower
/// to go in and round the room, and each table stands at least
/// [`MIN_PASSAGE`] from every wall. Checked, too: the world validates and
/// the wall follower's trace enters every room; a layout that fails is
/// replaced by another from a seed derived from `seed` (at most
/// [`MAX_ATTEMPTS`]; see [`aliasing_checked`] for an extra check, such as
/// driving the robot).
///
/// Errors: `alike` outside `[0, 1]` or NaN, `rooms` of 0 or more than
/// [`MAX_ALIASING_ROOMS`], no drivable layout.
pub fn aliasing(rooms: usize, alike: f64, seed: u64) -> Result<World, GenerateError> {
    aliasing_checked(rooms, alike, seed, &mut |_| Ok(()))
}

/// [`aliasing`], with `check` run on each layout that passes the plan
/// check; a layout `check` refuses (with its reason) is replaced by the next.
pub fn aliasing_checked(
    rooms: usize,
    alike: f64,
    seed: u64,
    check: &mut dyn FnMut(&World) -> Result<(), String>,
) -> Result<World, GenerateError> {
    if !(0.0..=1.0).contains(&alike) {
        return Err(GenerateError::AlikeOutOfRange(alike));
    }
    if rooms == 0 {
        return Err(GenerateError::NoRooms);
    }
    if rooms > MAX_ALIASING_ROOMS {
        return Err(GenerateError::TooManyRooms {
            rooms,
            max: MAX_ALIASING_ROOMS,
        });
    }
    // Every room's door is open: the trace must enter them all.
    let every_room = |world: &World| {
        (0..world.rooms.len())
            .filter(|&i| !world.rooms[i].name.starts_with("corridor"))
            .collect()
    };
    first_drivable(
        "aliasing",
        |attempt| aliasing_layout(rooms, alike, seed, attempt),
        every_room,
        check,
    )
}

/// Layout `attempt` of the aliasing world.
fn aliasing_layout(rooms: usize, alike: f64, seed: u64, attempt: u32) -> World {
    let mut rng = ChaCha8Rng::seed_from_u64(attempt_seed(seed, attempt));
    let template = {
        let size = [rng.random_range(4.0..7.0), rng.random_range(4.0..7.0)];
        let hue = rng.random_range(0.0..1.0);
        let kind = rng.random_range(0..TEXTURE_KINDS.len());
        draw_room(&mut rng, hue, size, kind)
    };
    let hue0: f64 = rng.random_range(0.0..1.0);
    let kind0 = rng.random_range(0..TEXTURE_KINDS.len());
    let widths = shuffled_levels(&mut rng, rooms);
    let depths = shuffled_levels(&mut rng, rooms);
    let mut own = Vec::with_capacity(rooms);
    let mut picks = Vec::with_capacity(rooms);
    for i in 0..rooms {
        let hue = hue0 + i as f64 / rooms as f64;
        // The first five rooms take the five kinds in turn; later ones cycle
        // through the four with parameters, so no two rooms are both plain.
        let kind = if i < TEXTURE_KINDS.len() {
            (kind0 + i) % TEXTURE_KINDS.len()
        } else {
            1 + (kind0 + i) % (TEXTURE_KINDS.len() - 1)
        };
        let draw = draw_room(&mut rng, hue, [widths[i], depths[i]], kind);
        own.push(draw);
        picks.push(rng.random_range(0.0..1.0));
    }
    let rooms_drawn: Vec<RoomDraw> = own
        .iter()
        .zip(&picks)
        .map(|(p, &pick)| blend(&template, p, alike, pick))
        .collect();

    let c = ALIASING_CORRIDOR_WIDTH;
    let mut world = World {
        name: format!("aliasing-{rooms}-{alike}-{seed}{}", layout_suffix(attempt)),
        description: format!(
            "Generated: a corridor with {rooms} rooms off it, alike = {alike} (0 all distinct, 1 all identical), seed {seed}{}",
            layout_note(attempt)
        ),
        materials: vec![
            material(
                "corridor-paint".into(),
                Srgb::new(0xd8, 0xd4, 0xc8),
                Texture::Plain,
            ),
            material(
                "corridor-floor".into(),
                Srgb::new(0x8c, 0x8c, 0x84),
                Texture::Plain,
            ),
            material(
                "ceiling".into(),
                Srgb::new(0xf0, 0xf0, 0xea),
                Texture::Plain,
            ),
            material("door".into(), Srgb::new(0x7a, 0x52, 0x30), Texture::Plain),
        ],
        walls: Vec::new(),
        doors: Vec::new(),
        furniture: Vec::new(),
        rooms: Vec::new(),
        ambient: Ambient {
            colour: Srgb::new(255, 255, 255),
            intensity: 0.4,
            indirect: None,
        },
        lights: Vec::new(),
        windows: Vec::new(),
        daylight: None,
        people: Vec::new(),
        routes: Vec::new(),
        grid: LocationGrid::default(),
    };
    let mut x = 0.0;
    let mut tour: Vec<Point> = vec![[0.8, c / 2.0]];
    let mut lefts = Vec::new();
    for (i, draw) in rooms_drawn.iter().enumerate() {
        let n = i + 1;
        let w = mm(draw.size[0]);
        let d = mm(draw.size[1]);
        let (x0, x1) = (mm(x), mm(x + w));
        lefts.push(x0);
        let wall_material = format!("room-{n}-wall");
        world.materials.push(material(
            wall_material.clone(),
            srgb(draw.wall),
            texture_of(draw),
        ));
        world.materials.push(material(
            format!("room-{n}-floor"),
            srgb(draw.floor),
            Texture::Plain,
        ));
        world.materials.push(material(
            format!("room-{n}-furniture"),
            srgb(draw.furniture),
            Texture::Plain,
        ));
        // The room's own three walls, set in by half a thickness so that
        // neighbours do not share a wall (each room shows only its own
        // material), and its stretch of the corridor wall.
        let h = WALL_THICKNESS / 2.0;
        world.walls.push(wall(
            vec![
                [mm(x0 + h), c],
                [mm(x0 + h), c + d],
                [mm(x1 - h), c + d],
                [mm(x1 - h), c],
            ],
            &wall_material,
        ));
        world
            .walls
            .push(wall(vec![[x0, c], [x1, c]], &wall_material));
        let door_x = mm(x0 + draw.door * w);
        world.doors.push(Door {
            name: format!("room-{n}-corridor-{n}"),
            centre: [door_x, c],
            width: ALIASING_DOOR_WIDTH,
            open: true,
            schedule: Vec::new(),
            material: "door".into(),
            frame: None,
        });
        // The table stands free, at least MIN_PASSAGE from every wall
        // face (its drawn centre moved in where it would be nearer), so
        // the wall follower goes round the room, not between table and wall.
        let [fx, fy, fw, fd] = draw.furniture_box;
        let (fw, fd) = (mm(fw), mm(fd));
        let free = |lo: f64, hi: f64, at: f64, half: f64| {
            let (lo, hi) = (lo + MIN_PASSAGE + half, hi - MIN_PASSAGE - half);
            if lo <= hi {
                at.clamp(lo, hi)
            } else {
                (lo + hi) / 2.0
            }
        };
        let table_x = mm(free(x0 + 2.0 * h, x1 - 2.0 * h, x0 + fx * w, fw / 2.0));
        let table_y = mm(free(c + h, c + d - h, c + fy * d, fd / 2.0));
        world.furniture.push(Furniture {
            name: format!("room-{n}-table"),
            shape: Shape::Box {
                centre: [table_x, table_y],
                size: [fw, fd],
                rotation_deg: 0.0,
            },
            height: 0.75,
            material: format!("room-{n}-furniture"),
            elevation: 0.0,
        });
        world.rooms.push(Room {
            name: format!("room-{n}"),
            polygon: rect(x0, c, x1, c + d),
            floor: format!("room-{n}-floor"),
            ceiling: "ceiling".into(),
            ceiling_height: 2.5,
        });
        world.lights.push(light(
            format!("room-{n}-light"),
            [x0 + w / 2.0, c + d / 2.0],
            2.5,
        ));
        // Into the room beside its table, and back out.
        let inside_y = mm(table_y - fd / 2.0 - 0.6);
        tour.push([door_x, c / 2.0]);
        tour.push([door_x, inside_y]);
        tour.push([door_x, c / 2.0]);
        x += w;
    }
    let length = mm(x);
    // The corridor: one place in front of each room.
    for (i, &x0) in lefts.iter().enumerate() {
        let x1 = lefts.get(i + 1).copied().unwrap_or(length);
        world.rooms.push(Room {
            name: format!("corridor-{}", i + 1),
            polygon: rect(x0, 0.0, x1, c),
            floor: "corridor-floor".into(),
            ceiling: "ceiling".into(),
            ceiling_height: 2.5,
        });
        world.lights.push(light(
            format!("corridor-{}-light", i + 1),
            [(x0 + x1) / 2.0, c / 2.0],
            1.5,
        ));
    }
    world.walls.push(wall(
        vec![[0.0, c], [0.0, 0.0], [length, 0.0], [length, c]],
        "corridor-paint",
    ));
    tour.push([mm(length - 0.8), c / 2.0]);
    let start = [0.8, mm(WALL_THICKNESS / 2.0 + FOLLOW_DISTANCE)];
    world.routes.push(Route::WallFollow {
        name: "every-room".into(),
        start: StartPose {
            position: start,
            heading_deg: 0.0,
        },
        side: Side::Right,
        distance: FOLLOW_DISTANCE,
        laps: 1,
    });
    world.routes.push(Route::Waypoints {
        name: "tour".into(),
        points: tour,
        laps: 1,
    });
    world
}

/// `-aK` for layout `K > 0` (the first layout's world keeps the plain name).
fn layout_suffix(attempt: u32) -> String {
    if attempt == 0 {
        String::new()
    } else {
        format!("-a{attempt}")
    }
}

fn layout_note(attempt: u32) -> String {
    if attempt == 0 {
        String::new()
    } else {
        format!(", layout {attempt} (the earlier ones could not be driven)")
    }
}

/// `n` distinct values evenly spaced in 4..7 m, shuffled.
fn shuffled_levels(rng: &mut ChaCha8Rng, n: usize) -> Vec<f64> {
    let mut levels: Vec<f64> = (0..n)
        .map(|k| 4.0 + 3.0 * (k as f64 + 0.5) / n as f64)
        .collect();
    // Fisher–Yates with the seeded generator.
    for i in (1..n).rev() {
        let j = rng.random_range(0..=i);
        levels.swap(i, j);
    }
    levels
}

fn check_size(name: &'static str, value: f64, min: f64, max: f64) -> Result<(), GenerateError> {
    if !value.is_finite() {
        return Err(GenerateError::NotFinite { name, value });
    }
    if value < min {
        return Err(GenerateError::FloorTooSmall { name, value, min });
    }
    if value > max {
        return Err(GenerateError::FloorTooLarge { name, value, max });
    }
    Ok(())
}

/// A random office floor `width_m` by `depth_m` metres.
///
/// A corridor 2.2 m wide runs east along the middle of the floor; the bands
/// north and south of it are cut into offices 3–5 m wide (the last office in
/// a band takes what is left, at least 3 m). Each office has a door on the
/// corridor (open with probability 0.6, then 1.3–1.5 m wide; 0.9–1.4 m
/// when closed), a colour of its own with a plain, striped or poster wall,
/// a carpet, a desk in a far corner and a light; the corridor is one place per office pair, plain, with
/// lights every 6 m. The route is a wall follower (0.5 m) with the
/// corridor's south wall on its right; the grid is the default 6 m.
///
/// Correct by construction: an open door is wide enough for the follower
/// to go in and round the office ([`OFFICE_OPEN_DOOR`]); a doorway is
/// flush with a side wall or leaves [`MIN_PASSAGE`] of wall either side;
/// the desk stands in a far corner, its free end [`MIN_PASSAGE`] from the
/// other side wall; the route starts on solid wall, away from open
/// doorways. Checked, too: the world validates and the wall follower's
/// trace enters every office whose door is open; a layout that fails is
/// replaced by another from a seed derived from `seed` (at most
/// [`MAX_ATTEMPTS`]; see [`office_checked`] for an extra check, such as
/// driving the robot).
///
/// Errors: a size not finite, below [`OFFICE_MIN_SIZE`] or above
/// [`OFFICE_MAX_SIZE`]; no drivable layout.
pub fn office(width_m: f64, depth_m: f64, seed: u64) -> Result<World, GenerateError> {
    office_checked(width_m, depth_m, seed, &mut |_| Ok(()))
}

/// [`office`], with `check` run on each layout that passes the plan check;
/// a layout `check` refuses (with its reason) is replaced by the next.
pub fn office_checked(
    width_m: f64,
    depth_m: f64,
    seed: u64,
    check: &mut dyn FnMut(&World) -> Result<(), String>,
) -> Result<World, GenerateError> {
    check_size("width", width_m, OFFICE_MIN_SIZE[0], OFFICE_MAX_SIZE[0])?;
    check_size("depth", depth_m, OFFICE_MIN_SIZE[1], OFFICE_MAX_SIZE[1])?;
    // The offices whose doors are open: the trace must enter them all.
    let open_offices = |world: &World| {
        world
            .doors
            .iter()
            .filter(|d| d.open)
            .filter_map(|d| {
                let office = d.name.trim_end_matches("-corridor");
                world.rooms.iter().position(|r| r.name == office)
            })
            .collect()
    };
    first_drivable(
        "office",
        |attempt| office_layout(width_m, depth_m, seed, attempt),
        open_offices,
        check,
    )
}

/// Layout `attempt` of the office floor.
fn office_layout(width_m: f64, depth_m: f64, seed: u64, attempt: u32) -> World {
    let mut rng = ChaCha8Rng::seed_from_u64(attempt_seed(seed, attempt));
    let width = mm(width_m);
    let depth = mm(depth_m);
    let corridor = 2.2;
    let y0 = mm((depth - corridor) / 2.0);
    let y1 = mm(y0 + corridor);
    let mut world = World {
        name: format!(
            "office-{width_m}x{depth_m}-{seed}{}",
            layout_suffix(attempt)
        ),
        description: format!(
            "Generated: an office floor {width_m} x {depth_m} m, a corridor with offices either side, seed {seed}{}",
            layout_note(attempt)
        ),
        materials: vec![
            material(
                "corridor-paint".into(),
                Srgb::new(0xdc, 0xd3, 0xbd),
                Texture::Plain,
            ),
            material(
                "corridor-lino".into(),
                Srgb::new(0x8f, 0x8a, 0x7a),
                Texture::Noise {
                    scale: 0.3,
                    amplitude: 0.08,
                    seed,
                },
            ),
            material(
                "ceiling".into(),
                Srgb::new(0xf0, 0xf0, 0xea),
                Texture::Plain,
            ),
            material("door".into(), Srgb::new(0x7a, 0x52, 0x30), Texture::Plain),
            material("desk".into(), Srgb::new(0x5b, 0x3a, 0x22), Texture::Plain),
            material(
                "outside".into(),
                Srgb::new(0xc8, 0xc8, 0xc0),
                Texture::Plain,
            ),
        ],
        walls: vec![
            wall(
                vec![[0.0, 0.0], [width, 0.0], [width, depth], [0.0, depth]],
                "outside",
            ),
            wall(vec![[0.0, depth], [0.0, 0.0]], "outside"),
            wall(vec![[0.0, y0], [width, y0]], "corridor-paint"),
            wall(vec![[0.0, y1], [width, y1]], "corridor-paint"),
        ],
        doors: Vec::new(),
        furniture: Vec::new(),
        rooms: vec![Room {
            name: "corridor".into(),
            polygon: rect(0.0, y0, width, y1),
            floor: "corridor-lino".into(),
            ceiling: "ceiling".into(),
            ceiling_height: 2.5,
        }],
        ambient: Ambient {
            colour: Srgb::new(255, 255, 255),
            intensity: 0.4,
            indirect: None,
        },
        lights: Vec::new(),
        windows: Vec::new(),
        daylight: None,
        people: Vec::new(),
        routes: Vec::new(),
        grid: LocationGrid::default(),
    };
    let mut number = 0;
    for (band, (ya, yb)) in [("south", (0.0, y0)), ("north", (y1, depth))] {
        let mut x = 0.0;
        while width - x >= 3.0 - 1e-9 {
            let rest = width - x;
            let w = if rest < 8.0 {
                rest
            } else {
                rng.random_range(3.0..5.0)
            };
            let (x0, x1) = (mm(x), mm(if rest < 8.0 { width } else { x + w }));
            number += 1;
            let name = format!("office-{number}");
            let hue: f64 = rng.random_range(0.0..1.0);
            let wall_colour = srgb(hsv(
                hue,
                rng.random_range(0.15..0.5),
                rng.random_range(0.7..0.9),
            ));
            let texture = match rng.random_range(0..3) {
                0 => Texture::Plain,
                1 => Texture::Stripes {
                    period: mm(rng.random_range(0.3..1.2)),
                    width: 0.1,
                    colour: srgb(hsv(hue, 0.5, 0.5)),
                    direction: StripeDirection::Vertical,
                },
                _ => Texture::Poster {
                    offset: 0.5,
                    elevation: 1.1,
                    width: mm(rng.random_range(0.6..1.5)),
                    height: 0.9,
                    colour: srgb(hsv(hue + 0.5, 0.7, 0.6)),
                },
            };
            world
                .materials
                .push(material(format!("{name}-wall"), wall_colour, texture));
            world.materials.push(material(
                format!("{name}-carpet"),
                srgb(hsv(
                    hue + 0.1,
                    rng.random_range(0.3..0.6),
                    rng.random_range(0.3..0.55),
                )),
                Texture::Noise {
                    scale: 0.15,
                    amplitude: 0.08,
                    seed: seed.wrapping_add(number as u64),
                },
            ));
            if x1 < width - 1e-9 {
                world
                    .walls
                    .push(wall(vec![[x1, ya], [x1, yb]], &format!("{name}-wall")));
            }
            // An open door is wide enough for the follower to go in and
            // round the office (more than twice its distance plus the
            // wall); a closed one may be any office door's width.
            let open = rng.random_range(0.0..1.0) < 0.6;
            let door_width = if open {
                mm(rng.random_range(OFFICE_OPEN_DOOR[0]..OFFICE_OPEN_DOOR[1]))
            } else {
                mm(rng.random_range(0.9..1.4))
            };
            // The doorway is flush with one of the office's side walls, or
            // leaves at least MIN_PASSAGE of wall on both sides: a shorter
            // stub of wall beside a doorway is a pocket the follower
            // squeezes into where the plan's trace turns away.
            let face = WALL_THICKNESS / 2.0;
            let (lo, hi) = (x0 + face + door_width / 2.0, x1 - face - door_width / 2.0);
            let pick = rng.random_range(0.0..1.0);
            let centred = (lo + MIN_PASSAGE, hi - MIN_PASSAGE);
            let door_x = if centred.0 <= centred.1 && pick < 0.5 {
                mm(centred.0 + (centred.1 - centred.0) * (pick / 0.5))
            } else if pick < 0.75 {
                mm(lo)
            } else {
                mm(hi)
            };
            let on_corridor = if band == "south" { y0 } else { y1 };
            world.doors.push(Door {
                name: format!("{name}-corridor"),
                centre: [door_x, on_corridor],
                width: door_width,
                open,
                schedule: Vec::new(),
                material: "door".into(),
                frame: None,
            });
            // The desk stands in a far corner, FLUSH_GAP from the far wall
            // and one side wall, so its free end leaves at least
            // MIN_PASSAGE to the other side wall.
            let face = face + FLUSH_GAP;
            let [desk_w, desk_d] = OFFICE_DESK;
            let far = if band == "south" {
                ya + face + desk_d / 2.0
            } else {
                yb - face - desk_d / 2.0
            };
            let side = if rng.random_range(0.0..1.0) < 0.5 {
                x0 + face + desk_w / 2.0
            } else {
                x1 - face - desk_w / 2.0
            };
            world.furniture.push(Furniture {
                name: format!("{name}-desk"),
                shape: Shape::Box {
                    centre: [mm(side), mm(far)],
                    size: OFFICE_DESK,
                    rotation_deg: 0.0,
                },
                height: 0.75,
                material: "desk".into(),
                elevation: 0.0,
            });
            world.rooms.push(Room {
                name,
                polygon: rect(x0, ya, x1, yb),
                floor: format!("office-{number}-carpet"),
                ceiling: "ceiling".into(),
                ceiling_height: 2.5,
            });
            world.lights.push(light(
                format!("office-{number}-light"),
                [(x0 + x1) / 2.0, (ya + yb) / 2.0],
                2.5,
            ));
            x = x1;
        }
    }
    let mut lx = 3.0;
    let mut k = 0;
    while lx < width {
        k += 1;
        world.lights.push(light(
            format!("corridor-light-{k}"),
            [lx, (y0 + y1) / 2.0],
            2.0,
        ));
        lx += 6.0;
    }
    // The start: on the corridor's south wall, at least START_CLEARANCE
    // from every open doorway in it, so the lap closes where the wall is
    // solid (a lap closes at the start, heading as the start does).
    let open_south: Vec<(f64, f64)> = world
        .doors
        .iter()
        .filter(|d| d.open && d.centre[1] == y0)
        .map(|d| (d.centre[0] - d.width / 2.0, d.centre[0] + d.width / 2.0))
        .collect();
    let clear = |x: f64| {
        open_south
            .iter()
            .all(|&(a, b)| x < a - START_CLEARANCE || x > b + START_CLEARANCE)
    };
    let start_x = (0..)
        .map(|k| 1.5 + 0.25 * f64::from(k))
        .take_while(|&x| x < width - 1.5)
        .find(|&x| clear(x))
        .unwrap_or(1.5);
    world.routes.push(Route::WallFollow {
        name: "corridor-follow".into(),
        start: StartPose {
            position: [mm(start_x), mm(y0 + WALL_THICKNESS / 2.0 + FOLLOW_DISTANCE)],
            heading_deg: 0.0,
        },
        side: Side::Right,
        distance: FOLLOW_DISTANCE,
        laps: 1,
    });
    world
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The aliasing world's rooms (not corridor places), in order.
    fn rooms(world: &World) -> Vec<&Room> {
        world
            .rooms
            .iter()
            .filter(|room| !room.name.starts_with("corridor"))
            .collect()
    }

    fn material<'a>(world: &'a World, name: &str) -> &'a Material {
        world
            .materials
            .iter()
            .find(|m| m.name == name)
            .unwrap_or_else(|| panic!("no material {name}"))
    }

    /// A room's look: its wall material's colour and texture, its floor colour.
    fn look(world: &World, room: &Room) -> (Srgb, Texture, Srgb) {
        let wall = material(world, &format!("{}-wall", room.name));
        let floor = material(world, &room.floor);
        (wall.colour, wall.texture.clone(), floor.colour)
    }

    /// The room's polygon moved so its first corner is at the origin.
    fn shape(room: &Room) -> Vec<Point> {
        let o = room.polygon[0];
        room.polygon
            .iter()
            .map(|p| [mm(p[0] - o[0]), mm(p[1] - o[1])])
            .collect()
    }

    /// Furniture of a room relative to the room's first corner, and its size.
    fn table(world: &World, room: &Room) -> (Point, [f64; 2], Srgb) {
        let o = room.polygon[0];
        let item = world
            .furniture
            .iter()
            .find(|f| f.name == format!("{}-table", room.name))
            .unwrap_or_else(|| panic!("no table in {}", room.name));
        let Shape::Box { centre, size, .. } = item.shape else {
            panic!("table is not a box");
        };
        (
            [mm(centre[0] - o[0]), mm(centre[1] - o[1])],
            size,
            material(world, &item.material).colour,
        )
    }

    fn channel_distance(a: Srgb, b: Srgb) -> f64 {
        (0..3)
            .map(|k| (f64::from(a.0[k]) - f64::from(b.0[k])).abs())
            .sum()
    }

    /// Mean over pairs of rooms of the wall-colour channel distance.
    fn mean_pair_distance(world: &World) -> f64 {
        let rs = rooms(world);
        let mut total = 0.0;
        let mut pairs = 0.0;
        for i in 0..rs.len() {
            for j in i + 1..rs.len() {
                total += channel_distance(look(world, rs[i]).0, look(world, rs[j]).0);
                pairs += 1.0;
            }
        }
        total / pairs
    }

    #[test]
    fn at_dial_one_every_room_is_identical_up_to_translation() {
        let world = aliasing(6, 1.0, 3).unwrap();
        let rs = rooms(&world);
        assert_eq!(rs.len(), 6);
        for room in &rs[1..] {
            assert_eq!(look(&world, room), look(&world, rs[0]), "{}", room.name);
            assert_eq!(shape(room), shape(rs[0]), "{}", room.name);
            assert_eq!(table(&world, room), table(&world, rs[0]), "{}", room.name);
        }
    }

    #[test]
    fn at_dial_zero_every_room_is_distinct_in_colour_texture_and_shape() {
        for seed in 0..8 {
            dial_zero_distinct(&aliasing(11, 0.0, seed).unwrap());
        }
    }

    fn dial_zero_distinct(world: &World) {
        let world = world.clone();
        let rs = rooms(&world);
        for i in 0..rs.len() {
            for j in i + 1..rs.len() {
                let (a, b) = (look(&world, rs[i]), look(&world, rs[j]));
                let names = format!("{} and {}", rs[i].name, rs[j].name);
                assert_ne!(a.0, b.0, "wall colours of {names}");
                assert_ne!(a.1, b.1, "wall textures of {names}");
                assert_ne!(a.2, b.2, "floor colours of {names}");
                assert_ne!(shape(rs[i]), shape(rs[j]), "shapes of {names}");
            }
        }
    }

    #[test]
    fn halfway_rooms_are_half_as_different_as_at_zero() {
        // Continuous properties blend linearly, so pairwise differences at
        // alike = 0.5 are half those at 0 (to within the rounding of colour
        // channels to integers: at most 1.5 per pair of rooms).
        let d0 = mean_pair_distance(&aliasing(6, 0.0, 3).unwrap());
        let d_half = mean_pair_distance(&aliasing(6, 0.5, 3).unwrap());
        let d1 = mean_pair_distance(&aliasing(6, 1.0, 3).unwrap());
        assert_eq!(d1, 0.0);
        assert!(d0 > 30.0, "rooms at dial 0 should differ clearly: {d0}");
        assert!(
            (d_half - d0 / 2.0).abs() <= 1.5,
            "at 0.5: {d_half}, at 0: {d0}"
        );
        // Widths too: the spread of room widths halves.
        let spread = |world: &World| {
            let widths: Vec<f64> = rooms(world)
                .iter()
                .map(|room| room.polygon[1][0] - room.polygon[0][0])
                .collect();
            let max = widths.iter().copied().fold(f64::MIN, f64::max);
            let min = widths.iter().copied().fold(f64::MAX, f64::min);
            max - min
        };
        let s0 = spread(&aliasing(6, 0.0, 3).unwrap());
        let s_half = spread(&aliasing(6, 0.5, 3).unwrap());
        assert!((s_half - s0 / 2.0).abs() <= 0.003, "{s_half} vs {s0}");
    }

    #[test]
    fn same_seed_same_world_other_seed_other_world() {
        assert_eq!(aliasing(5, 0.3, 9).unwrap(), aliasing(5, 0.3, 9).unwrap());
        assert_ne!(
            aliasing(5, 0.3, 9).unwrap().materials,
            aliasing(5, 0.3, 10).unwrap().materials
        );
        assert_eq!(
            office(30.0, 14.0, 4).unwrap(),
            office(30.0, 14.0, 4).unwrap()
        );
        assert_ne!(
            office(30.0, 14.0, 4).unwrap().rooms,
            office(30.0, 14.0, 5).unwrap().rooms
        );
    }

    #[test]
    fn generated_worlds_validate() {
        for alike in [0.0, 0.4, 1.0] {
            let world = aliasing(4, alike, 1).unwrap();
            assert!(world.validate().is_ok(), "{:?}", world.validation_errors());
        }
        for (w, d, seed) in [(40.0, 20.0, 1), (8.0, 10.0, 2), (23.5, 13.0, 3)] {
            let world = office(w, d, seed).unwrap();
            assert!(world.validate().is_ok(), "{:?}", world.validation_errors());
        }
    }

    #[test]
    fn office_floor_is_covered_by_corridor_and_offices() {
        // 40 x 20 m: the rooms' areas add up to the floor's.
        let world = office(40.0, 20.0, 1).unwrap();
        let area: f64 = world
            .rooms
            .iter()
            .map(|room| crate::geometry::signed_area(&room.polygon).abs())
            .sum();
        assert!((area - 800.0).abs() < 1e-6, "{area}");
        assert!(
            world.rooms.len() >= 17,
            "a corridor and at least 8 offices of 3-5 m per 40 m side"
        );
    }

    #[test]
    fn a_layout_the_check_refuses_is_replaced_and_all_refused_is_an_error() {
        let mut seen = Vec::new();
        let world = office_checked(20.0, 10.0, 4, &mut |w| {
            seen.push(w.name.clone());
            if seen.len() < 3 {
                Err(format!("refusing {}", w.name))
            } else {
                Ok(())
            }
        })
        .unwrap();
        assert_eq!(
            seen,
            ["office-20x10-4", "office-20x10-4-a1", "office-20x10-4-a2"]
        );
        assert_eq!(world.name, "office-20x10-4-a2");
        assert!(world.description.contains("layout 2"));
        // The same seed and refusals give the same world.
        let mut n = 0;
        let again = office_checked(20.0, 10.0, 4, &mut |_| {
            n += 1;
            if n < 3 { Err("no".into()) } else { Ok(()) }
        })
        .unwrap();
        assert_eq!(again, world);
        let error =
            aliasing_checked(3, 0.5, 1, &mut |_| Err("the robot is stuck".into())).unwrap_err();
        assert_eq!(
            error.to_string(),
            "no aliasing layout of 8 tried can be driven; the last failed: the robot is stuck"
        );
    }

    #[test]
    fn the_trace_of_every_generated_world_enters_every_open_room() {
        for seed in 0..10 {
            let world = office(30.0, 12.0, seed).unwrap();
            assert_eq!(world.name, format!("office-30x12-{seed}"), "a first layout");
            let lap = crate::route::trace(&world, &world.routes[0]).unwrap();
            let visited = crate::topology::rooms_along(&world, &lap.path);
            for door in &world.doors {
                let office = world
                    .rooms
                    .iter()
                    .position(|r| r.name == door.name.trim_end_matches("-corridor"))
                    .unwrap();
                assert_eq!(
                    visited.contains(&office),
                    door.open,
                    "seed {seed}: {}",
                    door.name
                );
            }
        }
    }

    #[test]
    fn bad_parameters_name_the_value() {
        assert_eq!(
            aliasing(3, 1.2, 0).unwrap_err(),
            GenerateError::AlikeOutOfRange(1.2)
        );
        assert!(matches!(
            aliasing(3, f64::NAN, 0),
            Err(GenerateError::AlikeOutOfRange(v)) if v.is_nan()
        ));
        assert_eq!(aliasing(0, 0.5, 0).unwrap_err(), GenerateError::NoRooms);
        assert_eq!(
            aliasing(201, 0.5, 0).unwrap_err().to_string(),
            "rooms = 201 is more than the 200 one corridor takes"
        );
        assert_eq!(
            office(6.0, 20.0, 0).unwrap_err().to_string(),
            "width = 6 m is too small for an office floor: at least 8 m"
        );
        assert_eq!(
            office(20.0, 9.5, 0).unwrap_err(),
            GenerateError::FloorTooSmall {
                name: "depth",
                value: 9.5,
                min: 10.0
            }
        );
        assert!(matches!(
            office(f64::INFINITY, 20.0, 0),
            Err(GenerateError::NotFinite { name: "width", .. })
        ));
        assert!(matches!(
            office(20.0, 100.0, 0),
            Err(GenerateError::FloorTooLarge { name: "depth", .. })
        ));
    }
}
