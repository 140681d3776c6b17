//! Daylight through windows: where the sun is at an hour of the day, and
//! the light each window lets in, as a point light at the window.
//!
//! The model (a choice; documented so a result can say what it used):
//! - Local solar time, a day from 6 h to 18 h (an equinox): the day's
//!   phase `d = (hour - 6) / 12` runs 0..1; outside it, night (no daylight).
//! - The sun's elevation is `noon_elevation * sin(pi d)` and its compass
//!   azimuth (clockwise from north) `90 deg + 180 deg * d`: east at 6 h,
//!   south at noon, west at 18 h (a building north of the tropics).
//! - A window's light is one point light 5 cm inside its centre, at the
//!   middle of its height, of colour `daylight.colour` and intensity
//!   `gain * width * height * (sky * sin(pi d) + sun * max(0, s . o) * cos e)`:
//!   the sky's share grows and falls with the sun's height, the sun's
//!   falls on the glass only when the sun is outside it (`s` the unit plan
//!   direction to the sun, `o` the window's outward normal, `e` the sun's
//!   elevation). Intensities are those of lamps (an intensity of 1 gives
//!   full white at 1 m on a surface facing it).

use super::lighting::PointLight;
use super::srgb::linear;
use std::f64::consts::PI;

/// The sun at `hour` (0..24, local solar time) on a day whose noon
/// elevation is `noon_elevation_deg`: `Some((elevation, azimuth))` in
/// radians (azimuth clockwise from north), or `None` at night.
pub fn sun(hour: f64, noon_elevation_deg: f64) -> Option<(f64, f64)> {
    let d = (hour - 6.0) / 12.0;
    if !(d > 0.0 && d < 1.0) {
        return None;
    }
    let elevation = noon_elevation_deg.to_radians() * (PI * d).sin();
    let azimuth = (90.0 + 180.0 * d).to_radians();
    Some((elevation, azimuth))
}

/// The unit plan direction towards compass azimuth `azimuth` (radians,
/// clockwise from north) where north is `north_deg` degrees
/// counter-clockwise from the plan's x axis.
pub fn plan_direction(azimuth: f64, north_deg: f64) -> [f64; 2] {
    // Clockwise from north is counter-clockwise by minus the azimuth.
    let a = north_deg.to_radians() - azimuth;
    [a.cos(), a.sin()]
}

/// The point light standing in for `window` under `daylight` (see the
/// module's docs).
pub fn window_light(window: &worlds::Window, daylight: &worlds::Daylight) -> PointLight {
    let facing = window.facing_deg.to_radians();
    let inward = [facing.cos(), facing.sin()];
    let position = [
        window.centre[0] + 0.05 * inward[0],
        window.centre[1] + 0.05 * inward[1],
        window.sill + window.height / 2.0,
    ];
    let intensity = window.gain * window.width * window.height * sky_and_sun(window, daylight);
    PointLight {
        position,
        power: linear(daylight.colour).map(|c| c * intensity),
    }
}

/// The daylight through one square metre of `window`'s glass before its
/// gain: `sky * sin(pi d) + sun * max(0, s . o) * cos e` (see the module's
/// docs), 0 at night.
fn sky_and_sun(window: &worlds::Window, daylight: &worlds::Daylight) -> f64 {
    let Some((elevation, azimuth)) = sun(daylight.hour, daylight.noon_elevation_deg) else {
        return 0.0;
    };
    let facing = window.facing_deg.to_radians();
    let inward = [facing.cos(), facing.sin()];
    let d = (daylight.hour - 6.0) / 12.0;
    let s = plan_direction(azimuth, daylight.north_deg);
    // The outward normal is minus the inward one.
    let through = (-(s[0] * inward[0] + s[1] * inward[1])).max(0.0);
    let sky = daylight.sky * (PI * d).sin();
    let sun = daylight.sun * through * elevation.cos();
    sky + sun
}

/// What the camera sees of `window`'s glass from inside, in the ring's
/// linear units (a white surface under an irradiance of 1 shows 1): the
/// glass as a Lambertian emitter whose intensity per square metre is the
/// window light's, `gain * (sky * sin(pi d) + sun * max(0, s . o) * cos e)`,
/// so its radiance times pi, `pi * gain * (...)`, per channel of the
/// daylight's colour (a surface of reflectance `rho` under irradiance `E`
/// shows `rho E`, its exitance, which is pi times its radiance). The
/// camera adds this to what the wall shows there (the pane by night, a
/// drawn blind: the wall's own colour), so the patch follows the daylight
/// and vanishes at night or with the blinds drawn (gain 0). At noon the
/// sky alone (0.4 by default) gives 1.26: a window saturates the camera
/// as real ones do.
pub fn glass_radiance(window: &worlds::Window, daylight: &worlds::Daylight) -> [f64; 3] {
    let value = PI * window.gain * sky_and_sun(window, daylight);
    linear(daylight.colour).map(|c| c * value)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sun_by_hand() {
        // Noon: the noon elevation, due south (azimuth 180 deg).
        let (e, a) = sun(12.0, 50.0).unwrap();
        assert!((e - 50f64.to_radians()).abs() < 1e-12 && (a - PI).abs() < 1e-12);
        // 9 h: d = 0.25, elevation 50 sin(45 deg) = 35.36 deg, azimuth 135 deg.
        let (e, a) = sun(9.0, 50.0).unwrap();
        assert!(
            (e.to_degrees() - 35.355_339).abs() < 1e-5,
            "{}",
            e.to_degrees()
        );
        assert!((a.to_degrees() - 135.0).abs() < 1e-9);
        assert!(sun(5.0, 50.0).is_none() && sun(18.0, 50.0).is_none());
        // North along +y: south is -y, east +x.
        let s = plan_direction(PI, 90.0);
        assert!(s[0].abs() < 1e-12 && (s[1] + 1.0).abs() < 1e-12);
        let e = plan_direction(PI / 2.0, 90.0);
        assert!((e[0] - 1.0).abs() < 1e-12 && e[1].abs() < 1e-12);
    }

    #[test]
    fn the_glass_by_hand_at_nine() {
        // 9 h: d = 0.25, the sun at elevation 50 sin 45 deg = 35.355 deg,
        // azimuth 135 deg (south-east). A window in a south wall (facing
        // north, 90 deg) sees the sky 0.4 sin 45 deg = 0.282843 and the sun
        // 1.5 * cos 45 deg (the sun's plan direction against the glass's
        // outward normal) * cos 35.355 deg = 0.865052: 1.147895 through a
        // square metre; the glass shows pi times that, times its gain.
        let daylight = worlds::Daylight {
            hour: 9.0,
            ..worlds::Daylight::default()
        };
        let window = worlds::Window {
            name: "w".into(),
            centre: [0.0, 0.0],
            facing_deg: 90.0,
            width: 2.0,
            sill: 0.9,
            height: 1.4,
            gain: 0.5,
        };
        let got = glass_radiance(&window, &daylight);
        // The daylight's red is full (#ff): linear 1.
        assert!((got[0] - 0.5 * 3.606_218).abs() < 1e-5, "{got:?}");
        // Its blue (#f0) is linear 0.871367.
        assert!(
            (got[2] - 0.5 * 3.606_218 * 0.871_367).abs() < 1e-5,
            "{got:?}"
        );
        // At night, and with the blind drawn, nothing.
        let night = worlds::Daylight {
            hour: 19.0,
            ..daylight
        };
        assert_eq!(glass_radiance(&window, &night), [0.0; 3]);
        let drawn = worlds::Window {
            gain: 0.0,
            ..window
        };
        assert_eq!(glass_radiance(&drawn, &daylight), [0.0; 3]);
    }

    #[test]
    fn a_window_lets_the_sun_in_only_from_outside_it() {
        let daylight: worlds::Daylight = toml::from_str("hour = 12\nsky = 0.5\nsun = 2.0").unwrap();
        let window = |facing_deg: f64| worlds::Window {
            name: "w".into(),
            centre: [0.0, 0.0],
            facing_deg,
            width: 1.0,
            sill: 1.0,
            height: 1.5,
            gain: 1.0,
        };
        // At noon the sun is due south (-y, north being +y by default). A
        // window in a south wall faces north into its room (facing 90 deg):
        // sky 0.5 * sin(pi / 2) plus sun 2 * 1 * cos 50 deg, times 1.5 m^2.
        let south_wall = window_light(&window(90.0), &daylight);
        let want = 1.5 * (0.5 + 2.0 * 50f64.to_radians().cos());
        assert!(
            (south_wall.power[0] - want).abs() < 1e-12,
            "{:?}",
            south_wall.power
        );
        let [x, y, z] = south_wall.position;
        assert!(
            x.abs() < 1e-12 && (y - 0.05).abs() < 1e-12 && z == 1.75,
            "{x} {y} {z}"
        );
        // A window in a north wall faces south: the sky only.
        let north_wall = window_light(&window(-90.0), &daylight);
        assert!(
            (north_wall.power[0] - 0.75).abs() < 1e-12,
            "{:?}",
            north_wall.power
        );
        // At night, nothing.
        let night = worlds::Daylight {
            hour: 22.0,
            ..daylight
        };
        assert_eq!(window_light(&window(90.0), &night).power, [0.0; 3]);
    }
}
