//! The robot in small hand-made worlds: it stays inside, keeps its distance
//! from the wall, closes its laps, and fails loudly when stuck or lost.

mod common;

use common::{box_room, drive_only, l_corridor, two_rooms, wall_distance};
use sim::record::{point_in_polygon, room_at};
use sim::robot::LapVariation;
use sim::{SimError, simulate};
use worlds::{Route, World};

/// Frames away from corners (more than 1.5 m from every room corner) keep
/// the wall distance: 0.6 m from the surface = 0.65 m from the centre line
/// of a 0.1 m wall, within 5 cm.
fn check_distance(world: &World, rec: &sim::Recording) {
    let corners: Vec<[f64; 2]> = world.walls.iter().flat_map(|w| w.points.clone()).collect();
    let mut checked = 0;
    for f in &rec.frames {
        let p = [f.truth.pose.x, f.truth.pose.y];
        if corners
            .iter()
            .any(|c| (c[0] - p[0]).hypot(c[1] - p[1]) < 1.5)
        {
            continue;
        }
        let d = wall_distance(world, p);
        assert!(
            (d - 0.65).abs() < 0.05,
            "frame at {p:?} is {d} m from the wall centre line"
        );
        checked += 1;
    }
    assert!(checked >= 5, "only {checked} frames away from corners");
}

fn check_inside(world: &World, rec: &sim::Recording) {
    for f in &rec.frames {
        let p = [f.truth.pose.x, f.truth.pose.y];
        assert!(
            world.rooms.iter().any(|r| point_in_polygon(p, &r.polygon)),
            "frame at {p:?} is outside every room"
        );
        // Never closer to a wall's centre line than the body's radius plus
        // half its thickness (doorways, where the line is cut, excepted).
        if world
            .doors
            .iter()
            .any(|d| (d.centre[0] - p[0]).hypot(d.centre[1] - p[1]) < d.width)
        {
            continue;
        }
        assert!(
            wall_distance(world, p) > 0.27 + 0.05 - 0.01,
            "frame at {p:?} is inside a wall"
        );
    }
}

#[test]
fn box_room_lap_closes_and_keeps_distance() {
    let world = box_room();
    // The exact motion: this checks the controller.
    let mut config = drive_only(1);
    config.robot.variation = LapVariation::none();
    let rec = simulate(&world, &config, &|_| {}).unwrap();
    check_inside(&world, &rec);
    check_distance(&world, &rec);
    // Lap: the 4.7 x 2.7 m rectangle of centres 0.65 m from the wall lines
    // (0.6 m from the surfaces) is 14.8 m round; turning in place at the
    // inner corners cuts nothing, so ~29-30 stops of 0.5 m plus the start.
    let last = rec.frames.last().unwrap();
    assert!(
        (13.5..16.0).contains(&last.truth.travelled),
        "lap of {} m",
        last.truth.travelled
    );
    assert!(
        (28..=33).contains(&rec.frames.len()),
        "{} frames",
        rec.frames.len()
    );
    // The lap closes near the start.
    let first = rec.frames[0].truth.pose;
    assert!(last.truth.pose.distance_to(&first) < 0.75);
}

#[test]
fn l_corridor_turns_both_kinds_of_corner() {
    let world = l_corridor();
    let mut config = drive_only(2);
    config.laps = Some(2);
    config.robot.variation = LapVariation::none();
    let rec = simulate(&world, &config, &|_| {}).unwrap();
    check_inside(&world, &rec);
    check_distance(&world, &rec);
    // Both arms are visited on each lap.
    for lap in 0..2 {
        for room in ["south", "west"] {
            assert!(
                rec.extras
                    .iter()
                    .any(|e| e.lap == lap && e.room.as_deref() == Some(room)),
                "lap {lap} never reaches {room}"
            );
        }
    }
    // Two laps of the same loop are the same length within a stop.
    let end_of = |lap: u32| {
        rec.frames
            .iter()
            .zip(&rec.extras)
            .filter(|(_, e)| e.lap == lap)
            .map(|(f, _)| f.truth.travelled)
            .fold(0.0, f64::max)
    };
    let (l1, l2) = (end_of(0), end_of(1) - end_of(0));
    assert!((l1 - l2).abs() < 1.0, "laps of {l1} and {l2} m");
}

#[test]
fn doorway_leads_into_the_next_room_and_back() {
    let world = two_rooms();
    let rec = simulate(&world, &drive_only(3), &|_| {}).unwrap();
    check_inside(&world, &rec);
    let rooms: Vec<Option<usize>> = rec
        .frames
        .iter()
        .map(|f| room_at(&world, [f.truth.pose.x, f.truth.pose.y]))
        .collect();
    assert!(rooms.contains(&Some(0)) && rooms.contains(&Some(1)));
    // It ends back in room a, where it started.
    assert_eq!(*rooms.last().unwrap(), Some(0));
    assert_eq!(rec.locations.adjacency, vec![(0, 1)]);
}

#[test]
fn a_waypoint_through_a_wall_is_reported_stuck_with_where_and_when() {
    let mut world = box_room();
    // From inside the room to a point beyond the east wall (x = 6).
    world.routes = vec![Route::Waypoints {
        name: "through".into(),
        points: vec![[3.0, 2.0], [8.0, 2.0]],
        laps: 1,
    }];
    match simulate(&world, &drive_only(4), &|_| {}) {
        Err(SimError::RobotStuck { x, time, .. }) => {
            // Stopped by the wall: centre within a radius (0.27) of the inner surface at 5.95.
            assert!((x - 5.68).abs() < 0.05, "stuck at x = {x}");
            assert!(time >= 20.0, "time {time}");
        }
        other => panic!("expected RobotStuck, got {other:?}"),
    }
}

#[test]
fn a_route_with_nothing_to_follow_is_refused_before_driving() {
    let mut world = box_room();
    world.walls.clear();
    let err = simulate(&world, &drive_only(5), &|_| {}).unwrap_err();
    assert!(matches!(err, SimError::RouteNotTraceable { .. }), "{err}");
    // Validation refuses it too, naming the route and the side.
    let validation: Vec<String> = world
        .validation_errors()
        .iter()
        .map(|e| e.to_string())
        .collect();
    assert!(
        validation
            .iter()
            .any(|e| e.contains("route \"round\"") && e.contains("on the right")),
        "{validation:#?}"
    );
}

#[test]
fn a_run_past_its_budget_says_the_budget_in_time_and_steps() {
    let mut world = box_room();
    // From inside the room to a point beyond the east wall (x = 6): the
    // robot presses on the wall. With a stuck window longer than the
    // budget, the budget ends the run. The lap is planned at 2 x 5 = 10 m;
    // at most 10 x 1.2 + 2 = 14 m; at 0.4 m/s twice over that is 70 s,
    // plus a pause of 1 s at each of 14 / 0.5 + 1 + 1 = 30 stops, plus a
    // minute: 160 s, 3200 steps of 0.05 s.
    world.routes = vec![Route::Waypoints {
        name: "through".into(),
        points: vec![[3.0, 2.0], [8.0, 2.0]],
        laps: 1,
    }];
    let mut config = drive_only(4);
    config.robot.stuck_window = 300.0;
    let err = simulate(&world, &config, &|_| {}).unwrap_err();
    match &err {
        SimError::RunTooLong {
            budget,
            steps,
            laps_done: 0,
            ..
        } => {
            assert!((budget - 160.0).abs() < 1e-9, "{budget}");
            assert_eq!(*steps, 3200);
        }
        other => panic!("{other}"),
    }
    let message = err.to_string();
    assert!(
        message.contains("160 s") && message.contains("3200 steps"),
        "{message}"
    );
}

#[test]
fn waypoints_drive_the_closed_polygon() {
    let mut world = box_room();
    world.routes = vec![Route::Waypoints {
        name: "square".into(),
        points: vec![[1.0, 1.0], [5.0, 1.0], [5.0, 3.0], [1.0, 3.0]],
        laps: 1,
    }];
    let rec = simulate(&world, &drive_only(6), &|_| {}).unwrap();
    // 12 m round; within the 0.15 m tolerance at each of 4 waypoints.
    let travelled = rec.frames.last().unwrap().truth.travelled;
    assert!((11.0..12.5).contains(&travelled), "{travelled} m");
    assert!(
        (22..=25).contains(&rec.frames.len()),
        "{} frames",
        rec.frames.len()
    );
}

#[test]
fn unknown_route_is_named() {
    let world = box_room();
    let mut config = drive_only(0);
    config.route = Some("nowhere".into());
    let err = simulate(&world, &config, &|_| {}).unwrap_err();
    assert!(
        err.to_string().contains("nowhere") && err.to_string().contains("round"),
        "{err}"
    );
}

/// Every file under `dir`, relative path and bytes, sorted.
fn folder_bytes(dir: &std::path::Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else {
                let rel = path
                    .strip_prefix(dir)
                    .unwrap()
                    .to_string_lossy()
                    .into_owned();
                out.push((rel, std::fs::read(&path).unwrap()));
            }
        }
    }
    out.sort();
    out
}

/// The issue's done-when check: `simulate duckett-a --laps 2 --seed 7`
/// writes the dataset; twice gives byte-identical folders; the path stays
/// inside the building and covers the route; stops = route length / 0.5 m per lap.
#[test]
fn duckett_a_two_laps_seed_7() {
    let world = worlds::builtin::get("duckett-a").unwrap();
    let config = sim::SimConfig {
        laps: Some(2),
        seed: 7,
        ..sim::SimConfig::default()
    };
    let tmp = std::env::temp_dir().join(format!("placebench-duckett-a-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).unwrap();
    let rec = simulate(&world, &config, &|_| {}).unwrap();
    rec.write_folder(tmp.join("d1")).unwrap();
    let again = simulate(&world, &config, &|_| {}).unwrap();
    again.write_folder(tmp.join("d2")).unwrap();
    let (a, b) = (folder_bytes(&tmp.join("d1")), folder_bytes(&tmp.join("d2")));
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert!(x == y, "{} differs between the two runs", x.0);
    }
    for name in [
        "frames.csv",
        "sonar.csv",
        "laser.csv",
        "groundtruth.txt",
        "world.toml",
        "manifest.json",
    ] {
        assert!(a.iter().any(|(n, _)| n == name), "{name} missing");
    }
    assert!(
        a.iter().any(|(n, _)| n.starts_with("rings"))
            && a.iter().any(|(n, _)| n.starts_with("donuts"))
    );

    // Inside the building: in some room polygon or within a wall's
    // thickness (a doorway) of one.
    for f in &rec.frames {
        let p = [f.truth.pose.x, f.truth.pose.y];
        let inside = world.rooms.iter().any(|r| {
            point_in_polygon(p, &r.polygon)
                || sim::record::distance_to_polygon(p, &r.polygon) <= 0.2
        });
        assert!(inside, "frame at {p:?} is outside the building");
    }
    // Covers the route: every point of the worlds crate's traced route is
    // within 0.6 m of a stop (stops are 0.5 m apart; the physical robot
    // rounds corners a little differently from the tracer).
    let route = &world.routes[0];
    let trace = worlds::route::trace(&world, route).unwrap();
    let stops = rec.stops();
    for q in &trace.path {
        let d = stops
            .iter()
            .map(|s| (s[0] - q[0]).hypot(s[1] - q[1]))
            .fold(f64::INFINITY, f64::min);
        assert!(d < 0.6, "traced route point {q:?} is {d} m from every stop");
    }
    // Stops: lap length / 0.5 m per lap, within 5 % (the tracer and the
    // robot turn corners differently: a few tens of centimetres a corner),
    // plus the start frame.
    let expected = 2.0 * trace.lap_length / 0.5 + 1.0;
    let got = rec.frames.len() as f64;
    assert!(
        (got - expected).abs() <= 0.05 * expected,
        "{got} stops, expected {expected}"
    );
    let _ = std::fs::remove_dir_all(&tmp);
}

/// Every built-in world drives one lap of its first route with its people
/// walking (sensors off, so it takes seconds in release), every stop inside
/// the building: in some room polygon or within a wall's thickness (0.2 m,
/// a doorway) of one. Release only: in debug the physics of seven worlds
/// takes minutes.
#[cfg(not(debug_assertions))]
#[test]
fn every_builtin_world_closes_a_lap() {
    for name in worlds::builtin::names() {
        let world = worlds::builtin::get(name).unwrap();
        let mut config = drive_only(21);
        config.laps = Some(1);
        let rec = match simulate(&world, &config, &|_| {}) {
            Ok(rec) => rec,
            Err(e) => panic!("{name}: {e}"),
        };
        assert!(rec.frames.len() > 10, "{name}: {} frames", rec.frames.len());
        for f in &rec.frames {
            let p = [f.truth.pose.x, f.truth.pose.y];
            let inside = world.rooms.iter().any(|r| {
                point_in_polygon(p, &r.polygon)
                    || sim::record::distance_to_polygon(p, &r.polygon) <= 0.2
            });
            assert!(inside, "{name}: frame at {p:?} is outside the building");
        }
    }
}

/// A person pacing across the robot's path: the robot stops short of them,
/// waits while they are in its way, and drives on once they have passed,
/// never touching them (so the kinematic body never shoves it). Frames at
/// 20 Hz, one per physics step, so every step is checked.
#[test]
fn robot_waits_for_a_person_in_its_way() {
    use sim::WorldState;
    use sim::record::FrameSchedule;
    let mut world = box_room();
    // The bottom leg of the followed rectangle runs east along y = 0.6; the
    // person paces north-south across it at x = 3, slowly (0.1 m/s), so
    // the robot arrives while they are in its way.
    world.people = toml::from_str::<PeopleOnly>(
        r##"
        [[people]]
        name = "pacer"
        path = [[3.0, 1.6], [3.0, 0.3]]
        speed = 0.1
        clothing = "#ff0000"
        "##,
    )
    .expect("person parses")
    .people;
    let mut config = drive_only(3);
    config.frames = FrameSchedule::FixedRate { hz: 20.0 };
    config.laps = Some(1);
    let rec = simulate(&world, &config, &|_| {}).expect("the lap closes");
    let radius = world.people[0].radius;
    let mut waited = 0.0;
    for pair in rec.frames.windows(2) {
        let (a, b) = (&pair[0], &pair[1]);
        let t = b.observation.time;
        let person = WorldState::at(&world, t).people[0];
        let (x, y) = (b.truth.pose.x, b.truth.pose.y);
        let gap = (person[0] - x).hypot(person[1] - y) - radius - 0.27;
        assert!(
            gap > 0.0,
            "robot at ({x:.2}, {y:.2}) touches the person at {person:?}, t = {t:.2} s"
        );
        let moved = a.truth.pose.distance_to(&b.truth.pose);
        if std::env::var("DEBUG_WAIT").is_ok() {
            eprintln!(
                "{t:.2} robot ({x:.2},{y:.2}) person {person:?} gap {gap:.2} moved {moved:.4}"
            );
        }
        if moved < 1e-3 && gap < 0.5 {
            waited += b.observation.time - a.observation.time;
        }
    }
    assert!(
        waited >= 1.0,
        "the robot waited only {waited} s beside the person"
    );
    // Without the person the same lap takes less time.
    let mut empty = world.clone();
    empty.people.clear();
    let alone = simulate(&empty, &config, &|_| {}).expect("the lap closes");
    let (with, without) = (
        rec.frames.last().unwrap().observation.time,
        alone.frames.last().unwrap().observation.time,
    );
    assert!(
        with > without + 1.0,
        "lap {with} s with the person, {without} s without"
    );
}

#[derive(serde::Deserialize)]
struct PeopleOnly {
    people: Vec<worlds::Person>,
}

/// Every built-in world with every door opened, and with every door
/// closed (the `all_doors` perturbation, its schedules dropped), with the
/// lap-to-lap variation on (the default) and off, seeds 0, 1 and 2: the
/// robot drives its lap to the end, every stop inside the building, and
/// with the doors open it visits rooms behind the doorways the doorway
/// rule enters (`worlds::plan::Doorway::passed_by`; issue 12, "Rooms
/// behind doors"). A waypoint route whose legs pass through a door the
/// perturbation closes cannot be driven; it is refused before the drive,
/// naming the door. Release only, like the lap test above (about 30 s on
/// one core).
#[cfg(not(debug_assertions))]
#[test]
fn every_builtin_world_drives_its_laps_with_all_doors_open_and_all_closed() {
    use sim::{Perturbation, SensorConfig};
    for name in worlds::builtin::names() {
        let mut visited = Vec::new();
        for open in [true, false] {
            let mut world = worlds::builtin::get(name).unwrap();
            let mut sensors = SensorConfig::default();
            sim::perturb::apply(&[Perturbation::AllDoors { open }], &mut world, &mut sensors)
                .unwrap();
            let mut rooms: Vec<String> = Vec::new();
            for variation in [true, false] {
                for seed in 0..3 {
                    let mut config = drive_only(seed);
                    config.laps = Some(1);
                    if !variation {
                        config.robot.variation = LapVariation::none();
                    }
                    let what = format!(
                        "{name} with every door {}, variation {}, seed {seed}",
                        if open { "open" } else { "closed" },
                        if variation { "on" } else { "off" },
                    );
                    let rec = match simulate(&world, &config, &|_| {}) {
                        Ok(rec) => rec,
                        Err(SimError::RouteThroughClosedDoor { door, .. }) if !open => {
                            assert!(
                                matches!(world.routes[0], Route::Waypoints { .. }),
                                "{what}: refused, door {door}"
                            );
                            continue;
                        }
                        Err(e) => panic!("{what}: {e}"),
                    };
                    assert!(rec.frames.len() > 10, "{what}: {} frames", rec.frames.len());
                    for f in &rec.frames {
                        let p = [f.truth.pose.x, f.truth.pose.y];
                        let inside = world.rooms.iter().any(|r| {
                            point_in_polygon(p, &r.polygon)
                                || sim::record::distance_to_polygon(p, &r.polygon) <= 0.2
                        });
                        assert!(inside, "{what}: frame at {p:?} is outside the building");
                    }
                    rooms.extend(rec.extras.iter().filter_map(|e| e.room.clone()));
                }
            }
            rooms.sort();
            rooms.dedup();
            visited.push(rooms);
        }
        // The wall follower enters the rooms behind doorways the rule
        // enters (duckett-a's stairwell, 1.4 m against 2 x 0.5 m plus the
        // wall's 0.15 m) and drives past narrower ones (the offices'
        // 0.9 m), as the planned trace does.
        if ["duckett-a"].contains(name) {
            let (open, closed) = (&visited[0], &visited[1]);
            assert!(
                open.len() > closed.len() && closed.iter().all(|r| open.contains(r)),
                "{name}: rooms visited with every door open {open:?}, closed {closed:?}"
            );
            assert!(
                open.iter().any(|r| r == "stairwell") && !open.iter().any(|r| r == "office-101"),
                "{name}: rooms visited with every door open {open:?}"
            );
        }
    }
}

/// Issue 12: with the default lap-to-lap variation, duckett-c's four laps
/// (the built-in study's recording: stop-and-scan every 0.5 m) stuck after
/// about an hour of driving on seeds 2 and 3, in the print bay: rapier's
/// locks on the body's tilt let a lean grow until the body lay on its side
/// (`Scene::step` now sets it upright). Seeds 1, 2 and 3 are the study's.
/// Release only (about 8 s).
#[cfg(not(debug_assertions))]
#[test]
fn duckett_c_drives_four_laps_with_the_default_variation() {
    let world = worlds::builtin::get("duckett-c").unwrap();
    for seed in [1, 2, 3] {
        let mut config = drive_only(seed);
        config.laps = Some(4);
        let rec = simulate(&world, &config, &|_| {})
            .unwrap_or_else(|e| panic!("duckett-c seed {seed}: {e}"));
        let laps = rec.extras.last().map(|e| e.lap);
        assert_eq!(laps, Some(3), "duckett-c seed {seed}: last lap");
    }
}

/// Distance from `p` to the polyline through `path`, in metres.
fn distance_to_path(p: [f64; 2], path: &[[f64; 2]]) -> f64 {
    path.windows(2)
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            let e = [b[0] - a[0], b[1] - a[1]];
            let len2 = e[0] * e[0] + e[1] * e[1];
            let t = if len2 > 0.0 {
                (((p[0] - a[0]) * e[0] + (p[1] - a[1]) * e[1]) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (p[0] - a[0] - t * e[0]).hypot(p[1] - a[1] - t * e[1])
        })
        .fold(f64::INFINITY, f64::min)
}

/// The distances of the second lap's stops from the first lap's path (the
/// polyline through its stops), sorted, in metres.
fn lap_spread(rec: &sim::Recording) -> Vec<f64> {
    let lap = |k: u32| -> Vec<[f64; 2]> {
        rec.frames
            .iter()
            .zip(&rec.extras)
            .filter(|(_, e)| e.lap == k)
            .map(|(f, _)| [f.truth.pose.x, f.truth.pose.y])
            .collect()
    };
    let first = lap(0);
    let mut d: Vec<f64> = lap(1)
        .iter()
        .map(|&p| distance_to_path(p, &first))
        .collect();
    d.sort_by(f64::total_cmp);
    d
}

/// Laps differ with the default lap-to-lap variation and retrace each
/// other without it; each run starts somewhere else near the route's start.
#[test]
fn laps_differ_with_the_variation_and_retrace_each_other_without_it() {
    let world = l_corridor();
    let run = |seed: u64, variation: LapVariation| {
        let mut config = drive_only(seed);
        config.laps = Some(2);
        config.robot.variation = variation;
        simulate(&world, &config, &|_| {}).unwrap()
    };
    // Without: the second lap runs on the first. Its stops fall at other
    // places along the path, so round a corner (radius about 0.5 m) they
    // can lie off the polyline through the first lap's stops, 0.5 m apart,
    // by up to its sagitta, 0.5 (1 - cos(0.5 / 0.5 / 2)) = 0.061 m.
    let exact = lap_spread(&run(4, LapVariation::none()));
    assert!(
        exact[exact.len() / 2] < 0.002,
        "median {}",
        exact[exact.len() / 2]
    );
    assert!(*exact.last().unwrap() < 0.062, "largest {:?}", exact.last());
    // With the defaults: centimetres in the median, under half a metre at most.
    let varied = run(4, LapVariation::default());
    let spread = lap_spread(&varied);
    let median = spread[spread.len() / 2];
    assert!((0.005..0.15).contains(&median), "median {median}");
    assert!(*spread.last().unwrap() < 0.5, "largest {:?}", spread.last());
    // Another seed puts the robot down elsewhere: within 3 sigma (0.21 m
    // and 9 degrees) of the route's start, (0.6, 5) heading -90 degrees.
    let other = run(5, LapVariation::default());
    let (a, b) = (varied.frames[0].truth.pose, other.frames[0].truth.pose);
    assert!(a.distance_to(&b) > 1e-3);
    for p in [a, b] {
        assert!(p.distance_to(&perception::Pose2::new(0.6, 5.0, p.heading)) < 0.3);
        assert!((p.heading + std::f64::consts::FRAC_PI_2).abs() < 9.1f64.to_radians());
    }
}

/// A person standing in the robot's path (pacing 1 cm at 1 cm/s): the
/// robot waits, then fails as stuck, and the message says the threshold and
/// who was in the way.
#[test]
fn a_robot_stuck_behind_a_person_says_so() {
    let mut world = box_room();
    // The followed rectangle's bottom leg runs east along y = 0.6 from
    // x = 0.6; the person stands on it at x = 3.
    world.people = toml::from_str::<PeopleOnly>(
        r##"
        [[people]]
        name = "blocker"
        path = [[3.0, 0.6], [3.0, 0.61]]
        speed = 0.01
        clothing = "#ff0000"
        "##,
    )
    .expect("person parses")
    .people;
    let err = simulate(&world, &drive_only(8), &|_| {}).unwrap_err();
    let message = err.to_string();
    assert!(matches!(err, SimError::RobotStuck { .. }), "{message}");
    for part in [
        "less than robot.stuck_distance = 0.05 m",
        "in the last 20 s",
        "person \"blocker\" stood in its way",
    ] {
        assert!(message.contains(part), "{message:?} lacks {part:?}");
    }
}
