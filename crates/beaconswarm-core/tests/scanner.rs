//! The scanner generalisation (`stirling2010_scanner`, docs/model.md "Scanner beacons")
//! on whole simulated trials: at K = 4 it is the paper's algorithm bit for bit; at
//! K = 16 it searches a corridor turned by 30 degrees (where the paper's cannot start),
//! redeploys from a dead end, and its forwards hop-counts are a shortest-path gradient.

use beaconswarm_core::geom::Vec2;
use beaconswarm_core::trial::{run_trial, BeaconState, EndReason, TrialConfig, TrialResult};
use beaconswarm_core::world::{self, Kind, Level, Raster, SizeParams, World};

const SCANNER: &str = "stirling2010_scanner";

/// A raster of `w` x `h` m at 0.05 m, floor where `free(p)` holds at a pixel's centre.
fn raster(w: f64, h: f64, free: impl Fn(Vec2) -> bool, base: Vec2) -> World {
    let res = 0.05;
    let (cols, rows) = ((w / res).round() as usize, (h / res).round() as usize);
    let pixels: Vec<bool> = (0..rows * cols)
        .map(|i| {
            free(Vec2::new(
                ((i % cols) as f64 + 0.5) * res,
                ((i / cols) as f64 + 0.5) * res,
            ))
        })
        .collect();
    let mut plan = Raster::from_free(res, cols, rows, &pixels).unwrap();
    plan.place_base(base).unwrap();
    World::Raster(plan)
}

/// Whether `p` lies in the 3 m wide corridor from `a` to `b`.
fn in_corridor(p: Vec2, a: Vec2, b: Vec2) -> bool {
    let axis = b - a;
    let len = axis.norm();
    let u = axis * (1.0 / len);
    let rel = p - a;
    let along = rel.dot(u);
    let across = rel.x * u.y - rel.y * u.x;
    (0.0..=len).contains(&along) && across.abs() <= 1.5
}

/// The point `along` m from `from` at `bearing` degrees clockwise from North (y south).
fn towards(from: Vec2, bearing: f64, along: f64) -> Vec2 {
    from + Vec2::from_bearing(bearing.to_radians()) * along
}

fn trial(map: World, algorithm: &str, robots: usize, seed: u64) -> TrialResult {
    let mut cfg = TrialConfig::paper(map, robots, seed);
    cfg.algorithm = algorithm.to_string();
    run_trial(cfg)
}

/// The beacons' forwards hop-counts form the gradient of Appendix A on the network
/// of beacons within radio range: the base 1, every other beacon known (> 0), one more
/// than some beacon within range, and never fewer than its hops in that network.
fn assert_hop_counts(beacons: &[BeaconState], range: f64) {
    let at = |b: &BeaconState| Vec2::new(b.x, b.y);
    let near = |a: &BeaconState, b: &BeaconState| a.id != b.id && (at(a) - at(b)).norm() <= range;
    assert_eq!(beacons[0].id, 0, "the base is listed first");
    assert_eq!(beacons[0].fwd, 1, "the base's forwards hop-count");
    // Hops from the base in the radio network (breadth first).
    let mut hops = vec![usize::MAX; beacons.len()];
    hops[0] = 0;
    let mut frontier = vec![0];
    while let Some(i) = frontier.pop() {
        for (j, b) in beacons.iter().enumerate() {
            if near(&beacons[i], b) && hops[j] > hops[i] + 1 {
                hops[j] = hops[i] + 1;
                frontier.push(j);
            }
        }
    }
    for (j, b) in beacons.iter().enumerate().skip(1) {
        assert!(b.fwd > 0, "beacon {} knows no route home", b.id);
        assert!(
            beacons.iter().any(|c| near(b, c) && c.fwd + 1 == b.fwd),
            "beacon {} (forwards {}) hears no beacon of {}",
            b.id,
            b.fwd,
            b.fwd - 1
        );
        assert!(hops[j] != usize::MAX, "beacon {} is cut off", b.id);
        assert!(
            usize::from(b.fwd) > hops[j],
            "beacon {}: forwards {} shorter than its {} hops",
            b.id,
            b.fwd,
            hops[j]
        );
    }
}

#[test]
fn at_four_directions_the_scanner_is_the_paper_bit_for_bit() {
    for (kind, seed) in [(Kind::Corridor, 3), (Kind::Open, 5), (Kind::Mixed, 7)] {
        let map = world::generate(kind, Level::Medium, &SizeParams::default(), seed).unwrap();
        let paper = TrialConfig::paper(map.clone(), 20, seed);
        let mut cfg = TrialConfig::paper(map, 20, seed);
        cfg.algorithm = SCANNER.to_string();
        let s = &mut cfg.model.scanner;
        let b = &paper.model.beacon;
        s.directions = 4;
        s.sector_half_width_deg = b.sector_half_width_deg;
        s.sector_keep_deg = b.sector_keep_deg;
        s.link_sure_deg = b.link_sure_deg;
        s.occupied_radius_m = b.occupied_radius_m;
        s.points_back_steps = 0;
        s.guide_commit = paper.model.explorer.guide_commit;
        s.bridge_gaps = false;
        s.give_way = paper.model.explorer.give_way;
        let (a, z) = (run_trial(paper), run_trial(cfg));
        let json = |r: &TrialResult| {
            let mut v = serde_json::to_value(r).unwrap();
            v.as_object_mut().unwrap().remove("algorithm");
            v
        };
        assert!(a.coverage > 0.3, "{kind:?}: a real search ({})", a.coverage);
        assert_eq!(json(&a), json(&z), "{kind:?} seed {seed}");
    }
}

#[test]
fn a_corridor_turned_by_thirty_degrees_is_searched() {
    // 30 m along bearing 60 (30 degrees off East), the base 1.5 m from its west end.
    let a = Vec2::new(3.0, 24.0);
    let b = towards(a, 60.0, 30.0);
    let map = raster(36.0, 30.0, |p| in_corridor(p, a, b), towards(a, 60.0, 1.5));
    let scanner = trial(map.clone(), SCANNER, 12, 1);
    let paper = trial(map, "stirling2010", 12, 1);
    eprintln!(
        "turned corridor: scanner {:.3} ({:?}), cardinal {:.3}",
        scanner.coverage, scanner.end_reason, paper.coverage
    );
    assert!(
        paper.coverage < 0.3,
        "the cardinal rules cannot start here: {}",
        paper.coverage
    );
    assert!(
        scanner.coverage > 0.9,
        "the scanner searches the turned corridor: {} ({:?})",
        scanner.coverage,
        scanner.end_reason
    );
    assert_hop_counts(&scanner.beacons, 4.0);
}

#[test]
fn a_dead_end_redeploys_to_the_other_branch() {
    // A corridor turned by 30 degrees, the base in its middle: 13.5 m either way, more
    // than 6 robots can hold at once, so one branch must be searched, then left.
    let mid = Vec2::new(18.0, 15.0);
    let (a, b) = (towards(mid, 240.0, 13.5), towards(mid, 60.0, 13.5));
    let map = raster(36.0, 30.0, |p| in_corridor(p, a, b), mid);
    let mut redeployed = 0;
    for seed in [1, 2] {
        let r = trial(map.clone(), SCANNER, 6, seed);
        eprintln!(
            "dead end, seed {seed}: {:.3} ({:?}), {} redeployments, {} beacons at the end",
            r.coverage,
            r.end_reason,
            r.redeployments,
            r.beacons.len()
        );
        assert!(
            r.coverage > 0.9,
            "seed {seed}: both branches searched: {} ({:?}, {} redeployments)",
            r.coverage,
            r.end_reason,
            r.redeployments
        );
        redeployed += r.redeployments;
        assert_hop_counts(&r.beacons, 4.0);
    }
    assert!(redeployed > 0, "the first branch's beacons left it");
}

#[test]
fn hop_counts_stay_a_gradient_in_a_hall_with_a_corridor() {
    // An open 15 m x 12 m hall turned by 30 degrees with a turned corridor out of it:
    // dispersion by the reverse gradient, then the corridor's chain.
    let c = Vec2::new(18.0, 18.0);
    let axis = Vec2::from_bearing(60f64.to_radians());
    let side = Vec2::new(-axis.y, axis.x);
    let hall = |p: Vec2| {
        let r = p - c;
        r.dot(axis).abs() <= 7.5 && r.dot(side).abs() <= 6.0
    };
    let out = (c + axis * 7.0, c + axis * 16.0);
    let map = raster(40.0, 36.0, |p| hall(p) || in_corridor(p, out.0, out.1), c);
    let r = trial(map, SCANNER, 20, 3);
    let open = r.beacons.iter().filter(|b| b.open_space).count();
    eprintln!(
        "hall: {:.3} ({:?}), {} beacons, {open} in open space",
        r.coverage,
        r.end_reason,
        r.beacons.len()
    );
    assert!(
        r.coverage > 0.8,
        "searched: {} ({:?})",
        r.coverage,
        r.end_reason
    );
    assert!(
        r.beacons.iter().any(|b| b.open_space),
        "the hall's beacons find open space"
    );
    assert_hop_counts(&r.beacons, 4.0);
}

#[test]
fn an_explorer_bridges_a_radio_gap_that_closes_a_loop() {
    // The paper's corridor building (medium branching, seed 1): round its loop the two
    // chains end 4-4.5 m apart, beyond the 4 m radio range, each offering a place within
    // 1.5 m of the other end. Counting that other end as taking the place, explorers fly
    // round the loop for good (batteries spent, the search exhausted at 0.56); an explorer
    // that counts only beacons its guide can hear attaches there and links the two.
    let map = world::generate(Kind::Corridor, Level::Medium, &SizeParams::default(), 1).unwrap();
    for seed in [3, 7, 12] {
        let run = |bridge: bool| {
            let mut cfg = TrialConfig::paper(map.clone(), 20, seed);
            cfg.algorithm = SCANNER.to_string();
            cfg.model.scanner.bridge_gaps = bridge;
            run_trial(cfg)
        };
        let (on, off) = (run(true), run(false));
        eprintln!(
            "seed {seed}: bridged {:.3} {:?} ({} spent), not {:.3} {:?} ({} spent)",
            on.coverage,
            on.end_reason,
            on.spent_landings,
            off.coverage,
            off.end_reason,
            off.spent_landings
        );
        assert!(
            off.coverage < 0.7 && off.spent_landings > 0,
            "seed {seed}: without the bridge the explorers circle the loop"
        );
        assert_eq!(on.end_reason, EndReason::Complete, "seed {seed}");
        assert_eq!(on.spent_landings, 0, "seed {seed}: no battery spent");
    }
}

#[test]
fn explorers_giving_way_are_not_pushed_out_of_range() {
    // The paper's corridor building (medium branching, seed 1). With every explorer
    // avoiding every other alike, the queue behind the first explorer at a frontier pushes
    // it past its place and out of radio range: it hears no beacon and lands, and a crowd
    // can form (seed 5: 2,836 collisions, exhausted at 0.74). The nearer one having the way,
    // none is lost and every trial completes.
    let map = World::Grid(
        world::generate(Kind::Corridor, Level::Medium, &SizeParams::default(), 1).unwrap(),
    );
    for seed in [1, 2, 4, 5, 8] {
        let run = |give_way: bool| {
            let mut cfg = TrialConfig::paper(map.clone(), 20, seed);
            cfg.algorithm = SCANNER.to_string();
            cfg.model.scanner.give_way = give_way;
            run_trial(cfg)
        };
        let (on, off) = (run(true), run(false));
        eprintln!(
            "seed {seed}: giving way {:.3} {:?}, {} landed, {:.0} s lost, {} collisions; \
             not {:.3} {:?}, {} landed, {:.0} s lost, {} collisions",
            on.coverage,
            on.end_reason,
            on.landed,
            on.flight_parts_s.lost,
            on.collisions,
            off.coverage,
            off.end_reason,
            off.landed,
            off.flight_parts_s.lost,
            off.collisions
        );
        assert!(
            off.landed > 0 && off.flight_parts_s.lost >= 5.0,
            "seed {seed}: without giving way explorers are lost"
        );
        assert_eq!(on.end_reason, EndReason::Complete, "seed {seed}");
        assert_eq!(on.landed, 0, "seed {seed}: no explorer landed lost");
        assert!(
            on.collisions <= 50,
            "seed {seed}: {} collisions",
            on.collisions
        );
    }
}
