//! Both coverage measures on hand-made rooms whose answers are worked out by hand:
//! the area raster (0.5 m squares, judged by their centres) and the 3 m cells
//! of which some part was seen.

use beaconswarm_core::geom::Vec2;
use beaconswarm_core::metrics::Coverage;
use beaconswarm_core::trial::{run_trial, TrialConfig};
use beaconswarm_core::world::{generate, parse_map, print_map, Kind, Level, SizeParams, World};

/// A camera at `(x, y)` with `radius` over `map`: (area share, cell share, cells complete).
fn seen(map: &str, at: (f64, f64), radius: f64) -> (f64, f64, bool) {
    let map: World = parse_map(map).unwrap().into();
    let mut cov = Coverage::new(&map, 0.5);
    cov.see_disc(&map, Vec2::new(at.0, at.1), radius);
    (cov.fraction(), cov.cell_fraction(), cov.cells_complete())
}

#[test]
fn a_camera_at_a_cells_centre_sees_all_of_it() {
    // The farthest square centre is (1.25, 1.25) m away: 1.77 m < 3.5 m.
    assert_eq!(seen("###\n#B#\n###\n", (4.5, 4.5), 3.5), (1.0, 1.0, true));
}

#[test]
fn a_corridor_seen_from_its_first_cell() {
    // Cells 1-3 span x 3-12 m; the camera at (4.5, 4.5), radius 3.5 m.
    // Cell 1: all 36 squares. Cell 2 (x 6-9): square centres at dx 1.75, 2.25,
    // 2.75, 3.25 m are within 3.5 m for every |dy| <= 1.25 m (3.25^2 + 1.25^2 =
    // 12.125 <= 12.25), at 3.75 m none: 4 columns x 6 rows = 24. Cell 3 starts
    // 4.5 m away. Area 60 / 108; cells 2 / 3.
    let (area, cells, complete) = seen("#####\n#B..#\n#####\n", (4.5, 4.5), 3.5);
    assert!((area - 60.0 / 108.0).abs() < 1e-12, "{area}");
    assert!((cells - 2.0 / 3.0).abs() < 1e-12, "{cells}");
    assert!(!complete);
}

#[test]
fn a_sliver_of_a_cell_counts_for_the_cell_measure_only() {
    // Radius 1.7 m from (4.5, 4.5) reaches x 6.2 m: 0.2 m into cell 2, short of
    // its first square centres (x 6.25 m). Cell 1 loses its 4 corner squares
    // (centres 1.77 m away). Area 32 / 72; cells 2 / 2.
    let (area, cells, complete) = seen("####\n#B.#\n####\n", (4.5, 4.5), 1.7);
    assert!((area - 32.0 / 72.0).abs() < 1e-12, "{area}");
    assert_eq!((cells, complete), (1.0, true));
}

#[test]
fn walls_hide_cells_from_the_cell_measure() {
    // #####      From the centre of B (4.5, 4.5), radius 6 m: the cell east of
    // #B#.#      the wall can only be reached through the wall or by grazing its
    // #...#      corner (9, 6); the cell below it only through the wall or its
    // #####      corner (9, 9). B and the two cells below B are seen: 3 / 5.
    let (_, cells, complete) = seen("#####\n#B#.#\n#...#\n#####\n", (4.5, 4.5), 6.0);
    assert!((cells - 3.0 / 5.0).abs() < 1e-12, "{cells}");
    assert!(!complete);
}

#[test]
fn trials_report_both_measures_and_cells_bound_the_area() {
    // Every cell with a seen square counts whole, so the cell share is never below the area share.
    for (kind, level, seed) in [
        (Kind::Open, Level::Low, 1),
        (Kind::Corridor, Level::Medium, 2),
    ] {
        let map = generate(kind, level, &SizeParams::default(), seed).unwrap();
        let map = parse_map(&print_map(&map)).unwrap();
        let r = run_trial(TrialConfig::paper(map, 15, seed));
        assert!(
            r.coverage_cells >= r.coverage,
            "{kind:?}: {} < {}",
            r.coverage_cells,
            r.coverage
        );
        assert!(!r.complete || r.complete_cells);
        assert!(r.coverage > 0.0 && r.coverage_cells <= 1.0);
    }
}
