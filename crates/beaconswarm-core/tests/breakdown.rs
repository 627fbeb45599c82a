//! Where the flight time goes: the parts of the breakdown add up to the flight
//! time, per robot and for the swarm, on real trials of every kind.

use beaconswarm_core::trial::{run_trial, TrialConfig};
use beaconswarm_core::world::{self, Kind, Level, SizeParams};

#[test]
fn the_parts_sum_to_the_flight_time_and_each_has_its_place() {
    let mut redeploy_seen = false;
    for (kind, seed) in [
        (Kind::Corridor, 1),
        (Kind::Mixed, 2),
        (Kind::Open, 3),
        (Kind::Corridor, 4),
    ] {
        let map = world::generate(kind, Level::High, &SizeParams::default(), seed).unwrap();
        let r = run_trial(TrialConfig::paper(map, 20, seed));
        let parts = r.flight_parts_s;
        let tol = 1e-6 * r.flight_time_s.max(1.0);
        assert!(
            (parts.total() - r.flight_time_s).abs() < tol,
            "{kind:?} {seed}: parts {} against flight time {}",
            parts.total(),
            r.flight_time_s
        );
        let per_robot: f64 = r.robot_flight_parts_s.iter().map(|p| p.total()).sum();
        assert!((per_robot - parts.total()).abs() < tol);
        assert_eq!(
            r.robot_flight_parts_s[0].total(),
            0.0,
            "the base never flies"
        );
        assert!(parts.take_off > 0.0 && parts.travel > 0.0 && parts.attach > 0.0);
        // Every robot that left the ground took off once (about 1.5 s each).
        let flew = r
            .robot_flight_parts_s
            .iter()
            .filter(|p| p.total() > 0.0)
            .count() as f64;
        assert!(
            parts.take_off > flew * 0.5 && parts.take_off < flew * 5.0,
            "{parts:?}"
        );
        assert_eq!(
            parts.redeploy > 0.0,
            r.redeployments > 0,
            "{kind:?} {seed}: {parts:?}"
        );
        redeploy_seen |= r.redeployments > 0;
    }
    assert!(redeploy_seen, "some trial redeployed");
}
