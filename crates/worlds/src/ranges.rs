//! The allowed range of every number in the world format.
//!
//! One table serves both the JSON Schema (each field's `minimum` and
//! `maximum`, through `#[schemars(range(...))]` attributes on the model
//! types) and [`World::validate`](crate::World::validate), which refuses a
//! value outside its range with the range in the message. The ranges are
//! what is physically plausible for a building a robot drives through, not
//! what a method needs: a wall 1e-320 m high or a light of intensity 1e308
//! is refused, not simulated.
//!
//! ```
//! use worlds::ranges::WALL_HEIGHT;
//! assert!(WALL_HEIGHT.contains(2.5));
//! assert!(!WALL_HEIGHT.contains(1e-320));
//! ```

use std::fmt;

/// A closed interval `min ..= max` of allowed values, in the field's unit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// The least value allowed.
    pub min: f64,
    /// The greatest value allowed.
    pub max: f64,
    /// The unit, as printed after the range (`m`, `s`, `deg`; empty for
    /// a pure number).
    pub unit: &'static str,
}

impl Range {
    /// Whether `value` is finite and within the range.
    pub fn contains(&self, value: f64) -> bool {
        value.is_finite() && (self.min..=self.max).contains(&value)
    }
}

impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} ..= {}", Num(self.min), Num(self.max))?;
        if !self.unit.is_empty() {
            write!(f, " {}", self.unit)?;
        }
        Ok(())
    }
}

/// A number printed compactly: Rust's shortest round-tripping form for
/// ordinary magnitudes, scientific notation (`1e308`, `1e-320`) outside
/// `1e-4 ..< 1e16`, so no message prints a number with 309 digits.
///
/// ```
/// use worlds::ranges::Num;
/// assert_eq!(Num(2.5).to_string(), "2.5");
/// assert_eq!(Num(1e308).to_string(), "1e308");
/// assert_eq!(Num(1e9).to_string(), "1000000000");
/// assert_eq!(Num(-1e-320).to_string(), "-1e-320");
/// assert_eq!(Num(0.0).to_string(), "0");
/// assert_eq!(Num(f64::NAN).to_string(), "NaN");
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        let magnitude = v.abs();
        if v == 0.0 || !v.is_finite() || (1e-4..1e16).contains(&magnitude) {
            write!(f, "{v}")
        } else {
            write!(f, "{v:e}")
        }
    }
}

const fn range(min: f64, max: f64, unit: &'static str) -> Range {
    Range { min, max, unit }
}

/// Any coordinate of the plan, in metres (±100 km: far beyond any
/// building, small enough that the geometry stays exact to well under a
/// millimetre). The same as [`crate::MAX_COORDINATE`].
pub const COORDINATE: Range = range(-crate::MAX_COORDINATE, crate::MAX_COORDINATE, "m");
/// A wall's thickness, in metres: 1 cm (a partition of board) to 2 m.
pub const WALL_THICKNESS: Range = range(0.01, 2.0, "m");
/// A wall's height, in metres: 0.3 m (at least the robot's steering range
/// sensors' height, 0.2 m, so the robot sees what it can hit) to 20 m.
pub const WALL_HEIGHT: Range = range(0.3, 20.0, "m");
/// A room's ceiling height, in metres: 1 m to 20 m.
pub const CEILING_HEIGHT: Range = range(1.0, 20.0, "m");
/// A doorway's width, in metres: 0.3 m to 20 m (a wide opening).
pub const DOOR_WIDTH: Range = range(0.3, 20.0, "m");
/// A piece of furniture's height, in metres: 2 cm (a mat) to 10 m.
pub const FURNITURE_HEIGHT: Range = range(0.02, 10.0, "m");
/// A box's side, in metres: 2 cm to 100 m.
pub const BOX_SIDE: Range = range(0.02, 100.0, "m");
/// A cylinder's radius, in metres: 1 cm to 50 m.
pub const CYLINDER_RADIUS: Range = range(0.01, 50.0, "m");
/// An angle in degrees (a heading, a rotation): one turn either way.
pub const ANGLE_DEG: Range = range(-360.0, 360.0, "deg");
/// A length of a texture's pattern (stripe period and width, check size,
/// noise feature size, poster width and height), in metres: 5 mm to 100 m.
pub const TEXTURE_LENGTH: Range = range(0.005, 100.0, "m");
/// A poster's offset along its surface, in metres.
pub const POSTER_OFFSET: Range = range(0.0, crate::MAX_COORDINATE, "m");
/// A poster's lower edge above the floor, in metres.
pub const POSTER_ELEVATION: Range = range(0.0, 20.0, "m");
/// A noise texture's amplitude: a fraction of the brightness.
pub const NOISE_AMPLITUDE: Range = range(0.0, 1.0, "");
/// The angle of incidence beyond which a specular surface gives no echo,
/// in degrees from the normal.
pub const CRITICAL_ANGLE_DEG: Range = range(0.0, 90.0, "deg");
/// The ambient light's intensity, as a fraction of full white (0 to 10).
pub const AMBIENT_INTENSITY: Range = range(0.0, 10.0, "");
/// The mean reflectance of a room's surfaces for the interreflected light
/// (0 to 0.95: a room of mirrors, reflectance 1, would hold its light for
/// ever).
pub const REFLECTANCE: Range = range(0.0, 0.95, "");
/// A point light's intensity: the irradiance at 1 m, as a fraction of
/// full white (0 to 1000; the built-in worlds use up to 4).
pub const LIGHT_INTENSITY: Range = range(0.0, 1000.0, "");
/// A point light's height above the floor, in metres.
pub const LIGHT_HEIGHT: Range = range(0.0, 20.0, "m");
/// A scheduled light level: 0 off, 1 full, between dimmed.
pub const LIGHT_LEVEL: Range = range(0.0, 1.0, "");
/// A scheduled event's time, in seconds since the start of the run (up to
/// a million seconds, about eleven and a half days).
pub const TIME: Range = range(0.0, 1e6, "s");
/// A person's walking speed, in metres per second: 1 cm/s to 3 m/s (a run).
pub const PERSON_SPEED: Range = range(0.01, 3.0, "m/s");
/// A person's footprint radius, in metres.
pub const PERSON_RADIUS: Range = range(0.05, 1.0, "m");
/// A person's height, in metres.
pub const PERSON_HEIGHT: Range = range(0.3, 2.5, "m");
/// A wall-following route's distance from the wall, in metres: what the
/// default robot's wall follower holds. Below 0.4 m its 0.27 m body grazes
/// inner corners and sticks; beyond 1.2 m it loses the wall (measured on
/// the built-in worlds: duckett-a and duckett-b drive their laps at every
/// distance from 0.4 to 1.2 m, neither at 0.32 or 1.4 m).
pub const FOLLOW_DISTANCE: Range = range(0.4, 1.2, "m");
/// The most laps a route (or a run) may drive.
pub const MAX_LAPS: u32 = 100;
/// Laps of a route: 1 to [`MAX_LAPS`].
pub const LAPS: Range = range(1.0, MAX_LAPS as f64, "");
/// The side of a location-grid cell, in metres: 0.5 m to 1 km (Duckett &
/// Nehmzow used 6 m).
pub const CELL_SIZE: Range = range(0.5, 1000.0, "m");
/// A surface's relief (root-mean-square height of its roughness), in
/// metres: 0 (a mirror) to 10 cm, far rougher than any building surface
/// (half a Polaroid wavelength, 3.5 mm, already scatters almost
/// everything; the roughest built-in kind, a radiator, is 2 cm). The same
/// as [`crate::MAX_RELIEF`].
pub const RELIEF: Range = range(0.0, crate::MAX_RELIEF, "m");
/// A skirting board's height above the floor, in metres: 1 cm to 1 m (a
/// dado panel).
pub const SKIRTING_HEIGHT: Range = range(0.01, 1.0, "m");
/// How far a skirting board stands out from its wall, in metres: 2 mm to
/// 10 cm.
pub const SKIRTING_DEPTH: Range = range(0.002, 0.1, "m");
/// An architrave's width beside and above a doorway, in metres: 1 cm to
/// 50 cm.
pub const ARCHITRAVE_WIDTH: Range = range(0.01, 0.5, "m");
/// How far an architrave stands out from its wall, in metres: 2 mm to
/// 20 cm.
pub const ARCHITRAVE_DEPTH: Range = range(0.002, 0.2, "m");
/// A door leaf's thickness, in metres: 5 mm (a glass pane) to 2 m (as
/// thick as the thickest wall).
pub const LEAF_THICKNESS: Range = range(0.005, 2.0, "m");
/// The underside of a piece of furniture above the floor, in metres: 0
/// (standing on the floor) to 20 m.
pub const FURNITURE_ELEVATION: Range = range(0.0, 20.0, "m");

/// A window's width or height.
pub const WINDOW_SIZE: Range = Range {
    min: 0.1,
    max: 20.0,
    unit: "m",
};

/// A window's sill above the floor.
pub const WINDOW_SILL: Range = Range {
    min: 0.0,
    max: 10.0,
    unit: "m",
};

/// The largest factor on a window's daylight.
pub const WINDOW_GAIN_MAX: f64 = 10.0;

/// The largest sky or sun intensity of [`crate::Daylight`].
pub const DAYLIGHT_MAX: f64 = 100.0;
