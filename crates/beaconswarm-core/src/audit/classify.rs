//! Why a trial ended where it did, read from its own result (the final network)
//! with global knowledge of the map that no controller has.

use crate::control::message::HOP_MAX;
use crate::metrics::Coverage;
use crate::trial::{BeaconState, EndReason, TrialResult};
use crate::world::{cell_of, GridMap, World, DIRS};
use serde::Serialize;

/// One reason a trial fell short, or that it did not.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Class {
    /// Coverage within the slack of the rules' cell-level ideal.
    AtIdeal,
    /// Finished short of complete with a frontier left, or given up for want of
    /// explorers: the swarm ran out of robots.
    RobotsExhausted,
    /// An explorer flew until its battery was spent.
    StuckExplorers,
    /// A frontier beacon wants a beacon where a wall is.
    PhantomFrontier,
    /// Two beacons hang in one cell.
    DuplicateBeacons,
    /// A beacon hangs more than a quarter of I_r from its cell's centre.
    OffLattice,
    /// A lattice link joins beacons whose cells do not share a side.
    DiagonalLinks,
    /// The trial ended "finished" with hop-counts that were not yet settled.
    PrematureFinish,
    /// The simulated-time cap ended the trial.
    TimeCap,
    /// Below the ideal, with none of the signs above.
    BelowIdeal,
}

/// The cell of a beacon.
fn cell(b: &BeaconState) -> (i64, i64) {
    (cell_of(b.x), cell_of(b.y))
}

/// A beacon's distance from its cell's centre (m).
fn offset(b: &BeaconState) -> f64 {
    let (c, r) = cell(b);
    let (x, y) = GridMap::cell_centre(c as usize, r as usize);
    ((b.x - x).powi(2) + (b.y - y).powi(2)).sqrt()
}

fn duplicate_cells(beacons: &[BeaconState]) -> bool {
    let mut cells: Vec<_> = beacons.iter().map(cell).collect();
    cells.sort_unstable();
    cells.windows(2).any(|w| w[0] == w[1])
}

/// Links between beacons, each as the pair of cells it joins.
fn link_cells(beacons: &[BeaconState]) -> Vec<((i64, i64), (i64, i64))> {
    let by_id = |id: i64| beacons.iter().find(|b| b.id as i64 == id);
    beacons
        .iter()
        .flat_map(|b| {
            b.links
                .iter()
                .filter_map(move |&l| by_id(l).map(|n| (cell(b), cell(n))))
        })
        .collect()
}

fn diagonal_links(beacons: &[BeaconState]) -> bool {
    link_cells(beacons)
        .iter()
        .any(|(a, b)| a.0.abs_diff(b.0) + a.1.abs_diff(b.1) != 1)
}

fn phantom_frontier(map: &GridMap, beacons: &[BeaconState]) -> bool {
    beacons.iter().any(|b| {
        let (c, r) = cell(b);
        (0..4).any(|d| {
            // DIRS is N, E, S, W like the controllers' directions.
            let (dc, dr) = DIRS[d];
            b.frontier_dirs[d] && !map.is_free(c + dc, r + dr)
        })
    })
}

/// Whether the final hop-counts are a fixed point of the gradient rules
/// (forwards: one more than the smallest link; reverse: 127 at a frontier,
/// otherwise one less than the largest link).
fn hop_counts_settled(beacons: &[BeaconState]) -> bool {
    let by_id = |id: i64| beacons.iter().find(|b| b.id as i64 == id);
    beacons.iter().all(|b| {
        let links: Vec<&BeaconState> = b.links.iter().filter_map(|&l| by_id(l)).collect();
        let fwd_ok = b.id == 0
            || match links.iter().filter(|n| n.fwd > 0).map(|n| n.fwd).min() {
                Some(m) if m < HOP_MAX - 1 => b.fwd == m + 1,
                _ => b.fwd == 0,
            };
        let rev_ok = if b.frontier_dirs.iter().any(|&e| e) {
            b.rev == HOP_MAX
        } else {
            b.rev
                == links
                    .iter()
                    .map(|n| n.rev)
                    .max()
                    .unwrap_or(0)
                    .saturating_sub(1)
        };
        fwd_ok && rev_ok
    })
}

/// The classes of trial `r` on `map`, given the ideal's coverage and the slack.
pub fn classify(map: &GridMap, r: &TrialResult, ideal: f64, slack: f64) -> Vec<Class> {
    let b = &r.beacons;
    let signs = [
        (r.end_reason == EndReason::TimeCap, Class::TimeCap),
        (r.spent_landings > 0, Class::StuckExplorers),
        (phantom_frontier(map, b), Class::PhantomFrontier),
        (duplicate_cells(b), Class::DuplicateBeacons),
        (b.iter().any(|x| offset(x) > 0.75), Class::OffLattice),
        (diagonal_links(b), Class::DiagonalLinks),
        (
            r.end_reason != EndReason::Complete
                && r.end_reason != EndReason::TimeCap
                && !hop_counts_settled(b),
            Class::PrematureFinish,
        ),
    ];
    let mut classes: Vec<Class> = signs.iter().filter(|s| s.0).map(|s| s.1).collect();
    let exhausted = r.end_reason == EndReason::Exhausted
        || (r.end_reason == EndReason::Finished
            && !r.complete
            && (r.frontiers_given_up > 0 || b.first().is_some_and(|base| base.rev > 0)));
    if r.coverage + slack >= ideal {
        classes.insert(0, Class::AtIdeal);
    } else if classes.is_empty() {
        classes.push(if exhausted {
            Class::RobotsExhausted
        } else {
            Class::BelowIdeal
        });
    }
    if exhausted && !classes.contains(&Class::RobotsExhausted) {
        classes.push(Class::RobotsExhausted);
    }
    classes
}

/// The reach bound: the coverage that beacons on every cell within `robots` hops
/// of the base would give (a chain of the base and `robots` beacons reaches no
/// farther, however it redeploys).
pub fn reach_bound(map: &GridMap, robots: usize, camera_radius_m: f64, res_m: f64) -> f64 {
    let dist = map.bfs_distances(map.base());
    let world = World::Grid(map.clone());
    let mut cov = Coverage::new(&world, res_m);
    for (c, r) in map.free_cells() {
        if dist[r * map.width() + c] as usize <= robots {
            let (x, y) = GridMap::cell_centre(c, r);
            cov.see_disc(&world, crate::geom::Vec2::new(x, y), camera_radius_m);
        }
    }
    cov.fraction()
}
