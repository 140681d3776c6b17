//! The world format: serde types read from TOML or JSON.
//!
//! Coordinates are in metres in a right-handed plan frame (x east, y north,
//! z up); angles in the file are in degrees (`*_deg`), times in seconds.
//! Every struct denies unknown fields, so a misspelt key is an error, not a
//! silent default.

use schemars::JsonSchema;

use crate::ranges;
use serde::{Deserialize, Serialize};

/// A point in the plan, `[x, y]`, in metres.
pub type Point = [f64; 2];

/// A colour in sRGB, written `"#rrggbb"` in files.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct Srgb(pub [u8; 3]);

impl Srgb {
    /// The colour from its three 8-bit channels.
    pub const fn new(r: u8, g: u8, b: u8) -> Self {
        Self([r, g, b])
    }

    /// `"#rrggbb"`.
    pub fn to_hex(self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.0[0], self.0[1], self.0[2])
    }

    /// Parse `"#rrggbb"` (the `#` is required).
    pub fn parse_hex(text: &str) -> Option<Self> {
        let hex = text.strip_prefix('#')?;
        if hex.len() != 6 || !hex.is_ascii() {
            return None;
        }
        let channel = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).ok();
        Some(Self([channel(0)?, channel(2)?, channel(4)?]))
    }
}

impl Serialize for Srgb {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(&self.to_hex())
    }
}

impl<'de> Deserialize<'de> for Srgb {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let text = String::deserialize(deserializer)?;
        Srgb::parse_hex(&text).ok_or_else(|| {
            serde::de::Error::custom(format!(
                "colour {text:?} is not of the form \"#rrggbb\" (six hex digits)"
            ))
        })
    }
}

impl JsonSchema for Srgb {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "Srgb".into()
    }

    fn json_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
        schemars::json_schema!({
            "type": "string",
            "pattern": "^#[0-9a-fA-F]{6}$",
            "description": "An sRGB colour, \"#rrggbb\"."
        })
    }
}

/// A whole world: the building, what lights it, who walks in it, and the
/// routes the robot drives.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct World {
    /// A short name, e.g. `duckett-a`.
    pub name: String,
    /// One line saying what the world is.
    #[serde(default)]
    pub description: String,
    /// Surface materials, referred to by name from walls, doors, furniture and rooms.
    #[serde(default)]
    pub materials: Vec<Material>,
    /// Walls: polylines with a thickness and a height.
    #[serde(default)]
    pub walls: Vec<Wall>,
    /// Doors set in walls.
    #[serde(default)]
    pub doors: Vec<Door>,
    /// Furniture: boxes and cylinders standing on the floor.
    #[serde(default)]
    pub furniture: Vec<Furniture>,
    /// Rooms: the places. Their adjacency is computed from doors and openings.
    #[serde(default)]
    pub rooms: Vec<Room>,
    /// Light that reaches every surface equally.
    #[serde(default)]
    pub ambient: Ambient,
    /// Point lights.
    #[serde(default)]
    pub lights: Vec<Light>,
    /// Windows in the walls, letting in the daylight `daylight` describes
    /// (none by default).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub windows: Vec<Window>,
    /// The daylight outside: the time of day and the sky's and sun's
    /// strength (`None`, the default: no daylight, windows dark).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub daylight: Option<Daylight>,
    /// People walking paths.
    #[serde(default)]
    pub people: Vec<Person>,
    /// Routes the robot can drive; the first is the default.
    #[serde(default)]
    pub routes: Vec<Route>,
    /// The location grid used for scoring.
    #[serde(default)]
    pub grid: LocationGrid,
}

/// A surface material: how it looks and how it echoes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// The name walls, doors, furniture and rooms refer to.
    pub name: String,
    /// The base colour (diffuse albedo), sRGB.
    pub colour: Srgb,
    /// The pattern on the surface.
    #[serde(default)]
    pub texture: Texture,
    /// How the surface reflects sonar.
    #[serde(default)]
    pub acoustic: Acoustic,
}

/// A pattern painted on a surface. Sizes in metres, measured along the
/// surface (along a wall horizontally, up it vertically; on floors, in the plan).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Texture {
    /// The base colour everywhere.
    #[default]
    Plain,
    /// Stripes of `colour` of `width` every `period` metres.
    Stripes {
        /// Distance between the starts of consecutive stripes, in metres.
        #[schemars(range(min = ranges::TEXTURE_LENGTH.min, max = ranges::TEXTURE_LENGTH.max))]
        period: f64,
        /// Width of each stripe, in metres.
        #[schemars(range(min = ranges::TEXTURE_LENGTH.min, max = ranges::TEXTURE_LENGTH.max))]
        width: f64,
        /// Colour of the stripes.
        colour: Srgb,
        /// Whether the stripes run vertically (default) or horizontally.
        #[serde(default)]
        direction: StripeDirection,
    },
    /// A checkerboard of squares of side `size`, alternating base colour and `colour`.
    Checks {
        /// Side of a square, in metres.
        #[schemars(range(min = ranges::TEXTURE_LENGTH.min, max = ranges::TEXTURE_LENGTH.max))]
        size: f64,
        /// The second colour.
        colour: Srgb,
    },
    /// Value noise: the base colour brightened and darkened by up to
    /// `amplitude` (0..1) with features about `scale` metres across, seeded.
    Noise {
        /// Feature size, in metres.
        #[schemars(range(min = ranges::TEXTURE_LENGTH.min, max = ranges::TEXTURE_LENGTH.max))]
        scale: f64,
        /// Largest relative change of brightness, 0..1.
        #[schemars(range(min = ranges::NOISE_AMPLITUDE.min, max = ranges::NOISE_AMPLITUDE.max))]
        amplitude: f64,
        /// Seed of the noise pattern.
        #[serde(default)]
        #[schemars(range(min = 0, max = u64::MAX))]
        seed: u64,
    },
    /// A rectangular poster of `colour`, `width` by `height` metres, whose
    /// lower-left corner is `offset` metres along the surface and `elevation`
    /// metres above the floor.
    Poster {
        /// Distance along the surface from its start, in metres.
        #[schemars(range(min = ranges::POSTER_OFFSET.min, max = ranges::POSTER_OFFSET.max))]
        offset: f64,
        /// Height of the poster's lower edge above the floor, in metres.
        #[schemars(range(min = ranges::POSTER_ELEVATION.min, max = ranges::POSTER_ELEVATION.max))]
        elevation: f64,
        /// Width, in metres.
        #[schemars(range(min = ranges::TEXTURE_LENGTH.min, max = ranges::TEXTURE_LENGTH.max))]
        width: f64,
        /// Height, in metres.
        #[schemars(range(min = ranges::TEXTURE_LENGTH.min, max = ranges::TEXTURE_LENGTH.max))]
        height: f64,
        /// The poster's colour.
        colour: Srgb,
    },
}

/// Which way stripes run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum StripeDirection {
    /// Stripes run up the surface.
    #[default]
    Vertical,
    /// Stripes run along the surface.
    Horizontal,
}

/// How a surface reflects sound (what the sonar model needs).
///
/// A surface both mirrors sound (the specular part, which echoes back to
/// the transducer only near normal incidence) and, when its relief is
/// rough at the sonar's wavelength, scatters part of it in every direction
/// (the diffuse part, which gives an echo at oblique incidence too). How
/// much is scattered follows from the surface's relief: see [`Surface`]
/// and `sim::sensors::sonar` for the model. Both parts at their defaults
/// (a smooth surface) give the purely specular model.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Acoustic {
    /// Whether the surface is smooth enough to reflect specularly: a ray that
    /// strikes it beyond `critical_angle_deg` from the normal bounces away
    /// instead of echoing back. Default true (painted walls, as the papers' buildings had).
    #[serde(default = "default_true")]
    pub specular: bool,
    /// Angle of incidence from the surface normal, in degrees, beyond which a
    /// specular surface gives no direct echo. Default 30.
    #[serde(default = "default_critical_angle_deg")]
    #[schemars(range(min = ranges::CRITICAL_ANGLE_DEG.min, max = ranges::CRITICAL_ANGLE_DEG.max))]
    pub critical_angle_deg: f64,
    /// What kind of surface it is, for the default of its relief (default
    /// `smooth`: no diffuse part).
    #[serde(default, skip_serializing_if = "Surface::is_smooth")]
    pub surface: Surface,
    /// Root-mean-square height of the surface's relief, in metres, when it
    /// differs from its kind's ([`Surface::relief`]); 0 is a mirror.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = ranges::RELIEF.min, max = ranges::RELIEF.max))]
    pub relief: Option<f64>,
}

impl Default for Acoustic {
    fn default() -> Self {
        Self {
            specular: true,
            critical_angle_deg: default_critical_angle_deg(),
            surface: Surface::Smooth,
            relief: None,
        }
    }
}

impl Acoustic {
    /// The relief the sonar model uses, in metres: `relief` if given, else
    /// the kind's.
    pub fn relief(&self) -> f64 {
        self.relief.unwrap_or_else(|| self.surface.relief())
    }
}

/// Kinds of surface by their relief at the wavelength of a Polaroid sonar
/// (49.4 kHz in air: 6.9 mm).
///
/// Bozma & Kuc ("Characterizing pulses reflected from rough surfaces using
/// ultrasound", J. Acoust. Soc. Am. 89(6), 1991; and their sonar maps of
/// smooth, moderately rough and rough surfaces, IROS 1991) sort surfaces
/// into smooth ones, which only mirror, and moderately rough and rough
/// ones, which also scatter, the more the larger their relief is against
/// the wavelength. By the Rayleigh criterion a surface stops being a
/// mirror at incidence `theta` once its relief exceeds `lambda / (8 cos
/// theta)` (0.9 mm square on, 1.7 mm at 60 degrees); beyond about half a
/// wavelength (3.5 mm) it scatters almost everything. Each kind's relief
/// is the typical height of that surface's relief (a choice, named with
/// what it stands for; give `relief` to override it).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum Surface {
    /// Painted plaster, glass, glazed tiles, varnished wood, laminate, sheet
    /// metal: relief well under a millimetre, a mirror (relief 0).
    #[default]
    Smooth,
    /// Textured paint or wallpaper, fabric-covered panels, upholstery:
    /// moderately rough, relief 1 mm.
    Textured,
    /// A cork or felt notice board with papers pinned to it: moderately
    /// rough, relief 2 mm.
    Cork,
    /// Fair-faced brick or concrete block with raked joints: rough, relief 4 mm.
    Masonry,
    /// Leaves of a plant: rough, relief 10 mm.
    Foliage,
    /// A column or panel radiator (columns or fins a few centimetres
    /// deep): rough, relief 20 mm.
    Radiator,
    /// Books and objects on open shelves: rough, relief 20 mm.
    Shelving,
}

impl Surface {
    /// The kind's relief (root-mean-square height), in metres.
    pub fn relief(self) -> f64 {
        match self {
            Surface::Smooth => 0.0,
            Surface::Textured => 0.001,
            Surface::Cork => 0.002,
            Surface::Masonry => 0.004,
            Surface::Foliage => 0.010,
            Surface::Radiator | Surface::Shelving => 0.020,
        }
    }

    /// Whether it is [`Surface::Smooth`].
    pub fn is_smooth(&self) -> bool {
        *self == Surface::Smooth
    }
}

fn default_true() -> bool {
    true
}
fn default_critical_angle_deg() -> f64 {
    30.0
}
fn default_wall_thickness() -> f64 {
    0.1
}
fn default_wall_height() -> f64 {
    2.5
}
fn default_laps() -> u32 {
    1
}
fn default_cell_size() -> f64 {
    6.0
}

/// A wall: a polyline of straight segments, extruded to a height.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Wall {
    /// The polyline's corners, `[x, y]` in metres; at least two.
    #[schemars(inner(inner(range(min = ranges::COORDINATE.min, max = ranges::COORDINATE.max))))]
    pub points: Vec<Point>,
    /// Whether the last point joins the first.
    #[serde(default)]
    pub closed: bool,
    /// Thickness, in metres (default 0.1).
    #[serde(default = "default_wall_thickness")]
    #[schemars(range(min = ranges::WALL_THICKNESS.min, max = ranges::WALL_THICKNESS.max))]
    pub thickness: f64,
    /// Height, in metres (default 2.5).
    #[serde(default = "default_wall_height")]
    #[schemars(range(min = ranges::WALL_HEIGHT.min, max = ranges::WALL_HEIGHT.max))]
    pub height: f64,
    /// The material's name.
    pub material: String,
    /// A skirting board along the foot of both faces, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub skirting: Option<Skirting>,
}

/// A skirting board: a strip standing out from a wall's face at its foot,
/// on both faces, broken at doorways.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Skirting {
    /// Height above the floor, in metres (default 0.1).
    #[serde(default = "default_skirting_height")]
    #[schemars(range(min = ranges::SKIRTING_HEIGHT.min, max = ranges::SKIRTING_HEIGHT.max))]
    pub height: f64,
    /// How far it stands out from the wall's face, in metres (default 0.015).
    #[serde(default = "default_skirting_depth")]
    #[schemars(range(min = ranges::SKIRTING_DEPTH.min, max = ranges::SKIRTING_DEPTH.max))]
    pub depth: f64,
    /// The material's name (default: the wall's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<String>,
}

fn default_skirting_height() -> f64 {
    0.1
}
fn default_skirting_depth() -> f64 {
    0.015
}

/// A door set in a wall: a gap of `width` centred at `centre`, which a door
/// leaf fills while closed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Door {
    /// A unique name, e.g. `kitchen-hall`.
    pub name: String,
    /// The centre of the doorway, on a wall, `[x, y]` in metres.
    #[schemars(inner(range(min = ranges::COORDINATE.min, max = ranges::COORDINATE.max)))]
    pub centre: Point,
    /// Width of the doorway, in metres.
    #[schemars(range(min = ranges::DOOR_WIDTH.min, max = ranges::DOOR_WIDTH.max))]
    pub width: f64,
    /// Whether the door is open at time 0.
    #[serde(default = "default_true")]
    pub open: bool,
    /// Changes over time: at each event's time the door becomes open or closed.
    #[serde(default)]
    pub schedule: Vec<DoorEvent>,
    /// The door leaf's material.
    pub material: String,
    /// The door's frame, if drawn: architraves round the doorway on both
    /// faces of the wall and a closed leaf set back in the opening.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame: Option<DoorFrame>,
}

/// A door frame: an architrave (the moulding round a doorway) standing out
/// from each face of the wall beside and above the opening, and a leaf
/// thinner than the wall, set in the middle of the opening's depth, so
/// that the jambs show beside a closed leaf. Architraves and jambs form the
/// corners and edges a sonar hears at a doorway.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DoorFrame {
    /// Width of the architrave beside and above the opening, in metres
    /// (default 0.07).
    #[serde(default = "default_architrave_width")]
    #[schemars(range(min = ranges::ARCHITRAVE_WIDTH.min, max = ranges::ARCHITRAVE_WIDTH.max))]
    pub width: f64,
    /// How far the architrave stands out from the wall's face, in metres
    /// (default 0.02).
    #[serde(default = "default_architrave_depth")]
    #[schemars(range(min = ranges::ARCHITRAVE_DEPTH.min, max = ranges::ARCHITRAVE_DEPTH.max))]
    pub depth: f64,
    /// Thickness of the door leaf, in metres (default 0.04); a leaf as
    /// thick as the wall or thicker fills the opening's depth.
    #[serde(default = "default_leaf_thickness")]
    #[schemars(range(min = ranges::LEAF_THICKNESS.min, max = ranges::LEAF_THICKNESS.max))]
    pub leaf_thickness: f64,
    /// The architraves' material (default: the door's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<String>,
}

impl Default for DoorFrame {
    fn default() -> Self {
        Self {
            width: default_architrave_width(),
            depth: default_architrave_depth(),
            leaf_thickness: default_leaf_thickness(),
            material: None,
        }
    }
}

fn default_architrave_width() -> f64 {
    0.07
}
fn default_architrave_depth() -> f64 {
    0.02
}
fn default_leaf_thickness() -> f64 {
    0.04
}

/// A door opening or closing at a time.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DoorEvent {
    /// Time since the start of the run, in seconds.
    #[schemars(range(min = ranges::TIME.min, max = ranges::TIME.max))]
    pub time: f64,
    /// Whether the door is open from then on.
    pub open: bool,
}

/// A piece of furniture standing on the floor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Furniture {
    /// A unique name, e.g. `sofa`.
    pub name: String,
    /// Its footprint.
    pub shape: Shape,
    /// Height of the piece itself, in metres (its top is `elevation +
    /// height` above the floor).
    #[schemars(range(min = ranges::FURNITURE_HEIGHT.min, max = ranges::FURNITURE_HEIGHT.max))]
    pub height: f64,
    /// The material's name.
    pub material: String,
    /// Height of its underside above the floor, in metres (default 0: it
    /// stands on the floor); a notice board or a radiator hangs on a wall.
    #[serde(default, skip_serializing_if = "is_zero")]
    #[schemars(range(min = ranges::FURNITURE_ELEVATION.min, max = ranges::FURNITURE_ELEVATION.max))]
    pub elevation: f64,
}

fn is_zero(value: &f64) -> bool {
    *value == 0.0
}

/// A footprint in the plan.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Shape {
    /// A rectangle.
    Box {
        /// Centre, `[x, y]` in metres.
        #[schemars(inner(range(min = ranges::COORDINATE.min, max = ranges::COORDINATE.max)))]
        centre: Point,
        /// Full extent `[along x, along y]` before rotation, in metres.
        #[schemars(inner(range(min = ranges::BOX_SIDE.min, max = ranges::BOX_SIDE.max)))]
        size: [f64; 2],
        /// Rotation counter-clockwise, in degrees.
        #[serde(default)]
        #[schemars(range(min = ranges::ANGLE_DEG.min, max = ranges::ANGLE_DEG.max))]
        rotation_deg: f64,
    },
    /// A circle.
    Cylinder {
        /// Centre, `[x, y]` in metres.
        #[schemars(inner(range(min = ranges::COORDINATE.min, max = ranges::COORDINATE.max)))]
        centre: Point,
        /// Radius, in metres.
        #[schemars(range(min = ranges::CYLINDER_RADIUS.min, max = ranges::CYLINDER_RADIUS.max))]
        radius: f64,
    },
}

/// A room: a named polygon of floor, one place of the topological map.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Room {
    /// A unique name, e.g. `kitchen`.
    pub name: String,
    /// The floor polygon's corners, `[x, y]` in metres, in order; at least three.
    #[schemars(inner(inner(range(min = ranges::COORDINATE.min, max = ranges::COORDINATE.max))))]
    pub polygon: Vec<Point>,
    /// The floor's material.
    pub floor: String,
    /// The ceiling's material.
    pub ceiling: String,
    /// Ceiling height, in metres (default 2.5).
    #[serde(default = "default_wall_height")]
    #[schemars(range(min = ranges::CEILING_HEIGHT.min, max = ranges::CEILING_HEIGHT.max))]
    pub ceiling_height: f64,
}

/// Light reaching every surface, whatever its orientation.
///
/// Without `indirect`, the same in every room: all the light that is not
/// the point lights' direct light. With `indirect`, `colour` and
/// `intensity` are only the light from elsewhere (neighbouring rooms,
/// the sky through openings the world does not model), and each room
/// adds the interreflected light of its own lamps and windows
/// (`sim::sensors::shading::indirect` has the model), so that switching a
/// lamp off or the sun moving changes rooms unevenly.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Ambient {
    /// Colour of the light.
    pub colour: Srgb,
    /// Intensity, 0..1 of full white (default 0.35).
    #[schemars(range(min = ranges::AMBIENT_INTENSITY.min, max = ranges::AMBIENT_INTENSITY.max))]
    pub intensity: f64,
    /// Each room's interreflected light from its lamps and windows, added
    /// to the ambient light in that room (`None`, the default: none, the
    /// ambient light alone, as earlier versions had it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub indirect: Option<Indirect>,
}

impl Default for Ambient {
    fn default() -> Self {
        Self {
            colour: Srgb::new(255, 255, 255),
            intensity: 0.35,
            indirect: None,
        }
    }
}

/// The interreflected ("indirect") light of a room's lamps and windows.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct Indirect {
    /// The mean reflectance of a room's surfaces (floor, walls and
    /// ceiling together), 0..0.95 (default 0.5: a light ceiling, mid
    /// walls and a dark floor, the usual design figures of 0.7, 0.5 and
    /// 0.2 weighted by their areas in a room of a few metres).
    #[schemars(range(min = ranges::REFLECTANCE.min, max = ranges::REFLECTANCE.max))]
    pub reflectance: f64,
}

impl Default for Indirect {
    fn default() -> Self {
        Self { reflectance: 0.5 }
    }
}

/// A point light.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Light {
    /// A unique name.
    pub name: String,
    /// Position `[x, y, z]`, in metres (z above the floor).
    #[schemars(schema_with = "light_position_schema")]
    pub position: [f64; 3],
    /// Colour of the light.
    #[serde(default = "white")]
    pub colour: Srgb,
    /// Intensity: the irradiance at 1 m on a surface facing the light, as a
    /// fraction of full white (default 1). Falls off with the square of distance.
    #[serde(default = "one")]
    #[schemars(range(min = ranges::LIGHT_INTENSITY.min, max = ranges::LIGHT_INTENSITY.max))]
    pub intensity: f64,
    /// Changes over time: at each event's time the light's level (0 = off,
    /// 1 = full) changes.
    #[serde(default)]
    pub schedule: Vec<LightEvent>,
}

/// The schema of a light's `[x, y, z]`: x and y plan coordinates, z a
/// height above the floor, each with its range.
fn light_position_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
    let (c, h) = (ranges::COORDINATE, ranges::LIGHT_HEIGHT);
    schemars::json_schema!({
        "type": "array",
        "prefixItems": [
            {"type": "number", "minimum": c.min, "maximum": c.max},
            {"type": "number", "minimum": c.min, "maximum": c.max},
            {"type": "number", "minimum": h.min, "maximum": h.max}
        ],
        "items": false,
        "minItems": 3,
        "maxItems": 3
    })
}

fn white() -> Srgb {
    Srgb::new(255, 255, 255)
}
fn one() -> f64 {
    1.0
}

/// A window in a wall: a rectangle of glass letting daylight into the
/// room it faces (`sim::sensors::shading::daylight` has the model).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Window {
    /// A unique name.
    pub name: String,
    /// The middle of the glass in the plan, `[x, y]` in metres, on the
    /// inner face of its wall.
    #[schemars(inner(range(min = ranges::COORDINATE.min, max = ranges::COORDINATE.max)))]
    pub centre: Point,
    /// The direction the window faces into its room, in degrees
    /// counter-clockwise from the x axis (its light goes that way).
    #[schemars(range(min = ranges::ANGLE_DEG.min, max = ranges::ANGLE_DEG.max))]
    pub facing_deg: f64,
    /// Width of the glass, in metres.
    #[schemars(range(min = ranges::WINDOW_SIZE.min, max = ranges::WINDOW_SIZE.max))]
    pub width: f64,
    /// Height of the sill above the floor, in metres (default 0.9).
    #[serde(default = "default_sill")]
    #[schemars(range(min = ranges::WINDOW_SILL.min, max = ranges::WINDOW_SILL.max))]
    pub sill: f64,
    /// Height of the glass, in metres.
    #[schemars(range(min = ranges::WINDOW_SIZE.min, max = ranges::WINDOW_SIZE.max))]
    pub height: f64,
    /// Factor on the daylight this window lets in (default 1; 0 a blind
    /// drawn).
    #[serde(default = "one")]
    #[schemars(range(min = ranges::LIGHT_LEVEL.min, max = ranges::WINDOW_GAIN_MAX))]
    pub gain: f64,
}

fn default_sill() -> f64 {
    0.9
}

/// The daylight outside a building's windows.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct Daylight {
    /// Local solar time, in hours (default 12: noon). Daylight runs from
    /// 6 h to 18 h.
    #[schemars(range(min = 0.0, max = 24.0))]
    pub hour: f64,
    /// The sun's elevation at noon, in degrees (default 50: a spring or
    /// autumn noon in mid latitudes).
    #[schemars(range(min = 0.0, max = 90.0))]
    pub noon_elevation_deg: f64,
    /// Where north is, in degrees counter-clockwise from the plan's x axis
    /// (default 90: north up the plan).
    #[schemars(range(min = ranges::ANGLE_DEG.min, max = ranges::ANGLE_DEG.max))]
    pub north_deg: f64,
    /// The diffuse sky's intensity through a square metre of glass at
    /// noon, as a lamp's intensity (default 0.4).
    #[schemars(range(min = 0.0, max = ranges::DAYLIGHT_MAX))]
    pub sky: f64,
    /// The direct sun's intensity through a square metre of glass facing
    /// it, as a lamp's intensity (default 1.5; 0 an overcast day).
    #[schemars(range(min = 0.0, max = ranges::DAYLIGHT_MAX))]
    pub sun: f64,
    /// Colour of the daylight (default `#fff8f0`).
    pub colour: Srgb,
}

impl Default for Daylight {
    fn default() -> Self {
        Self {
            hour: 12.0,
            noon_elevation_deg: 50.0,
            north_deg: 90.0,
            sky: 0.4,
            sun: 1.5,
            colour: Srgb::new(0xff, 0xf8, 0xf0),
        }
    }
}

/// A light changing level at a time.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LightEvent {
    /// Time since the start of the run, in seconds.
    #[schemars(range(min = ranges::TIME.min, max = ranges::TIME.max))]
    pub time: f64,
    /// Level from then on: 0 off, 1 full, between dimmed.
    #[schemars(range(min = ranges::LIGHT_LEVEL.min, max = ranges::LIGHT_LEVEL.max))]
    pub level: f64,
}

/// A person walking a path, back and forth or round a loop.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Person {
    /// A unique name.
    pub name: String,
    /// The path's corners, `[x, y]` in metres; at least two.
    #[schemars(inner(inner(range(min = ranges::COORDINATE.min, max = ranges::COORDINATE.max))))]
    pub path: Vec<Point>,
    /// Whether the path is a loop (last point back to the first) rather than walked back and forth.
    #[serde(default)]
    pub looped: bool,
    /// Walking speed, in metres per second.
    #[schemars(range(min = ranges::PERSON_SPEED.min, max = ranges::PERSON_SPEED.max))]
    pub speed: f64,
    /// Radius of the body's footprint, in metres (default 0.25).
    #[serde(default = "default_person_radius")]
    #[schemars(range(min = ranges::PERSON_RADIUS.min, max = ranges::PERSON_RADIUS.max))]
    pub radius: f64,
    /// Height, in metres (default 1.75).
    #[serde(default = "default_person_height")]
    #[schemars(range(min = ranges::PERSON_HEIGHT.min, max = ranges::PERSON_HEIGHT.max))]
    pub height: f64,
    /// Colour of the clothing.
    pub clothing: Srgb,
    /// When the person walks, stands or is away: at each event's time
    /// (seconds since the start of the run, in time order) the activity
    /// changes. Before the first event the person walks; empty (the
    /// default), they walk the whole run. A person walks only while
    /// walking, so after a stand or an absence they go on from where they
    /// stopped; while away they are nowhere (not seen, not sensed, not in
    /// the robot's way).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub schedule: Vec<PersonEvent>,
}

/// A change of what a person does, at a time.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PersonEvent {
    /// Time since the start of the run, in seconds.
    #[schemars(range(min = ranges::TIME.min, max = ranges::TIME.max))]
    pub time: f64,
    /// What the person does from then on.
    pub activity: Activity,
}

/// What a person does.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Activity {
    /// Walks the path at the person's speed.
    Walk,
    /// Stands where they are.
    Stand,
    /// Is not in the building (has left, or has not yet come).
    Away,
}

fn default_person_radius() -> f64 {
    0.25
}
fn default_person_height() -> f64 {
    1.75
}

/// A robot's start pose, in the file's units.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StartPose {
    /// Position `[x, y]`, in metres.
    #[schemars(inner(range(min = ranges::COORDINATE.min, max = ranges::COORDINATE.max)))]
    pub position: Point,
    /// Heading, in degrees counter-clockwise from the x axis.
    #[schemars(range(min = ranges::ANGLE_DEG.min, max = ranges::ANGLE_DEG.max))]
    pub heading_deg: f64,
}

/// Which hand the followed wall is on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// The wall is on the robot's left.
    Left,
    /// The wall is on the robot's right.
    Right,
}

/// A route the robot drives.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Route {
    /// Follow a wall from a start pose until back at the start, `laps` times.
    WallFollow {
        /// A unique name.
        name: String,
        /// Where the robot starts.
        start: StartPose,
        /// Which hand the followed wall is on.
        side: Side,
        /// Distance kept from the wall, in metres.
        #[schemars(range(min = ranges::FOLLOW_DISTANCE.min, max = ranges::FOLLOW_DISTANCE.max))]
        distance: f64,
        /// How many laps (default 1).
        #[serde(default = "default_laps")]
        #[schemars(range(min = 1, max = ranges::MAX_LAPS))]
        laps: u32,
    },
    /// Drive a closed list of waypoints in order, `laps` times.
    Waypoints {
        /// A unique name.
        name: String,
        /// The waypoints, `[x, y]` in metres; the first is the start, and the
        /// route closes back to it.
        #[schemars(inner(inner(range(min = ranges::COORDINATE.min, max = ranges::COORDINATE.max))))]
        points: Vec<Point>,
        /// How many laps (default 1).
        #[serde(default = "default_laps")]
        #[schemars(range(min = 1, max = ranges::MAX_LAPS))]
        laps: u32,
    },
}

impl Route {
    /// The route's name.
    pub fn name(&self) -> &str {
        match self {
            Route::WallFollow { name, .. } | Route::Waypoints { name, .. } => name,
        }
    }

    /// How many laps it drives.
    pub fn laps(&self) -> u32 {
        match self {
            Route::WallFollow { laps, .. } | Route::Waypoints { laps, .. } => *laps,
        }
    }
}

/// The square grid whose cells are the locations for scoring (Duckett &
/// Nehmzow: 6 m by 6 m cells).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LocationGrid {
    /// The corner of cell (0, 0), `[x, y]` in metres (default `[0, 0]`).
    #[serde(default)]
    #[schemars(inner(range(min = ranges::COORDINATE.min, max = ranges::COORDINATE.max)))]
    pub origin: Point,
    /// Side of a cell, in metres (default 6).
    #[serde(default = "default_cell_size")]
    #[schemars(range(min = ranges::CELL_SIZE.min, max = ranges::CELL_SIZE.max))]
    pub cell_size: f64,
}

impl Default for LocationGrid {
    fn default() -> Self {
        Self {
            origin: [0.0, 0.0],
            cell_size: default_cell_size(),
        }
    }
}

impl LocationGrid {
    /// The cell `(column, row)` a point lies in.
    pub fn cell_of(&self, point: Point) -> (i64, i64) {
        (
            ((point[0] - self.origin[0]) / self.cell_size).floor() as i64,
            ((point[1] - self.origin[1]) / self.cell_size).floor() as i64,
        )
    }
}
