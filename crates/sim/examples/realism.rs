//! How real the simulated building looks to the sonar, and how much laps
//! differ: per built-in world, two laps of its first route (sonar on,
//! camera and laser off), then
//! - the mean fraction of occupied, empty and unknown cells in the
//!   occupancy grid of one scan (`perception::OccupancyGridBuilder`, its
//!   defaults: 64 x 64 cells of 0.15 m, no-echo readings dropped), over
//!   every stop;
//! - the fraction of readings with no echo;
//! - the spread of the second lap's stops from the first lap's path: the
//!   distance of each stop of lap 2 to the polyline through the stops of
//!   lap 1, in metres (median, 95th percentile, largest).
//!
//! `cargo run --release -p sim --example realism [seed]`. Prints a Markdown
//! table. With `PLACEBENCH_IDEAL_ACOUSTICS=1`, the "before" of issue 12:
//! the sonar uses the purely specular model
//! (`SonarConfig::purely_specular`), the robot the exact motion
//! (`LapVariation::none`), and the worlds lose the building features the
//! issue added ([`without_features`]: door frames, skirting, wall-hung
//! notice boards and radiators, every surface's relief), for a comparison
//! in one build. The rooms behind the doors stay (the routes need them).

use perception::{CellState, OccupancyGridBuilder, OccupancyGridConfig};
use sim::{SensorConfig, SimConfig, simulate};

fn main() {
    let seed: u64 = std::env::args()
        .nth(1)
        .map(|s| s.parse().expect("the seed is a whole number"))
        .unwrap_or(0);
    let ideal = std::env::var("PLACEBENCH_IDEAL_ACOUSTICS").is_ok_and(|v| v == "1");
    let builder = OccupancyGridBuilder::new(OccupancyGridConfig::default()).expect("default grid");
    println!(
        "| world | occupied | empty | unknown | no echo | lap spread median / p95 / max (m) |"
    );
    println!("|---|---|---|---|---|---|");
    for name in worlds::builtin::names() {
        let mut world = worlds::builtin::get(name).expect("built in");
        let mut config = SimConfig {
            seed,
            laps: Some(2),
            sensors: SensorConfig {
                camera: None,
                laser: None,
                ..SensorConfig::default()
            },
            ..SimConfig::default()
        };
        if ideal {
            realism_off(&mut config);
            without_features(&mut world);
        }
        let rec = match simulate(&world, &config, &|_| {}) {
            Ok(rec) => rec,
            Err(e) => {
                println!("| {name} | failed: {e} | | | | |");
                continue;
            }
        };
        let (mut occupied, mut empty, mut unknown, mut cells) = (0usize, 0usize, 0usize, 0usize);
        let (mut silent, mut readings) = (0usize, 0usize);
        for frame in &rec.frames {
            let scan = frame.observation.sonar.as_ref().expect("sonar on");
            readings += scan.readings.len();
            silent += scan.readings.iter().filter(|r| r.range.is_none()).count();
            let grid = builder.build(scan).expect("a scan builds a grid");
            let n = grid.cells();
            for y in 0..n {
                for x in 0..n {
                    match grid.state(x, y) {
                        CellState::Occupied => occupied += 1,
                        CellState::Empty => empty += 1,
                        CellState::Unknown => unknown += 1,
                    }
                }
            }
            cells += n * n;
        }
        let first: Vec<[f64; 2]> = rec
            .frames
            .iter()
            .zip(&rec.extras)
            .filter(|(_, e)| e.lap == 0)
            .map(|(f, _)| [f.truth.pose.x, f.truth.pose.y])
            .collect();
        let mut spread: Vec<f64> = rec
            .frames
            .iter()
            .zip(&rec.extras)
            .filter(|(_, e)| e.lap == 1)
            .map(|(f, _)| distance_to_path([f.truth.pose.x, f.truth.pose.y], &first))
            .collect();
        spread.sort_by(f64::total_cmp);
        let at = |q: f64| {
            if spread.is_empty() {
                f64::NAN
            } else {
                spread[((spread.len() - 1) as f64 * q).round() as usize]
            }
        };
        let pct = |k: usize, n: usize| 100.0 * k as f64 / n.max(1) as f64;
        println!(
            "| {name} | {:.1} % | {:.1} % | {:.1} % | {:.1} % | {:.3} / {:.3} / {:.3} |",
            pct(occupied, cells),
            pct(empty, cells),
            pct(unknown, cells),
            pct(silent, readings),
            at(0.5),
            at(0.95),
            at(1.0),
        );
    }
}

/// The configuration of earlier versions: the purely specular sonar and
/// the exact motion.
fn realism_off(config: &mut SimConfig) {
    if let Some(sonar) = config.sensors.sonar.take() {
        config.sensors.sonar = Some(sonar.purely_specular());
    }
    config.robot.variation = sim::robot::LapVariation::none();
}

/// `world` without the building features issue 12 added: no door frames,
/// no skirting, no furniture hung on a wall (notice boards, radiators:
/// anything above the floor), and every material smooth to the sonar (the
/// bare block walls, shelves, plants and fabrics a mirror like paint).
fn without_features(world: &mut worlds::World) {
    for door in &mut world.doors {
        door.frame = None;
    }
    for wall in &mut world.walls {
        wall.skirting = None;
    }
    world.furniture.retain(|f| f.elevation == 0.0);
    for material in &mut world.materials {
        material.acoustic.surface = worlds::Surface::Smooth;
        material.acoustic.relief = None;
    }
}

/// Distance from `p` to the polyline through `path`, in metres.
fn distance_to_path(p: [f64; 2], path: &[[f64; 2]]) -> f64 {
    path.windows(2)
        .map(|w| segment_distance(p, w[0], w[1]))
        .fold(f64::INFINITY, f64::min)
}

fn segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let e = [b[0] - a[0], b[1] - a[1]];
    let len2 = e[0] * e[0] + e[1] * e[1];
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * e[0] + (p[1] - a[1]) * e[1]) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let q = [a[0] + t * e[0], a[1] + t * e[1]];
    (p[0] - q[0]).hypot(p[1] - q[1])
}
