//! Growing 1-cell-wide corridors in a bounded grid: the two corridor generators.
//!
//! `tree` is the first generator (a trunk and side branches at random places,
//! lengths split at random, no loops). `compact` is the default: a core (a
//! straight trunk grown both ways from its middle, or a ring) and arms of
//! near-equal length attached close to the core. docs/model.md gives both with
//! their measured statistics.

use super::grid::{Cell, GridMap, DIRS};
use rand::seq::SliceRandom;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Gamma};

/// A cell of the grid as signed (column, row).
pub type Pos = (i64, i64);

/// Junction cells tried for one side branch before the whole building is redrawn.
const BRANCH_TRIES: usize = 400;

/// Probability that a corridor walk turns at a cell (assumed, docs/model.md).
const TURN_PROB: f64 = 0.25;

/// Shape of the Gamma weights that split a compact building's cells among its
/// arms: coefficient of variation 1/sqrt(8) = 0.35, near-equal arms (assumed,
/// docs/model.md; the tree generator's exponential weights are shape 1).
const ARM_SHAPE: f64 = 8.0;

/// Candidate junction cells drawn per arm; the one nearest the core wins
/// (assumed, docs/model.md: arms attach near the core, not only at it).
const TOURNAMENT: usize = 3;

/// Failed arms near the core after which an arm may start anywhere.
const CROWDED_TRIES: usize = 50;

/// Smallest ring: the 3 x 3 rectangle around one wall cell.
pub const MIN_RING: usize = 8;

/// The shape a compact building is grown to: its junctions and whether its core is a ring.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Plan {
    pub junctions: usize,
    pub ring: bool,
}

/// Splits `total` cells into one length of at least `min` per weight, in
/// proportion to the weights (the remainder goes to random parts).
fn split_lengths(
    total: usize,
    weights: &[f64],
    min: usize,
    rng: &mut ChaCha8Rng,
) -> Option<Vec<usize>> {
    let parts = weights.len();
    if parts == 0 || parts * min > total {
        return None;
    }
    let sum: f64 = weights.iter().sum::<f64>().max(f64::MIN_POSITIVE);
    let spare = total - parts * min;
    let mut lengths: Vec<usize> = weights
        .iter()
        .map(|w| min + ((w / sum * spare as f64).floor() as usize).min(spare))
        .collect();
    let mut left = total.saturating_sub(lengths.iter().sum::<usize>());
    while left > 0 {
        let i = rng.gen_range(0..parts);
        lengths[i] += 1;
        left -= 1;
    }
    (lengths.iter().sum::<usize>() == total).then_some(lengths)
}

/// `parts` exponential weights: a uniformly random split (the tree generator's).
fn exponential_weights(parts: usize, rng: &mut ChaCha8Rng) -> Vec<f64> {
    (0..parts).map(|_| -(1.0 - rng.gen::<f64>()).ln()).collect()
}

/// `parts` Gamma(`ARM_SHAPE`) weights: a near-equal split (the compact generator's).
fn balanced_weights(parts: usize, rng: &mut ChaCha8Rng) -> Vec<f64> {
    let gamma = Gamma::new(ARM_SHAPE, 1.0).expect("a positive shape");
    (0..parts).map(|_| gamma.sample(rng)).collect()
}

/// Whether a wall cell may become corridor after `from`: inside the border and
/// touching no free cell but `from` (no accidental junctions, loops or wide corridors).
fn can_dig(map: &GridMap, c: i64, r: i64, from: Pos) -> bool {
    if c < 1 || r < 1 || c >= map.width() as i64 - 1 || r >= map.height() as i64 - 1 {
        return false;
    }
    if map.is_free(c, r) {
        return false;
    }
    DIRS.iter()
        .all(|&(dc, dr)| (c + dc, r + dr) == from || !map.is_free(c + dc, r + dr))
}

/// Digs a random walk of `len` cells starting next to `from` heading `dir`.
/// Returns the cells dug, or `None` (and digs nothing) if the walk gets stuck.
fn dig_walk(
    map: &mut GridMap,
    from: Pos,
    dir: usize,
    len: usize,
    rng: &mut ChaCha8Rng,
) -> Option<Vec<Pos>> {
    let mut dug: Vec<Pos> = Vec::with_capacity(len);
    let (mut at, mut heading) = (from, dir);
    for step in 0..len {
        let mut options = if step > 0 && rng.gen::<f64>() < TURN_PROB {
            let side = if rng.gen::<bool>() { 1 } else { 3 };
            vec![(heading + side) % 4, heading, (heading + 4 - side) % 4]
        } else {
            let mut turns = [(heading + 1) % 4, (heading + 3) % 4];
            turns.shuffle(rng);
            vec![heading, turns[0], turns[1]]
        };
        if step == 0 {
            options.truncate(1);
        }
        let next = options.into_iter().find_map(|d| {
            let cell = (at.0 + DIRS[d].0, at.1 + DIRS[d].1);
            can_dig(map, cell.0, cell.1, at).then_some((cell, d))
        });
        let Some((cell, d)) = next else {
            for &(c, r) in &dug {
                map.set(c as usize, r as usize, Cell::Wall);
            }
            return None;
        };
        map.set(cell.0 as usize, cell.1 as usize, Cell::Free);
        dug.push(cell);
        at = cell;
        heading = d;
    }
    Some(dug)
}

/// A random interior cell of a `w` x `h` grid (which has an interior: w, h >= 3).
fn interior_cell(w: usize, h: usize, rng: &mut ChaCha8Rng) -> Pos {
    (
        rng.gen_range(1..w - 1) as i64,
        rng.gen_range(1..h - 1) as i64,
    )
}

/// The tree generator: a trunk from a random cell and `junctions` side branches
/// from random straight or corner cells, lengths split uniformly at random.
pub fn tree(
    w: usize,
    h: usize,
    cells: usize,
    junctions: usize,
    rng: &mut ChaCha8Rng,
) -> Option<GridMap> {
    let weights = exponential_weights(junctions + 1, rng);
    let lengths = split_lengths(cells, &weights, 2, rng)?;
    let start = interior_cell(w, h, rng);
    let mut map = GridMap::new_walled(w, h, (start.0 as usize, start.1 as usize));
    let mut corridor = vec![start];
    let trunk_dir = rng.gen_range(0..4);
    corridor.extend(dig_walk(&mut map, start, trunk_dir, lengths[0] - 1, rng)?);
    for &len in &lengths[1..] {
        corridor.extend(dig_branch(&mut map, &corridor, len, rng)?);
    }
    Some(map)
}

/// The compact generator: a core (a trunk grown both ways from its middle, or a
/// ring) worth two arms, and `plan.junctions` arms of near-equal length, each
/// attached near the core (`dig_near_core`).
pub fn compact(
    w: usize,
    h: usize,
    cells: usize,
    plan: Plan,
    rng: &mut ChaCha8Rng,
) -> Option<GridMap> {
    let weights = balanced_weights(plan.junctions + 2, rng);
    let lengths = split_lengths(cells, &weights, 1, rng)?;
    let (mut map, core, mut depth) = if plan.ring {
        let ring = ring_size(lengths[0] + lengths[1], plan.junctions, cells)?;
        let (map, core) = dig_ring(w, h, ring, rng)?;
        let depth = vec![0; core.len()];
        (map, core, depth)
    } else {
        let (map, core) = dig_trunk(w, h, lengths[0], lengths[1], rng)?;
        (map, core, trunk_depths(lengths[0], lengths[1]))
    };
    let mut arms = lengths[2..].to_vec();
    // A ring rounds the core to an even number of cells; the arms absorb the difference.
    let used = core.len() + arms.iter().sum::<usize>();
    rebalance(&mut arms, cells as i64 - used as i64)?;
    let mut corridor = core;
    for len in arms {
        let (dug, from) = dig_near_core(&mut map, &corridor, &depth, len, rng)?;
        let d0 = depth[from];
        depth.extend((1..=dug.len() as u32).map(|i| d0 + i));
        corridor.extend(dug);
    }
    Some(map)
}

/// Depths from the core cell of a trunk dug by `dig_trunk` (core, half a, half b).
fn trunk_depths(a: usize, b: usize) -> Vec<u32> {
    let half = |n: usize| (1..n as u32).collect::<Vec<_>>();
    let mut depth = vec![0];
    depth.extend(half(a));
    depth.extend(half(b + 1));
    depth
}

/// Cells of the ring: even, at least `MIN_RING`, all cells when there is no arm.
fn ring_size(core_cells: usize, junctions: usize, cells: usize) -> Option<usize> {
    let size = if junctions == 0 { cells } else { core_cells };
    let even = size - size % 2;
    let ring = even.max(MIN_RING);
    (ring <= cells && (junctions > 0 || ring == cells)).then_some(ring)
}

/// Adds `delta` cells (or removes them) over the arms, each keeping at least one.
fn rebalance(arms: &mut [usize], delta: i64) -> Option<()> {
    if delta == 0 {
        return Some(());
    }
    let n = arms.len();
    if n == 0 {
        return None;
    }
    let mut left = delta;
    let mut i = 0;
    let mut stalled = 0;
    while left != 0 && stalled < n {
        let a = &mut arms[i % n];
        if left > 0 {
            *a += 1;
            left -= 1;
            stalled = 0;
        } else if *a > 1 {
            *a -= 1;
            left += 1;
            stalled = 0;
        } else {
            stalled += 1;
        }
        i += 1;
    }
    (left == 0).then_some(())
}

/// A trunk through a random cell: `a - 1` cells one way and `b` the other.
fn dig_trunk(
    w: usize,
    h: usize,
    a: usize,
    b: usize,
    rng: &mut ChaCha8Rng,
) -> Option<(GridMap, Vec<Pos>)> {
    let start = interior_cell(w, h, rng);
    let mut map = GridMap::new_walled(w, h, (start.0 as usize, start.1 as usize));
    let dir = rng.gen_range(0..4);
    let mut trunk = vec![start];
    trunk.extend(dig_walk(&mut map, start, dir, a.saturating_sub(1), rng)?);
    trunk.extend(dig_walk(&mut map, start, (dir + 2) % 4, b, rng)?);
    Some((map, trunk))
}

/// A rectangular ring of `cells` cells (even, >= 8) at a random place and aspect.
fn dig_ring(w: usize, h: usize, cells: usize, rng: &mut ChaCha8Rng) -> Option<(GridMap, Vec<Pos>)> {
    let sides = (cells + 4) / 2; // outer width + outer height
    let widest = sides.checked_sub(3).filter(|&hi| hi >= 3)?;
    let rw = rng.gen_range(3..=widest);
    let rh = sides - rw;
    if rw + 2 > w || rh + 2 > h {
        return None;
    }
    let c0 = rng.gen_range(1..=w - 1 - rw) as i64;
    let r0 = rng.gen_range(1..=h - 1 - rh) as i64;
    let ring = ring_cells(c0, r0, rw as i64, rh as i64);
    let mut map = GridMap::new_walled(w, h, (ring[0].0 as usize, ring[0].1 as usize));
    for &(c, r) in &ring {
        map.set(c as usize, r as usize, Cell::Free);
    }
    Some((map, ring))
}

/// The boundary cells of the rectangle at (c0, r0) of outer size rw x rh, clockwise.
fn ring_cells(c0: i64, r0: i64, rw: i64, rh: i64) -> Vec<Pos> {
    let (c1, r1) = (c0 + rw - 1, r0 + rh - 1);
    let top = (c0..c1).map(|c| (c, r0));
    let right = (r0..r1).map(|r| (c1, r));
    let bottom = (c0 + 1..=c1).rev().map(|c| (c, r1));
    let left = (r0 + 1..=r1).rev().map(|r| (c0, r));
    top.chain(right).chain(bottom).chain(left).collect()
}

/// Digs one side branch of `len` cells from a random straight or corner cell (tree).
fn dig_branch(
    map: &mut GridMap,
    corridor: &[Pos],
    len: usize,
    rng: &mut ChaCha8Rng,
) -> Option<Vec<Pos>> {
    for _ in 0..BRANCH_TRIES {
        let &(c, r) = corridor.choose(rng)?;
        if map.free_degree(c, r) != 2 {
            continue;
        }
        let dir = rng.gen_range(0..4);
        if let Some(dug) = dig_walk(map, (c, r), dir, len, rng) {
            return Some(dug);
        }
    }
    None
}

/// Digs one arm of `len` cells (compact): from the straight or corner cell
/// nearest the core among `TOURNAMENT` random ones, in a random direction; once
/// `CROWDED_TRIES` have failed (the core is crowded, as in large buildings),
/// from any random one. Returns the cells dug and the index in `corridor` of
/// the cell it left from.
fn dig_near_core(
    map: &mut GridMap,
    corridor: &[Pos],
    depth: &[u32],
    len: usize,
    rng: &mut ChaCha8Rng,
) -> Option<(Vec<Pos>, usize)> {
    for attempt in 0..BRANCH_TRIES {
        let k = if attempt < CROWDED_TRIES {
            TOURNAMENT
        } else {
            1
        };
        let from = (0..k)
            .map(|_| rng.gen_range(0..corridor.len()))
            .filter(|&i| map.free_degree(corridor[i].0, corridor[i].1) == 2)
            .min_by_key(|&i| depth[i]);
        let Some(i) = from else { continue };
        let dir = rng.gen_range(0..4);
        if let Some(dug) = dig_walk(map, corridor[i], dir, len, rng) {
            return Some((dug, i));
        }
    }
    None
}
