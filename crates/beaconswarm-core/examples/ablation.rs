//! Issue 9's fixes one at a time: each variant turns one rule back to what it was
//! and runs the paper's conditions on fresh seeds. Prints, per variant and building
//! kind, livelocked trials (a battery spent, > 50 collisions or the time cap) and
//! mean coverage. Usage: ablation [seeds per condition] [first seed]

use beaconswarm_core::params::ModelParams;
use beaconswarm_core::trial::{run_trial, TrialConfig};
use beaconswarm_core::world::{self, Kind, Level, SizeParams};
use rayon::prelude::*;

type Variant = (&'static str, fn(&mut ModelParams));

// The obstacle threshold is derived now (I_r + body radius, params/views.rs), so
// issue 9's "obstacle 2.25 m" variant is not a parameter any more; docs/model.md
// (beacon rule 1) keeps what it measured.
const VARIANTS: [Variant; 7] = [
    ("all fixes", |_| {}),
    ("links 35/50 deg, one reading", |m| {
        m.beacon.sector_half_width_deg = 35.0;
        m.beacon.sector_keep_deg = 50.0;
        m.beacon.link_min_readings = 1;
    }),
    ("one wall reading", |m| m.sensing.beacon_wall_samples = 1),
    ("no guide hysteresis", |m| {
        m.explorer.guide_switch_margin_m = 0.0
    }),
    ("no commitment to a free place", |m| {
        m.explorer.place_taken_m = f64::INFINITY
    }),
    ("fill every empty direction", |m| {
        m.beacon.strict_dfs = false
    }),
    ("finish without settling", |m| m.sim.finish_settle_s = 0.0),
];

fn conditions() -> Vec<(Kind, Level, f64, usize)> {
    let mut out = Vec::new();
    for level in [Level::Low, Level::Medium, Level::High] {
        for ilp in [6.0, 12.0, 24.0] {
            out.push((Kind::Corridor, level, ilp, 20));
        }
        let robots = match level {
            Level::Low => 15,
            Level::Medium => 18,
            Level::High => 20,
        };
        for ilp in [3.0, 6.0, 12.0] {
            out.push((Kind::Open, level, ilp, robots));
        }
    }
    for ilp in [6.0, 12.0, 24.0] {
        out.push((Kind::Mixed, Level::Medium, ilp, 20));
    }
    out
}

fn main() {
    let args: Vec<u64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    let (per, first) = (
        args.first().copied().unwrap_or(20),
        args.get(1).copied().unwrap_or(800_000),
    );
    for (name, change) in VARIANTS {
        let mut model = ModelParams::default();
        change(&mut model);
        let jobs: Vec<_> = conditions()
            .into_iter()
            .flat_map(|c| (first..first + per).map(move |s| (c, s)))
            .collect();
        let rows: Vec<(Kind, bool, f64)> = jobs
            .into_par_iter()
            .map(|((kind, level, ilp, robots), seed)| {
                let map = world::generate(kind, level, &SizeParams::default(), seed).unwrap();
                let mut cfg = TrialConfig::paper(map, robots, seed);
                cfg.ilp_s = ilp;
                cfg.model = model.clone();
                let r = run_trial(cfg);
                let stuck = r.spent_landings > 0
                    || r.collisions > 50
                    || r.end_reason == beaconswarm_core::trial::EndReason::TimeCap;
                (kind, stuck, r.coverage)
            })
            .collect();
        let mut line = format!("{name:<32}");
        for kind in [Kind::Corridor, Kind::Open, Kind::Mixed] {
            let k: Vec<_> = rows.iter().filter(|r| r.0 == kind).collect();
            let stuck = k.iter().filter(|r| r.1).count();
            let cov = k.iter().map(|r| r.2).sum::<f64>() / k.len() as f64;
            line += &format!(
                "  {kind:?}: {stuck:>3}/{:<4} stuck, coverage {cov:.4}",
                k.len()
            );
        }
        println!("{line}");
    }
}
