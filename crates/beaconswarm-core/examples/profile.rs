//! Workloads for profilers (perf, callgrind) and quick timings.
//! Usage: profile trials [corridor|open|mixed] [count]
//!        profile flying [robots] [simulated s]   (the benchmark workload, sized building)

use beaconswarm_core::trial::{run_trial, TrialConfig};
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

fn all_flying(robots: usize, sim_s: f64) {
    let size = SizeParams {
        rooms: (robots / 50).max(2),
        mixed_corridor_cells: 2 * robots,
        ..SizeParams::default()
    };
    let map = world::generate(Kind::Mixed, Level::Medium, &size, 1).unwrap();
    let mut cfg = TrialConfig::paper(map, robots, 1);
    cfg.bench_all_flying = true;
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

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |i: usize, default: &str| args.get(i).cloned().unwrap_or(default.into());
    match arg(1, "trials").as_str() {
        "flying" => all_flying(
            arg(2, "200").parse().unwrap(),
            arg(3, "120").parse().unwrap(),
        ),
        _ => paper_trials(
            Kind::parse(&arg(2, "mixed")).expect("a building kind"),
            arg(3, "20").parse().unwrap(),
        ),
    }
}
