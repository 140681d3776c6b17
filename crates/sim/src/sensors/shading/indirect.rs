//! The interreflected ("indirect") light of a room's lamps and windows:
//! the ambient term as light that comes from somewhere.
//!
//! The model (used when the world's `ambient.indirect` is set; a choice,
//! documented so a result can say what it used) is the integrating-sphere
//! estimate of the interreflected component, the one the split-flux method
//! of daylighting and the lumen method of electric lighting use
//! (Hopkinson, Longmore & Petherbridge, *Daylighting*, 1966, ch. 14; the
//! CIBSE and IES handbooks): a room whose surfaces (area `A`, square
//! metres) reflect a mean fraction `rho` of the light falling on them,
//! receiving a flux `F` directly from its lights, holds after the first
//! bounce `rho F`, after the second `rho^2 F`, and so on, spread evenly
//! over its surfaces, so every surface of the room receives the
//! interreflected irradiance
//!
//! ```text
//! E_indirect = rho F / (A (1 - rho))
//! ```
//!
//! on top of its direct light. In this module:
//! - `A` is the room's floor and ceiling (twice its polygon's area) plus its
//!   walls (the polygon's perimeter times the ceiling height);
//! - a lamp of intensity `I` (the simulator's unit: the irradiance at 1 m
//!   facing it, as a fraction of full white) is an isotropic point source,
//!   `F = 4 pi I`; a window's point light (`super::daylight`) shines into
//!   its room's half-space only, `F = 2 pi I`; each per channel, times the
//!   light's level (lamps follow their schedules; windows are at level 1);
//! - a light belongs to the room whose polygon holds its plan position
//!   (the first such in `world.rooms`; a light in no room lights no room
//!   indirectly); its indirect light stays in that room (none leaks
//!   through doorways: a choice, the first-order term of light shared
//!   between rooms);
//! - every surface in a room (walls as seen from inside it, floor,
//!   ceiling, furniture, people) gets the world's ambient light (now the
//!   light from elsewhere) plus its room's indirect light; a surface in no
//!   room gets the room the camera is in.

use super::lighting::PointLight;
use std::f64::consts::PI;

/// The surface area of a room, square metres: floor and ceiling (each the
/// polygon's area) and walls (perimeter times `ceiling_height`, metres).
pub fn room_area(polygon: &[[f64; 2]], ceiling_height: f64) -> f64 {
    let n = polygon.len();
    let perimeter: f64 = (0..n)
        .map(|i| {
            let (a, b) = (polygon[i], polygon[(i + 1) % n]);
            (b[0] - a[0]).hypot(b[1] - a[1])
        })
        .sum();
    2.0 * worlds::geometry::signed_area(polygon).abs() + perimeter * ceiling_height
}

/// The interreflected irradiance per unit of flux in a room of surface
/// area `area` (square metres) and mean reflectance `reflectance`:
/// `rho / (A (1 - rho))`, per square metre.
pub fn per_flux(reflectance: f64, area: f64) -> f64 {
    if area > 0.0 && reflectance < 1.0 {
        reflectance / (area * (1.0 - reflectance))
    } else {
        0.0
    }
}

/// The flux of a lamp of intensity `intensity` (an isotropic point source):
/// `4 pi I`.
pub fn lamp_flux(intensity: f64) -> f64 {
    4.0 * PI * intensity
}

/// The flux of a window's point light of intensity `intensity` (shining
/// into a half-space): `2 pi I`.
pub fn window_flux(intensity: f64) -> f64 {
    2.0 * PI * intensity
}

/// Each room's indirect light at level 1, light by light: for room `r`,
/// the pairs `(index into lights, irradiance per channel)` of the lights
/// it holds. `lights` are the lamps (the first `lamps` of them, powers
/// `colour * intensity`) then the windows.
pub fn room_terms(
    world: &worlds::World,
    reflectance: f64,
    lights: &[PointLight],
    lamps: usize,
) -> Vec<Vec<(u16, [f64; 3])>> {
    let mut terms: Vec<Vec<(u16, [f64; 3])>> = vec![Vec::new(); world.rooms.len()];
    for (i, light) in lights.iter().enumerate() {
        let p = [light.position[0], light.position[1]];
        let Some(r) = world
            .rooms
            .iter()
            .position(|room| worlds::geometry::point_in_polygon(p, &room.polygon))
        else {
            continue;
        };
        let room = &world.rooms[r];
        let k = per_flux(reflectance, room_area(&room.polygon, room.ceiling_height));
        // Power is colour times intensity: the flux per channel.
        let flux = |power: f64| {
            if i < lamps {
                lamp_flux(power)
            } else {
                window_flux(power)
            }
        };
        terms[r].push((i as u16, light.power.map(|p| k * flux(p))));
    }
    terms
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_room_by_hand() {
        // 5 m x 4 m under a 2.5 m ceiling: 2 * 20 + 18 * 2.5 = 85 m^2.
        let room = [[0.0, 0.0], [5.0, 0.0], [5.0, 4.0], [0.0, 4.0]];
        assert!((room_area(&room, 2.5) - 85.0).abs() < 1e-12);
        // rho 0.5: 0.5 / (85 * 0.5) = 1 / 85 per unit of flux; a lamp of
        // intensity 1 gives 4 pi / 85 = 0.147840 of full white.
        let e = per_flux(0.5, 85.0) * lamp_flux(1.0);
        assert!((e - 0.147_839_9).abs() < 1e-6, "{e}");
        // A window's light of intensity 1: half that.
        assert!((per_flux(0.5, 85.0) * window_flux(1.0) - 0.073_919_9).abs() < 1e-6);
        assert_eq!(per_flux(0.0, 85.0), 0.0);
    }
}
