//! The paper's rules and our departures from them (docs/model.md, "Departures from the
//! paper"), each switch's behaviour on real simulated trials: how a search that cannot
//! go on ends, when a redeploying chain's beacons leave, where explorers go once the
//! search is over, the `paper` profile, and where the time goes.

use beaconswarm_core::api;
use beaconswarm_core::params::{ModelParams, Profile, SearchOver, WaitStart};
use beaconswarm_core::trial::{run_trial, EndReason, Life, Steppable, TrialConfig};
use beaconswarm_core::world::parse_map;

const SEEDS: [u64; 3] = [1, 2, 3];

/// A straight east-west corridor of `cells` cells with the base at the west end.
fn straight(cells: usize) -> String {
    let wall = "#".repeat(cells + 2);
    format!("{wall}\n#B{}#\n{wall}\n", ".".repeat(cells - 1))
}

fn config(map: &str, robots: usize, seed: u64, model: ModelParams) -> TrialConfig {
    let mut cfg = TrialConfig::paper(parse_map(map).expect("test map parses"), robots, seed);
    cfg.model = model;
    cfg
}

#[test]
fn a_chain_that_runs_out_of_robots_ends_exhausted_soon_after_its_last_beacon() {
    for seed in SEEDS {
        let r = run_trial(config(&straight(40), 10, seed, ModelParams::default()));
        assert_eq!(r.end_reason, EndReason::Exhausted, "seed {seed}");
        assert_eq!(r.beacons_final, 11, "every robot hangs in the chain");
        assert_eq!(r.redeployments, 0);
        // The last robot launches at 60 s and flies 10 cells: the end follows within
        // a couple of minutes, not at the time cap.
        assert!(
            r.sim_time_s < 200.0,
            "seed {seed}: ended at {}",
            r.sim_time_s
        );
        assert!(r.beacons.iter().any(|b| b.frontier_dirs.contains(&true)));
    }
}

#[test]
fn with_patience_the_same_chain_gives_up_and_finishes() {
    let mut m = ModelParams::default();
    m.beacon.frontier_patience_ilps = 10.0;
    for seed in SEEDS {
        let r = run_trial(config(&straight(40), 10, seed, m.clone()));
        assert_eq!(r.end_reason, EndReason::Finished, "seed {seed}");
        assert!(r.frontiers_given_up > 0);
        assert!(
            r.beacons.iter().all(|b| !b.frontier_dirs.contains(&true)),
            "seed {seed}: no frontier is left once the last one gave up"
        );
        assert!(r.time_parts_s.patience > 30.0, "it waited its patience");
    }
}

/// The times at which each robot stopped being an attached beacon (detached), in order.
fn detach_times(mut sim: Box<dyn Steppable>) -> Vec<f64> {
    let mut was = vec![false; sim.len()];
    let mut times = Vec::new();
    while sim.end_reason().is_none() {
        sim.tick();
        let snap = sim.snapshot();
        for (i, life) in snap.life.iter().enumerate() {
            let beacon = *life == Life::Beacon;
            if was[i] && *life == Life::Detaching {
                times.push(snap.t);
            }
            was[i] = beacon;
        }
    }
    times
}

/// A dead-end branch off a corridor: the branch north of the junction is 4 cells, the
/// corridor goes on east out of the swarm's reach, so the branch's chain redeploys.
const BRANCH: &str = "\
###########
#.#########
#.#########
#.#########
#.#########
#B........#
###########
";

fn stepped(model: ModelParams, seed: u64, ilp_s: f64) -> Box<dyn Steppable> {
    let cfg = serde_json::json!({
        "map": BRANCH, "robots": 6, "ilp_s": ilp_s, "seed": seed, "time_cap_s": 900.0,
        "stop_at_complete": false, "model": serde_json::to_value(model).unwrap(),
    });
    api::steppable(&cfg.to_string()).unwrap()
}

#[test]
fn a_redeploying_chain_leaves_one_ilp_apart_unless_its_waits_overlap() {
    let ilp = 12.0;
    for seed in SEEDS {
        let times = detach_times(stepped(ModelParams::default(), seed, ilp));
        assert!(
            times.len() >= 3,
            "seed {seed}: the branch redeploys ({times:?})"
        );
        let gaps: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
        assert!(
            gaps.iter().all(|g| *g >= ilp - 0.5),
            "seed {seed}: each beacon waits one ILP after the one before left: {times:?}"
        );
        let mut m = ModelParams::default();
        m.beacon.detach_wait_from = WaitStart::Phase;
        let times = detach_times(stepped(m, seed, ilp));
        let gaps: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
        assert!(
            gaps.iter().any(|g| *g < ilp / 2.0),
            "seed {seed}: waits started with the phase overlap: {times:?}"
        );
    }
}

/// Where the robots that landed are, at the end of a stepped trial, and the base.
fn landed_at(mut sim: Box<dyn Steppable>) -> (Vec<[f64; 3]>, [f64; 3]) {
    while sim.end_reason().is_none() {
        sim.tick();
    }
    let snap = sim.snapshot();
    let landed = (0..snap.life.len())
        .filter(|&i| snap.life[i] == Life::Landed)
        .map(|i| snap.pos[i])
        .collect();
    (landed, snap.pos[0])
}

#[test]
fn once_the_search_is_over_explorers_fly_home_or_land_where_they_are() {
    // A hall with more robots than it needs: the search ends with robots in the air.
    let hall = "#########\n#B......#\n#.......#\n#.......#\n#########\n";
    let far = |landed: &[[f64; 3]], base: [f64; 3]| {
        landed
            .iter()
            .filter(|p| (p[0] - base[0]).hypot(p[1] - base[1]) > 4.5)
            .count()
    };
    let run = |search_over: SearchOver, seed: u64| {
        let mut m = ModelParams::default();
        m.explorer.search_over = search_over;
        // Issue 9's giving way: no explorer is pushed out of range in the crowd and lands
        // lost (the paper's avoidance can do that at an ILP of 1 s), so every landing
        // here is one the search's end made.
        m.explorer.give_way = true;
        let cfg = serde_json::json!({
            "map": hall, "robots": 30, "ilp_s": 1.0, "seed": seed, "stop_at_complete": false,
            "model": serde_json::to_value(m).unwrap(),
        });
        landed_at(api::steppable(&cfg.to_string()).unwrap())
    };
    let (mut home_far, mut here_far) = (0, 0);
    for seed in SEEDS {
        let (landed, base) = run(SearchOver::ReturnToBase, seed);
        assert!(!landed.is_empty(), "seed {seed}: robots were left to land");
        home_far += far(&landed, base);
        let (landed, base) = run(SearchOver::LandHere, seed);
        here_far += far(&landed, base);
    }
    assert_eq!(
        home_far, 0,
        "flying home, robots land where the base guides them"
    );
    assert!(
        here_far > 0,
        "landing where they are, some land far from the base"
    );
}

#[test]
fn the_paper_profile_is_its_values_under_the_configs_own() {
    let paper = Profile::named("paper").unwrap();
    let cfg = serde_json::json!({
        "map": straight(6), "robots": 6, "seed": 4, "profile": "paper",
        "model": {"explorer": {"give_way": true}},
    });
    let r: serde_json::Value =
        serde_json::from_str(&api::run_trial(&cfg.to_string()).unwrap()).unwrap();
    assert_eq!(r["end_reason"], "complete");
    let m = paper.model();
    assert!(!m.explorer.give_way && !m.beacon.strict_dfs);
    let bad = serde_json::json!({"map": straight(4), "profile": "papers"});
    let err = api::run_trial(&bad.to_string()).unwrap_err();
    assert!(err.contains("profile") && err.contains("paper"), "{err}");
}

#[test]
fn a_trials_time_and_its_beacons_seconds_add_up_by_phase() {
    let map = straight(40);
    for seed in SEEDS {
        let r = run_trial(config(&map, 10, seed, ModelParams::default()));
        let t = r.time_parts_s;
        assert!(
            (t.total() - r.sim_time_s).abs() < 1e-6,
            "{t:?} vs {}",
            r.sim_time_s
        );
        assert!(
            (t.launching - 60.0).abs() < 0.11,
            "robot 10 launches at 60 s: {t:?}"
        );
        let beacon_w = 5.0;
        let b = r.beacon_parts_s.total() * beacon_w;
        assert!(
            (b - r.energy_j.beacon).abs() < 1e-6,
            "{b} vs {}",
            r.energy_j.beacon
        );
    }
}

#[test]
fn inf_is_a_value_of_patience_and_refused_where_a_finite_number_is_needed() {
    let ok = serde_json::json!({
        "map": straight(4), "model": {"beacon": {"frontier_patience_ilps": "inf"}},
    });
    api::check_trial(&ok.to_string()).unwrap();
    let bad = serde_json::json!({"map": straight(4), "model": {"radio": {"range_m": "inf"}}});
    let err = api::check_trial(&bad.to_string()).unwrap_err();
    assert!(err.starts_with("model.radio.range_m"), "{err}");
    let word = serde_json::json!({"map": straight(4), "model": {"radio": {"range_m": "far"}}});
    let err = api::check_trial(&word.to_string()).unwrap_err();
    assert!(err.contains("model.radio.range_m"), "{err}");
}

#[test]
fn every_literal_reading_of_the_new_switches_still_searches_a_short_corridor() {
    // Issue 36's switches, each at the paper's literal reading alone: a corridor the
    // swarm can fill is still searched to the end, whatever the reading.
    let readings = [
        (
            "beacon",
            "corridor_test",
            serde_json::json!("opposing_walls"),
        ),
        ("beacon", "occupied_label", serde_json::json!(false)),
        ("beacon", "skip_pointing_back", serde_json::json!(false)),
        ("beacon", "detach_needs_frontier", serde_json::json!(false)),
        ("explorer", "avoid_robots", serde_json::json!("rays")),
        ("explorer", "lost_land_s", serde_json::json!("inf")),
        ("explorer", "filter_alpha", serde_json::json!(1.0)),
        ("body", "noise_kind", serde_json::json!("force")),
    ];
    for (section, key, value) in readings {
        for seed in SEEDS {
            let cfg = serde_json::json!({
                "map": straight(6), "robots": 6, "seed": seed,
                "model": {section: {key: value}},
            });
            let r: serde_json::Value =
                serde_json::from_str(&api::run_trial(&cfg.to_string()).unwrap()).unwrap();
            assert_eq!(r["end_reason"], "complete", "{section}.{key}, seed {seed}");
            assert!(
                r["collisions"].as_u64().unwrap() < 10,
                "{section}.{key}, seed {seed}: {r}"
            );
        }
    }
}
