//! The search's behaviours, each on real simulated trials over several seeds.

use beaconswarm_core::energy::BeaconMode;
use beaconswarm_core::trial::{run_trial, EndReason, TrialConfig, TrialResult};
use beaconswarm_core::world::{self, parse_map, Kind, Level, SizeParams, CELL_M};
use rayon::prelude::*;

fn config(map: &str, robots: usize, seed: u64) -> TrialConfig {
    TrialConfig::paper(parse_map(map).expect("test map parses"), robots, seed)
}

/// A straight east-west corridor of `cells` cells with the base at the west end.
fn straight(cells: usize) -> String {
    let wall = "#".repeat(cells + 2);
    format!("{wall}\n#B{}#\n{wall}\n", ".".repeat(cells - 1))
}

fn cell_of(x: f64, y: f64) -> (usize, usize) {
    ((x / CELL_M) as usize, (y / CELL_M) as usize)
}

const SEEDS: [u64; 4] = [1, 2, 3, 4];

#[test]
fn a_short_corridor_gets_a_beacon_on_every_cell() {
    for seed in SEEDS {
        let r = run_trial(config(&straight(8), 20, seed));
        assert_eq!(r.end_reason, EndReason::Complete, "seed {seed}");
        assert_eq!(r.coverage, 1.0);
        let mut cells: Vec<_> = r.beacons.iter().map(|b| cell_of(b.x, b.y)).collect();
        cells.sort();
        assert_eq!(
            cells,
            (1..=8).map(|c| (c, 1)).collect::<Vec<_>>(),
            "seed {seed}"
        );
    }
}

#[test]
fn a_long_corridor_gets_a_single_chain_and_ends_exhausted() {
    for seed in SEEDS {
        let r = run_trial(config(&straight(60), 20, seed));
        assert_eq!(r.end_reason, EndReason::Exhausted, "seed {seed}");
        assert_eq!(r.beacons.len(), 21, "every robot is a beacon");
        let mut xs: Vec<f64> = r.beacons.iter().map(|b| b.x).collect();
        xs.sort_by(f64::total_cmp);
        for pair in xs.windows(2) {
            assert!(
                (2.0..4.0).contains(&(pair[1] - pair[0])),
                "lattice spacing {:?}",
                pair
            );
        }
        // 21 beacons 3 m apart see about 21 * 3 m (+ the chain's far end) of 180 m.
        assert!(
            (0.33..0.40).contains(&r.coverage),
            "coverage {}",
            r.coverage
        );
        let mut fwd: Vec<u8> = r.beacons.iter().map(|b| b.fwd).collect();
        fwd.sort();
        assert_eq!(
            fwd,
            (1..=21).collect::<Vec<u8>>(),
            "hop-counts count along the chain"
        );
    }
}

/// A T: the base at the foot of a stem going north; a short dead end east, a long branch west.
const TEE: &str = "\
######################
#................J...#
################.#####
################.#####
################B#####
######################
";

#[test]
fn a_t_junction_is_searched_clockwise_and_the_dead_end_redeploys() {
    let map = TEE.replace('J', ".");
    for seed in SEEDS {
        let mut cfg = config(&map, 20, seed);
        cfg.replay_hz = 10.0;
        let r = run_trial(cfg);
        let frames = &r.replay.as_ref().unwrap().frames;
        let first_beacon_in = |cols: std::ops::RangeInclusive<usize>| {
            frames.iter().position(|f| {
                (0..f.x.len()).any(|i| {
                    let (c, row) = cell_of(f.x[i] as f64, f.y[i] as f64);
                    f.state[i] >= 2 && row == 1 && cols.contains(&c)
                })
            })
        };
        let east = first_beacon_in(17..=20).expect("the east branch is entered");
        let west = first_beacon_in(1..=15).expect("the west branch is entered");
        assert!(
            east < west,
            "seed {seed}: east (clockwise from north, first) before west"
        );
        assert!(
            r.redeployments >= 4,
            "seed {seed}: the dead end's beacons redeploy"
        );
        assert_eq!(r.end_reason, EndReason::Complete, "seed {seed}");
        assert_eq!(r.coverage, 1.0);
        let east_beacons = r
            .beacons
            .iter()
            .filter(|b| cell_of(b.x, b.y).0 >= 18)
            .count();
        assert_eq!(east_beacons, 0, "seed {seed}: the dead end was emptied");
    }
}

/// A loop of 20 cells around a block, the base on it.
const LOOP: &str = "\
##########
#........#
#.######.#
#.######.#
#B.......#
##########
";

#[test]
fn a_loop_closes_and_its_hop_counts_settle() {
    for seed in SEEDS {
        let mut cfg = config(LOOP, 24, seed);
        cfg.stop_at_complete = false;
        let r = run_trial(cfg);
        assert_ne!(r.end_reason, EndReason::TimeCap, "seed {seed}");
        assert_eq!(r.coverage, 1.0);
        // Lattice neighbours: beacons in cells that share a side.
        for a in &r.beacons {
            for b in &r.beacons {
                let ((ac, ar), (bc, br)) = (cell_of(a.x, a.y), cell_of(b.x, b.y));
                if ac.abs_diff(bc) + ar.abs_diff(br) == 1 {
                    assert!(
                        a.fwd.abs_diff(b.fwd) <= 1,
                        "seed {seed}: neighbours {} and {}",
                        a.fwd,
                        b.fwd
                    );
                }
            }
        }
        // Settled: every beacon but the base has a lattice neighbour one hop nearer the base.
        for a in r.beacons.iter().filter(|a| a.fwd != 1) {
            let parent = r.beacons.iter().any(|b| {
                let ((ac, ar), (bc, br)) = (cell_of(a.x, a.y), cell_of(b.x, b.y));
                ac.abs_diff(bc) + ar.abs_diff(br) == 1 && b.fwd + 1 == a.fwd
            });
            assert!(parent, "seed {seed}: hop-count {} has no parent", a.fwd);
        }
        let far = r.beacons.iter().map(|b| b.fwd).max().unwrap();
        assert!(
            far <= 11,
            "seed {seed}: the network took the shortest way round the loop"
        );
    }
}

#[test]
fn an_open_room_is_covered() {
    let room = "#######\n#.....#\n#.....#\n#..B..#\n#.....#\n#.....#\n#######\n";
    for seed in SEEDS {
        let r = run_trial(config(room, 24, seed));
        assert!(r.coverage >= 0.99, "seed {seed}: coverage {}", r.coverage);
        assert!(r.beacons.iter().filter(|b| b.open_space).count() >= 20);
    }
}

fn generated(kind: Kind, level: Level, seed: u64) -> TrialConfig {
    let map = world::generate(kind, level, &SizeParams::default(), seed).unwrap();
    let robots = match (kind, level) {
        (Kind::Open, Level::Low) => 15,
        (Kind::Open, Level::Medium) => 18,
        _ => 20,
    };
    TrialConfig {
        map: map.into(),
        ..config("###\n#B#\n###\n", robots, seed)
    }
}

fn generated_trials() -> Vec<(Kind, Level, u64, TrialResult)> {
    let kinds = [
        (Kind::Corridor, Level::Low),
        (Kind::Corridor, Level::Medium),
        (Kind::Corridor, Level::High),
        (Kind::Open, Level::Low),
        (Kind::Open, Level::Medium),
        (Kind::Open, Level::High),
        (Kind::Mixed, Level::Medium),
    ];
    let jobs: Vec<_> = kinds
        .iter()
        .flat_map(|&(k, l)| (1..=20).map(move |s| (k, l, s)))
        .collect();
    jobs.into_par_iter()
        .map(|(k, l, s)| (k, l, s, run_trial(generated(k, l, s))))
        .collect()
}

#[test]
fn generated_buildings_end_without_the_time_cap_and_keep_the_physics_honest() {
    for (kind, level, seed, r) in generated_trials() {
        let what = format!("{kind:?} {level:?} seed {seed}");
        assert_ne!(r.end_reason, EndReason::TimeCap, "{what}");
        assert_eq!(r.wall_violations, 0, "{what}: a robot inside a wall");
        let e = r.energy_j;
        assert!(
            (e.flight + e.beacon + e.ground - e.total).abs() < 1e-6 * e.total.max(1.0),
            "{what}"
        );
        assert!(e.flight > 0.0 && e.beacon > 0.0 && e.ground > 0.0, "{what}");
        assert!(r.coverage > 0.2 && r.coverage <= 1.0, "{what}");
        let map = generated(kind, level, seed).map;
        for b in &r.beacons {
            assert!(!map.is_wall_at(b.x, b.y), "{what}: a beacon in a wall");
        }
    }
}

#[test]
fn same_seed_same_bits_other_seed_other_trial() {
    let run = |seed| {
        serde_json::to_string(&run_trial(generated(Kind::Mixed, Level::Medium, seed))).unwrap()
    };
    assert_eq!(run(5), run(5));
    let a = run_trial(generated(Kind::Mixed, Level::Medium, 5));
    let mut other = generated(Kind::Mixed, Level::Medium, 5);
    other.seed = 6;
    let b = run_trial(other);
    assert_ne!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap()
    );
}

#[test]
fn hovering_beacons_cost_more_energy_than_ceiling_beacons() {
    // Compared as mean power (energy per simulated second): trials differ in length
    // (a chain that runs out of robots waits its patience, then searches on), and
    // their length, not their beacons, would decide a comparison of energies.
    let power = |r: &TrialResult, joules: f64| joules / r.sim_time_s;
    for seed in SEEDS {
        let ceiling = run_trial(generated(Kind::Mixed, Level::Medium, seed));
        let mut cfg = generated(Kind::Mixed, Level::Medium, seed);
        cfg.beacon_mode = BeaconMode::Hover;
        let hover = run_trial(cfg);
        assert!(
            power(&hover, hover.energy_j.total) > 2.0 * power(&ceiling, ceiling.energy_j.total),
            "seed {seed}"
        );
        assert!(
            power(&hover, hover.energy_j.beacon) > 10.0 * power(&ceiling, ceiling.energy_j.beacon),
            "seed {seed}"
        );
    }
}

#[test]
fn the_all_flying_benchmark_keeps_every_robot_in_the_air_to_the_cap() {
    let room = format!(
        "{}\n{}",
        "#".repeat(22),
        "#....................#\n".repeat(20)
    );
    let room = format!("{room}{}\n", "#".repeat(22)).replacen('.', "B", 1);
    let mut cfg = config(&room, 50, 3);
    cfg.model.launch.policy = beaconswarm_core::params::LaunchPolicy::BenchScatter;
    cfg.time_cap_s = 60.0;
    let r = run_trial(cfg);
    assert_eq!(r.end_reason, EndReason::TimeCap);
    assert_eq!(r.beacons.len(), 1, "only the base is a beacon");
    assert_eq!(r.landed, 0);
    assert_eq!(r.ticks, 600);
    assert_eq!(
        r.robot_steps,
        600 * 51,
        "every robot and the base, every tick"
    );
    assert!((r.flight_time_s - 50.0 * 60.0).abs() < 1e-6);
    assert_eq!(r.wall_violations, 0);
}

#[test]
fn robot_steps_count_only_robots_in_the_air_or_attached() {
    let r = run_trial(config(&straight(8), 20, 1));
    assert!(r.robot_steps > r.ticks, "the base and some explorers");
    assert!(
        r.robot_steps < r.ticks * 21,
        "robots waiting on the ground are not counted"
    );
}
