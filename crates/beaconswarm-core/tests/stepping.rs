//! A trial stepped from outside (trial/step.rs): to its end it gives `run_trial`'s
//! result bit for bit; between ticks its snapshot and each robot's observation
//! are what the trial holds and what the controller received; explorers of
//! `stirling2010_external` fly by the actions handed to them.

use beaconswarm_core::api;
use beaconswarm_core::geom::Vec2;
use beaconswarm_core::trial::{Life, Role, Steppable};

/// A small generated building of `kind` (seconds to simulate).
fn small_map(kind: &str, seed: u64) -> String {
    let size = r#"{"corridor_cells": 24, "mixed_corridor_cells": 16, "rooms": 1, "room_side": 3,
                  "open_width": 5, "open_height": 5}"#;
    api::generate_map(kind, seed, "medium", "medium", Some(size)).unwrap()
}

fn config(map: &str, seed: u64, algorithm: &str, replay_hz: f64) -> String {
    serde_json::json!({
        "map": map, "robots": 6, "ilp_s": 5.0, "seed": seed, "time_cap_s": 400.0,
        "replay_hz": replay_hz, "algorithm": algorithm,
    })
    .to_string()
}

/// Steps a trial to its end, reading every robot's observation and the snapshot
/// at every tick (neither may change what happens), and returns the result's JSON.
fn stepped_to_end(config_json: &str) -> String {
    let mut sim = api::steppable(config_json).unwrap();
    let reason = loop {
        sim.tick();
        let _ = sim.snapshot();
        for i in 0..sim.len() {
            let _ = sim.observation(i);
        }
        if let Some(r) = sim.end_reason() {
            break r;
        }
    };
    serde_json::to_string(&sim.finish(reason)).unwrap()
}

#[test]
fn stepping_to_the_end_equals_run_trial_bit_for_bit() {
    for kind in ["corridor", "open", "mixed"] {
        for seed in [1, 2, 3] {
            let replay_hz = if seed == 2 { 2.0 } else { 0.0 };
            let cfg = config(&small_map(kind, seed), seed, "stirling2010", replay_hz);
            let run = api::run_trial(&cfg).unwrap();
            assert_eq!(stepped_to_end(&cfg), run, "{kind} seed {seed}");
        }
    }
}

#[test]
fn the_external_algorithm_steps_like_its_own_run_when_no_action_is_given() {
    let cfg = config(&small_map("corridor", 4), 4, "stirling2010_external", 1.0);
    assert_eq!(stepped_to_end(&cfg), api::run_trial(&cfg).unwrap());
}

/// Ticks until some robot is flying as an explorer; returns it.
fn first_explorer(sim: &mut Box<dyn Steppable>) -> usize {
    for _ in 0..200 {
        sim.tick();
        if let Some(i) = sim.snapshot().life.iter().position(|l| *l == Life::Flying) {
            sim.tick(); // its controller has run at least once
            return i;
        }
    }
    panic!("no robot took off");
}

#[test]
fn an_observation_is_what_the_controller_received_and_no_more() {
    let cfg = config(&small_map("mixed", 5), 5, "stirling2010", 0.0);
    let mut sim = api::steppable(&cfg).unwrap();
    let i = first_explorer(&mut sim);
    let snap = sim.snapshot();
    let obs = sim
        .observation(i)
        .expect("a flying explorer has an observation");
    assert_eq!(obs.role, Role::Explorer);
    assert_eq!(obs.source, i as u32);
    assert_eq!(obs.tick, snap.ticks - 1);
    assert!((obs.dt - 0.1).abs() < 1e-12);
    assert!(obs.flown_s > 0.0 && (obs.flown_s - snap.flown_s[i]).abs() < 1e-12);
    assert!(obs.dist.iter().all(|d| *d > 0.0 && *d <= 10.0));
    assert!(
        obs.heard.iter().all(|h| h.source != i as u32),
        "it does not hear itself"
    );
    let base = obs
        .heard
        .iter()
        .find(|h| h.source == 0)
        .expect("it hears the base");
    assert!(base.msg.beacon);
    // The relative position is the sensor's (noisy) view of the true one.
    let (me, b) = (snap.pos[i], snap.pos[0]);
    let truth = Vec2::new(b[0] - me[0], b[1] - me[1]);
    assert!(
        (base.rel - truth).norm() < 1.0,
        "{:?} vs {truth:?}",
        base.rel
    );
    // The base's own controller is a beacon's; robots still on the ground ran none.
    assert_eq!(sim.observation(0).unwrap().role, Role::Beacon);
    let waiting = snap.life.iter().position(|l| *l == Life::Waiting).unwrap();
    assert!(sim.observation(waiting).is_none());
}

#[test]
fn the_snapshot_holds_every_robot() {
    let cfg = config(&small_map("open", 6), 6, "stirling2010", 0.0);
    let mut sim = api::steppable(&cfg).unwrap();
    let before = sim.snapshot();
    assert_eq!(before.pos.len(), 7);
    assert_eq!(before.life[0], Life::Beacon);
    assert_eq!(before.fwd[0], 1, "the base's forwards hop-count");
    for _ in 0..100 {
        sim.tick();
    }
    let after = sim.snapshot();
    assert!((after.t - 10.0).abs() < 1e-9 && after.ticks == 100);
    assert!(after.energy_j.flight > 0.0 && after.energy_j.total > before.energy_j.total);
    assert!(after.coverage >= before.coverage && after.floor_m2 > 0.0);
    assert!(after.life.iter().any(|l| l.airborne()));
}

#[test]
fn only_an_external_algorithm_takes_actions() {
    let cfg = config(&small_map("corridor", 7), 7, "stirling2010", 0.0);
    let mut sim = api::steppable(&cfg).unwrap();
    let e = sim.set_action(1, Vec2::new(1.0, 0.0)).unwrap_err();
    assert!(e.contains("takes no actions"), "{e}");
    let cfg = config(&small_map("corridor", 7), 7, "stirling2010_external", 0.0);
    let mut sim = api::steppable(&cfg).unwrap();
    assert!(
        sim.set_action(0, Vec2::new(1.0, 0.0)).is_err(),
        "the base is no explorer"
    );
    assert!(
        sim.set_action(7, Vec2::new(1.0, 0.0)).is_err(),
        "no robot 7"
    );
    assert!(sim.set_action(1, Vec2::new(f64::NAN, 0.0)).is_err());
    assert!(sim.set_action(1, Vec2::new(1.0, 0.0)).is_ok());
}

/// A straight corridor east of the base, 20 cells (60 m).
fn corridor_east() -> String {
    format!("{w}\n#B{c}#\n{w}\n", w = "#".repeat(22), c = ".".repeat(19))
}

#[test]
fn an_external_explorer_flies_by_its_action_and_attaches_when_it_stops() {
    let cfg = config(&corridor_east(), 8, "stirling2010_external", 0.0);
    let mut sim = api::steppable(&cfg).unwrap();
    let i = first_explorer(&mut sim);
    let x0 = sim.snapshot().pos[i][0];
    sim.set_action(i, Vec2::new(1.0, 0.0)).unwrap();
    // East until 2.5 m from the base: beyond I_r / 2 (1.5 m), within radio range (4 m).
    for _ in 0..100 {
        sim.tick();
        if sim.snapshot().pos[i][0] > x0 + 2.5 {
            break;
        }
    }
    let snap = sim.snapshot();
    assert_eq!(snap.life[i], Life::Flying, "|T| > epsilon: it keeps flying");
    assert!(
        snap.pos[i][0] > x0 + 2.5,
        "it flew east: {x0} -> {}",
        snap.pos[i][0]
    );
    assert!((snap.target[i][0] - 1.0).abs() < 1e-12);
    sim.set_action(i, Vec2::default()).unwrap();
    sim.tick();
    sim.tick();
    let life = sim.snapshot().life[i];
    assert!(matches!(life, Life::Attaching | Life::Beacon), "{life:?}");
}
