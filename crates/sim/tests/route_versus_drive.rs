//! The route `placebench world show` reports and the path `placebench
//! simulate` drives agree (issue 13, "one plan geometry"): on every built-in
//! world, on generated ones, and on a round room off a 1.2 m door from a
//! corridor, one lap of every wall-following route is driven as `simulate`
//! drives it (the default configuration, stop-and-scan every 0.5 m; the
//! sensors never change the path, so none are built) and compared with the
//! traced lap: its length within [`TOLERANCE`] of the trace's, and the same
//! rooms passed. Both take their walls and doorways from the one
//! `worlds::plan::Plan`. Release only: the physics of a dozen worlds takes
//! minutes in debug.

#![cfg(not(debug_assertions))]

mod common;

use rayon::prelude::*;
use sim::SimConfig;
use sim::record::Drive;
use worlds::topology::rooms_along;
use worlds::{Route, World};

/// How far a driven lap's length may be from the traced one, as a
/// fraction: the follower's controller corrects its distance from the wall
/// as it goes, and it turns outside corners wider than the trace's arcs and
/// cuts inside ones. Measured on these worlds, without the lap-to-lap
/// variation: every driven lap 0.6 % to
/// 2.4 % longer than its trace (each lap's ratio is printed with
/// `--nocapture`).
const TOLERANCE: f64 = 0.05;

/// Every wall-following route of `world`: `Err` naming the route when its
/// driven lap and its trace disagree.
fn agrees(world: &World) -> Result<(), String> {
    for route in &world.routes {
        if !matches!(route, Route::WallFollow { .. }) {
            continue;
        }
        let name = route.name();
        let trace = worlds::route::trace(world, route)
            .map_err(|e| format!("{}: route {name:?} does not trace: {e}", world.name))?;
        // Without the lap-to-lap variation (the wheels' and range readings'
        // noise, on by default): the trace is the noiseless path, and the
        // noise's wobble lengthens a lap by 2 to 3 % on its own.
        let mut config = SimConfig {
            route: Some(name.to_string()),
            laps: Some(1),
            ..SimConfig::default()
        };
        config.robot.variation = sim::robot::LapVariation::none();
        let (mut drive, first) = Drive::new(world, &config)
            .map_err(|e| format!("{}: route {name:?}: {e}", world.name))?;
        let mut path = vec![[first.pose.x, first.pose.y]];
        while !drive.finished() {
            match drive.step() {
                Ok(Some(stop)) => path.push([stop.pose.x, stop.pose.y]),
                Ok(None) => {}
                Err(e) => return Err(format!("{}: route {name:?}: {e}", world.name)),
            }
        }
        let driven = drive.report().laps[0];
        let ratio = driven / trace.lap_length;
        eprintln!(
            "{} {name}: driven {driven:.2} m, traced {:.2} m, ratio {ratio:.4}",
            world.name, trace.lap_length
        );
        if !((1.0 - TOLERANCE)..=(1.0 + TOLERANCE)).contains(&ratio) {
            return Err(format!(
                "{}: route {name:?}: drove {driven:.2} m of a lap traced at {:.2} m",
                world.name, trace.lap_length
            ));
        }
        let mut planned = rooms_along(world, &trace.path);
        let mut passed = rooms_along(world, &path);
        planned.sort_unstable();
        passed.sort_unstable();
        if planned != passed {
            let names = |rooms: &[usize]| {
                rooms
                    .iter()
                    .map(|&r| world.rooms[r].name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            return Err(format!(
                "{}: route {name:?}: the trace passes {} but the drive passes {}",
                world.name,
                names(&planned),
                names(&passed)
            ));
        }
    }
    Ok(())
}

#[test]
fn a_round_room_off_a_door_is_traced_and_driven_alike() {
    let world = common::round_room();
    let trace = worlds::route::trace(&world, &world.routes[0]).unwrap();
    // The trace goes into the round room (a lap of the corridor alone,
    // 0.5 m off its walls' faces, would be 2 x (29 + 2) = 62 m).
    assert_eq!(rooms_along(&world, &trace.path), vec![0, 1]);
    assert!(trace.lap_length > 70.0, "{}", trace.lap_length);
    agrees(&world).unwrap();
}

#[test]
fn built_in_worlds_are_traced_and_driven_alike() {
    let failures: Vec<String> = worlds::builtin::names()
        .par_iter()
        .filter_map(|name| {
            // Every route: `ulrich-office`'s `corridor-follow` was left out
            // while a person overtaking the robot shoved it off its route
            // (sim's scene docs, "People").
            let world = worlds::builtin::get(name).expect("built in");
            agrees(&world).err()
        })
        .collect();
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn generated_worlds_are_traced_and_driven_alike() {
    let mut worlds = Vec::new();
    for seed in 0..4 {
        worlds.extend(worlds::generate::office(20.0, 10.0, seed).ok());
        worlds.extend(worlds::generate::aliasing(2 + seed as usize, 0.5, seed).ok());
    }
    assert!(worlds.len() >= 6, "{} generated", worlds.len());
    let failures: Vec<String> = worlds.par_iter().filter_map(|w| agrees(w).err()).collect();
    assert!(failures.is_empty(), "{failures:#?}");
}
