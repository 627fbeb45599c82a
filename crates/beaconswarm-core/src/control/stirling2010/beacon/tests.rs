//! Unit tests of the beacon rules on hand-made observations.

use super::*;
use crate::control::Heard;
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
            scan: dist,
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
        demand: false,
        crowd: false,
        held: false,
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
fn the_papers_searched_memory_needs_a_deeper_neighbour_pointing_back() {
    // `searched_rule = points_back` (3.3.1): redeploying is not enough, the deeper
    // neighbour must point back (D ~ -N); once recorded, the flag stays.
    let p = BeaconParams {
        searched_points_back: true,
        ..BeaconParams::default()
    };
    let run = |north: Message, mem: &mut BeaconMemory| {
        let heard = [
            beacon_at(1, Vec2::new(0.0, -3.0), north),
            beacon_at(2, Vec2::new(0.0, 3.0), msg(3, 0, false)),
        ];
        let obs = BeaconObs {
            dist: &NS_CORRIDOR,
            scan: &NS_CORRIDOR,
            heard: &heard,
            dt: 0.1,
            attached: true,
        };
        step(mem, &obs, &p)
    };
    let mut mem = BeaconMemory::new(false, 4);
    run(msg(5, 1, true), &mut mem);
    assert!(
        !mem.searched[0],
        "redeploying but pointing east: not searched"
    );
    run(msg(5, 2, false), &mut mem);
    assert!(mem.searched[0], "deeper and pointing back: searched");
    run(msg(5, 0, false), &mut mem);
    assert!(mem.searched[0], "the paper stores it for good");
    let mut level = BeaconMemory::new(false, 5);
    run(msg(5, 2, true), &mut level);
    assert!(
        !level.searched[0],
        "an equal hop-count is not deeper (a loop's closure)"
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
    let mut mem: BeaconMemory = BeaconMemory::new(false, 8);
    let mut detached_at = None;
    for tick in 0..20 {
        let out = step(
            &mut mem,
            &BeaconObs {
                dist: &dist,
                scan: &dist,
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

/// A corridor beacon at hop 5 between its parent south (hop 4) and a child north
/// (hop 6, deploying), both heard for 4 s: established links, watched for silence.
fn linked_between_parent_and_child() -> (BeaconMemory, [Heard; 2]) {
    let mut child = msg(6, 2, false);
    child.rev = 120;
    linked_between_parent_and(child)
}

/// The same beacon with `child` north of it.
fn linked_between_parent_and(child: Message) -> (BeaconMemory, [Heard; 2]) {
    let heard = [
        beacon_at(1, Vec2::new(0.0, -3.0), child),
        beacon_at(2, Vec2::new(0.0, 3.0), msg(4, 0, false)),
    ];
    let mut mem = BeaconMemory::new(false, 5);
    for _ in 0..40 {
        step_once(&mut mem, &NS_CORRIDOR, &heard);
    }
    assert_eq!(mem.links[0], 1);
    assert_eq!(mem.links[2], 2);
    (mem, heard)
}

#[test]
fn a_silent_link_is_held_for_the_timeout_then_declared_failed_and_its_place_wanted_first() {
    let (mut mem, heard) = linked_between_parent_and_child();
    let p = BeaconParams::default();
    let ticks = (p.silence_timeout_s / 0.1).round() as usize;
    for tick in 1..ticks {
        let out = step_once(&mut mem, &NS_CORRIDOR, &heard[1..]);
        assert_eq!(
            out.lost, None,
            "tick {tick}: a silence shorter than the timeout"
        );
        assert_eq!(mem.links[0], 1, "held with its last message");
        assert_eq!(out.msg.fwd, 5);
    }
    let out = step_once(&mut mem, &NS_CORRIDOR, &heard[1..]);
    assert_eq!(out.lost, Some(1), "declared failed after the timeout");
    assert!(mem.gap[0] && !mem.searched[0]);
    assert_eq!(out.msg.dir, 0, "the failed neighbour's place first");
    assert_eq!(
        out.msg.rev, HOP_MAX,
        "a gap is a frontier: it draws a replacement"
    );
}

#[test]
fn with_the_repair_off_a_failed_neighbours_place_counts_as_searched() {
    let (mut mem, heard) = linked_between_parent_and_child();
    let p = BeaconParams {
        repair: false,
        ..BeaconParams::default()
    };
    let obs = BeaconObs {
        dist: &NS_CORRIDOR,
        scan: &NS_CORRIDOR,
        heard: &heard[1..],
        dt: 0.1,
        attached: true,
    };
    let lost = (0..40).find_map(|_| step(&mut mem, &obs, &p).lost);
    assert_eq!(lost, Some(1));
    assert!(mem.searched[0] && !mem.gap[0]);
    let out = step(&mut mem, &obs, &p);
    assert_eq!(out.msg.rev, 0, "no frontier: nobody is drawn there");
}

#[test]
fn a_young_link_that_falls_silent_is_dropped_not_declared_failed() {
    // Heard for 2 s only (a neighbour heard while one of the two climbed).
    let (_, heard) = linked_between_parent_and_child();
    let mut mem = BeaconMemory::new(false, 5);
    for _ in 0..20 {
        step_once(&mut mem, &NS_CORRIDOR, &heard);
    }
    let out = step_once(&mut mem, &NS_CORRIDOR, &heard[1..]);
    assert_eq!(out.lost, None);
    let declared = (0..40).find_map(|_| step_once(&mut mem, &NS_CORRIDOR, &heard[1..]).lost);
    assert_eq!(
        declared, None,
        "dropped after the timeout, never declared failed"
    );
    assert_eq!(mem.links[0], u32::MAX);
    assert!(
        !mem.gap[0] && !mem.searched[0],
        "its place is as it was before the link"
    );
}

#[test]
fn a_silent_redeploying_neighbour_has_left_rather_than_failed() {
    let (mut mem, heard) = linked_between_parent_and(msg(6, 2, true));
    for _ in 0..40 {
        let out = step_once(&mut mem, &NS_CORRIDOR, &heard[1..]);
        assert_eq!(out.lost, None, "never declared failed");
    }
    assert!(
        mem.searched[0],
        "its place counts as searched, as after a detach"
    );
}

#[test]
fn a_beacon_whose_route_home_failed_sends_hop_count_zero_until_a_shorter_route_returns() {
    let (mut mem, heard) = linked_between_parent_and_child();
    let child = &heard[..1];
    let fwd = |m: &mut BeaconMemory| step_once(m, &NS_CORRIDOR, child).msg.fwd;
    let before_timeout = (0..19).map(|_| fwd(&mut mem)).collect::<Vec<_>>();
    assert!(
        before_timeout.iter().all(|&f| f == 5),
        "held: {before_timeout:?}"
    );
    // Declared failed; the child still repeats 6 (it has not heard of the failure
    // yet): taking it would count up for ever through each other.
    for _ in 0..5 {
        assert_eq!(fwd(&mut mem), 0, "cut off: no route home");
    }
    let mut replacement = msg(4, 0, false);
    replacement.rev = 0;
    let mended = [heard[0], beacon_at(3, Vec2::new(0.0, 3.0), replacement)];
    let out = (0..10)
        .map(|_| step_once(&mut mem, &NS_CORRIDOR, &mended))
        .last()
        .unwrap();
    assert_eq!(out.msg.fwd, 5, "a replacement at hop 4 mends the route");
}
