//! The sonar's acoustics: diffuse echoes from rough surfaces, corners as
//! retro-reflectors, edges as diffracting targets, each checked against a
//! value worked out by hand in the test's comments; and, with those parts
//! switched off, the readings of the purely specular model of earlier
//! versions, bit for bit.

mod common;
use perception::{Pose2, SonarScan};
use sim::sensors::SonarConfig;
use sim::{SensorConfig, WorldState};

/// FNV-1a over the bits of every reading of `scans`: bearing, then range
/// (`u64::MAX` for no echo).
fn fingerprint(scans: &[SonarScan]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for scan in scans {
        for r in &scan.readings {
            for v in [r.bearing.to_bits(), r.range.map_or(u64::MAX, f64::to_bits)] {
                for b in v.to_le_bytes() {
                    h ^= u64::from(b);
                    h = h.wrapping_mul(0x0000_0100_0000_01b3);
                }
            }
        }
    }
    h
}

/// A plan with something of every kind: rooms of walls 0.1–0.2 m thick
/// with open and closed doors, a rotated box, a cylinder and a person.
fn mixed_world() -> worlds::World {
    toml::from_str(
        r##"
        name = "mixed"
        [[materials]]
        name = "paint"
        colour = "#c0c0c0"
        [[materials]]
        name = "wood"
        colour = "#8a5a2b"
        [[walls]]
        points = [[0, 0], [12, 0], [12, 8], [0, 8]]
        closed = true
        thickness = 0.2
        material = "paint"
        [[walls]]
        points = [[5, 0], [5, 8]]
        material = "paint"
        [[walls]]
        points = [[5, 4], [12, 4]]
        thickness = 0.15
        material = "paint"
        [[doors]]
        name = "open-west"
        centre = [5, 2]
        width = 0.9
        material = "wood"
        [[doors]]
        name = "closed-west"
        centre = [5, 6]
        width = 0.9
        open = false
        material = "wood"
        [[doors]]
        name = "closed-east"
        centre = [8.5, 4]
        width = 1.2
        open = false
        material = "wood"
        [[furniture]]
        name = "desk"
        shape = { kind = "box", centre = [2.5, 5.5], size = [1.6, 0.8], rotation_deg = 25 }
        height = 0.75
        material = "wood"
        [[furniture]]
        name = "bin"
        shape = { kind = "cylinder", centre = [9.5, 1.5], radius = 0.3 }
        height = 0.9
        material = "paint"
        [[people]]
        name = "walker"
        path = [[1, 1], [4, 1]]
        speed = 0.5
        clothing = "#aa2222"
        [[rooms]]
        name = "west"
        polygon = [[0, 0], [5, 0], [5, 8], [0, 8]]
        floor = "wood"
        ceiling = "paint"
        [[rooms]]
        name = "south-east"
        polygon = [[5, 0], [12, 0], [12, 4], [5, 4]]
        floor = "wood"
        ceiling = "paint"
        [[rooms]]
        name = "north-east"
        polygon = [[5, 4], [12, 4], [12, 8], [5, 8]]
        floor = "wood"
        ceiling = "paint"
        "##,
    )
    .expect("test world parses")
}

/// Sonar scans of `world` with `sonar` at a spread of poses, times and seeds.
fn scans(world: &worlds::World, sonar: SonarConfig) -> Vec<SonarScan> {
    let config = SensorConfig {
        camera: None,
        laser: None,
        sonar: Some(sonar),
        ..SensorConfig::default()
    };
    let suite = common::sensors_of(world, &config).expect("suite builds");
    let mut out = Vec::new();
    for k in 0..40 {
        let t = k as f64 * 0.37;
        let x = 0.6 + (k as f64 * 1.913) % 10.8;
        let y = 0.6 + (k as f64 * 0.771) % 6.8;
        let heading = k as f64 * 0.61;
        let state = WorldState::at(world, t);
        let captured = suite.capture(&state, Pose2::new(x, y, heading), 1000 + k);
        out.push(captured.sonar.expect("sonar on"));
    }
    out
}

/// The purely specular model: the default configuration with the diffuse,
/// corner and edge parts switched off.
fn purely_specular() -> SonarConfig {
    SonarConfig::default().purely_specular()
}

/// What the purely specular model of earlier versions read in
/// `mixed_world` (the default sonar, its faults on), fingerprinted by
/// [`fingerprint`] with the code as it stood before the acoustics were
/// added (commit faae6c2).
const SPECULAR_FINGERPRINT: u64 = 0xa4c7_ecac_0e4d_f932;

/// The same for the ideal model (specular reflection off too).
const IDEAL_FINGERPRINT: u64 = 0x2aef_0e1f_f84d_f0e0;

#[test]
fn with_the_diffuse_corner_and_edge_parts_off_the_readings_are_as_before() {
    let world = mixed_world();
    let got = fingerprint(&scans(&world, purely_specular()));
    assert_eq!(got, SPECULAR_FINGERPRINT, "{got:#018x}");
    let ideal = SonarConfig::default().ideal();
    let got = fingerprint(&scans(&world, ideal));
    assert_eq!(got, IDEAL_FINGERPRINT, "{got:#018x}");
    // The scans hold echoes and silences both.
    let all = scans(&world, purely_specular());
    let silent = all
        .iter()
        .flat_map(|s| &s.readings)
        .filter(|r| r.range.is_none())
        .count();
    assert!(
        silent > 100 && silent < 40 * 144 - 100,
        "{silent} silent readings"
    );
}

/// The sonar with every fault off (cross-talk, noise, compass), the rest default.
fn faultless(sonar: SonarConfig) -> SensorConfig {
    SensorConfig {
        camera: None,
        laser: None,
        sonar: Some(SonarConfig {
            crosstalk_probability: 0.0,
            range_noise_sigma: 0.0,
            ..sonar
        }),
        compass: sim::sensors::CompassConfig {
            noise_sigma: 0.0,
            bias: 0.0,
        },
        ..SensorConfig::default()
    }
}

fn reading(
    world: &worlds::World,
    config: &SensorConfig,
    pose: Pose2,
    bearing_deg: f64,
) -> Option<f64> {
    let suite = common::sensors_of(world, config).expect("suite builds");
    let scan = suite
        .capture(&WorldState::at(world, 0.0), pose, 7)
        .sonar
        .expect("sonar on");
    scan.readings
        .iter()
        .find(|r| (r.bearing - bearing_deg.to_radians()).abs() < 1e-9)
        .expect("a reading at that bearing")
        .range
}

/// One wall 40 m long along the x axis, 0.1 m thick (its north face at
/// y = 0.05), of a material with the given surface kind.
fn one_wall(surface: &str) -> worlds::World {
    toml::from_str(&format!(
        r##"
        name = "wall"
        [[materials]]
        name = "m"
        colour = "#c0c0c0"
        acoustic = {{ surface = "{surface}" }}
        [[walls]]
        points = [[-20, 0], [20, 0]]
        material = "m"
        "##
    ))
    .expect("test world parses")
}

#[test]
fn a_rough_wall_at_60_degrees_echoes_where_a_smooth_one_does_not() {
    // The transducer at (0, 1.05), 1 m from the face; the beam at bearing
    // 330 degrees (transducer 14, set 6), one ray on its axis, meets the face
    // 60 degrees from its normal after 1 / cos 60 = 2 m. Smooth: beyond the
    // 30 degree critical angle it mirrors away along the wall, no echo.
    // Masonry (4 mm relief, `echoes` module): g = (2 k h cos 60)^2 = 13.09,
    // diffuse level 10 log10(0.5) - 16.28 = -19.29 dB, heard within 10.7 -
    // 19.29 / 3.28 = 4.82 m: an echo at 2 m.
    let one_ray = SonarConfig {
        rays_per_beam: 1,
        ..SonarConfig::default()
    };
    let config = faultless(one_ray.clone());
    let pose = Pose2::new(0.0, 1.05, 0.0);
    assert_eq!(reading(&one_wall("smooth"), &config, pose, 330.0), None);
    let rough = reading(&one_wall("masonry"), &config, pose, 330.0).expect("an echo");
    assert!((rough - 2.0).abs() < 1e-9, "{rough}");
    // The purely specular model hears no roughness.
    let specular = faultless(one_ray.clone().purely_specular());
    assert_eq!(reading(&one_wall("masonry"), &specular, pose, 330.0), None);
    // Textured (1 mm): g = 0.8180, level 10 log10(0.5587 * 0.5) - 16.28 =
    // -21.82 dB, heard within 10.7 - 21.82 / 3.28 = 4.047 m: at 1.95 m from
    // the face (range 3.9 m) heard, at 2.1 m (range 4.2 m) not.
    let textured = one_wall("textured");
    let near = reading(&textured, &config, Pose2::new(0.0, 2.0, 0.0), 330.0);
    assert!(near.is_some_and(|r| (r - 3.9).abs() < 1e-9), "{near:?}");
    assert_eq!(
        reading(&textured, &config, Pose2::new(0.0, 2.15, 0.0), 330.0),
        None
    );
}

#[test]
fn a_convex_corner_echoes_from_the_corner() {
    // A 1 m box whose corner is at (0.5, 0.5); the transducer 0.35 m out on
    // the corner's bisector, the beam at 225 degrees (transducer 10, set 0)
    // aimed at it. Every ray meets a face 32.5 to 57.5 degrees from its
    // normal and mirrors away; the edge (a right-angle wedge, n = 1.5)
    // echoes at -36.81 - 10 log10(0.35) = -32.25 dB, heard within 0.35 m
    // (threshold -3.28 * (10.7 - 0.35) = -33.95 dB): the reading is the
    // corner's range, 0.35 m. From 0.6 m it is -34.59 dB against -33.13:
    // not heard.
    let world: worlds::World = toml::from_str(
        r##"
        name = "box"
        [[materials]]
        name = "m"
        colour = "#c0c0c0"
        [[furniture]]
        name = "crate"
        shape = { kind = "box", centre = [0, 0], size = [1, 1] }
        height = 1.0
        material = "m"
        "##,
    )
    .unwrap();
    let config = faultless(SonarConfig::default());
    let at = |d: f64| {
        let s = d / 2f64.sqrt();
        Pose2::new(0.5 + s, 0.5 + s, 0.0)
    };
    let r = reading(&world, &config, at(0.35), 225.0).expect("the edge echoes");
    assert!((r - 0.35).abs() < 1e-9, "{r}");
    assert_eq!(reading(&world, &config, at(0.6), 225.0), None);
    let no_edges = faultless(SonarConfig {
        edges: false,
        ..SonarConfig::default()
    });
    assert_eq!(reading(&world, &no_edges, at(0.35), 225.0), None);
}

#[test]
fn a_concave_corner_echoes_at_the_corners_range() {
    // The box room's inner corner at (3.95, 2.95) (walls 0.1 m thick on
    // (0, 0)-(4, 3)); the transducer at (2.45, 1.55), the beam at 45
    // degrees: the corner lies 1.97 degrees off its axis (two-way pattern
    // -0.82 dB), sqrt(1.5^2 + 1.4^2) = 2.051828 m away, and echoes as a wall
    // would (0 dB, its faces metres long). Every ray meets a wall 32.5
    // degrees or more from its normal and mirrors; the rays that come back
    // from the corner pass the transducer 0.14 m or more away, beyond the
    // 0.1 m receive radius: the purely specular model hears nothing near.
    let world: worlds::World = toml::from_str(
        r##"
        name = "room"
        [[materials]]
        name = "m"
        colour = "#c0c0c0"
        [[walls]]
        points = [[0, 0], [4, 0], [4, 3], [0, 3]]
        closed = true
        material = "m"
        [[rooms]]
        name = "room"
        polygon = [[0, 0], [4, 0], [4, 3], [0, 3]]
        floor = "m"
        ceiling = "m"
        "##,
    )
    .unwrap();
    let pose = Pose2::new(2.45, 1.55, 0.0);
    let r = reading(&world, &faultless(SonarConfig::default()), pose, 45.0).expect("an echo");
    assert!((r - 4.21f64.sqrt()).abs() < 1e-9, "{r}");
    let specular = faultless(SonarConfig::default().purely_specular());
    let before = reading(&world, &specular, pose, 45.0);
    assert!(before.is_none_or(|b| b > r + 0.5), "{before:?}");
}
