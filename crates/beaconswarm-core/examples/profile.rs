//! Workloads for profilers (perf, callgrind) and quick timings.
//! Usage: profile trials [corridor|open|mixed] [count]
//!        profile flying [robots] [simulated s] [room] [fair]   (the benchmark workload: a sized building, or the 60 m room; fair: 24 robot-seeing rays)
//!        profile stats [corridor|open|mixed] [count]   (means and standard errors, seeds 1000...)

use beaconswarm_core::trial::{run_trial, TrialConfig, TrialResult};
use beaconswarm_core::world::{self, Kind, Level, SizeParams};
use std::time::Instant;

fn paper_trials(kind: Kind, count: u64) {
    let start = Instant::now();
    let (mut sim, mut steps) = (0.0, 0);
    for seed in 1..=count {
        let map = world::generate(kind, Level::Medium, &SizeParams::default(), seed).unwrap();
        let robots = if kind == Kind::Open { 18 } else { 20 };
        let r = run_trial(TrialConfig::paper(map, robots, seed));
        sim += r.sim_time_s;
        steps += r.robot_steps;
    }
    let wall = start.elapsed().as_secs_f64();
    println!(
        "{count} trials in {wall:.2} s ({:.1}/s), {sim:.0} simulated s, {:.0} ns per robot-step",
        count as f64 / wall,
        wall * 1e9 / steps as f64
    );
}

/// The all-flying benchmark's walled 60 m x 60 m building (docs/performance.md):
/// a 20 x 20-cell room.
fn room() -> world::GridMap {
    let wall = "#".repeat(22);
    let row = format!("#{}#\n", ".".repeat(20));
    let text = format!("{wall}\n{}{wall}\n", row.repeat(20)).replacen('.', "B", 1);
    world::parse_map(&text).unwrap()
}

fn all_flying(robots: usize, sim_s: f64, in_room: bool, fair: bool) {
    let size = SizeParams {
        rooms: (robots / 50).max(2),
        mixed_corridor_cells: 2 * robots,
        ..SizeParams::default()
    };
    let map = if in_room {
        room()
    } else {
        world::generate(Kind::Mixed, Level::Medium, &size, 1).unwrap()
    };
    let mut cfg = TrialConfig::paper(map, robots, 1);
    cfg.model.launch.policy = beaconswarm_core::params::LaunchPolicy::BenchScatter;
    if fair {
        // The bench's fair workload: ARGoS's eye-bot ring of 24 rays that see robots.
        cfg.model.sensing.sees_robots = true;
        cfg.model.sensing.rays_per_sensor = 3;
    }
    cfg.time_cap_s = sim_s;
    let start = Instant::now();
    let r = run_trial(cfg);
    let wall = start.elapsed().as_secs_f64();
    println!(
        "{robots} robots flying {sim_s} s: {wall:.2} s, {:.0} ns per robot-step, {} collisions",
        wall * 1e9 / r.robot_steps as f64,
        r.collisions
    );
}

fn mean_se(xs: &[f64]) -> (f64, f64) {
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}

/// How to read one figure off a trial's result.
type Metric = fn(&TrialResult) -> f64;

fn study_stats(kind: Kind, count: u64) {
    use rayon::prelude::*;
    let results: Vec<_> = (1000..1000 + count)
        .into_par_iter()
        .map(|seed| {
            let map = world::generate(kind, Level::Medium, &SizeParams::default(), seed).unwrap();
            let robots = if kind == Kind::Open { 18 } else { 20 };
            run_trial(TrialConfig::paper(map, robots, seed))
        })
        .collect();
    let metrics: [(&str, Metric); 5] = [
        ("coverage", |r| r.coverage),
        ("coverage_time_s", |r| r.coverage_time_s),
        ("flight_time_s", |r| r.flight_time_s),
        ("energy_total_j", |r| r.energy_j.total),
        ("collisions", |r| r.collisions as f64),
    ];
    for (name, get) in metrics {
        let xs: Vec<f64> = results.iter().map(get).collect();
        let (m, se) = mean_se(&xs);
        let mut sorted = xs.clone();
        sorted.sort_by(f64::total_cmp);
        let median = sorted[sorted.len() / 2];
        println!("{kind:?} {name}: {m:.4} +- {se:.4} (median {median:.4})");
    }
    let long = results.iter().filter(|r| r.coverage_time_s > 600.0).count();
    println!("{kind:?} trials over 600 s: {long} of {count}");
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |i: usize, default: &str| args.get(i).cloned().unwrap_or(default.into());
    match arg(1, "trials").as_str() {
        "stats" => study_stats(
            Kind::parse(&arg(2, "mixed")).expect("a building kind"),
            arg(3, "300").parse().unwrap(),
        ),
        "flying" => all_flying(
            arg(2, "200").parse().unwrap(),
            arg(3, "120").parse().unwrap(),
            arg(4, "") == "room",
            arg(5, "") == "fair",
        ),
        _ => paper_trials(
            Kind::parse(&arg(2, "mixed")).expect("a building kind"),
            arg(3, "20").parse().unwrap(),
        ),
    }
}
