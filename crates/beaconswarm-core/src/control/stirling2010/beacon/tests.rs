//! Unit tests of the beacon rules on hand-made observations.

use super::*;
use crate::geom::Vec2;

fn beacon_at(source: u32, rel: Vec2, msg: Message) -> Heard {
    Heard {
        source,
        rel,
        dz: 0.0,
        msg,
    }
}

/// One step of a beacon with these readings and neighbours, default settings.
fn step_once(mem: &mut BeaconMemory, dist: &[f64; 8], heard: &[Heard]) -> BeaconDecision {
    step(
        mem,
        &BeaconObs {
            dist,
            heard,
            dt: 0.1,
            attached: true,
        },
        &BeaconParams::default(),
    )
}

fn msg(fwd: u8, dir: Dir, redeploying: bool) -> Message {
    Message {
        beacon: true,
        redeploying,
        dir,
        fwd,
        rev: 0,
        room_rev: 0,
        goal_cm: 0,
    }
}

/// A corridor running north-south: walls east and west, open north and south.
const NS_CORRIDOR: [f64; 8] = [3.5, 2.1, 1.5, 2.1, 3.5, 2.1, 1.5, 2.1];

#[test]
fn fig3_north_neighbour_pointing_back_is_recorded_as_searched() {
    // Beacon b (hop-count 4) with n north of it (hop-count 5) pointing south, redeploying.
    let heard = [
        beacon_at(1, Vec2::new(0.0, -3.0), msg(5, 2, true)),
        beacon_at(2, Vec2::new(0.0, 3.0), msg(3, 0, false)),
    ];
    let mut mem = BeaconMemory::new(false, 4);
    let out = step_once(&mut mem, &NS_CORRIDOR, &heard);
    assert!(mem.searched[0], "north is recorded as searched");
    assert!(!mem.open_space);
    assert!(mem.redeploying, "no deeper unblocked direction: redeploy");
    assert_eq!(mem.fwd, 4);
    assert_eq!(
        out.msg.dir, 2,
        "points back, to the lowest forwards neighbour"
    );
}

#[test]
fn deployment_points_to_the_first_empty_direction_clockwise() {
    // A junction: walls north only; beacon south (came from there), east and west empty.
    let dist = [1.5, 2.1, 3.5, 2.1, 3.5, 2.1, 3.5, 2.1];
    let heard = [beacon_at(1, Vec2::new(0.0, 3.0), msg(2, 0, false))];
    let mut mem = BeaconMemory::new(false, 3);
    let out = step_once(&mut mem, &dist, &heard);
    assert!(!mem.open_space, "a junction is a corridor beacon");
    assert_eq!(
        out.msg.dir, 1,
        "east is the first empty direction clockwise from north"
    );
    assert_eq!(
        out.msg.rev, HOP_MAX,
        "a frontier emits the reverse gradient"
    );
}

#[test]
fn dead_end_redeploys_and_detaches_after_the_wait() {
    // Walls N, E, W; the only neighbour is south with a lower hop-count; a frontier exists elsewhere.
    let dist = [1.5, 2.1, 1.5, 2.1, 3.5, 2.1, 1.5, 2.1];
    let mut south = msg(7, 0, false);
    south.rev = 100;
    let heard = [beacon_at(1, Vec2::new(0.0, 3.0), south)];
    let p = BeaconParams {
        ilp_s: 1.0,
        ..BeaconParams::default()
    };
    let mut mem = BeaconMemory::new(false, 8);
    let mut detached_at = None;
    for tick in 0..20 {
        let out = step(
            &mut mem,
            &BeaconObs {
                dist: &dist,
                heard: &heard,
                dt: 0.1,
                attached: true,
            },
            &p,
        );
        assert!(out.msg.redeploying);
        assert_eq!(out.msg.dir, 2);
        if out.detach && detached_at.is_none() {
            detached_at = Some(tick);
        }
    }
    assert_eq!(
        detached_at,
        Some(9),
        "detaches once the inter-launch period has passed"
    );
}

#[test]
fn a_beacon_with_a_deeper_neighbour_never_detaches() {
    let dist = NS_CORRIDOR;
    let mut deeper = msg(6, 0, false);
    deeper.rev = 120;
    let heard = [
        beacon_at(1, Vec2::new(0.0, -3.0), deeper),
        beacon_at(2, Vec2::new(0.0, 3.0), msg(4, 0, false)),
    ];
    let mut mem = BeaconMemory::new(false, 5);
    for _ in 0..200 {
        let out = step_once(&mut mem, &dist, &heard);
        assert!(!out.detach && !out.wants_detach);
        assert_eq!(
            out.msg.dir, 0,
            "guides explorers deeper (higher forwards hop-count)"
        );
    }
}

#[test]
fn open_space_follows_the_reverse_gradient() {
    let dist = [3.5; 8];
    let mut north = msg(3, 0, false);
    north.rev = 120;
    north.room_rev = 60;
    let mut east = msg(3, 0, false);
    east.rev = 125;
    east.room_rev = 62;
    let heard = [
        beacon_at(1, Vec2::new(0.0, -3.0), north),
        beacon_at(2, Vec2::new(3.0, 0.0), east),
        beacon_at(3, Vec2::new(0.0, 3.0), msg(2, 0, false)),
        beacon_at(4, Vec2::new(-3.0, 0.0), msg(3, 0, false)),
    ];
    let mut mem = BeaconMemory::new(false, 3);
    let out = step_once(&mut mem, &dist, &heard);
    assert!(mem.open_space);
    assert_eq!((out.msg.rev, out.msg.room_rev), (124, 61));
    assert_eq!(out.msg.dir, 1, "towards the highest reverse hop-count");
}
