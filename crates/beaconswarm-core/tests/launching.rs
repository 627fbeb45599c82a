//! The launch policies that read local cues (docs/model.md, "Launching by need"), on
//! real trials stepped tick by tick: density and gated release a robot exactly when
//! the base beacon hears fewer than k explorers; demand and gated launch no robot
//! while no frontier asks, and demand none while an explorer is on its way; the quiet
//! detach cue lets no beacon leave while it hears an explorer; every take-off is
//! recorded with its reason.

use beaconswarm_core::geom::Vec2;
use beaconswarm_core::params::{DetachCue, LaunchPolicy};
use beaconswarm_core::trial::{registry, run_trial, EndReason, Life, Snapshot, TrialConfig};
use beaconswarm_core::world::{self, GridMap, Kind, Level, SizeParams, World};

/// The paper's trial on a generated building, with `robots` robots and `policy`.
fn config(kind: Kind, seed: u64, robots: usize, policy: LaunchPolicy) -> TrialConfig {
    let map = world::generate(kind, Level::Medium, &SizeParams::default(), seed).unwrap();
    let mut cfg = TrialConfig::paper(map, robots, seed);
    cfg.model.launch.policy = policy;
    cfg
}

/// A straight corridor of `cells` free cells, the base at its west end.
fn straight(cells: usize) -> GridMap {
    let wall = "#".repeat(cells + 2);
    world::parse_map(&format!("{wall}\n#B{}#\n{wall}\n", ".".repeat(cells - 1))).unwrap()
}

/// Robots in the air that send an explorer's message (attaching robots send a beacon's).
fn explorer(life: Life) -> bool {
    matches!(
        life,
        Life::TakingOff | Life::Flying | Life::Detaching | Life::Landing
    )
}

/// The explorers robot `i` hears in snapshot `s`: within the radio range (3-D), with
/// line of sight on `map` (the radio's own rule; a perfect radio hears all of them).
fn explorers_heard(s: &Snapshot, map: &World, i: usize, range: f64) -> Vec<usize> {
    let at = s.pos[i];
    (0..s.pos.len())
        .filter(|&j| j != i && explorer(s.life[j]))
        .filter(|&j| {
            let p = s.pos[j];
            let d =
                ((p[0] - at[0]).powi(2) + (p[1] - at[1]).powi(2) + (p[2] - at[2]).powi(2)).sqrt();
            d <= range && map.line_of_sight(Vec2::new(at[0], at[1]), Vec2::new(p[0], p[1]))
        })
        .collect()
}

/// Steps the trial to its end; calls `each(before, after)` with the snapshots around
/// every tick (`before` also being what the robots sensed at that tick's control step).
fn step(cfg: TrialConfig, mut each: impl FnMut(&Snapshot, &Snapshot)) -> EndReason {
    let stepper = registry::stepper(&cfg.algorithm).unwrap();
    let mut sim = stepper(cfg);
    let mut before = sim.snapshot();
    loop {
        sim.tick();
        let after = sim.snapshot();
        each(&before, &after);
        if let Some(reason) = sim.end_reason() {
            return reason;
        }
        before = after;
    }
}

/// Robots that took off between two snapshots.
fn took_off(before: &Snapshot, after: &Snapshot) -> Vec<usize> {
    (1..before.life.len())
        .filter(|&i| before.life[i] == Life::Waiting && after.life[i] != Life::Waiting)
        .collect()
}

#[test]
fn density_releases_a_robot_exactly_when_the_base_hears_fewer_than_k_explorers() {
    for (k, seed) in [(1u16, 3u64), (2, 4)] {
        let mut cfg = config(Kind::Corridor, seed, 14, LaunchPolicy::Density);
        cfg.model.launch.density_k = k;
        let map = cfg.map.clone();
        let (range, spot) = (cfg.model.radio.range_m, cfg.model.launch.spot_m);
        // The base decides at tick n on what it heard at tick n - 1: the robots of the
        // snapshot before that tick (`sensed`), and one that took off in it (`rising`,
        // heard at the take-off spot).
        let mut sensed: Option<Snapshot> = None;
        let mut rising = false;
        let (mut launched, mut withheld) = (0, 0);
        step(cfg, |before, after| {
            let ups = took_off(before, after);
            assert!(ups.len() <= 1, "one robot per base step, got {ups:?}");
            if let Some(s) = sensed.as_ref().filter(|s| s.rev[0] > 0) {
                let heard = explorers_heard(s, &map, 0, range);
                let off_spot = |j: usize| {
                    let (p, b) = (s.pos[j], s.pos[0]);
                    ((p[0] - b[0]).powi(2) + (p[1] - b[1]).powi(2)).sqrt()
                };
                // Range-and-bearing noise (about 6 cm here) blurs the spot's edge; the
                // range is exact.
                let unsure = heard.iter().any(|&j| (off_spot(j) - spot).abs() < 0.25);
                let spot_taken = rising || heard.iter().any(|&j| off_spot(j) < spot);
                let count = heard.len() + usize::from(rising);
                if before.life.contains(&Life::Waiting) {
                    let crowded = count >= usize::from(k);
                    if crowded || !unsure {
                        let go = !crowded && !spot_taken;
                        assert_eq!(
                            !ups.is_empty(),
                            go,
                            "t {:.1}: base heard {heard:?} (k {k}), spot taken {spot_taken}",
                            before.t
                        );
                    }
                    withheld += usize::from(crowded);
                }
            }
            launched += ups.len();
            rising = !ups.is_empty();
            sensed = Some(before.clone());
        });
        assert!(launched >= 10, "k {k}: {launched} launched");
        assert!(
            withheld > 20,
            "k {k}: the cue held the launch back only {withheld} ticks"
        );
    }
}

#[test]
fn demand_and_gated_launch_no_robot_while_no_frontier_asks() {
    // A corridor of 5 cells needs 4 beacons beside the base; 10 robots wait. Demand
    // sends one robot per request; gated may send one more while the last frontier's
    // robot is on its way but not yet heard there. Once no frontier asks, the rest
    // stay on the ground, where the schedule launches them all the same.
    for (policy, most) in [(LaunchPolicy::Demand, 4), (LaunchPolicy::Gated, 5)] {
        let mut cfg = TrialConfig::paper(straight(5), 10, 1);
        cfg.model.launch.policy = policy;
        cfg.stop_at_complete = false;
        let r = run_trial(cfg.clone());
        assert_eq!(r.end_reason, EndReason::Finished, "{policy:?}");
        assert_eq!(r.beacons_final, 5, "{policy:?}: base and 4 beacons");
        let launched = r.launches.len();
        assert!(
            (4..=most).contains(&launched),
            "{policy:?}: {launched} launched"
        );
        cfg.model.launch.policy = LaunchPolicy::Staggered;
        let staggered = run_trial(cfg);
        assert!(
            staggered.launches.len() >= launched + 3,
            "the schedule launches robots nobody asked for: {}",
            staggered.launches.len()
        );
    }
}

#[test]
fn demand_launches_no_robot_while_an_explorer_is_on_its_way() {
    // In a straight corridor every explorer is on the way to its one frontier.
    let mut cfg = TrialConfig::paper(straight(12), 8, 2);
    cfg.model.launch.policy = LaunchPolicy::Demand;
    let mut launched = 0;
    step(cfg.clone(), |before, after| {
        for i in took_off(before, after) {
            let flying: Vec<usize> = (1..before.life.len())
                .filter(|&j| explorer(before.life[j]))
                .collect();
            assert!(
                flying.is_empty(),
                "t {:.1}: robot {i} took off with {flying:?} on their way",
                before.t
            );
            launched += 1;
        }
    });
    assert_eq!(launched, 8);
    // With k = 2 a beacon passes the request on while it hears one explorer.
    cfg.model.launch.demand_k = 2;
    let mut overlapped = false;
    step(cfg, |before, after| {
        overlapped |= !took_off(before, after).is_empty()
            && (1..before.life.len()).any(|j| explorer(before.life[j]));
    });
    assert!(
        overlapped,
        "demand_k = 2 lets a robot go while one is on its way"
    );
}

#[test]
fn the_quiet_cue_lets_no_beacon_detach_while_it_hears_an_explorer() {
    let mut cfg = config(Kind::Corridor, 5, 20, LaunchPolicy::Density);
    cfg.model.beacon.detach_cue = DetachCue::Quiet;
    let map = cfg.map.clone();
    let range = cfg.model.radio.range_m;
    let mut detached = 0;
    step(cfg, |before, after| {
        for i in 1..before.life.len() {
            if before.life[i] == Life::Beacon && after.life[i] == Life::Detaching {
                let heard = explorers_heard(before, &map, i, range);
                assert!(
                    heard.is_empty(),
                    "t {:.1}: beacon {i} left hearing {heard:?}",
                    before.t
                );
                detached += 1;
            }
        }
    });
    assert!(detached >= 3, "{detached} beacons detached");
}

#[test]
fn every_take_off_is_recorded_with_its_reason() {
    let r = run_trial(config(Kind::Mixed, 6, 10, LaunchPolicy::Staggered));
    assert!(!r.launches.is_empty());
    for l in &r.launches {
        assert_eq!(l.policy, LaunchPolicy::Staggered);
        assert!(
            (l.t_s - l.robot as f64 * 6.0).abs() < 0.11,
            "robot {} at {}",
            l.robot,
            l.t_s
        );
        assert!(l.request_from.is_none());
    }
    let mut cfg = config(Kind::Mixed, 6, 10, LaunchPolicy::Demand);
    cfg.replay_hz = 1.0;
    let r = run_trial(cfg);
    assert_eq!(
        r.launches[0].request_from,
        Some("base"),
        "the base asks first"
    );
    assert!(r.launches.iter().all(|l| l.request_from.is_some()));
    let replay = r.replay.expect("replay");
    assert_eq!(
        replay.launches, r.launches,
        "the replay lists the take-offs too"
    );
    let robots: Vec<usize> = r.launches.iter().map(|l| l.robot).collect();
    assert!(
        robots.windows(2).all(|w| w[0] < w[1]),
        "next in line: {robots:?}"
    );
}

#[test]
fn a_quiet_beacon_announces_its_leaving_or_its_place_is_refilled_for_ever() {
    // A room's last beacon turns redeploying and, hearing no explorer, would leave at
    // once: its neighbours never hear it redeploying, call its place empty, and the
    // next robot refills it, again and again (issue 25's census, mixed seed 93000000).
    let mut cfg = config(Kind::Mixed, 93_000_000, 20, LaunchPolicy::Density);
    cfg.model.beacon.detach_cue = DetachCue::Quiet;
    cfg.time_cap_s = 600.0;
    let announced = run_trial(cfg.clone());
    assert_ne!(announced.end_reason, EndReason::TimeCap);
    assert!(announced.redeployments < 40, "{}", announced.redeployments);
    cfg.model.beacon.quiet_announce_s = 0.0;
    let unannounced = run_trial(cfg);
    assert_eq!(unannounced.end_reason, EndReason::TimeCap);
    assert!(
        unannounced.redeployments > 40,
        "{}",
        unannounced.redeployments
    );
}
