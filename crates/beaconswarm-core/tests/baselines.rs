//! The baselines' behaviours on real trials: the random walk leaves beacons where
//! none was within I_r, potential-field robots fly until their batteries are spent,
//! and one-at-a-time launches a robot only once the one before has settled.

use beaconswarm_core::params::{Cameras, LaunchPolicy};
use beaconswarm_core::trial::{run_trial, EndReason, TrialConfig};
use beaconswarm_core::world::{self, Kind, Level, SizeParams};

fn config(kind: Kind, seed: u64, algorithm: &str) -> TrialConfig {
    let map = world::generate(kind, Level::Medium, &SizeParams::default(), seed).unwrap();
    let mut cfg = TrialConfig::paper(map, 12, seed);
    cfg.algorithm = algorithm.to_string();
    cfg
}

#[test]
fn a_random_walk_leaves_beacons_no_closer_than_it_could_hear() {
    for seed in [1, 2, 3] {
        let r = run_trial(config(Kind::Mixed, seed, "random_walk"));
        assert_eq!(r.end_reason, EndReason::Finished, "seed {seed}");
        assert_eq!(r.beacons_final, 13, "every robot attached: seed {seed}");
        assert_eq!(r.redeployments, 0);
        // Each attached where no beacon was heard within I_r (3 m, noisy range): apart
        // from range noise and the climb's drift, no two beacons are much closer.
        for (k, a) in r.beacons.iter().enumerate() {
            for b in &r.beacons[k + 1..] {
                let d = ((a.x - b.x).powi(2) + (a.y - b.y).powi(2)).sqrt();
                assert!(
                    d > 2.0,
                    "beacons {} and {} {d:.2} m apart (seed {seed})",
                    a.id,
                    b.id
                );
            }
        }
        assert!(
            r.coverage > 0.2 && r.coverage < 1.0,
            "coverage {}",
            r.coverage
        );
    }
}

#[test]
fn potential_field_robots_fly_until_their_batteries_are_spent() {
    let mut cfg = config(Kind::Open, 4, "potential_field");
    cfg.stop_at_complete = false;
    cfg.model.coverage.cameras = Cameras::All;
    cfg.model.energy.endurance_s = 120.0;
    let r = run_trial(cfg);
    assert_eq!(r.end_reason, EndReason::Finished);
    assert_eq!(r.beacons_final, 1, "only the base: nobody attaches");
    assert_eq!(r.spent_landings, 12);
    assert!(r.flight_time_s > 12.0 * 120.0, "flight {}", r.flight_time_s);
    assert_eq!(
        r.energy_j.beacon, 0.0,
        "all the energy is flight and ground"
    );
    assert!(r.coverage > 0.5, "cameras in the air see: {}", r.coverage);
}

#[test]
fn one_at_a_time_launches_only_after_the_one_before_has_settled() {
    let mut cfg = config(Kind::Corridor, 5, "stirling2010");
    cfg.model.launch.policy = LaunchPolicy::OneAtATime;
    cfg.replay_hz = 10.0;
    let r = run_trial(cfg);
    let replay = r.replay.expect("replay");
    let n = replay.robots;
    // The first frame in which each robot is off the ground, and in which it has
    // settled: attached (state 2 or 3) or back on the ground after flying.
    let (mut up, mut settled) = (vec![f64::INFINITY; n], vec![f64::INFINITY; n]);
    for f in &replay.frames {
        for i in 1..n {
            if f.state[i] > 0 && up[i].is_infinite() {
                up[i] = f.t;
            }
            let back_down = f.state[i] == 0 && up[i].is_finite();
            if (f.state[i] >= 2 || back_down) && settled[i].is_infinite() {
                settled[i] = f.t;
            }
        }
    }
    let launched = (1..n).filter(|&i| up[i].is_finite()).count();
    assert!(launched >= 5, "{launched} robots launched");
    for i in 2..n {
        assert!(
            up[i] >= settled[i - 1],
            "robot {i} up at {} before robot {} settled at {}",
            up[i],
            i - 1,
            settled[i - 1]
        );
    }
    let staggered = run_trial(config(Kind::Corridor, 5, "stirling2010"));
    assert!(
        r.sim_time_s > staggered.sim_time_s,
        "one at a time is slower"
    );
}
