//! Frames per second of the sensor suite: one frame is a 360 x 40 ring plus
//! 144 sonar readings of 5 rays each (the figure; no donut, no
//! laser), in `duckett-c`, on one core and on two (rayon over frames).
//!
//! Run with `cargo bench -p sim --bench frame`. Besides criterion's timings
//! it prints frames/s (the median of five timed passes of 1,280 frames, and
//! their range), 2-D rays/s (one per ring column plus one per sonar ray,
//! bounces not counted) and the 3-D-ray equivalent (one per ring pixel plus
//! one per sonar ray), for comparison with pybullet's `rayTestBatch` (the
//! project's peer script `raycast.py`).
//! Sonar rays are counted as the model defines them (144 beams x 5 rays);
//! rays of different beams that point the same way are traced once (about
//! 290 distinct directions per frame by default, see `sim::sensors::sonar`).
//! The summary times the default sonar (diffuse echoes, corners and edges)
//! and the purely specular model (`SonarConfig::purely_specular`, the
//! model of earlier versions) in alternate passes of the same run, and
//! prints their ratio pass by pass.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use observations::Pose2;
use rayon::prelude::*;
use sim::sensors::{CameraConfig, SonarConfig};
use sim::{SensorConfig, SensorSuite, WorldState};
use std::time::{Duration, Instant};

/// Frames per batch.
const FRAMES: usize = 64;

fn world() -> (worlds::World, &'static str) {
    let world = worlds::builtin::get("duckett-c").expect("duckett-c is built in");
    (world, "duckett-c")
}

/// Poses along the L: down the middle of the south arm, then up the north arm.
fn poses() -> Vec<Pose2> {
    (0..FRAMES)
        .map(|i| {
            let s = i as f64 * 60.0 / FRAMES as f64;
            if s < 31.0 {
                Pose2::new(1.0 + s, 1.2, 0.0)
            } else {
                Pose2::new(32.8, 1.2 + (s - 31.0), std::f64::consts::FRAC_PI_2)
            }
        })
        .collect()
}

fn config() -> SensorConfig {
    SensorConfig {
        camera: Some(CameraConfig {
            donut: None,
            ..CameraConfig::default()
        }),
        sonar: Some(SonarConfig::default()),
        laser: None,
        ..SensorConfig::default()
    }
}

fn run(suite: &SensorSuite, state: &WorldState, poses: &[Pose2], seed: u64) -> usize {
    poses
        .par_iter()
        .enumerate()
        .map(|(i, &pose)| {
            let c = suite.capture(state, pose, seed ^ i as u64);
            c.ring.map_or(0, |r| r.pixels[0][0] as usize)
        })
        .sum()
}

fn frame(c: &mut Criterion) {
    let (world, name) = world();
    let suite = SensorSuite::of_world(&world, &config()).expect("bench world builds");
    let state = WorldState::at(&world, 0.0);
    let poses = poses();
    let pools: Vec<(usize, rayon::ThreadPool)> = [1, 2]
        .into_iter()
        .map(|n| {
            (
                n,
                rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .build()
                    .expect("thread pool"),
            )
        })
        .collect();

    let mut group = c.benchmark_group("frame");
    group.throughput(Throughput::Elements(FRAMES as u64));
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(4));
    for (n, pool) in &pools {
        group.bench_function(format!("ring360x40_sonar144x5/{n}_threads"), |b| {
            let mut seed = 0;
            b.iter(|| {
                seed += 1;
                pool.install(|| run(&suite, &state, &poses, seed))
            })
        });
    }
    group.finish();

    // A plain summary, measured the same way.
    let sonar = SonarConfig::default();
    let rays_2d = 360 + sonar.transducers * sonar.sets * sonar.rays_per_beam;
    let rays_3d = 360 * 40 + sonar.transducers * sonar.sets * sonar.rays_per_beam;
    println!(
        "\nframe benchmark in {name}: {} segments, {} circles; one frame = 360 x 40 ring + 144 sonar readings x 5 rays",
        suite.plan().segments().len(),
        suite.plan().circles().len()
    );
    // Five timed passes of 20 batches each, the default model and the purely
    // specular one alternately; the median is the figure (a VM moves by
    // about 10 % from pass to pass, so the range is printed too).
    let mut specular_config = config();
    specular_config.sonar = Some(SonarConfig::default().purely_specular());
    let specular = SensorSuite::of_world(&world, &specular_config).expect("bench world builds");
    for (n, pool) in &pools {
        let batches: u64 = 20;
        let mut sink = 0;
        let mut time = |suite: &SensorSuite, pass: u64| {
            let start = Instant::now();
            for b in 0..batches {
                sink += pool.install(|| run(suite, &state, &poses, 1000 + 100 * pass + b));
            }
            (batches as usize * FRAMES) as f64 / start.elapsed().as_secs_f64()
        };
        let (mut fps, mut base, mut ratios) = (Vec::new(), Vec::new(), Vec::new());
        for pass in 0..5u64 {
            let rich = time(&suite, pass);
            let plain = time(&specular, pass);
            fps.push(rich);
            base.push(plain);
            ratios.push(rich / plain);
        }
        for v in [&mut fps, &mut base, &mut ratios] {
            v.sort_by(f64::total_cmp);
        }
        let median = fps[2];
        println!(
            "  {n} thread(s): {median:.0} frames/s (median of 5 passes; {:.0} to {:.0}), {:.2} M 2-D rays/s ({rays_2d} per frame), {:.1} M 3-D-ray equivalents/s ({rays_3d} per frame)",
            fps[0],
            fps[4],
            median * rays_2d as f64 / 1e6,
            median * rays_3d as f64 / 1e6
        );
        println!(
            "    purely specular sonar, same run: {:.0} frames/s ({:.0} to {:.0}); default / specular {:.3} (pass ratios {:.3} to {:.3}) [checksum {sink}]",
            base[2], base[0], base[4], ratios[2], ratios[0], ratios[4]
        );
    }
}

criterion_group!(benches, frame);
criterion_main!(benches);
