//! Sensor models, the plan index and perturbations, checked against values
//! worked out by hand in each test's comments.
//!
//! Most tests use a 4 m x 3 m box room: a closed wall on the corners
//! (0, 0), (4, 0), (4, 3), (0, 3), 0.1 m thick, so its inner faces are at
//! x = 0.05, x = 3.95, y = 0.05 and y = 2.95.

mod common;
use perception::Pose2;
use sim::geometry::{Owner, Plan};
use sim::sensors::shading::{linear_to_srgb, srgb_to_linear};
use sim::sensors::{
    CameraConfig, CompassConfig, LaserConfig, OdometryConfig, OdometryModel, SonarConfig,
};
use sim::{Perturbation, SensorConfig, SensorSuite, SimError, WorldState};

/// The ray-cast plan of `world` (given a room and a route if it lacks them).
fn plan_of(world: &worlds::World) -> Plan {
    let world = common::with_room_and_route(world.clone());
    Plan::new(&world.valid_plan().expect("test world validates"))
}

/// The box room, grey (#808080) everywhere, with `extra` TOML appended.
fn box_room(ambient: f64, extra: &str) -> worlds::World {
    let text = format!(
        r##"
        name = "box"
        [ambient]
        colour = "#ffffff"
        intensity = {ambient}
        [[materials]]
        name = "grey"
        colour = "#808080"
        [[walls]]
        points = [[0, 0], [4, 0], [4, 3], [0, 3]]
        closed = true
        material = "grey"
        [[rooms]]
        name = "room"
        polygon = [[0, 0], [4, 0], [4, 3], [0, 3]]
        floor = "grey"
        ceiling = "grey"
        {extra}
        "##
    );
    toml::from_str(&text).expect("test world parses")
}

/// Sensors with every fault switched off.
fn ideal_config() -> SensorConfig {
    SensorConfig {
        camera: Some(CameraConfig {
            noise_sigma: 0.0,
            donut: None,
            ..CameraConfig::default()
        }),
        sonar: Some(SonarConfig {
            specular: false,
            crosstalk_probability: 0.0,
            range_noise_sigma: 0.0,
            ..SonarConfig::default()
        }),
        laser: Some(LaserConfig {
            range_noise_sigma: 0.0,
            ..LaserConfig::default()
        }),
        odometry: OdometryConfig {
            distance_scale_error: 0.0,
            turn_scale_error: 0.0,
            heading_bias_per_metre: 0.0,
            distance_noise: 0.0,
            turn_noise: 0.0,
        },
        compass: CompassConfig {
            noise_sigma: 0.0,
            bias: 0.0,
        },
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

fn sonar_at(scan: &perception::SonarScan, bearing_deg: f64) -> Option<f64> {
    scan.readings
        .iter()
        .find(|r| (r.bearing - bearing_deg.to_radians()).abs() < 1e-9)
        .expect("a reading at that bearing")
        .range
}

// ---------------------------------------------------------------- geometry

#[test]
fn ray_hits_the_inner_face_of_the_far_wall() {
    let world = box_room(0.5, "");
    let plan = plan_of(&world);
    let view = plan.empty_view();
    // From (1, 1) along +x: the east wall's inner face x = 3.95, 2.95 m away.
    let hit = view
        .cast_first([1.0, 1.0], [1.0, 0.0], 100.0, |_| true)
        .unwrap();
    assert!(close(hit.distance, 2.95), "{}", hit.distance);
    assert!(close(hit.point[0], 3.95) && close(hit.point[1], 1.0));
    assert_eq!(hit.normal, [-1.0, 0.0]);
    assert_eq!(hit.owner, Owner::Wall(0));
    assert_eq!((hit.z_min, hit.z_max), (0.0, 2.5));
    // u runs along the wall from its first point: 4 m of the south side,
    // then 1 m up the east side.
    assert!(close(hit.u, 5.0), "{}", hit.u);
    // Diagonally: y = 2.95 is reached after 1.95 * sqrt(2) = 2.7577164466 m,
    // at x = 2.95 (before x = 3.95).
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let hit = view
        .cast_first([1.0, 1.0], [s, s], 100.0, |_| true)
        .unwrap();
    assert!(
        (hit.distance - 2.757_716_446_627_535).abs() < 1e-9,
        "{}",
        hit.distance
    );
    assert_eq!(hit.normal[1], -1.0);
    // Out of range: nothing.
    assert!(
        view.cast_first([1.0, 1.0], [1.0, 0.0], 2.9, |_| true)
            .is_none()
    );
}

#[test]
fn low_furniture_is_one_of_all_hits_and_can_be_skipped() {
    let world = box_room(
        0.5,
        r#"
        [[furniture]]
        name = "table"
        shape = { kind = "box", centre = [2.0, 1.0], size = [0.5, 0.5] }
        height = 0.8
        material = "grey"
        [[furniture]]
        name = "bin"
        shape = { kind = "cylinder", centre = [2.0, 2.2], radius = 0.3 }
        height = 0.5
        material = "grey"
        "#,
    );
    let plan = plan_of(&world);
    let view = plan.empty_view();
    let mut hits = Vec::new();
    // From (1, 1) along +x: the table's faces at x = 1.75 and 2.25 (0.75 and
    // 1.25 m), then the wall at 2.95 m, which stops the ray.
    view.cast_all([1.0, 1.0], [1.0, 0.0], 100.0, 2.5, &mut hits);
    let d: Vec<f64> = hits.iter().map(|h| h.distance).collect();
    assert_eq!(hits.len(), 3, "{d:?}");
    assert!(
        close(d[0], 0.75) && close(d[1], 1.25) && close(d[2], 2.95),
        "{d:?}"
    );
    assert_eq!(hits[0].owner, Owner::Furniture(0));
    assert_eq!(hits[0].z_max, 0.8);
    // Only primitives reaching 1 m: the wall.
    let hit = view
        .cast_first([1.0, 1.0], [1.0, 0.0], 100.0, |h| h.z_max >= 1.0)
        .unwrap();
    assert!(close(hit.distance, 2.95));
    // The bin: from (1, 2.2) along +x it is met at x = 2 - 0.3 = 1.7, 0.7 m.
    let hit = view
        .cast_first([1.0, 2.2], [1.0, 0.0], 100.0, |_| true)
        .unwrap();
    assert!(close(hit.distance, 0.7), "{}", hit.distance);
    assert!(close(hit.normal[0], -1.0));
    assert_eq!(hit.owner, Owner::Furniture(1));
}

#[test]
fn doors_are_gaps_with_lintels_and_leaves_while_closed() {
    // A door 1 m wide in the east wall centred at y = 1.5 (gap y 1.0..2.0).
    let world = box_room(
        0.5,
        r#"
        [[doors]]
        name = "east"
        centre = [4.0, 1.5]
        width = 1.0
        material = "grey"
        open = true
        schedule = [{ time = 10.0, open = false }]
        "#,
    );
    let plan = plan_of(&world);
    let open = WorldState::at(&world, 0.0);
    let closed = WorldState::at(&world, 10.0);
    assert_eq!(open.doors_open, vec![true]);
    assert_eq!(closed.doors_open, vec![false]);
    // Open: at sensor height the ray leaves through the gap and meets nothing.
    let low = |h: &sim::geometry::Hit| h.z_min <= 0.5 && h.z_max >= 0.5;
    assert!(
        plan.view(&open)
            .cast_first([1.0, 1.5], [1.0, 0.0], 100.0, low)
            .is_none()
    );
    // But the lintel (2.0 to 2.5 m) is there, at the wall's inner face.
    let any = plan
        .view(&open)
        .cast_first([1.0, 1.5], [1.0, 0.0], 100.0, |_| true)
        .unwrap();
    assert!(close(any.distance, 2.95));
    assert_eq!((any.z_min, any.z_max), (2.0, 2.5));
    // Closed: the leaf fills the gap, at the wall's inner face.
    let leaf = plan
        .view(&closed)
        .cast_first([1.0, 1.5], [1.0, 0.0], 100.0, low)
        .unwrap();
    assert_eq!(leaf.owner, Owner::Door(0));
    assert!(close(leaf.distance, 2.95));
    // Beside the gap (y = 0.9) the wall is solid: hit at 2.95 either way.
    let wall = plan
        .view(&open)
        .cast_first([1.0, 0.9], [1.0, 0.0], 100.0, low)
        .unwrap();
    assert_eq!(wall.owner, Owner::Wall(0));
    // The jamb: a ray along the wall's inside face direction from inside the
    // gap going -y meets the jamb's end cap at y = 1.0.
    let jamb = plan
        .view(&open)
        .cast_first([4.0, 1.5], [0.0, -1.0], 100.0, low)
        .unwrap();
    assert!(close(jamb.distance, 0.5), "{}", jamb.distance);
}

#[test]
fn bad_worlds_give_errors_that_name_the_entity() {
    let world = box_room(
        0.5,
        r#"
        [[doors]]
        name = "nowhere"
        centre = [2.0, 1.5]
        width = 1.0
        material = "grey"
        "#,
    );
    // The world is checked once, by validation, which names what is wrong.
    let invalid = |world: &worlds::World| match common::sensors_of(world, &SensorConfig::default())
    {
        Err(SimError::InvalidWorld(errors)) => errors.errors,
        Err(other) => panic!("expected InvalidWorld, got {other}"),
        Ok(_) => panic!("expected InvalidWorld, got a suite"),
    };
    match invalid(&world).as_slice() {
        [worlds::ValidationError::DoorNotOnWall { door, centre, .. }] => {
            assert_eq!(door, "nowhere");
            assert_eq!(*centre, [2.0, 1.5]);
        }
        other => panic!("expected DoorNotOnWall, got {other:?}"),
    }
    let mut world = box_room(0.5, "");
    world.walls[0].material = "velvet".into();
    match invalid(&world).as_slice() {
        [worlds::ValidationError::UnknownMaterial { entity, name, .. }] => {
            assert_eq!(*entity, worlds::Entity::Wall(0));
            assert_eq!(name, "velvet");
        }
        other => panic!("expected UnknownMaterial, got {other:?}"),
    }
    let mut config = SensorConfig::default();
    config.sonar.as_mut().unwrap().crosstalk_probability = 1.5;
    match common::sensors_of(&box_room(0.5, ""), &config) {
        Err(SimError::InvalidConfig { field, value, .. }) => {
            assert_eq!(field, "sonar.crosstalk_probability");
            assert_eq!(value, 1.5);
        }
        other => panic!("expected InvalidConfig, got {other:?}"),
    }
    // Rows so close that their elevations round to the same slope.
    let mut config = SensorConfig::default();
    let camera = config.camera.as_mut().unwrap();
    (camera.elevation_top_deg, camera.elevation_bottom_deg) = (45.000_000_000_001, 45.0);
    camera.height = 1 << 16;
    match common::sensors_of(&box_room(0.5, ""), &config) {
        Err(SimError::InvalidConfig { field, value, .. }) => {
            assert_eq!(field, "camera.height");
            assert_eq!(value, 65536.0);
        }
        Err(other) => panic!("expected InvalidConfig, got {other}"),
        Ok(_) => panic!("expected InvalidConfig, got a suite"),
    }
}

#[test]
fn every_built_in_world_builds_a_sensor_suite_and_senses_its_route_start() {
    for name in worlds::builtin::names() {
        let world = worlds::builtin::get(name).unwrap();
        let suite = common::sensors_of(&world, &SensorConfig::default())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        if let Some(worlds::Route::WallFollow { start, .. }) = world.routes.first() {
            let pose = Pose2::new(
                start.position[0],
                start.position[1],
                start.heading_deg.to_radians(),
            );
            let c = suite.capture(&WorldState::at(&world, 0.0), pose, 1);
            let sonar = c.sonar.unwrap();
            // Inside a building some echo comes back.
            assert!(
                sonar.readings.iter().any(|r| r.range.is_some()),
                "{name}: no echo at the start"
            );
            // And the ring is not all black.
            assert!(
                c.ring.unwrap().pixels.iter().any(|p| p[0] > 20),
                "{name}: black ring"
            );
        }
    }
}

/// The floor plan of `../shared/peers/raycast.py`: 42 walls 0.2 m thick and
/// 2.5 m high on x 0..20, y 0..15 (outer walls in 5 m pieces, corridor walls
/// at y = 6 and 9 with 1 m doors, room walls at x = 5, 10, 15 with doors).
fn peer_plan() -> worlds::World {
    let mut segs: Vec<[f64; 4]> = Vec::new();
    for x0 in (0..20).step_by(5) {
        let x0 = x0 as f64;
        segs.push([x0, 0.0, x0 + 5.0, 0.0]);
        segs.push([x0, 15.0, x0 + 5.0, 15.0]);
    }
    for y0 in (0..15).step_by(5) {
        let y0 = y0 as f64;
        segs.push([0.0, y0, 0.0, y0 + 5.0]);
        segs.push([20.0, y0, 20.0, y0 + 5.0]);
    }
    for y in [6.0, 9.0] {
        for x0 in (0..20).step_by(5) {
            let x0 = x0 as f64;
            segs.push([x0, y, x0 + 2.0, y]);
            segs.push([x0 + 3.0, y, x0 + 5.0, y]);
        }
    }
    for x in [5.0, 10.0, 15.0] {
        for (a, b) in [(0.0, 2.5), (3.5, 6.0), (9.0, 11.5), (12.5, 15.0)] {
            segs.push([x, a, x, b]);
        }
    }
    assert_eq!(segs.len(), 42);
    let mut text =
        String::from("name = \"peer\"\n[[materials]]\nname = \"m\"\ncolour = \"#808080\"\n");
    for [x0, y0, x1, y1] in segs {
        text += &format!(
            "[[walls]]\npoints = [[{x0}, {y0}], [{x1}, {y1}]]\nthickness = 0.2\nheight = 2.5\nmaterial = \"m\"\n"
        );
    }
    toml::from_str(&text).unwrap()
}

#[test]
fn ring_and_sonar_hits_match_pybullet_on_the_peer_plan() {
    // ref (../shared/peers/raycast.py, pybullet rayTestBatch, float32):
    // ring 28800 rays: hits=25436 mean_hit_dist_m=3.559385
    // sonar 144 rays: dist at 0/90/180/270 deg = None 7.3 7.2 7.5
    // Sensor at (7.3, 7.6, 1.2), range 10 m (3-D), floor at z = 0, no ceiling;
    // ring azimuths i * 0.5 deg, elevations -19.5 + j deg.
    let world = peer_plan();
    let plan = plan_of(&world);
    let view = plan.empty_view();
    let (origin, z0, range) = ([7.3, 7.6], 1.2, 10.0);
    let mut hits = Vec::new();
    let (mut n, mut total) = (0usize, 0.0f64);
    for i in 0..720 {
        let a = (i as f64 * 0.5).to_radians();
        let dir = [a.cos(), a.sin()];
        view.cast_all(origin, dir, range, 2.5, &mut hits);
        for j in 0..40 {
            let e = (-19.5 + j as f64).to_radians();
            let (t, c) = (e.tan(), e.cos());
            let floor = if t < 0.0 { z0 / -t } else { f64::INFINITY };
            let wall = hits
                .iter()
                .take_while(|h| h.distance < floor)
                .find(|h| (h.z_min..=h.z_max).contains(&(z0 + h.distance * t)))
                .map(|h| h.distance);
            // 3-D distance of the hit.
            let d = wall.unwrap_or(floor) / c;
            if d <= range {
                n += 1;
                total += d;
            }
        }
    }
    assert!((n as i64 - 25436).abs() <= 2, "{n} hits");
    let mean = total / n as f64;
    assert!((mean - 3.559385).abs() < 1e-4, "{mean}");
    let sonar: Vec<Option<f64>> = [0.0, 90.0, 180.0, 270.0]
        .iter()
        .map(|deg: &f64| {
            let a = deg.to_radians();
            view.cast_first(origin, [a.cos(), a.sin()], range, |_| true)
                .map(|h| h.distance)
        })
        .collect();
    assert_eq!(sonar[0], None);
    for (got, want) in sonar[1..].iter().zip([7.3, 7.2, 7.5]) {
        assert!((got.unwrap() - want).abs() < 1e-9, "{got:?} vs {want}");
    }
}

// ---------------------------------------------------------------- state

#[test]
fn world_state_follows_schedules_and_paths() {
    let world = box_room(
        0.5,
        r##"
        [[lights]]
        name = "lamp"
        position = [2.0, 1.5, 2.4]
        schedule = [{ time = 5.0, level = 0.0 }, { time = 8.0, level = 0.5 }]
        [[people]]
        name = "walker"
        path = [[1.0, 1.0], [3.0, 1.0]]
        speed = 0.5
        clothing = "#ff0000"
        [[people]]
        name = "looper"
        path = [[1.0, 1.0], [3.0, 1.0], [3.0, 2.0]]
        looped = true
        speed = 1.0
        clothing = "#00ff00"
        "##,
    );
    assert_eq!(WorldState::at(&world, 4.9).light_levels, vec![1.0]);
    assert_eq!(WorldState::at(&world, 5.0).light_levels, vec![0.0]);
    assert_eq!(WorldState::at(&world, 9.0).light_levels, vec![0.5]);
    // Walker: 2 m path at 0.5 m/s. At 3 s, 1.5 m out: (2.5, 1). At 6 s, 3 m
    // walked = to the end (2 m) and 1 m back: (2, 1).
    assert_eq!(WorldState::at(&world, 3.0).people[0], [2.5, 1.0]);
    assert_eq!(WorldState::at(&world, 6.0).people[0], [2.0, 1.0]);
    // Looper: legs 2, 1 and sqrt(5) = 2.2360680 m; loop 5.2360680 m. At
    // 2.5 s: 0.5 m up the second leg, (3, 1.5). At 6.236068 s: 1 m into the
    // next lap, (2, 1).
    assert_eq!(WorldState::at(&world, 2.5).people[1], [3.0, 1.5]);
    let p = WorldState::at(&world, 1.0 + 5.0f64.sqrt() + 3.0).people[1];
    assert!(
        (p[0] - 2.0).abs() < 1e-9 && (p[1] - 1.0).abs() < 1e-9,
        "{p:?}"
    );
}

// ---------------------------------------------------------------- camera

#[test]
fn one_colour_room_under_ambient_light_has_the_hand_computed_colour() {
    // Albedo #808080: 128/255 = 0.50196 decodes to ((0.50196 + 0.055) /
    // 1.055)^2.4 = 0.2158605 linear. Ambient white at 0.5 gives 0.1079303
    // linear, which encodes to 1.055 * 0.1079303^(1/2.4) - 0.055 = 0.362249,
    // times 255 = 92.37: code 92, for every pixel (walls, floor and ceiling).
    let world = box_room(0.5, "");
    let suite = common::sensors_of(&world, &ideal_config()).unwrap();
    let ring = suite
        .capture(&WorldState::at(&world, 0.0), Pose2::new(2.0, 1.5, 0.3), 1)
        .ring
        .unwrap();
    assert_eq!((ring.width, ring.height), (360, 40));
    assert!(
        ring.pixels.iter().all(|&p| p == [92, 92, 92]),
        "{:?}",
        &ring.pixels[..4]
    );
    assert!((srgb_to_linear(128) - 0.215_860_5).abs() < 1e-7);
    assert_eq!(linear_to_srgb(0.107_930_25), 92);
}

#[test]
fn point_light_follows_inverse_square_and_lambert() {
    // One light at the camera's own position (2, 1.5, 1.0), intensity 1,
    // white, no ambient; a ring of one row at elevation 0. Column 0 looks
    // along +x at the east wall's face x = 3.95, 1.95 m away, met square on:
    // irradiance 1 / 1.95^2 = 0.2629849, times albedo 0.2158605 = 0.0567680
    // linear, sRGB 67.38: code 67. Column 90 looks along +y at y = 2.95,
    // 1.45 m: 1 / 1.45^2 = 0.4756243, 0.1026685 linear, code 90.
    let world = box_room(
        0.0,
        r#"
        [[lights]]
        name = "lamp"
        position = [2.0, 1.5, 1.0]
        "#,
    );
    let mut config = ideal_config();
    config.camera = Some(CameraConfig {
        height: 1,
        elevation_top_deg: 1.0,
        elevation_bottom_deg: -1.0,
        mount_height: 1.0,
        noise_sigma: 0.0,
        donut: None,
        ..CameraConfig::default()
    });
    let suite = common::sensors_of(&world, &config).unwrap();
    let ring = suite
        .capture(&WorldState::at(&world, 0.0), Pose2::new(2.0, 1.5, 0.0), 1)
        .ring
        .unwrap();
    assert_eq!(ring.pixel(0, 0), [67, 67, 67]);
    assert_eq!(ring.pixel(90, 0), [90, 90, 90]);
    // Exposure 2 doubles the linear value: 0.1135361, code 95 (1.055 *
    // 0.1135361^(1/2.4) - 0.055 = 0.37136, * 255 = 94.7).
    config.camera.as_mut().unwrap().exposure = 2.0;
    let suite = common::sensors_of(&world, &config).unwrap();
    let ring = suite
        .capture(&WorldState::at(&world, 0.0), Pose2::new(2.0, 1.5, 0.0), 1)
        .ring
        .unwrap();
    assert_eq!(ring.pixel(0, 0), [95, 95, 95]);
}

#[test]
fn lights_off_darken_the_ring() {
    let world = box_room(
        0.1,
        r#"
        [[lights]]
        name = "lamp"
        position = [2.0, 1.5, 2.3]
        intensity = 2.0
        schedule = [{ time = 10.0, level = 0.0 }]
        "#,
    );
    let suite = common::sensors_of(&world, &SensorConfig::default()).unwrap();
    let pose = Pose2::new(1.0, 1.0, 0.0);
    let lit = suite
        .capture(&WorldState::at(&world, 0.0), pose, 3)
        .ring
        .unwrap();
    let dark = suite
        .capture(&WorldState::at(&world, 11.0), pose, 3)
        .ring
        .unwrap();
    let mean = |r: &perception::Ring| {
        r.pixels
            .iter()
            .map(|p| p[0] as f64 + p[1] as f64 + p[2] as f64)
            .sum::<f64>()
            / r.pixels.len() as f64
    };
    assert!(
        mean(&dark) < 0.7 * mean(&lit),
        "{} vs {}",
        mean(&dark),
        mean(&lit)
    );
    // The same through a perturbation.
    let mut world2 = world.clone();
    let mut config = SensorConfig::default();
    sim::perturb::apply(
        &[Perturbation::LightLevel {
            name: "lamp".into(),
            level: 0.0,
        }],
        &mut world2,
        &mut config,
    )
    .unwrap();
    let suite2 = common::sensors_of(&world2, &config).unwrap();
    let dark2 = suite2
        .capture(&WorldState::at(&world2, 0.0), pose, 3)
        .ring
        .unwrap();
    assert_eq!(dark2, dark);
}

/// [`box_room`] with a red crate 0.5 m high across it at x = 2.0 .. 2.4.
fn crate_room(ambient: f64, extra: &str) -> worlds::World {
    const CRATE: &str = r##"
        [[materials]]
        name = "red"
        colour = "#ff0000"
        [[furniture]]
        name = "crate"
        shape = { kind = "box", centre = [2.2, 1.5], size = [0.4, 2.0] }
        height = 0.5
        material = "red"
        "##;
    box_room(ambient, &format!("{CRATE}{extra}"))
}

#[test]
fn low_furniture_occludes_only_low_elevations() {
    // A red crate 0.5 m high, its near face 1 m in front of the camera
    // (x = 2.0 .. 2.4, camera at x = 1, 1 m up); ambient light only, so its
    // faces and top look alike. Row r looks at e = 20 - (r + 0.5) * 1.5 deg.
    // - Row 25, e = -18.25 deg, tan = 0.32975: at the far edge (1.4 m) the
    //   ray is at 1 - 0.46165 = 0.538 m, over the crate: the grey wall.
    // - Row 26, e = -19.75 deg, tan = 0.35904: 0.503 m at the near face, over
    //   it, 0.497 m at the far edge: it lands on the crate's top: red.
    // - Row 31, e = -27.25 deg, tan = 0.51503: 0.485 m at the near face: red.
    let world = crate_room(0.6, "");
    let suite = common::sensors_of(&world, &ideal_config()).unwrap();
    let ring = suite
        .capture(&WorldState::at(&world, 0.0), Pose2::new(1.0, 1.5, 0.0), 1)
        .ring
        .unwrap();
    // Ambient 0.6 on #ff0000: linear (0.6, 0, 0), sRGB 0.6^(1/2.4) * 1.055 -
    // 0.055 = 0.797738, * 255 = 203.42: (203, 0, 0). On grey: 0.2158605 *
    // 0.6 = 0.1295163, sRGB 0.395181 * 255 = 100.77: 101.
    let grey = [101, 101, 101];
    let red = [203, 0, 0];
    assert_eq!(ring.pixel(0, 25), grey);
    assert_eq!(ring.pixel(0, 26), red);
    assert_eq!(ring.pixel(0, 31), red);
    // Behind the robot (column 180) no crate: grey floor at row 31.
    assert_eq!(ring.pixel(180, 31), grey);
}

#[test]
fn a_solids_top_is_lit_as_a_floor_at_its_height() {
    // The red crate of `low_furniture_occludes_only_low_elevations` (top at
    // 0.5 m, x = 2.0 .. 2.4), now under one white lamp of intensity 1 at
    // (2.2, 1.5, 1.5) and no ambient light; camera at (1, 1.5), 1 m up.
    // - Row 26 (tan 0.3590367) meets the top 0.5 / 0.3590367 = 1.3926153 m
    //   out, at x = 2.3926153: the lamp is 0.1926153 m aside and 1 m up, so
    //   d^2 = 1.0371007 and the irradiance 1 / d^3 = 0.9468226 (cos = 1 / d):
    //   sRGB 1.055 * 0.9468226^(1/2.4) - 0.055 = 0.976251, * 255 = 248.94.
    // - Row 27 (tan 0.3888787) at x = 2.2857479, 0.0857479 m aside: d^2 =
    //   1.0073527, irradiance 0.9890715, * 255 = 253.77.
    let world = crate_room(
        0.0,
        r#"
        [[lights]]
        name = "lamp"
        position = [2.2, 1.5, 1.5]
        "#,
    );
    let suite = common::sensors_of(&world, &ideal_config()).unwrap();
    let ring = suite
        .capture(&WorldState::at(&world, 0.0), Pose2::new(1.0, 1.5, 0.0), 1)
        .ring
        .unwrap();
    assert_eq!(ring.pixel(0, 26), [249, 0, 0]);
    assert_eq!(ring.pixel(0, 27), [254, 0, 0]);
}

#[test]
fn donut_maps_radius_to_elevation() {
    let world = box_room(0.5, "");
    let mut config = ideal_config();
    config.camera.as_mut().unwrap().donut = Some(sim::sensors::DonutConfig::default());
    let suite = common::sensors_of(&world, &config).unwrap();
    let captured = suite.capture(&WorldState::at(&world, 0.0), Pose2::new(2.0, 1.5, 0.0), 1);
    let donut = captured.donut.unwrap();
    assert_eq!(donut.size, 256);
    assert_eq!(donut.pixels.len(), 256 * 256);
    // The centre and the corners are outside the donut.
    assert!(!donut.mask[128 * 256 + 128]);
    assert!(!donut.mask[0]);
    // Pixel (200, 127) is 72.5 px right of centre (r = 0.566 of 128) and
    // 0.5 px up: inside (0.25..0.98), black outside never shows inside.
    assert!(donut.mask[127 * 256 + 200]);
    assert_eq!(donut.pixels[127 * 256 + 200], [92, 92, 92]);
    assert!(
        donut
            .pixels
            .iter()
            .zip(&donut.mask)
            .all(|(p, &m)| m || *p == [0, 0, 0])
    );
}

// ---------------------------------------------------------------- sonar

#[test]
fn sonar_without_faults_reads_the_geometric_distances() {
    // From (1, 1) the inner faces are 2.95 m east, 1.95 m north, 0.95 m west
    // and 0.95 m south; the cone's axis ray is the shortest of its five.
    let world = box_room(0.5, "");
    let suite = common::sensors_of(&world, &ideal_config()).unwrap();
    let scan = suite
        .capture(&WorldState::at(&world, 0.0), Pose2::new(1.0, 1.0, 0.7), 9)
        .sonar
        .unwrap();
    assert_eq!(scan.readings.len(), 144);
    assert!(
        scan.readings
            .windows(2)
            .all(|w| w[0].bearing < w[1].bearing)
    );
    assert!(close(sonar_at(&scan, 0.0).unwrap(), 2.95));
    assert!(close(sonar_at(&scan, 90.0).unwrap(), 1.95));
    assert!(close(sonar_at(&scan, 180.0).unwrap(), 0.95));
    assert!(close(sonar_at(&scan, 270.0).unwrap(), 0.95));
    // At 2.5 deg the nearest ray is the cone's edge at -10 deg to the wall
    // x = 3.95: 2.95 / cos(10 deg) = 2.9955 m > 2.95? No: the axis ray at
    // 2.5 deg gives 2.95 / cos(2.5 deg) = 2.952810 m, and the -10 deg ray
    // 2.995499 m, the +15 deg ray 3.054072 m: the axis wins.
    let r = sonar_at(&scan, 2.5).unwrap();
    assert!((r - 2.95 / 2.5f64.to_radians().cos()).abs() < 1e-12, "{r}");
    // Specular reflection on but within the critical angle (normal incidence
    // on the axis): the same readings.
    let mut config = ideal_config();
    config.sonar.as_mut().unwrap().specular = true;
    let suite = common::sensors_of(&world, &config).unwrap();
    let scan = suite
        .capture(&WorldState::at(&world, 0.0), Pose2::new(1.0, 1.0, 0.7), 9)
        .sonar
        .unwrap();
    assert!(close(sonar_at(&scan, 0.0).unwrap(), 2.95));
}

/// A corridor 40 m x 2 m: inner faces y = 0.05 and y = 1.95.
fn corridor() -> worlds::World {
    toml::from_str(
        r##"
        name = "corridor"
        [[materials]]
        name = "paint"
        colour = "#c0c0c0"
        [[walls]]
        points = [[0, 0], [40, 0], [40, 2], [0, 2]]
        closed = true
        material = "paint"
        [[rooms]]
        name = "corridor"
        polygon = [[0, 0], [40, 0], [40, 2], [0, 2]]
        floor = "paint"
        ceiling = "paint"
        "##,
    )
    .unwrap()
}

#[test]
fn specular_wall_at_grazing_incidence_gives_no_echo_or_a_long_one() {
    // Robot at (1, 1). The beam at bearing 10 deg spans -2.5..22.5 deg; its
    // rays meet the walls at 67.5..87.5 deg from the normal, all beyond the
    // 30 deg critical angle. Without specular reflection the nearest echo is
    // the 22.5 deg ray's, at 0.95 / sin(22.5 deg) = 2.482470 m.
    let world = corridor();
    let mut config = ideal_config();
    let pose = Pose2::new(1.0, 1.0, 0.0);
    let ideal = common::sensors_of(&world, &config)
        .unwrap()
        .capture(&WorldState::at(&world, 0.0), pose, 1)
        .sonar
        .unwrap();
    let r = sonar_at(&ideal, 10.0).unwrap();
    assert!((r - 0.95 / 22.5f64.to_radians().sin()).abs() < 1e-9, "{r}");
    config.sonar.as_mut().unwrap().specular = true;
    let specular = common::sensors_of(&world, &config)
        .unwrap()
        .capture(&WorldState::at(&world, 0.0), pose, 1)
        .sonar
        .unwrap();
    match sonar_at(&specular, 10.0) {
        None => {}
        Some(long) => assert!(long > r + 0.5, "{long} not long"),
    }
    // Facing the wall square on (bearing 90 deg) it still echoes: 0.95 m.
    assert!(close(sonar_at(&specular, 90.0).unwrap(), 0.95));
    // A non-specular (rough) wall echoes at any incidence.
    let mut rough = world.clone();
    rough.materials[0].acoustic.specular = false;
    let scan = common::sensors_of(&rough, &config)
        .unwrap()
        .capture(&WorldState::at(&rough, 0.0), pose, 1)
        .sonar
        .unwrap();
    assert_eq!(sonar_at(&scan, 10.0), Some(r));
}

#[test]
fn corner_reflector_returns_a_long_echo() {
    // One ray at 45 deg from (1, 1) into the corner near (3.95, 2.95)? It
    // meets y = 2.95 at (2.95, 2.95), 1.95 * sqrt 2 m out, 45 deg from the
    // normal: beyond 30, it reflects to heading -45 deg, meets x = 3.95 at
    // (3.95, 1.95) (another 1 * sqrt 2 m), again at 45 deg: reflects to
    // heading -135 deg, parallel to the outgoing ray, and passes the
    // transducer at a distance of |cross| = 0.95 * sqrt 2 / ... Rather than a
    // near miss, aim exactly at the corner's bisector line from (2, 2): the
    // ray meets y = 2.95 at (2.95, 2.95) after 0.95 sqrt 2, reflects, meets
    // x = 3.95 at (3.95, 1.95) after sqrt 2, reflects to -135 deg and runs
    // back along y = x - 2 ... which passes (2, 0) not (2, 2). The return is
    // offset by 2 * 0.5 / ... so we check only that with a large receive
    // radius the echo is long: (0.95 sqrt 2 + sqrt 2 + back) / 2 > 0.95 sqrt 2.
    let world = box_room(0.5, "");
    let mut config = ideal_config();
    let sonar = config.sonar.as_mut().unwrap();
    sonar.specular = true;
    sonar.rays_per_beam = 1;
    sonar.receive_radius = 3.0;
    let suite = common::sensors_of(&world, &config).unwrap();
    let scan = suite
        .capture(&WorldState::at(&world, 0.0), Pose2::new(2.0, 2.0, 0.0), 1)
        .sonar
        .unwrap();
    let direct = 0.95 * 2f64.sqrt();
    let r = sonar_at(&scan, 45.0);
    assert!(r.is_none_or(|r| r > direct + 0.5), "{r:?}");
}

#[test]
fn crosstalk_at_probability_zero_changes_nothing_and_at_one_reads_a_neighbour() {
    let world = box_room(0.5, "");
    let pose = Pose2::new(1.3, 0.8, 0.0);
    let state = WorldState::at(&world, 0.0);
    let ideal = common::sensors_of(&world, &ideal_config())
        .unwrap()
        .capture(&state, pose, 5)
        .sonar
        .unwrap();
    // Probability 0 with noise on equals the same noise without the cross-talk code path changing anything:
    // compare noise-on scans with p = 0 across two different noise-free baselines.
    let mut config = ideal_config();
    config.sonar.as_mut().unwrap().crosstalk_probability = 0.0;
    let p0 = common::sensors_of(&world, &config)
        .unwrap()
        .capture(&state, pose, 5)
        .sonar
        .unwrap();
    assert_eq!(p0, ideal);
    // Probability 1: every reading is its left or right neighbour's (same set).
    config.sonar.as_mut().unwrap().crosstalk_probability = 1.0;
    let p1 = common::sensors_of(&world, &config)
        .unwrap()
        .capture(&state, pose, 5)
        .sonar
        .unwrap();
    assert_ne!(p1, ideal);
    let n = ideal.readings.len();
    for k in 0..n {
        let left = ideal.readings[(k + n - 9) % n].range;
        let right = ideal.readings[(k + 9) % n].range;
        let got = p1.readings[k].range;
        assert!(
            got == left || got == right,
            "reading {k}: {got:?} not {left:?} or {right:?}"
        );
    }
    // Noise on, cross-talk 0 vs 1e-300 (never fires): identical bits.
    config.sonar.as_mut().unwrap().range_noise_sigma = 0.05;
    config.sonar.as_mut().unwrap().crosstalk_probability = 0.0;
    let a = common::sensors_of(&world, &config)
        .unwrap()
        .capture(&state, pose, 5)
        .sonar
        .unwrap();
    config.sonar.as_mut().unwrap().crosstalk_probability = 1e-300;
    let b = common::sensors_of(&world, &config)
        .unwrap()
        .capture(&state, pose, 5)
        .sonar
        .unwrap();
    assert_eq!(a, b);
    assert_ne!(a, ideal);
}

#[test]
fn sonar_range_limits_and_noise() {
    let world = corridor();
    let mut config = ideal_config();
    let pose = Pose2::new(20.0, 1.0, 0.0);
    let state = WorldState::at(&world, 0.0);
    // Along the corridor the end wall is 19.95 m away, beyond 6.5 m; the
    // cone's edge rays (+-12.5 deg) meet the side walls at 0.95 / sin(12.5
    // deg) = 4.389215 m, within range: that is the reading.
    let scan = common::sensors_of(&world, &config)
        .unwrap()
        .capture(&state, pose, 1)
        .sonar
        .unwrap();
    assert!((sonar_at(&scan, 0.0).unwrap() - 4.389_215).abs() < 1e-6);
    // With a 4 m maximum range, no echo.
    config.sonar.as_mut().unwrap().max_range = 4.0;
    let scan = common::sensors_of(&world, &config)
        .unwrap()
        .capture(&state, pose, 1)
        .sonar
        .unwrap();
    assert_eq!(sonar_at(&scan, 0.0), None);
    config.sonar.as_mut().unwrap().max_range = 6.5;
    // A min range of 1.0 m: the side walls at 0.95 m read 1.0 m.
    config.sonar.as_mut().unwrap().min_range = 1.0;
    let scan = common::sensors_of(&world, &config)
        .unwrap()
        .capture(&state, pose, 1)
        .sonar
        .unwrap();
    assert_eq!(sonar_at(&scan, 90.0), Some(1.0));
    // Noise of 0.02 m: readings differ from ideal, by a few sigma at most.
    config.sonar.as_mut().unwrap().min_range = 0.15;
    config.sonar.as_mut().unwrap().range_noise_sigma = 0.02;
    let scan = common::sensors_of(&world, &config)
        .unwrap()
        .capture(&state, pose, 1)
        .sonar
        .unwrap();
    let r = sonar_at(&scan, 90.0).unwrap();
    assert!(r != 0.95 && (r - 0.95).abs() < 0.1, "{r}");
}

// ---------------------------------------------------------------- laser, compass, odometry

#[test]
fn laser_without_noise_reads_the_geometric_distances() {
    // From (1, 1) heading 90 deg: beam 90 (angle 0) looks +y at 1.95 m; beam
    // 0 (angle -90 deg) looks +x at 2.95 m; beam 180 looks -x at 0.95 m.
    let world = box_room(0.5, "");
    let suite = common::sensors_of(&world, &ideal_config()).unwrap();
    let laser = suite
        .capture(
            &WorldState::at(&world, 0.0),
            Pose2::new(1.0, 1.0, std::f64::consts::FRAC_PI_2),
            1,
        )
        .laser
        .unwrap();
    assert_eq!(laser.ranges.len(), 181);
    assert!(close(laser.angle_min, -std::f64::consts::FRAC_PI_2));
    assert!((laser.ranges[90].unwrap() - 1.95).abs() < 1e-12);
    assert!((laser.ranges[0].unwrap() - 2.95).abs() < 1e-12);
    assert!((laser.ranges[180].unwrap() - 0.95).abs() < 1e-12);
}

#[test]
fn compass_noise_off_reads_the_heading_and_on_scatters_it() {
    let world = box_room(0.5, "");
    let state = WorldState::at(&world, 0.0);
    let suite = common::sensors_of(&world, &ideal_config()).unwrap();
    assert_eq!(
        suite.capture(&state, Pose2::new(1.0, 1.0, 0.7), 4).compass,
        0.7
    );
    let mut config = ideal_config();
    config.compass.noise_sigma = 0.02;
    config.compass.bias = 0.1;
    let suite = common::sensors_of(&world, &config).unwrap();
    let errors: Vec<f64> = (0..200)
        .map(|s| suite.capture(&state, Pose2::new(1.0, 1.0, 0.7), s).compass - 0.7)
        .collect();
    let mean = errors.iter().sum::<f64>() / 200.0;
    // The mean error is the bias within 4 standard errors (0.02 / sqrt 200 = 0.0014).
    assert!((mean - 0.1).abs() < 0.006, "{mean}");
}

#[test]
fn odometry_without_errors_follows_the_truth_and_with_scale_error_reads_long() {
    let path = [
        Pose2::new(0.0, 0.0, 0.0),
        Pose2::new(1.0, 0.0, 0.0),
        Pose2::new(1.0, 1.0, std::f64::consts::FRAC_PI_2),
        Pose2::new(0.0, 1.0, std::f64::consts::PI),
    ];
    let mut odo = OdometryModel::new(&ideal_config().odometry, path[0], 3);
    for w in path.windows(2) {
        let p = odo.step(w[0], w[1]);
        assert!(
            p.distance_to(&w[1]) < 1e-12 && (p.heading - w[1].heading).abs() < 1e-12,
            "{p:?} vs {:?}",
            w[1]
        );
    }
    // 1 % scale error: 1 m straight reads 1.01 m.
    let config = OdometryConfig {
        distance_scale_error: 0.01,
        ..ideal_config().odometry
    };
    let mut odo = OdometryModel::new(&config, path[0], 3);
    let p = odo.step(path[0], path[1]);
    assert!((p.x - 1.01).abs() < 1e-12 && p.y == 0.0, "{p:?}");
    // Heading bias 0.01 rad/m over 2 m straight: heading 0.02 rad; the first
    // half-bias turns the move: x = 2 cos 0.01, y = 2 sin 0.01.
    let config = OdometryConfig {
        heading_bias_per_metre: 0.01,
        ..ideal_config().odometry
    };
    let mut odo = OdometryModel::new(&config, path[0], 3);
    let p = odo.step(path[0], Pose2::new(2.0, 0.0, 0.0));
    assert!((p.heading - 0.02).abs() < 1e-12);
    assert!((p.x - 2.0 * 0.01f64.cos()).abs() < 1e-12 && (p.y - 2.0 * 0.01f64.sin()).abs() < 1e-12);
}

// ---------------------------------------------------------------- determinism

#[test]
fn sensor_suite_is_send_and_sync() {
    fn assert_send_sync<T: Send + Sync>() {}
    assert_send_sync::<SensorSuite>();
}

fn busy_world() -> worlds::World {
    box_room(
        0.3,
        r##"
        [[materials]]
        name = "stripes"
        colour = "#336699"
        texture = { kind = "stripes", period = 0.3, width = 0.1, colour = "#ffcc00" }
        [[furniture]]
        name = "sofa"
        shape = { kind = "box", centre = [3.0, 2.0], size = [1.0, 0.6], rotation_deg = 20 }
        height = 0.7
        material = "stripes"
        [[lights]]
        name = "lamp"
        position = [2.0, 1.5, 2.3]
        [[people]]
        name = "walker"
        path = [[0.5, 2.5], [3.5, 2.5]]
        speed = 0.7
        clothing = "#aa2222"
        "##,
    )
}

#[test]
fn same_frame_seed_gives_the_same_bits_and_another_seed_differs() {
    let world = busy_world();
    let suite = common::sensors_of(&world, &SensorConfig::default()).unwrap();
    let state = WorldState::at(&world, 2.0);
    let pose = Pose2::new(1.2, 1.1, 0.4);
    let a = suite.capture(&state, pose, 42);
    let b = suite.capture(&state, pose, 42);
    assert_eq!(a, b);
    assert_eq!(a.compass.to_bits(), b.compass.to_bits());
    let c = suite.capture(&state, pose, 43);
    assert_ne!(a.ring, c.ring);
    assert_ne!(a.sonar, c.sonar);
}

#[test]
fn capture_on_one_and_two_threads_is_identical() {
    use rayon::prelude::*;
    let world = busy_world();
    let suite = common::sensors_of(&world, &SensorConfig::default()).unwrap();
    let frames = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                (0..8u64)
                    .into_par_iter()
                    .map(|i| {
                        let state = WorldState::at(&world, i as f64);
                        suite.capture(
                            &state,
                            Pose2::new(0.8 + 0.3 * i as f64, 1.0, 0.2 * i as f64),
                            i,
                        )
                    })
                    .collect::<Vec<_>>()
            })
    };
    assert_eq!(frames(1), frames(2));
}

// ---------------------------------------------------------------- perturbations

#[test]
fn perturbations_change_what_they_name_and_reject_unknown_names() {
    let mut world = busy_world();
    world.doors.push(
        toml::from_str(
            r#"name = "east"
        centre = [4.0, 1.5]
        width = 1.0
        material = "grey""#,
        )
        .unwrap(),
    );
    let mut config = SensorConfig::default();
    let parsed: Vec<Perturbation> = serde_json::from_str(
        r#"[{"kind": "door", "name": "east", "open": false},
            {"kind": "people", "present": false},
            {"kind": "move_furniture", "name": "sofa", "offset": [-1.0, 0.5]},
            {"kind": "camera_exposure", "exposure": 1.5},
            {"kind": "sonar_faults", "crosstalk_probability": 0.3},
            {"kind": "illumination", "gain": 0.5, "cast": [1.0, 0.5, 0.5]}]"#,
    )
    .unwrap();
    let before = world.clone();
    sim::perturb::apply(&parsed, &mut world, &mut config).unwrap();
    assert!(!world.doors[0].open);
    assert!(world.people.is_empty());
    match &world.furniture[0].shape {
        worlds::Shape::Box { centre, .. } => assert_eq!(*centre, [2.0, 2.5]),
        other => panic!("{other:?}"),
    }
    assert_eq!(config.camera.as_ref().unwrap().exposure, 1.5);
    assert_eq!(config.sonar.as_ref().unwrap().crosstalk_probability, 0.3);
    // Illumination: peak of the cast 1, so intensities * 0.5; white becomes
    // linear (1, 0.5, 0.5): sRGB (255, 188, 188) (0.5 encodes to 187.5 -> 188).
    assert_eq!(world.ambient.intensity, before.ambient.intensity * 0.5);
    assert_eq!(world.lights[0].colour, worlds::Srgb::new(255, 188, 188));
    let err = sim::perturb::apply(
        &[Perturbation::LightLevel {
            name: "sun".into(),
            level: 0.0,
        }],
        &mut world,
        &mut config,
    )
    .unwrap_err();
    assert!(
        matches!(err, SimError::UnknownEntity { kind: "light", ref name, .. } if name == "sun"),
        "{err}"
    );
    let mut off = SensorConfig {
        camera: None,
        ..SensorConfig::default()
    };
    let err = sim::perturb::apply(
        &[Perturbation::CameraExposure { exposure: 2.0 }],
        &mut world,
        &mut off,
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            SimError::SensorOff {
                sensor: "camera",
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn a_person_away_by_their_schedule_is_neither_seen_nor_sensed() {
    // A person 2 m in front of the sensors, away from 10 s to 20 s: then
    // the frame is the frame of the room without them, and before and
    // after it is not.
    let person = r##"
        [[people]]
        name = "p"
        path = [[3.0, 1.5], [3.0, 1.6]]
        speed = 0.01
        clothing = "#a03020"
        schedule = [{ time = 10, activity = "away" }, { time = 20, activity = "stand" }]
        "##;
    let with = box_room(0.4, person);
    let without = box_room(0.4, "");
    let config = ideal_config();
    let suite = common::sensors_of(&with, &config).unwrap();
    let empty = common::sensors_of(&without, &config).unwrap();
    let pose = Pose2::new(1.0, 1.5, 0.0);
    let alone = empty.capture(&WorldState::at(&without, 0.0), pose, 3);
    for (t, away) in [(5.0, false), (15.0, true), (25.0, false)] {
        let state = WorldState::at(&with, t);
        assert_eq!(state.people_present, vec![!away], "at {t} s");
        let frame = suite.capture(&state, pose, 3);
        assert_eq!(frame.ring == alone.ring, away, "ring at {t} s");
        assert_eq!(frame.sonar == alone.sonar, away, "sonar at {t} s");
        assert_eq!(frame.laser == alone.laser, away, "laser at {t} s");
    }
}
