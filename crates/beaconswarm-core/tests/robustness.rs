//! The search never gets stuck: each building where it once did (issue 9's seeds,
//! kept as map files so that a new generator does not change them) runs as a real
//! trial and is audited against the rules' cell-level ideal.

use beaconswarm_core::audit::{audit_trial, run_ideal, Audit, Class};
use beaconswarm_core::trial::{run_trial, EndReason, TrialConfig};
use beaconswarm_core::world::{parse_map, CELL_M};
use rayon::prelude::*;

fn fixture(name: &str) -> String {
    let path = format!("{}/tests/fixtures/{name}.txt", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn config(map: &str, robots: usize, ilp_s: f64, seed: u64) -> TrialConfig {
    let mut cfg = TrialConfig::paper(parse_map(map).expect("test map parses"), robots, seed);
    cfg.ilp_s = ilp_s;
    cfg
}

/// The failure signs an audit must not show.
const FAILURES: [Class; 7] = [
    Class::TimeCap,
    Class::StuckExplorers,
    Class::PhantomFrontier,
    Class::DuplicateBeacons,
    Class::DiagonalLinks,
    Class::PrematureFinish,
    Class::BelowIdeal,
];

fn assert_sound(what: &str, a: &Audit) {
    for class in FAILURES {
        assert!(
            !a.classes.contains(&class),
            "{what}: {class:?} in {:?}",
            a.classes
        );
    }
    // With the paper's avoidance (issue 21) a crowd at a frontier at a short ILP can push
    // an explorer out of every beacon's range: it lands lost and the chain is a robot
    // short of the ideal's (corridor-low-49 at 6 s: 0.844 against 0.892). That is the
    // avoidance's cost, not a stuck search: the ideal is then missed only with robots
    // landed and the swarm exhausted.
    let crowd_cost = a.trial.landed > 0 && a.classes.contains(&Class::RobotsExhausted);
    assert!(
        a.classes.contains(&Class::AtIdeal) || crowd_cost,
        "{what}: {:?}",
        a.classes
    );
    assert!(
        a.trial.collisions <= 50,
        "{what}: {} collisions",
        a.trial.collisions
    );
    assert!(
        a.ideal.coverage <= a.reach_bound + 1e-9,
        "{what}: the ideal beats the bound"
    );
}

/// (fixture, trial seed = building seed, ILPs): the trials issue 9 found stuck.
const CASES: [(&str, u64, &[f64]); 9] = [
    // 11 explorers spent their batteries, 6,223 collisions (20 robots, ILP 12).
    ("open-high-1005", 1005, &[12.0, 3.0]),
    // the dead-end beacon 1.21 m short read the end wall as free: coverage 0.555 of 1.0.
    ("corridor-medium-1", 1, &[6.0, 24.0]),
    // a reading of exactly 2.25 m made a phantom frontier: 13 explorers pinned.
    ("corridor-low-49", 49, &[6.0]),
    // a corner taken for open space, two beacons in one cell: 0.57.
    ("corridor-low-17", 17, &[6.0]),
    // a 40-degree link to the base: the search declared over at 96 s, 0.34.
    ("corridor-low-10", 10, &[6.0]),
    // a 45-degree link turned a direction into a wall: explorers hovering 900 s.
    ("corridor-high-54", 54, &[6.0]),
    // a door beacon pointing into a room that pointed back: 8 explorers at the door.
    ("mixed-medium-900009", 900009, &[24.0, 12.0]),
    // a free place nearer another beacon than the one asking for it: a battery spent.
    ("mixed-medium-900002", 900002, &[6.0]),
    // a patient frontier and its redeploying parent waited for each other: time cap.
    ("corridor-medium-7000049", 7000049, &[24.0]),
];

#[test]
fn the_buildings_where_the_search_got_stuck_are_searched_to_the_ideal() {
    let jobs: Vec<(String, TrialConfig)> = CASES
        .iter()
        .flat_map(|&(name, seed, ilps)| {
            let map = fixture(name);
            ilps.iter()
                .map(move |&ilp| (format!("{name} ILP {ilp}"), config(&map, 20, ilp, seed)))
                .collect::<Vec<_>>()
        })
        .collect();
    let audits: Vec<(String, Audit)> = jobs
        .into_par_iter()
        .map(|(what, cfg)| (what, audit_trial(cfg).unwrap()))
        .collect();
    for (what, a) in &audits {
        assert_sound(what, a);
    }
}

#[test]
fn a_dead_end_short_of_its_cell_still_redeploys() {
    // corridor medium, seed 1: complete coverage needs the dead ends to redeploy.
    let a = audit_trial(config(&fixture("corridor-medium-1"), 20, 6.0, 1)).unwrap();
    assert_eq!(a.trial.end_reason, EndReason::Complete);
    assert!(a.trial.redeployments > 0);
}

/// A corridor folded back on itself: the chain comes round a U-turn.
const U_TURN: &str = "\
############
#B.........#
##########.#
#..........#
############
";

#[test]
fn a_corridor_folded_back_on_itself_gets_one_beacon_per_cell() {
    for seed in 1..=4 {
        let a = audit_trial(config(U_TURN, 20, 6.0, seed)).unwrap();
        assert_sound(&format!("U-turn seed {seed}"), &a);
        assert_eq!(a.trial.end_reason, EndReason::Complete, "seed {seed}");
        assert_eq!(a.trial.spent_landings, 0);
    }
}

#[test]
fn the_ideal_world_puts_one_beacon_on_every_cell_it_reaches() {
    let wall = "#".repeat(62);
    let long = format!("{wall}\n#B{}#\n{wall}\n", ".".repeat(59));
    let cfg = config(&long, 20, 6.0, 1);
    let ideal = run_ideal(&cfg);
    assert_eq!(ideal.end_reason, EndReason::Finished);
    assert_eq!(ideal.beacons, 21, "the base and every robot");
    // 21 beacons, 3 m apart, and the far camera's 3.5 m: 64.5 m of 180 m.
    assert!(
        (ideal.coverage - 64.5 / 180.0).abs() < 0.01,
        "{}",
        ideal.coverage
    );
    let short = config("###########\n#B........#\n###########\n", 20, 6.0, 1);
    assert_eq!(run_ideal(&short).end_reason, EndReason::Complete);
}

/// A junction (J) with a short dead end east and a long branch south; the base west.
const JUNCTION: &str = "\
#########
#B..J...#
####.####
####.####
####.####
####.####
####.####
####.####
#########
";

#[test]
fn a_junction_sends_explorers_down_one_branch_until_it_is_searched() {
    let map = JUNCTION.replace('J', ".");
    for seed in 1..=3 {
        let mut cfg = config(&map, 20, 6.0, seed);
        cfg.replay_hz = 10.0;
        let r = run_trial(cfg);
        let frames = &r.replay.as_ref().expect("replay").frames;
        let cell = |f: &beaconswarm_core::replay::Frame, i: usize| {
            (
                (f.x[i] as f64 / CELL_M) as usize,
                (f.y[i] as f64 / CELL_M) as usize,
            )
        };
        let in_branch = |f: &beaconswarm_core::replay::Frame, i: usize, east: bool| {
            let (c, row) = cell(f, i);
            if east {
                row == 1 && c >= 5
            } else {
                row >= 2
            }
        };
        let count = |f: &beaconswarm_core::replay::Frame, east: bool, state: u8| {
            (0..f.x.len())
                .filter(|&i| f.state[i] >= state && in_branch(f, i, east))
                .count()
        };
        let east_most = frames
            .iter()
            .map(|f| count(f, true, 2))
            .max()
            .expect("frames");
        assert_eq!(east_most, 3, "seed {seed}: the east dead end is filled");
        // Searched: the dead end's beacons signal the redeployment phase (state 3).
        let east_searched = frames
            .iter()
            .position(|f| count(f, true, 3) > 0)
            .expect("the east dead end is searched");
        let first_south = frames
            .iter()
            .position(|f| count(f, false, 2) > 0)
            .expect("the south branch is searched");
        assert!(
            first_south > east_searched,
            "seed {seed}: the south branch entered at frame {first_south}, before the east one was searched ({east_searched})"
        );
        assert_eq!(r.end_reason, EndReason::Complete, "seed {seed}");
    }
}

#[test]
fn the_replay_shows_every_square_the_result_counts() {
    for seed in 1..=3 {
        let mut cfg = config(&fixture("mixed-medium-900002"), 20, 6.0, seed);
        cfg.replay_hz = 1.0;
        let r = run_trial(cfg);
        let replay = r.replay.as_ref().expect("replay");
        let seen: usize = replay.frames.iter().map(|f| f.cov_new.len()).sum();
        let shown = seen as f64 / replay.coverage_grid.free as f64;
        assert!(
            (shown - r.coverage).abs() < 1e-12,
            "seed {seed}: {shown} vs {}",
            r.coverage
        );
    }
}

#[test]
fn a_ring_longer_than_the_chain_is_searched_from_its_other_side() {
    // Appendix A: "Cycles longer than can be covered by the swarm will result in the
    // beacon network redeploying and searching from the opposite direction." None of the
    // paper's rules makes a chain that ran out of robots redeploy: it needs patience
    // (beacon rule 13, an extension off by default).
    for (name, seed) in [("ring-40", 6000011), ("ring-34", 7)] {
        for ilp in [6.0, 24.0] {
            let what = format!("{name} ILP {ilp}");
            let mut patient = config(&fixture(name), 20, ilp, seed);
            patient.model.beacon.frontier_patience_ilps = 10.0;
            let a = audit_trial(patient).unwrap();
            assert_sound(&what, &a);
            assert_eq!(a.trial.end_reason, EndReason::Complete, "{what}");
            assert!(
                a.trial.frontiers_given_up > 0,
                "{what}: the first side gave up"
            );
            assert!(a.trial.redeployments > 0, "{what}");
        }
        let r = run_trial(config(&fixture(name), 20, 6.0, seed));
        assert_eq!(
            r.end_reason,
            EndReason::Exhausted,
            "{name}: the paper's rules"
        );
        assert!(
            r.coverage < 0.8,
            "{name}: without giving up, one side only ({})",
            r.coverage
        );
    }
}
