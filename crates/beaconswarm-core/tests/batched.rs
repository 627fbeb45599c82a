//! The batched control path (trial/batch.rs, control/batch.rs): the paper's pair run
//! through it (`stirling2010_batched`) searches as the paper's does and is a pure
//! function of config and seed, stepped or run; a controller that fails, or answers
//! what the trial cannot apply, fails the trial with one line naming the algorithm
//! and the tick; `stirling2010_learner` takes actions for robot 1 only.

use beaconswarm_core::api;
use beaconswarm_core::control::batch::{Act, Batch, BatchController, BeaconOut, ExplorerOut};
use beaconswarm_core::control::{Activity, BeaconReport, Message, Relay};
use beaconswarm_core::geom::Vec2;

fn small_map(kind: &str, seed: u64) -> String {
    let size = r#"{"corridor_cells": 20, "open_width": 4, "open_height": 4}"#;
    api::generate_map(kind, seed, "medium", "medium", Some(size)).unwrap()
}

fn config(kind: &str, seed: u64, algorithm: &str) -> String {
    serde_json::json!({
        "map": small_map(kind, seed), "robots": 8, "ilp_s": 4.0, "seed": seed,
        "time_cap_s": 600.0, "algorithm": algorithm,
    })
    .to_string()
}

fn result(json: &str) -> serde_json::Value {
    serde_json::from_str(json).unwrap()
}

#[test]
fn the_papers_pair_searches_through_the_batched_path_as_it_does_robot_by_robot() {
    let mut covered = [0.0; 2];
    for seed in 1..=6 {
        for (k, alg) in ["stirling2010", "stirling2010_batched"].iter().enumerate() {
            let r = result(&api::run_trial(&config("open", seed, alg)).unwrap());
            assert_eq!(r["algorithm"], *alg);
            covered[k] += r["coverage"].as_f64().unwrap() / 6.0;
        }
    }
    // A 4 x 4 room with obstacles: the paper's pair covers it all, by either path.
    assert!(covered[1] > 0.85, "batched coverage {covered:?}");
    assert!((covered[0] - covered[1]).abs() < 0.05, "{covered:?}");
}

#[test]
fn a_batched_trial_is_a_pure_function_of_config_and_seed_stepped_or_run() {
    let cfg = config("corridor", 3, "stirling2010_batched");
    let once = api::run_trial(&cfg).unwrap();
    assert_eq!(once, api::run_trial(&cfg).unwrap());
    let mut sim = api::steppable(&cfg).unwrap();
    let reason = loop {
        sim.tick();
        if let Some(r) = sim.end_reason() {
            break r;
        }
    };
    let stepped = serde_json::to_string(&sim.finish(reason)).unwrap();
    assert_eq!(result(&once), result(&stepped));
    let other = api::run_trial(&config("corridor", 3, "stirling2010")).unwrap();
    assert_ne!(
        result(&once)["flight_time_s"],
        result(&other)["flight_time_s"]
    );
}

/// What a test controller does wrong, from tick `at` on.
#[derive(Clone, Copy)]
enum Fault {
    None,
    Fails,
    NanT,
    TooFew,
    BadMessage,
}

/// Explorers fly east off the side walls and land after 10 s of flight; beacons say
/// they are there. `fault` strikes from tick `at`.
struct East {
    fault: Fault,
    at: u64,
}

impl BatchController for East {
    fn width(&self) -> usize {
        1
    }

    fn explore(
        &mut self,
        b: &Batch,
        out: &mut Vec<ExplorerOut>,
        mem: &mut [f64],
    ) -> Result<(), String> {
        let strike = b.tick >= self.at;
        if strike && matches!(self.fault, Fault::Fails) {
            return Err("no way east".into());
        }
        out.clear();
        for (k, ticks) in mem.iter_mut().enumerate() {
            *ticks += 1.0; // counts the robot's own ticks as an explorer (a slot of 1)
            let side = (b.ir[k][4] - b.ir[k][0]) * 0.5;
            let nan = strike && matches!(self.fault, Fault::NanT);
            out.push(ExplorerOut {
                t: Vec2::new(if nan { f64::NAN } else { 1.0 }, side),
                act: if b.flown_s[k] > 10.0 {
                    Act::Land
                } else {
                    Act::Fly
                },
                msg: Message::EXPLORER,
                activity: Activity::Travel,
            });
        }
        if strike && matches!(self.fault, Fault::TooFew) {
            out.pop();
        }
        Ok(())
    }

    fn relay(&mut self, b: &Batch, out: &mut Vec<BeaconOut>, _: &mut [f64]) -> Result<(), String> {
        let bad = b.tick >= self.at && matches!(self.fault, Fault::BadMessage);
        out.clear();
        for _ in 0..b.len() {
            out.push(BeaconOut {
                relay: Relay {
                    msg: Message {
                        beacon: true,
                        fwd: if bad { 200 } else { 1 },
                        ..Message::default()
                    },
                    detach: false,
                    pending: false,
                    detach_wait: false,
                    gave_up: false,
                    lost: None,
                },
                climb: Vec2::default(),
                report: BeaconReport::default(),
            });
        }
        Ok(())
    }
}

fn run_east(fault: Fault, at: u64) -> Result<serde_json::Value, String> {
    let mut ctrl = East { fault, at };
    api::run_batched(&config("corridor", 2, "east"), &mut ctrl).map(|r| result(&r))
}

#[test]
fn a_batched_controller_runs_its_robots_with_their_memory() {
    let r = run_east(Fault::None, u64::MAX).unwrap();
    assert_eq!(r["algorithm"], "east");
    assert_eq!(r["end_reason"], "finished", "every explorer landed: {r}");
    assert_eq!(r["landed"], 8);
}

#[test]
fn a_failing_controller_fails_its_trial_in_one_line_naming_algorithm_and_tick() {
    let cases = [
        (Fault::Fails, "explore: no way east"),
        (Fault::NanT, "explore: robot 1's t (NaN, "),
        (Fault::TooFew, "explore: 0 decisions for 1 robots"),
        (
            Fault::BadMessage,
            "relay: robot 0's message field fwd = 200 is above 127",
        ),
    ];
    for (fault, says) in cases {
        let at = 3; // robot 1 flies its first tick as an explorer after its take-off
        let e = run_east(fault, at).unwrap_err();
        let tick: u64 = e
            .strip_prefix("algorithm \"east\" failed at tick ")
            .and_then(|rest| rest.split(' ').next())
            .and_then(|t| t.parse().ok())
            .unwrap_or_else(|| panic!("{e}"));
        assert!(
            tick >= at && e.contains(&format!("(t = {:.1} s): ", tick as f64 / 10.0)),
            "{e}"
        );
        assert!(e.contains(says), "{e}");
        assert!(!e.contains('\n'), "{e}");
    }
}

#[test]
fn the_learner_algorithm_takes_actions_for_robot_one_only() {
    let cfg = config("corridor", 4, "stirling2010_learner");
    let mut sim = api::steppable(&cfg).unwrap();
    for _ in 0..10 {
        sim.tick();
    }
    sim.set_action(1, Vec2::new(0.5, 0.0)).unwrap();
    let e = sim.set_action(2, Vec2::new(0.5, 0.0)).unwrap_err();
    assert!(e.contains("takes no actions"), "{e}");
    let r = result(&api::run_trial(&cfg).unwrap());
    assert!(
        r["beacons_final"].as_u64().unwrap() > 1,
        "the paper's explorers attach: {r}"
    );
}

/// The take-off times of a trial's launches.
fn launch_times(r: &serde_json::Value) -> Vec<f64> {
    let launches = r["launches"].as_array().unwrap();
    launches
        .iter()
        .map(|l| l["t_s"].as_f64().unwrap())
        .collect()
}

#[test]
fn the_cue_launch_policies_perceive_the_base_through_the_batched_path_too() {
    // The base's cue (explorers heard, the take-off spot, the request bit) comes from
    // its own control step; on the batched path as on the robot-by-robot one.
    for policy in ["density", "demand"] {
        let (mut gaps, mut counts) = ([0.0; 2], [0usize; 2]);
        for seed in 1..=3 {
            for (k, alg) in ["stirling2010", "stirling2010_batched"].iter().enumerate() {
                let mut cfg: serde_json::Value = result(&config("corridor", seed, alg));
                cfg["model"] = serde_json::json!({"launch": {"policy": policy}});
                let r = result(&api::run_trial(&cfg.to_string()).unwrap());
                let times = launch_times(&r);
                for w in times.windows(2) {
                    assert!(w[1] - w[0] > 1.0, "{alg} {policy} seed {seed}: {times:?}");
                    gaps[k] += w[1] - w[0];
                    counts[k] += 1;
                }
            }
        }
        assert!(
            counts[1] > 0,
            "{policy}: the batched path launched nobody after the first"
        );
        let mean = [gaps[0] / counts[0] as f64, gaps[1] / counts[1] as f64];
        assert!(
            (mean[1] / mean[0] - 1.0).abs() < 0.3,
            "{policy}: mean gaps {mean:?}"
        );
    }
}
