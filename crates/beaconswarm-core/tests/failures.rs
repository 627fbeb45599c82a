//! Failures and repair (trial/faults.rs, the beacon's silence timeout) on real
//! trials: a beacon killed in the middle of a corridor chain is detected by its
//! neighbours and replaced, and the hop-counts beyond it settle again; with the
//! repair off what lay beyond is cut off for good; packet loss alone makes no
//! beacon declare a neighbour failed; faults are seeded like everything else.

use beaconswarm_core::api;
use beaconswarm_core::params::ModelParams;
use beaconswarm_core::trial::{run_trial, Life, Steppable, TrialConfig, TrialResult};
use beaconswarm_core::world::{self, Kind, Level, SizeParams, CELL_M};
use rayon::prelude::*;

/// A straight east-west corridor of `cells` cells with the base at the west end.
fn straight(cells: usize) -> String {
    let wall = "#".repeat(cells + 2);
    format!("{wall}\n#B{}#\n{wall}\n", ".".repeat(cells - 1))
}

fn config(seed: u64, model: serde_json::Value) -> String {
    serde_json::json!({
        "map": straight(60), "robots": 20, "ilp_s": 6.0, "seed": seed,
        "time_cap_s": 1200.0, "stop_at_complete": false, "model": model,
    })
    .to_string()
}

/// Steps until the chain is 9 beacons long, kills the one with forwards hop-count
/// 5, and runs on to the end: the result and where the killed beacon was (x, m).
fn kill_mid_chain(seed: u64, repair: bool) -> (TrialResult, f64) {
    let cfg = config(seed, serde_json::json!({"beacon": {"repair": repair}}));
    let mut sim: Box<dyn Steppable> = api::steppable(&cfg).unwrap();
    let victim = loop {
        sim.tick();
        assert!(
            sim.end_reason().is_none(),
            "seed {seed}: ended before the kill"
        );
        let s = sim.snapshot();
        let beacon = |i: usize| s.life[i] == Life::Beacon;
        let deepest = (0..sim.len())
            .filter(|&i| beacon(i))
            .map(|i| s.fwd[i])
            .max();
        if deepest >= Some(9) {
            let mid = (0..sim.len()).find(|&i| beacon(i) && s.fwd[i] == 5);
            break (mid.expect("a beacon at hop 5"), s.pos[mid.unwrap()][0]);
        }
    };
    sim.fail(victim.0).unwrap();
    assert!(
        sim.fail(victim.0).is_err(),
        "a failed robot cannot fail again"
    );
    assert!(sim.fail(0).is_err(), "the base does not fail");
    let reason = loop {
        sim.tick();
        if let Some(r) = sim.end_reason() {
            break r;
        }
    };
    (sim.finish(reason), victim.1)
}

#[test]
fn a_beacon_killed_mid_chain_is_detected_and_replaced_and_the_hop_counts_settle() {
    for seed in [1, 2, 3] {
        let (r, x) = kill_mid_chain(seed, true);
        let f = &r.faults;
        assert_eq!(f.beacon_failures, 1);
        assert_eq!(
            f.detections, 2,
            "seed {seed}: both neighbours notice the silence"
        );
        assert_eq!(f.false_detections, 0);
        assert_eq!(f.repairs, 1, "seed {seed}: a new beacon took the place");
        assert!(f.disconnected_s > 0.0 && f.disconnected_s < 60.0, "{f:?}");
        let near = r.beacons.iter().any(|b| (b.x - x).abs() < CELL_M / 2.0);
        assert!(near, "seed {seed}: a beacon hangs where the failed one did");
        let mut fwd: Vec<u8> = r.beacons.iter().map(|b| b.fwd).collect();
        fwd.sort();
        assert_eq!(
            fwd,
            (1..=20).collect::<Vec<u8>>(),
            "seed {seed}: one unbroken chain again, counted from the base"
        );
    }
}

#[test]
fn with_the_repair_off_the_part_beyond_a_failure_is_lost() {
    for seed in [1, 2, 3] {
        let (off, x) = kill_mid_chain(seed, false);
        let (on, _) = kill_mid_chain(seed, true);
        assert_eq!(off.faults.repairs, 0, "seed {seed}");
        assert!(off.faults.detections >= 1);
        let near = off.beacons.iter().any(|b| (b.x - x).abs() < CELL_M / 2.0);
        assert!(
            !near,
            "seed {seed}: nobody refills the failed beacon's place"
        );
        let cut_off: Vec<_> = off.beacons.iter().filter(|b| b.x > x).collect();
        assert!(!cut_off.is_empty());
        assert!(
            cut_off.iter().all(|b| b.fwd == 0),
            "seed {seed}: the beacons beyond know no route home"
        );
        assert!(
            off.coverage < on.coverage - 0.1,
            "seed {seed}: coverage {} without repair against {} with",
            off.coverage,
            on.coverage
        );
    }
}

/// A trial on a generated building of `kind` and medium difficulty, with `model`.
fn generated(kind: Kind, seed: u64, model: ModelParams) -> TrialResult {
    let map = world::generate(kind, Level::Medium, &SizeParams::default(), seed).unwrap();
    let mut cfg = TrialConfig::paper(map, 20, seed);
    cfg.model = model;
    run_trial(cfg)
}

#[test]
fn packet_loss_alone_makes_no_beacon_declare_a_neighbour_failed() {
    // 30 % loss: the documented rate the 2 s silence timeout is set for.
    let mut lossy = ModelParams::default();
    lossy.radio.packet_loss = 0.3;
    let jobs: Vec<(Kind, u64)> = [Kind::Corridor, Kind::Mixed, Kind::Open]
        .into_iter()
        .flat_map(|k| [1, 2].map(|seed| (k, seed)))
        .collect();
    let results: Vec<_> = jobs
        .par_iter()
        .map(|&(kind, seed)| {
            let clean = generated(kind, seed, ModelParams::default());
            (kind, seed, generated(kind, seed, lossy.clone()), clean)
        })
        .collect();
    for (kind, seed, r, _) in &results {
        assert_eq!(r.faults.detections, 0, "{kind:?} seed {seed}");
        assert_eq!(r.faults.disconnected_s, 0.0);
        assert!(
            r.beacons.len() > 3,
            "{kind:?} seed {seed}: a network was built"
        );
    }
    // Beacons hold silent links and explorers silent guides: the search barely notices.
    let mean = |f: &dyn Fn(&TrialResult) -> f64| {
        results.iter().map(|(_, _, r, c)| f(r) - f(c)).sum::<f64>() / results.len() as f64
    };
    let lost_coverage = -mean(&|r: &TrialResult| r.coverage);
    assert!(
        lost_coverage < 0.05,
        "30 % loss costs {lost_coverage} of coverage"
    );
}

#[test]
fn random_failures_are_seeded_and_counted() {
    let mut faulty = ModelParams::default();
    faulty.faults.beacon_per_h = 20.0;
    faulty.faults.explorer_per_h = 5.0;
    faulty.faults.battery_spread = 0.2;
    let a = generated(Kind::Corridor, 4, faulty.clone());
    let b = generated(Kind::Corridor, 4, faulty);
    assert_eq!(
        serde_json::to_string(&a.faults).unwrap(),
        serde_json::to_string(&b.faults).unwrap()
    );
    let f = &a.faults;
    assert!(f.beacon_failures > 0, "{f:?}");
    assert_eq!(
        f.failed.len() as u64,
        f.beacon_failures + f.explorer_failures
    );
    assert!(f.repairs <= f.beacon_failures);
    assert_eq!(f.repair_times_s.len() as u64, f.repairs);
    assert!(f.repair_times_s.iter().all(|&t| t > 0.0));
    assert!(a
        .beacons
        .iter()
        .all(|b| f.failed.iter().all(|x| x.id != b.id)));
}
