//! The generators: the paper's published statistics over 1,000 samples, the
//! compactness the paper's complete-coverage rates imply, and invariants of
//! every generated building over many seeds.

use beaconswarm_core::world::generate::LOOP_PROB;
use beaconswarm_core::world::stats::{loop_count, room_count, summarise, Summary};
use beaconswarm_core::world::{generate, Generator, GridMap, Kind, Level, SizeParams};

const LEVELS: [Level; 3] = [Level::Low, Level::Medium, Level::High];

fn with(generator: Generator) -> SizeParams {
    SizeParams {
        generator,
        ..SizeParams::default()
    }
}

fn corridor_summary(generator: Generator, level: Level) -> Summary {
    summarise(Kind::Corridor, level, &with(generator), 1000, 1).unwrap()
}

fn assert_paper_branches(s: &Summary, mean: f64, std: f64) {
    eprintln!(
        "{} {}: branches {:.3} ({:.3}), reach {:.3}, loops {:.3}, depth {:.2} ({:.2})",
        s.generator,
        s.level,
        s.branches_mean,
        s.branches_std,
        s.reach_share,
        s.loops_mean,
        s.base_depth_mean,
        s.base_depth_std
    );
    let what = format!("{} {}", s.generator, s.level);
    assert!(
        (s.branches_mean - mean).abs() / mean < 0.05,
        "{what} mean {}",
        s.branches_mean
    );
    assert!(
        (s.branches_std - std).abs() / std < 0.25,
        "{what} std {}",
        s.branches_std
    );
    assert_eq!(s.cells_mean, 40.0);
}

/// The paper's branch counts: mean (std) per level.
const PAPER: [(Level, f64, f64); 3] = [
    (Level::Low, 3.56, 1.23),
    (Level::Medium, 5.82, 1.07),
    (Level::High, 9.5, 1.63),
];

#[test]
fn compact_buildings_match_the_paper_and_are_within_reach() {
    // At least the shares of buildings the paper's swarm could cover wholly
    // (issue 10: implied by its complete-coverage rates).
    let reach = [0.40, 0.65, 0.75];
    for ((level, mean, std), min_reach) in PAPER.into_iter().zip(reach) {
        let s = corridor_summary(Generator::Compact, level);
        assert_paper_branches(&s, mean, std);
        assert_eq!(s.robots, 20);
        assert!(
            s.reach_share >= min_reach,
            "{level:?} reach {}",
            s.reach_share
        );
        // One loop (a ring core) with LOOP_PROB: 1000 draws lie within 4.5 sd.
        let sd = (LOOP_PROB * (1.0 - LOOP_PROB) / 1000.0).sqrt();
        assert!(
            (s.loops_mean - LOOP_PROB).abs() < 4.5 * sd,
            "{level:?} loops {}",
            s.loops_mean
        );
        assert_eq!(s.loops_share, s.loops_mean, "at most one loop per building");
    }
}

#[test]
fn tree_buildings_still_match_the_paper_and_have_no_loops() {
    for (level, mean, std) in PAPER {
        let s = corridor_summary(Generator::Tree, level);
        assert_paper_branches(&s, mean, std);
        assert_eq!(s.loops_mean, 0.0);
    }
}

#[test]
fn a_longer_reach_covers_more_buildings() {
    let size = |robots| SizeParams {
        robots: Some(robots),
        ..SizeParams::default()
    };
    let share = |robots| {
        summarise(Kind::Corridor, Level::Medium, &size(robots), 300, 1)
            .unwrap()
            .reach_share
    };
    let (short, paper, long) = (share(10), share(20), share(39));
    assert!(short < paper && paper < long, "{short} {paper} {long}");
    assert_eq!(
        long, 1.0,
        "40 connected cells lie within 39 steps of any of them"
    );
}

#[test]
fn open_and_mixed_match_the_paper() {
    for (level, n) in [(Level::Low, 5.0), (Level::Medium, 7.0), (Level::High, 10.0)] {
        let s = summarise(Kind::Open, level, &SizeParams::default(), 1000, 1).unwrap();
        assert_eq!(s.obstacles_mean, n);
        assert_eq!(s.rooms_mean, 1.0);
        assert_eq!(s.corridor_cells_mean, 0.0);
        assert_eq!(
            s.loops_mean, 0.0,
            "a room's own cycles are not corridor loops"
        );
        assert_eq!(s.base_in_room_share, None);
    }
    for generator in [Generator::Compact, Generator::Tree] {
        let s = summarise(Kind::Mixed, Level::Medium, &with(generator), 1000, 1).unwrap();
        assert_eq!(s.rooms_mean, 2.0);
        assert_eq!(s.corridor_cells_mean, 22.0);
        // 18 of 40 free cells are room cells; the base is uniform over free cells.
        let in_room = s.base_in_room_share.unwrap();
        assert!(
            (in_room - 18.0 / 40.0).abs() < 0.06,
            "{generator:?} base in room {in_room}"
        );
    }
}

/// No 2 x 2 block of free cells: every free cell of a corridor is corridor (rule 3).
fn no_open_space(map: &GridMap) -> bool {
    map.free_cells()
        .iter()
        .all(|&(c, r)| !map.has_free_quadrant(c as i64, r as i64))
}

#[test]
fn every_corridor_building_is_connected_exact_and_only_corridor() {
    for generator in [Generator::Compact, Generator::Tree] {
        for level in LEVELS {
            let mut loops = 0;
            for seed in 0..300 {
                let map = generate(Kind::Corridor, level, &with(generator), seed).unwrap();
                let what = format!("{generator:?} {level:?} seed {seed}");
                assert_eq!(map.free_count(), 40, "{what}");
                assert!(map.is_connected(), "{what}");
                assert!(no_open_space(&map), "{what}");
                loops += loop_count(&map);
            }
            let expected = if generator == Generator::Tree {
                0.0
            } else {
                300.0 * LOOP_PROB
            };
            assert!(
                (loops as f64 - expected).abs() <= 40.0,
                "{generator:?} {level:?} loops {loops}"
            );
        }
    }
}

#[test]
fn every_mixed_building_has_its_rooms_and_corridor_cells() {
    for generator in [Generator::Compact, Generator::Tree] {
        for seed in 0..200 {
            let map = generate(Kind::Mixed, Level::Medium, &with(generator), seed).unwrap();
            assert_eq!(map.free_count(), 22 + 18, "{generator:?} seed {seed}");
            assert!(map.is_connected());
            assert_eq!(room_count(&map), 2, "{generator:?} seed {seed}");
        }
    }
}

#[test]
fn generators_are_deterministic() {
    for generator in [Generator::Compact, Generator::Tree] {
        for kind in [Kind::Corridor, Kind::Open, Kind::Mixed] {
            let s = with(generator);
            let a = generate(kind, Level::High, &s, 11).unwrap();
            assert_eq!(a, generate(kind, Level::High, &s, 11).unwrap());
            assert_ne!(a, generate(kind, Level::High, &s, 12).unwrap());
        }
    }
    let s = SizeParams::default();
    assert_ne!(
        generate(Kind::Corridor, Level::Low, &s, 3).unwrap(),
        generate(Kind::Corridor, Level::Low, &with(Generator::Tree), 3).unwrap()
    );
}

#[test]
fn bad_size_parameters_are_errors_not_panics() {
    let cases: Vec<(Kind, SizeParams, &str)> = vec![
        (
            Kind::Corridor,
            SizeParams {
                grid: Some(0),
                ..SizeParams::default()
            },
            "grid",
        ),
        (
            Kind::Corridor,
            SizeParams {
                grid: Some(1),
                ..SizeParams::default()
            },
            "grid",
        ),
        (
            Kind::Mixed,
            SizeParams {
                grid: Some(2),
                ..SizeParams::default()
            },
            "grid",
        ),
        (
            Kind::Corridor,
            SizeParams {
                grid: Some(7),
                ..SizeParams::default()
            },
            "too small",
        ),
        (
            Kind::Corridor,
            SizeParams {
                corridor_cells: 0,
                ..SizeParams::default()
            },
            "corridor_cells",
        ),
        (
            Kind::Corridor,
            SizeParams {
                corridor_cells: 1,
                ..SizeParams::default()
            },
            "corridor_cells",
        ),
        (
            Kind::Mixed,
            SizeParams {
                mixed_corridor_cells: 0,
                ..SizeParams::default()
            },
            "mixed_corridor_cells",
        ),
        (
            Kind::Mixed,
            SizeParams {
                room_side: 0,
                ..SizeParams::default()
            },
            "room_side",
        ),
        (
            Kind::Open,
            SizeParams {
                open_width: 0,
                ..SizeParams::default()
            },
            "open_width",
        ),
        (
            Kind::Open,
            SizeParams {
                obstacle_count: Some(25),
                ..SizeParams::default()
            },
            "obstacle_count",
        ),
        (
            Kind::Open,
            SizeParams {
                robots: Some(0),
                ..SizeParams::default()
            },
            "robots",
        ),
        (
            Kind::Corridor,
            SizeParams {
                grid: Some(usize::MAX),
                ..SizeParams::default()
            },
            "grid",
        ),
        (
            Kind::Corridor,
            SizeParams {
                corridor_cells: usize::MAX,
                ..SizeParams::default()
            },
            "corridor_cells",
        ),
    ];
    for (kind, size, key) in cases {
        let e = generate(kind, Level::Medium, &size, 1).unwrap_err();
        assert!(e.0.contains(key), "{kind:?} {size:?}: {e}");
    }
}

#[test]
fn small_grids_either_fit_or_fail_cleanly() {
    let (mut fits, mut fails) = (0, 0);
    for side in 3..12 {
        for generator in [Generator::Compact, Generator::Tree] {
            for cells in [2, 3, 8, 9, 20] {
                let size = SizeParams {
                    corridor_cells: cells,
                    grid: Some(side),
                    generator,
                    ..SizeParams::default()
                };
                match generate(Kind::Corridor, Level::High, &size, 1) {
                    Ok(map) => {
                        assert_eq!(map.free_count(), cells);
                        assert!(map.is_connected() && no_open_space(&map));
                        fits += 1;
                    }
                    Err(e) => {
                        assert!(e.0.contains("grid"), "{e}");
                        fails += 1;
                    }
                }
            }
        }
    }
    assert!(fits > 0 && fails > 0, "fits {fits}, fails {fails}");
}

#[test]
fn a_ten_thousand_cell_building_generates() {
    for generator in [Generator::Compact, Generator::Tree] {
        let size = SizeParams {
            corridor_cells: 10_000,
            generator,
            ..SizeParams::default()
        };
        let map = generate(Kind::Corridor, Level::Medium, &size, 3).unwrap();
        assert_eq!(map.free_count(), 10_000);
        assert!(map.is_connected() && no_open_space(&map));
    }
}
