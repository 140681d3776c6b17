//! A 5-lap recording of `duckett-c` (about 1,500 stops) with every sensor,
//! written to disk as a plain folder. Target: under 5 s on 2 cores.
//!
//! The drive is sequential; each stop is sensed on a background thread as
//! soon as the robot reaches it (see `sim::sensors::background`), so on two
//! cores sensing mostly overlaps the drive, and the folder's images and
//! tables are written in parallel.
//!
//! Run: `cargo bench -p sim --bench record`. Besides criterion's timing it
//! prints the seconds of one recording, split into simulating (driving and
//! sensing) and writing.

use criterion::{Criterion, criterion_group, criterion_main};
use sim::{SimConfig, simulate};
use std::time::{Duration, Instant};

fn record(c: &mut Criterion) {
    let world = worlds::builtin::get("duckett-c").expect("duckett-c is built in");
    let config = SimConfig {
        laps: Some(5),
        seed: 1,
        ..SimConfig::default()
    };
    let out = std::env::temp_dir().join(format!("placebench-bench-record-{}", std::process::id()));
    let mut frames = 0;
    let mut group = c.benchmark_group("record");
    group.sample_size(10);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(20));
    group.bench_function("duckett-c 5 laps, simulate + write_folder", |b| {
        b.iter(|| {
            let rec = simulate(&world, &config, &|_| {}).expect("duckett-c drives");
            rec.write_folder(&out).expect("dataset written");
            frames = rec.frames.len();
        })
    });
    group.finish();

    // A plain summary: the best of three recordings, timed the same way.
    let mut best = (f64::INFINITY, 0.0, 0.0);
    for _ in 0..3 {
        let start = Instant::now();
        let rec = simulate(&world, &config, &|_| {}).expect("duckett-c drives");
        let simulated = start.elapsed().as_secs_f64();
        rec.write_folder(&out).expect("dataset written");
        let total = start.elapsed().as_secs_f64();
        frames = rec.frames.len();
        if total < best.0 {
            best = (total, simulated, total - simulated);
        }
    }
    println!(
        "record: duckett-c, 5 laps, {frames} frames: {:.2} s (simulate {:.2} s, write {:.2} s; target: under 5 s)",
        best.0, best.1, best.2
    );
    let _ = std::fs::remove_dir_all(&out);
}

criterion_group!(benches, record);
criterion_main!(benches);
