//! Criterion benchmarks of the core's hot paths: `cargo bench -p beaconswarm-core`.

use beaconswarm_core::geom::Vec2;
use beaconswarm_core::sensing::{ray_dirs, ray_to_wall};
use beaconswarm_core::spatial::SpatialGrid;
use beaconswarm_core::trial::{run_trial, Trial, TrialConfig};
use beaconswarm_core::world::{self, GridMap, Kind, Level, SizeParams};
use criterion::{black_box, criterion_group, criterion_main, Criterion};

fn paper_mixed(seed: u64) -> GridMap {
    world::generate(Kind::Mixed, Level::Medium, &SizeParams::default(), seed).unwrap()
}

/// The all-flying benchmark's walled 60 m x 60 m building (docs/performance.md):
/// 20 x 20 free cells.
fn room() -> GridMap {
    let wall = "#".repeat(22);
    let row = format!("#{}#\n", ".".repeat(20));
    let text = format!("{wall}\n{}{wall}\n", row.repeat(20)).replacen('.', "B", 1);
    world::parse_map(&text).unwrap()
}

/// A few pseudo-random points on the free cells of `map` (fixed, no RNG crate needed).
fn free_points(map: &GridMap, count: usize) -> Vec<Vec2> {
    let cells = map.free_cells();
    (0..count)
        .map(|k| {
            let (c, r) = cells[(k * 7919) % cells.len()];
            let (x, y) = GridMap::cell_centre(c, r);
            let jitter = ((k * 37) % 100) as f64 / 100.0 - 0.5;
            Vec2::new(x + jitter, y - jitter)
        })
        .collect()
}

fn control_tick_200(c: &mut Criterion) {
    let mut cfg = TrialConfig::paper(room(), 200, 1);
    cfg.model.launch.policy = beaconswarm_core::params::LaunchPolicy::BenchScatter;
    cfg.time_cap_s = 1e9;
    let mut trial = Trial::<beaconswarm_core::control::stirling2010::Stirling2010>::new(cfg);
    for _ in 0..20 {
        trial.tick(); // past take-off
    }
    c.bench_function("tick: 200 robots flying (control + 5 physics steps)", |b| {
        b.iter(|| trial.tick())
    });
}

fn ray_cast(c: &mut Criterion) {
    let map = paper_mixed(1);
    let points = free_points(&map, 64);
    let dirs = ray_dirs();
    c.bench_function("ray cast: 8 rays of 3.5 m from 64 points", |b| {
        b.iter(|| {
            let mut sum = 0.0;
            for p in &points {
                for d in &dirs {
                    sum += ray_to_wall(&map, black_box(*p), *d, 3.5);
                }
            }
            sum
        })
    });
}

fn grid_rebuild(c: &mut Criterion) {
    let size = SizeParams {
        rooms: 40,
        mixed_corridor_cells: 4000,
        ..SizeParams::default()
    };
    let map = world::generate(Kind::Mixed, Level::Medium, &size, 1).unwrap();
    let points = free_points(&map, 2000);
    let mut grid = SpatialGrid::new(map.width(), map.height());
    c.bench_function("spatial grid rebuild: 2000 robots", |b| {
        b.iter(|| grid.rebuild(points.iter().map(|&p| (p, true))))
    });
}

fn paper_trial(c: &mut Criterion) {
    let map = paper_mixed(3);
    c.bench_function("whole trial: paper mixed building, 20 robots", |b| {
        b.iter(|| run_trial(TrialConfig::paper(map.clone(), 20, 3)))
    });
}

criterion_group!(
    benches,
    control_tick_200,
    ray_cast,
    grid_rebuild,
    paper_trial
);
criterion_main!(benches);
