//! Issue 16's candidate mechanisms, each off by default: a ceiling attachment that
//! takes time, and infrared rays that see other robots.

use beaconswarm_core::trial::{run_trial, EndReason, TrialConfig, TrialResult};
use beaconswarm_core::world::{self, Kind, Level, SizeParams};

fn trial(seed: u64, change: impl Fn(&mut TrialConfig)) -> TrialResult {
    let map = world::generate(Kind::Mixed, Level::Medium, &SizeParams::default(), seed).unwrap();
    let mut cfg = TrialConfig::paper(map, 20, seed);
    change(&mut cfg);
    run_trial(cfg)
}

#[test]
fn an_attachment_that_takes_time_is_flown_for_every_beacon() {
    for seed in [1, 2] {
        let quick = trial(seed, |_| {});
        let slow = trial(seed, |c| c.model.beacon.attach_s = 5.0);
        let attachments = (slow.beacons_final - 1) as f64 + slow.redeployments as f64;
        assert!(
            slow.flight_parts_s.attach >= 5.0 * attachments - 1e-6,
            "seed {seed}: {} s of attaching for {attachments} attachments",
            slow.flight_parts_s.attach
        );
        let per_quick = quick.flight_parts_s.attach
            / ((quick.beacons_final - 1) as f64 + quick.redeployments as f64);
        assert!(per_quick < 5.0, "a climb alone takes {per_quick} s");
    }
}

#[test]
fn infrared_rays_that_see_robots_change_the_flight_but_not_the_ending() {
    let mut changed = 0;
    for seed in [3, 4] {
        let blind = trial(seed, |_| {});
        let seeing = trial(seed, |c| c.model.sensing.sees_robots = true);
        changed += usize::from(blind.flight_time_s != seeing.flight_time_s);
        assert_ne!(seeing.end_reason, EndReason::TimeCap, "seed {seed}");
        assert_eq!(seeing.spent_landings, 0, "seed {seed}");
        assert!((seeing.flight_parts_s.total() - seeing.flight_time_s).abs() < 1e-6);
    }
    assert!(changed > 0, "rays that see robots change some flight");
}

#[test]
fn a_take_off_spot_that_must_be_clear_holds_robots_on_the_ground() {
    use beaconswarm_core::params::LaunchPolicy;
    let seed = 5;
    let crowd = trial(seed, |c| c.model.launch.policy = LaunchPolicy::AllAtOnce);
    let queue = trial(seed, |c| {
        c.model.launch.policy = LaunchPolicy::AllAtOnce;
        c.model.launch.clear_radius_m = 1.0;
    });
    assert!(
        queue.collisions < crowd.collisions,
        "{} collisions queueing against {} rising together",
        queue.collisions,
        crowd.collisions
    );
    assert!(queue.flight_parts_s.take_off > 0.0);
    assert_ne!(queue.end_reason, EndReason::TimeCap);
}

#[test]
fn explorers_that_always_give_way_fly_less_and_still_finish() {
    // Issue 9's rule against the paper's avoidance (the default since issue 21): the
    // farther explorer yields at once, so standoffs cost no flight (over four buildings:
    // one trial's holding is noisy, the means differ by some 240 s).
    let (mut yielding, mut avoiding) = (0.0, 0.0);
    for seed in [6, 7, 8, 9] {
        let r = trial(seed, |c| c.model.explorer.give_way = true);
        let default = trial(seed, |_| {});
        yielding += r.flight_parts_s.hold + r.flight_parts_s.lost;
        avoiding += default.flight_parts_s.hold + default.flight_parts_s.lost;
        assert_ne!(r.end_reason, EndReason::TimeCap, "seed {seed}");
    }
    assert!(
        yielding < avoiding,
        "{yielding} s holding or lost giving way against {avoiding} s"
    );
}
