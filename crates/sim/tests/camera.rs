//! The panoramic camera's automatic controls (auto-exposure and auto white
//! balance, `sim::sensors::camera`): switched off, the rings are today's
//! bytes; switched on, a change of the light's level or colour is settled
//! away as a real camera's controls would.

use perception::{Pose2, Ring};
use sim::sensors::CameraConfig;
use sim::{FrameSchedule, SensorConfig, SensorSuite, SimConfig, WorldState};

/// Two rooms, 5 m x 4 m each, joined by a doorway: textured walls and
/// floors (noise, stripes, checks, a poster), a warm lamp and a cool one,
/// furniture and a person. Defined here, not taken from the built-in
/// worlds, so that the fingerprints below change only with the camera.
fn world() -> worlds::World {
    toml::from_str(
        r##"
name = "camera-test"
[ambient]
colour = "#fff4e0"
intensity = 0.3
[[materials]]
name = "plaster"
colour = "#c9c1b0"
texture = { kind = "noise", scale = 0.4, amplitude = 0.15, seed = 3 }
[[materials]]
name = "tiles"
colour = "#7aa6c2"
texture = { kind = "checks", size = 0.3, colour = "#d8d4c8" }
[[materials]]
name = "boards"
colour = "#8a5a2b"
texture = { kind = "stripes", period = 0.2, width = 0.03, colour = "#5a3a1b" }
[[materials]]
name = "poster-wall"
colour = "#b8c4a0"
texture = { kind = "poster", offset = 1.0, elevation = 0.8, width = 1.5, height = 1.0, colour = "#b5542d" }
[[materials]]
name = "ceiling"
colour = "#f0f0f0"
[[walls]]
points = [[0, 0], [10, 0], [10, 4], [0, 4]]
closed = true
material = "plaster"
[[walls]]
points = [[5, 0], [5, 4]]
material = "poster-wall"
[[doors]]
name = "middle"
centre = [5, 2]
width = 1.4
material = "boards"
[[furniture]]
name = "table"
shape = { kind = "box", centre = [2.5, 2.0], size = [1.2, 0.6] }
height = 0.75
material = "boards"
[[rooms]]
name = "west"
polygon = [[0, 0], [5, 0], [5, 4], [0, 4]]
floor = "boards"
ceiling = "ceiling"
[[rooms]]
name = "east"
polygon = [[5, 0], [10, 0], [10, 4], [5, 4]]
floor = "tiles"
ceiling = "ceiling"
ceiling_height = 2.8
[[lights]]
name = "warm"
position = [2.5, 2.0, 2.4]
colour = "#ffd9a8"
intensity = 2.0
[[lights]]
name = "cool"
position = [7.5, 2.0, 2.6]
colour = "#e8f0ff"
intensity = 2.5
schedule = [{ time = 20.0, level = 0.3 }]
[[people]]
name = "walker"
path = [[6.5, 1.6], [8.5, 1.6]]
speed = 0.5
clothing = "#2e4a7a"
[[routes]]
kind = "wall_follow"
name = "round"
start = { position = [0.6, 2.0], heading_deg = -90 }
side = "right"
distance = 0.6
"##,
    )
    .expect("test world parses")
}

/// FNV-1a over every pixel's bytes, ring after ring.
fn fnv(rings: &[&Ring]) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for ring in rings {
        for byte in ring.pixels.iter().flatten() {
            h ^= u64::from(*byte);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    }
    h
}

fn camera_only(camera: CameraConfig) -> SensorConfig {
    SensorConfig {
        camera: Some(camera),
        sonar: None,
        laser: None,
        ..SensorConfig::default()
    }
}

/// Poses in both rooms, by the walls, in the doorway and facing the person.
const POSES: [(f64, f64, f64); 6] = [
    (1.0, 1.0, 0.3),
    (2.5, 1.2, 2.0),
    (4.6, 2.0, 0.0),
    (5.4, 2.1, -1.0),
    (7.0, 2.0, 3.1),
    (9.3, 0.7, 1.57),
];

fn rings(world: &worlds::World, camera: CameraConfig, time: f64) -> Vec<Ring> {
    let suite = SensorSuite::of_world(world, &camera_only(camera)).expect("builds");
    let state = WorldState::at(world, time);
    POSES
        .iter()
        .enumerate()
        .map(|(i, &(x, y, h))| {
            let captured = suite.capture(&state, Pose2::new(x, y, h), 1000 + i as u64);
            captured.ring.expect("the camera is on")
        })
        .collect()
}

#[test]
fn with_the_controls_off_rings_are_the_fingerprinted_bytes() {
    // Fingerprints of the rings this camera gave before it had automatic
    // controls: the default camera (with noise), one with another exposure
    // and no noise, at two moments (the cool lamp dims at 20 s).
    let world = world();
    let default = rings(&world, CameraConfig::default(), 5.0);
    let other = rings(
        &world,
        CameraConfig {
            exposure: 1.7,
            noise_sigma: 0.0,
            ..CameraConfig::default()
        },
        30.0,
    );
    let got = [
        fnv(&default.iter().collect::<Vec<_>>()),
        fnv(&other.iter().collect::<Vec<_>>()),
    ];
    assert_eq!(
        got,
        [0x2705_3fa1_4369_bd20, 0x0739_2392_2fbe_2532],
        "{got:x?}"
    );
}

#[test]
fn with_the_controls_off_a_recording_has_the_fingerprinted_rings() {
    let world = world();
    let config = SimConfig {
        frames: FrameSchedule::FixedRate { hz: 1.0 },
        sensors: camera_only(CameraConfig::default()),
        seed: 5,
        laps: Some(1),
        ..SimConfig::default()
    };
    let rec = sim::simulate(&world, &config, &|_| {}).expect("drives");
    let rings: Vec<&Ring> = rec
        .frames
        .iter()
        .map(|f| f.observation.ring.as_ref().expect("a ring"))
        .collect();
    assert!(rings.len() > 20, "{} frames", rings.len());
    // Re-taken when main's lap variation changed the drive itself (114
    // frames, not 82); the ring-level fingerprints above did not move.
    assert_eq!(
        fnv(&rings),
        0xdf77_1a89_7299_86ee,
        "{:x} over {} frames",
        fnv(&rings),
        rings.len()
    );
}

#[test]
fn the_controls_settle_with_their_time_constants_by_hand() {
    use sim::sensors::{AutoExposure, AutoWhiteBalance, CameraControls};
    let camera = CameraConfig {
        auto_exposure: Some(AutoExposure {
            target: 0.18,
            time_constant_s: 1.0,
            max_gain: 16.0,
        }),
        auto_white_balance: Some(AutoWhiteBalance {
            time_constant_s: 2.0,
            max_gain: 4.0,
        }),
        ..CameraConfig::default()
    };
    let mut controls = CameraControls::new(&camera).expect("on");
    // First frame, settled: mean (0.2, 0.1, 0.05) gives white balance
    // (0.1 / 0.2, 1, 0.1 / 0.05) = (0.5, 1, 2); the balanced mean is
    // (0.1, 0.1, 0.1), of luminance 0.1, so the exposure gain is 0.18 / 0.1
    // = 1.8 and the gains are (0.9, 1.8, 3.6).
    let g = controls.gains(10.0, [0.2, 0.1, 0.05]);
    for (got, want) in g.iter().zip([0.9, 1.8, 3.6]) {
        assert!((got - want).abs() < 1e-12, "{g:?}");
    }
    // One second later the scene is grey (0.05, 0.05, 0.05): the settled
    // white balance is (1, 1, 1), and one exposure time constant (1 s) makes
    // up 1 - 1/e of the step in the logarithm, half a white-balance time
    // constant 1 - e^-0.5: red ln 0.5 * e^-0.5, blue ln 2 * e^-0.5.
    let g = controls.gains(11.0, [0.05, 0.05, 0.05]);
    let k_wb = (-0.5f64).exp();
    let w = [0.5f64.powf(k_wb), 1.0, 2.0f64.powf(k_wb)];
    let y = 0.05 * (0.2126 * w[0] + 0.7152 * w[1] + 0.0722 * w[2]);
    let settled = 0.18 / y;
    let a = 1.8f64 * (settled / 1.8).powf(1.0 - (-1.0f64).exp());
    for c in 0..3 {
        assert!(
            (g[c] - a * w[c]).abs() < 1e-12,
            "{g:?}, not {:?}",
            w.map(|x| a * x)
        );
    }
    // Long after, settled: white balance 1, gain 0.18 / 0.05 = 3.6.
    let g = controls.gains(1000.0, [0.05, 0.05, 0.05]);
    assert!(g.iter().all(|&x| (x - 3.6).abs() < 1e-9), "{g:?}");
    // A black ring: the largest exposure gain, the white balance unchanged.
    let g = controls.gains(2000.0, [0.0, 0.0, 0.0]);
    assert!(g.iter().all(|&x| (x - 16.0).abs() < 1e-9), "{g:?}");
    // Off: no controls.
    assert!(CameraControls::new(&CameraConfig::default()).is_none());
}

/// The mean of the sRGB codes' luma `0.2126 R' + 0.7152 G' + 0.0722 B'`
/// over `rings`, in codes.
fn mean_luma(rings: &[Ring]) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for ring in rings {
        for p in &ring.pixels {
            sum += 0.2126 * f64::from(p[0]) + 0.7152 * f64::from(p[1]) + 0.0722 * f64::from(p[2]);
            n += 1;
        }
    }
    sum / n as f64
}

/// The mean chromaticity `(r, g) = (R', G') / (R' + G' + B')` of the codes
/// of `rings`.
fn mean_chroma(rings: &[Ring]) -> [f64; 2] {
    let (mut r, mut g, mut n) = (0.0, 0.0, 0usize);
    for ring in rings {
        for p in &ring.pixels {
            let s = f64::from(p[0]) + f64::from(p[1]) + f64::from(p[2]);
            if s > 0.0 {
                r += f64::from(p[0]) / s;
                g += f64::from(p[1]) / s;
                n += 1;
            }
        }
    }
    [r / n as f64, g / n as f64]
}

/// A one-lap recording's rings of the test world under `perturbations`
/// with `camera`, at 1 Hz.
fn recorded(camera: CameraConfig, perturbations: &[sim::Perturbation]) -> Vec<Ring> {
    let mut world = world();
    let mut sensors = camera_only(camera);
    sim::perturb::apply(perturbations, &mut world, &mut sensors).expect("applies");
    let config = SimConfig {
        frames: FrameSchedule::FixedRate { hz: 1.0 },
        sensors,
        seed: 5,
        laps: Some(1),
        ..SimConfig::default()
    };
    let rec = sim::simulate(&world, &config, &|_| {}).expect("drives");
    rec.frames
        .into_iter()
        .map(|f| f.observation.ring.expect("a ring"))
        .collect()
}

fn illumination(gain: f64, cast: [f64; 3]) -> Vec<sim::Perturbation> {
    vec![sim::Perturbation::Illumination { gain, cast }]
}

#[test]
fn with_auto_exposure_half_and_double_the_light_settle_to_the_same_luminance() {
    let on = CameraConfig {
        auto_exposure: Some(sim::sensors::AutoExposure::default()),
        ..CameraConfig::default()
    };
    let white = [1.0, 1.0, 1.0];
    let reference = mean_luma(&recorded(on.clone(), &illumination(1.0, white)));
    for gain in [0.5, 2.0] {
        let off = mean_luma(&recorded(
            CameraConfig::default(),
            &illumination(gain, white),
        ));
        let off_1 = mean_luma(&recorded(
            CameraConfig::default(),
            &illumination(1.0, white),
        ));
        // Off, the light's level shows: tens of codes.
        assert!(
            (off - off_1).abs() > 15.0,
            "gain {gain}: off {off} vs {off_1}"
        );
        let settled = mean_luma(&recorded(on.clone(), &illumination(gain, white)));
        assert!(
            (settled - reference).abs() < 2.0,
            "gain {gain}: {settled} codes against {reference} at gain 1"
        );
    }
    // And the first frames of a run: a camera settled on the gain-1 scene
    // that meets the gain-0.5 scene settles within a few frames (time
    // constant 0.5 s, frames 1 s apart: 86 % of the step in stops a frame).
    let world = world();
    let mut dim = world.clone();
    let mut sensors = camera_only(on.clone());
    sim::perturb::apply(&illumination(0.5, white), &mut dim, &mut sensors).unwrap();
    let bright = SensorSuite::of_world(&world, &sensors).unwrap();
    let dimmed = SensorSuite::of_world(&dim, &sensors).unwrap();
    let pose = Pose2::new(2.0, 1.0, 0.4);
    let state = WorldState::at(&world, 0.0);
    let mut controls = bright.camera_controls().expect("on");
    let (mut frame, raw) = bright.sense(&state, pose, 1);
    bright.develop(&mut frame, &raw.unwrap(), &mut controls, 0.0);
    let target = mean_luma(&[frame.ring.unwrap()]);
    let mut lumas = Vec::new();
    for k in 1..=6 {
        let (mut frame, raw) = dimmed.sense(&state, pose, 1);
        dimmed.develop(&mut frame, &raw.unwrap(), &mut controls, k as f64);
        lumas.push(mean_luma(&[frame.ring.unwrap()]));
    }
    // The first dim frame is still dark (14 % of a stop short), the later
    // ones within a code.
    assert!(target - lumas[0] > 3.0, "{target} then {lumas:?}");
    assert!((lumas[5] - target).abs() < 1.0, "{target} then {lumas:?}");
    assert!(lumas.windows(2).all(|w| w[1] >= w[0] - 0.5), "{lumas:?}");
}

#[test]
fn with_auto_white_balance_a_warmer_light_settles_near_the_neutral_chroma() {
    let on = CameraConfig {
        auto_white_balance: Some(sim::sensors::AutoWhiteBalance::default()),
        ..CameraConfig::default()
    };
    let warm = [1.0, 0.92, 0.8];
    let white = [1.0, 1.0, 1.0];
    let distance = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]);
    let off = distance(
        mean_chroma(&recorded(CameraConfig::default(), &illumination(1.0, warm))),
        mean_chroma(&recorded(
            CameraConfig::default(),
            &illumination(1.0, white),
        )),
    );
    let balanced = distance(
        mean_chroma(&recorded(on.clone(), &illumination(1.0, warm))),
        mean_chroma(&recorded(on.clone(), &illumination(1.0, white))),
    );
    assert!(off > 0.01, "off: the warm light moves the chroma by {off}");
    assert!(balanced < off / 5.0, "balanced: {balanced}, off: {off}");
}

/// The test world with a window in the west room's south wall (facing
/// north into the room) and daylight at `hour`.
fn daylit(hour: f64) -> worlds::World {
    let mut world = world();
    let extra: worlds::World = toml::from_str(&format!(
        r##"
name = "x"
[[windows]]
name = "south"
centre = [2.5, 0.05]
facing_deg = 90
width = 2.0
height = 1.4
[daylight]
hour = {hour}
"##
    ))
    .expect("parses");
    world.windows = extra.windows;
    world.daylight = extra.daylight;
    world
}

#[test]
fn the_sun_moving_brightens_the_room_whose_window_faces_it_and_not_the_other() {
    let camera = CameraConfig {
        noise_sigma: 0.0,
        ..CameraConfig::default()
    };
    let luma_at = |world: &worlds::World, pose: Pose2| {
        let suite = SensorSuite::of_world(world, &camera_only(camera.clone())).unwrap();
        let frame = suite.capture(&WorldState::at(world, 0.0), pose, 1);
        mean_luma(&[frame.ring.unwrap()])
    };
    let west = Pose2::new(2.5, 2.0, 0.0);
    let east = Pose2::new(8.5, 2.5, 0.0);
    let (morning, noon, night) = (daylit(7.0), daylit(12.0), daylit(23.0));
    // At night the windows give nothing: the world's own rings.
    assert_eq!(luma_at(&night, west), luma_at(&world(), west));
    let west_gain = luma_at(&noon, west) - luma_at(&morning, west);
    let east_gain = luma_at(&noon, east) - luma_at(&morning, east);
    // The south window sees the noon sun: the west room brightens by many
    // codes; the east room, lit through the doorway at most, by far less.
    assert!(
        west_gain > 10.0,
        "west room {west_gain} codes brighter at noon"
    );
    assert!(
        east_gain < west_gain / 4.0,
        "east {east_gain}, west {west_gain}"
    );
    // Daylight perturbations: blinds drawn on the north-facing windows
    // (this one) take the daylight away; on the south-facing (none), nothing.
    let mut drawn = noon.clone();
    let mut sensors = camera_only(camera.clone());
    let blinds = |facing_deg| sim::Perturbation::Daylight {
        gain: 0.0,
        facing_deg: Some(facing_deg),
    };
    sim::perturb::apply(&[blinds(90.0)], &mut drawn, &mut sensors).unwrap();
    assert_eq!(luma_at(&drawn, west), luma_at(&world(), west));
    let mut other = noon.clone();
    sim::perturb::apply(&[blinds(-90.0)], &mut other, &mut sensors).unwrap();
    assert_eq!(luma_at(&other, west), luma_at(&noon, west));
    // Time of day as a perturbation.
    let mut later = noon.clone();
    sim::perturb::apply(
        &[sim::Perturbation::TimeOfDay { hour: 7.0 }],
        &mut later,
        &mut sensors,
    )
    .unwrap();
    assert_eq!(luma_at(&later, west), luma_at(&morning, west));
    // Without daylight the perturbation is refused, naming it.
    let mut plain = world();
    let error = sim::perturb::apply(
        &[sim::Perturbation::TimeOfDay { hour: 7.0 }],
        &mut plain,
        &mut sensors,
    )
    .unwrap_err()
    .to_string();
    assert!(
        error.contains("time_of_day") && error.contains("daylight"),
        "{error}"
    );
}

#[test]
fn a_lamp_switched_off_lowers_its_rooms_ambient_by_its_indirect_light_only() {
    // The test world with each room's interreflected light on (mean
    // reflectance 0.5) and the warm lamp (west room) off from 10 s.
    let mut world = world();
    world.ambient.indirect = Some(worlds::Indirect { reflectance: 0.5 });
    world.lights[0].schedule = vec![worlds::LightEvent {
        time: 10.0,
        level: 0.0,
    }];
    let suite = SensorSuite::of_world(&world, &camera_only(CameraConfig::default())).unwrap();
    let on = suite.room_ambient(&WorldState::at(&world, 5.0));
    let off = suite.room_ambient(&WorldState::at(&world, 15.0));
    // West: 5 m x 4 m under 2.5 m, 2 * 20 + 18 * 2.5 = 85 m^2 of surface;
    // rho / (A (1 - rho)) = 1 / 85; the warm lamp's flux in red is
    // 4 pi * 2 * 1 (#ff): 8 pi / 85 = 0.295679 of full white, on top of
    // the ambient 0.3 * 1 (#ff).
    assert!((on[0][0] - (0.3 + 0.295_679)).abs() < 1e-6, "{:?}", on[0]);
    assert!(
        (on[0][0] - off[0][0] - 0.295_679).abs() < 1e-6,
        "{on:?} {off:?}"
    );
    assert!((off[0][0] - 0.3).abs() < 1e-12, "{:?}", off[0]);
    // East (2.8 m ceiling: 40 + 18 * 2.8 = 90.4 m^2), lit by the cool lamp
    // only: unchanged, bit for bit. Its blue: the ambient 0.3 * 0.745404
    // (#e0) plus 4 pi * 2.5 * 1 (#ff) / 90.4 = 0.347521.
    assert_eq!(on[1], off[1]);
    assert!(
        (on[1][2] - (0.223_621 + 0.347_521)).abs() < 1e-6,
        "{:?}",
        on[1]
    );
    // The cool lamp dims to 0.3 at 20 s: the east room loses 0.7 of it.
    let dim = suite.room_ambient(&WorldState::at(&world, 25.0));
    assert!(
        (on[1][2] - dim[1][2] - 0.7 * 0.347_521).abs() < 1e-6,
        "{dim:?}"
    );
    // The camera sees it: the west room darker with the lamp off, by more
    // than the lamp's direct light alone takes away (which the world
    // without indirect light shows).
    let plain = world.clone();
    let mut plain = plain;
    plain.ambient.indirect = None;
    let camera = CameraConfig {
        noise_sigma: 0.0,
        ..CameraConfig::default()
    };
    let luma = |world: &worlds::World, time: f64| {
        let suite = SensorSuite::of_world(world, &camera_only(camera.clone())).unwrap();
        let frame = suite.capture(&WorldState::at(world, time), Pose2::new(2.0, 2.0, 0.0), 1);
        mean_luma(&[frame.ring.unwrap()])
    };
    let with = luma(&world, 5.0) - luma(&world, 15.0);
    let without = luma(&plain, 5.0) - luma(&plain, 15.0);
    assert!(with > without + 5.0, "{with} codes with, {without} without");
    // And without indirect light the rings are those of the world as it
    // was (the fingerprinted bytes are the test above).
    assert_eq!(luma(&plain, 5.0), luma(&self::world(), 5.0));
}

/// sRGB code to linear (IEC 61966-2-1), written out here.
fn decode(code: u8) -> f64 {
    let v = f64::from(code) / 255.0;
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

#[test]
fn a_window_is_a_bright_patch_on_its_wall_following_the_daylight() {
    // The south window (2 m wide, sill 0.9 m, 1.4 m tall, centre [2.5,
    // 0.05]) at a gain of 0.1, seen from the west room facing it, at 9 h
    // and by night: in the glass the ring's red is the wall's (lit by the
    // lamp and the ambient light only: a window does not light its own
    // wall) plus the glass's pi * 0.1 * 1.147895 = 0.360622 (see
    // `sim::sensors::shading::daylight`; the daylight's red is #ff).
    let at = |hour: f64| {
        let mut world = daylit(hour);
        world.windows[0].gain = 0.1;
        world
    };
    let camera = CameraConfig {
        noise_sigma: 0.0,
        ..CameraConfig::default()
    };
    let ring = |world: &worlds::World| {
        let suite = SensorSuite::of_world(world, &camera_only(camera.clone())).unwrap();
        let pose = Pose2::new(2.5, 2.5, -std::f64::consts::FRAC_PI_2);
        suite
            .capture(&WorldState::at(world, 0.0), pose, 1)
            .ring
            .unwrap()
    };
    let (day, night) = (ring(&at(9.0)), ring(&at(21.0)));
    let want = 0.360_622;
    let (mut in_glass, mut brighter) = (0, 0);
    for (d, n) in day.pixels.iter().zip(&night.pixels) {
        let (ld, ln) = (decode(d[0]), decode(n[0]));
        // The window's light brightens the room too (the floor under it by
        // under 0.05): only the glass adds more than half its value.
        if ld > ln + want / 2.0 {
            brighter += 1;
            // One code either side: an sRGB step is at most 1.2 % of the
            // value above 0.2 in linear light.
            if d[0] < 255 && (ld - ln - want).abs() < 0.013 * ld.max(0.2) {
                in_glass += 1;
            }
        }
    }
    // The glass spans 2 m at 2.45 m (about 44 degrees: 44 columns of 360)
    // and 1.4 m of height: hundreds of pixels, every one of them by the
    // glass's value (none brighter by as much for anything else).
    assert!(in_glass > 200, "{in_glass} pixels in the glass");
    assert_eq!(in_glass, brighter, "{brighter} brighter pixels");
    // At night the glass adds nothing: the world without the window.
    let mut bare = at(21.0);
    bare.windows.clear();
    assert_eq!(ring(&bare).pixels, night.pixels);
}
