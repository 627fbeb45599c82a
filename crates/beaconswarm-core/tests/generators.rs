//! The generators match the paper's published statistics over 1,000 samples.

use beaconswarm_core::world::stats::summarise;
use beaconswarm_core::world::{Kind, Level, SizeParams};

#[test]
fn corridor_branch_counts_match_the_paper() {
    let paper = [
        (Level::Low, 3.56, 1.23),
        (Level::Medium, 5.82, 1.07),
        (Level::High, 9.5, 1.63),
    ];
    for (level, mean, std) in paper {
        let s = summarise(Kind::Corridor, level, &SizeParams::default(), 1000, 1).unwrap();
        eprintln!(
            "{level:?}: branches {:.3} ({:.3}), depth {:.2} ({:.2})",
            s.branches_mean, s.branches_std, s.base_depth_mean, s.base_depth_std
        );
        assert!(
            (s.branches_mean - mean).abs() / mean < 0.05,
            "{level:?} mean {}",
            s.branches_mean
        );
        assert!(
            (s.branches_std - std).abs() / std < 0.25,
            "{level:?} std {}",
            s.branches_std
        );
        assert_eq!(s.cells_mean, 40.0);
    }
}

#[test]
fn open_and_mixed_match_the_paper() {
    for (level, n) in [(Level::Low, 5.0), (Level::Medium, 7.0), (Level::High, 10.0)] {
        let s = summarise(Kind::Open, level, &SizeParams::default(), 1000, 1).unwrap();
        assert_eq!(s.obstacles_mean, n);
        assert_eq!(s.rooms_mean, 1.0);
        assert_eq!(s.corridor_cells_mean, 0.0);
    }
    let s = summarise(Kind::Mixed, Level::Medium, &SizeParams::default(), 1000, 1).unwrap();
    assert_eq!(s.rooms_mean, 2.0);
    assert_eq!(s.corridor_cells_mean, 22.0);
}

#[test]
fn a_ten_thousand_cell_building_generates() {
    let size = SizeParams {
        corridor_cells: 10_000,
        ..SizeParams::default()
    };
    let t = std::time::Instant::now();
    let map = beaconswarm_core::world::generate(Kind::Corridor, Level::Medium, &size, 3).unwrap();
    eprintln!("10,000 corridor cells in {:?}", t.elapsed());
    assert_eq!(map.free_count(), 10_000);
    assert!(map.is_connected());
}
