//! The paper's random buildings (Sect. 3.5): corridors, open spaces and mixed.
//!
//! Each generator is a pure function of its parameters and seed (ChaCha8, portable).
//! docs/model.md explains every choice and the measured statistics.

use super::grid::{Cell, GridMap, DIRS};
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::Deserialize;

/// Corridor branching level (paper: low, medium, high complexity).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Level {
    Low,
    Medium,
    High,
}

impl Level {
    /// Parses `low`, `medium` or `high`.
    pub fn parse(s: &str) -> Option<Level> {
        match s {
            "low" => Some(Level::Low),
            "medium" => Some(Level::Medium),
            "high" => Some(Level::High),
            _ => None,
        }
    }
}

/// Junctions per 40 corridor cells: mean and spread of a rounded normal.
/// A tree of T-junctions has 2J + 1 branches, so these set the paper's branch
/// counts 3.56 (1.23), 5.82 (1.07), 9.5 (1.63); tuned in docs/model.md.
fn junction_distribution(level: Level) -> (f64, f64) {
    match level {
        Level::Low => (1.28, 0.54),
        Level::Medium => (2.41, 0.45),
        Level::High => (4.25, 0.76),
    }
}

/// Obstacle cells in a 5 x 5 open space (paper: 5, 7, 10).
pub fn obstacle_count(level: Level) -> usize {
    match level {
        Level::Low => 5,
        Level::Medium => 7,
        Level::High => 10,
    }
}

/// Size parameters of the generators; defaults are the paper's.
#[derive(Clone, Debug, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SizeParams {
    /// Corridor cells of a corridor building (paper: 40).
    pub corridor_cells: usize,
    /// Corridor cells of a mixed building (paper: 22).
    pub mixed_corridor_cells: usize,
    /// Rooms of a mixed building (paper: 2).
    pub rooms: usize,
    /// Side of a mixed building's square rooms, in cells (paper: 3).
    pub room_side: usize,
    /// Open space size in cells (paper: 5 x 5).
    pub open_width: usize,
    pub open_height: usize,
    /// Obstacles in an open space; `None`: the paper's count for the level, scaled by area.
    pub obstacle_count: Option<usize>,
    /// Side of the square grid the corridors grow in; `None`: sized to the cell count.
    pub grid: Option<usize>,
}

impl Default for SizeParams {
    fn default() -> Self {
        SizeParams {
            corridor_cells: 40,
            mixed_corridor_cells: 22,
            rooms: 2,
            room_side: 3,
            open_width: 5,
            open_height: 5,
            obstacle_count: None,
            grid: None,
        }
    }
}

/// Why a generator gave up.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GenerateError(pub String);

impl std::fmt::Display for GenerateError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

const MAX_ATTEMPTS: usize = 2000;

/// Junction cells tried for one side branch before the whole building is redrawn.
const BRANCH_TRIES: usize = 400;

/// Probability that a corridor walk turns at a cell (assumed, docs/model.md).
const TURN_PROB: f64 = 0.25;

/// A random corridor building.
pub fn corridor(level: Level, size: &SizeParams, seed: u64) -> Result<GridMap, GenerateError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let cells = size.corridor_cells.max(1);
    let side = size.grid.unwrap_or_else(|| default_grid_side(cells));
    for _ in 0..MAX_ATTEMPTS {
        let junctions = sample_junctions(level, cells, &mut rng);
        if let Some(mut map) = grow_corridor_tree(side, side, cells, junctions, &mut rng) {
            place_base(&mut map, &mut rng);
            return Ok(map);
        }
    }
    Err(GenerateError(format!(
        "could not fit {cells} corridor cells in a {side} x {side} grid"
    )))
}

/// A random open space with obstacles.
pub fn open(level: Level, size: &SizeParams, seed: u64) -> Result<GridMap, GenerateError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (w, h) = (size.open_width.max(1), size.open_height.max(1));
    let scaled = (obstacle_count(level) as f64 * (w * h) as f64 / 25.0).round() as usize;
    let obstacles = size.obstacle_count.unwrap_or(scaled);
    for _ in 0..MAX_ATTEMPTS {
        if let Some(mut map) = place_obstacles(w, h, obstacles, &mut rng) {
            place_base(&mut map, &mut rng);
            return Ok(map);
        }
    }
    Err(GenerateError(format!(
        "could not place {obstacles} obstacles in a {w} x {h} open space without corridors"
    )))
}

/// A random mixed building: rooms joined by corridors of the given branching.
pub fn mixed(level: Level, size: &SizeParams, seed: u64) -> Result<GridMap, GenerateError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let cells = size.mixed_corridor_cells.max(1);
    let room_cells = size.rooms * size.room_side * size.room_side;
    let side = size
        .grid
        .unwrap_or_else(|| default_grid_side(cells + 2 * room_cells));
    for _ in 0..MAX_ATTEMPTS {
        let junctions = sample_junctions(level, cells, &mut rng);
        let Some(mut map) = grow_corridor_tree(side, side, cells, junctions, &mut rng) else {
            continue;
        };
        if (0..size.rooms).all(|_| attach_room(&mut map, size.room_side, &mut rng)) {
            place_base(&mut map, &mut rng);
            return Ok(map);
        }
    }
    Err(GenerateError(format!(
        "could not fit the mixed building in a {side} x {side} grid"
    )))
}

/// Side of the bounded square grid for `cells` free cells (border included).
fn default_grid_side(cells: usize) -> usize {
    ((5.0 * cells as f64).sqrt().ceil() as usize).max(8) + 2
}

/// Junctions for `cells` corridor cells: the level's rate per 40 cells.
fn sample_junctions(level: Level, cells: usize, rng: &mut ChaCha8Rng) -> usize {
    let (mean, std) = junction_distribution(level);
    let scale = cells as f64 / 40.0;
    let normal = Normal::new(mean * scale, std * scale.sqrt()).expect("valid normal");
    let max = cells.saturating_sub(1) / 3;
    (normal.sample(rng).round().max(0.0) as usize).min(max)
}

/// Splits `total` cells into `parts` lengths of at least `min` each.
fn split_lengths(
    total: usize,
    parts: usize,
    min: usize,
    rng: &mut ChaCha8Rng,
) -> Option<Vec<usize>> {
    if parts * min > total {
        return None;
    }
    let weights: Vec<f64> = (0..parts).map(|_| -(1.0 - rng.gen::<f64>()).ln()).collect();
    let sum: f64 = weights.iter().sum();
    let spare = total - parts * min;
    let mut lengths: Vec<usize> = weights
        .iter()
        .map(|w| min + (w / sum * spare as f64).floor() as usize)
        .collect();
    let mut left = total - lengths.iter().sum::<usize>();
    while left > 0 {
        let i = rng.gen_range(0..parts);
        lengths[i] += 1;
        left -= 1;
    }
    Some(lengths)
}

/// Whether a wall cell may become corridor after `from`: inside the border and
/// touching no free cell but `from` (no accidental junctions, loops or wide corridors).
fn can_dig(map: &GridMap, c: i64, r: i64, from: (i64, i64)) -> bool {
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
    from: (i64, i64),
    dir: usize,
    len: usize,
    rng: &mut ChaCha8Rng,
) -> Option<Vec<(i64, i64)>> {
    let mut dug: Vec<(i64, i64)> = Vec::with_capacity(len);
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

/// Grows a tree of 1-cell-wide corridors: a trunk and `junctions` side branches.
fn grow_corridor_tree(
    w: usize,
    h: usize,
    cells: usize,
    junctions: usize,
    rng: &mut ChaCha8Rng,
) -> Option<GridMap> {
    let lengths = split_lengths(cells, junctions + 1, 2, rng)?;
    let start = (
        rng.gen_range(1..w - 1) as i64,
        rng.gen_range(1..h - 1) as i64,
    );
    let mut map = GridMap::new_walled(w, h, (start.0 as usize, start.1 as usize));
    let mut corridor = vec![start];
    let trunk_dir = rng.gen_range(0..4);
    corridor.extend(dig_walk(&mut map, start, trunk_dir, lengths[0] - 1, rng)?);
    for &len in &lengths[1..] {
        corridor.extend(dig_branch(&mut map, &corridor, len, rng)?);
    }
    Some(map)
}

/// Digs one side branch of `len` cells from a random straight or corner cell.
fn dig_branch(
    map: &mut GridMap,
    corridor: &[(i64, i64)],
    len: usize,
    rng: &mut ChaCha8Rng,
) -> Option<Vec<(i64, i64)>> {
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

/// Places obstacles one by one where they keep the space connected and corridor-free.
fn place_obstacles(w: usize, h: usize, obstacles: usize, rng: &mut ChaCha8Rng) -> Option<GridMap> {
    if obstacles >= w * h {
        return None;
    }
    let mut map = GridMap::new_walled(w + 2, h + 2, (1, 1));
    for r in 1..=h {
        for c in 1..=w {
            map.set(c, r, Cell::Free);
        }
    }
    let mut candidates: Vec<(usize, usize)> = map.free_cells();
    candidates.shuffle(rng);
    let mut placed = 0;
    for (c, r) in candidates {
        if placed == obstacles {
            break;
        }
        map.set(c, r, Cell::Wall);
        if open_invariants_hold_near(&map, c as i64, r as i64) && free_cells_connected(&map) {
            placed += 1;
        } else {
            map.set(c, r, Cell::Free);
        }
    }
    (placed == obstacles).then_some(map)
}

/// Whether every free cell around (c, r) still has a free quadrant (is open space).
fn open_invariants_hold_near(map: &GridMap, c: i64, r: i64) -> bool {
    (-1..=1).all(|dr| {
        (-1..=1).all(|dc| !map.is_free(c + dc, r + dr) || map.has_free_quadrant(c + dc, r + dr))
    })
}

/// Whether all free cells form one 4-connected component.
pub fn free_cells_connected(map: &GridMap) -> bool {
    let Some(&first) = map.free_cells().first() else {
        return false;
    };
    let dist = map.bfs_distances(first);
    dist.iter().filter(|&&d| d != u32::MAX).count() == map.free_count()
}

/// Attaches a square room by one door to a corridor cell; false if none fits.
fn attach_room(map: &mut GridMap, side: usize, rng: &mut ChaCha8Rng) -> bool {
    let (w, h) = (map.width() as i64, map.height() as i64);
    let s = side as i64;
    if w < s + 2 || h < s + 2 {
        return false;
    }
    for _ in 0..400 {
        let (c0, r0) = (rng.gen_range(1..=w - 1 - s), rng.gen_range(1..=h - 1 - s));
        if room_fits(map, c0, r0, s) {
            for r in r0..r0 + s {
                for c in c0..c0 + s {
                    map.set(c as usize, r as usize, Cell::Free);
                }
            }
            return true;
        }
    }
    false
}

/// Whether a room at (c0, r0) overlaps nothing and touches exactly one corridor cell.
fn room_fits(map: &GridMap, c0: i64, r0: i64, s: i64) -> bool {
    let mut doors = 0;
    for r in r0..r0 + s {
        for c in c0..c0 + s {
            if map.is_free(c, r) {
                return false;
            }
            for (dc, dr) in DIRS {
                let (nc, nr) = (c + dc, r + dr);
                let inside = nc >= c0 && nc < c0 + s && nr >= r0 && nr < r0 + s;
                if !inside && map.is_free(nc, nr) {
                    if map.has_free_quadrant(nc, nr) {
                        return false; // touching another room would merge the two
                    }
                    doors += 1;
                }
            }
        }
    }
    doors == 1
}

/// Puts the base beacon on a random free cell (the paper's random start).
fn place_base(map: &mut GridMap, rng: &mut ChaCha8Rng) {
    let free = map.free_cells();
    let base = *free.choose(rng).expect("a building has free cells");
    map.set_base(base);
    *map = map.cropped();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corridor_has_exact_cell_count_and_is_a_corridor() {
        for seed in 0..200 {
            for level in [Level::Low, Level::Medium, Level::High] {
                let map = corridor(level, &SizeParams::default(), seed).unwrap();
                assert_eq!(map.free_count(), 40);
                assert!(map.is_connected());
                for (c, r) in map.free_cells() {
                    assert!(!map.has_free_quadrant(c as i64, r as i64), "seed {seed}");
                }
            }
        }
    }

    #[test]
    fn open_space_has_no_accidental_corridor() {
        for seed in 0..200 {
            for level in [Level::Low, Level::Medium, Level::High] {
                let map = open(level, &SizeParams::default(), seed).unwrap();
                assert_eq!(map.free_count(), 25 - obstacle_count(level));
                assert!(map.is_connected());
                for (c, r) in map.free_cells() {
                    assert!(map.has_free_quadrant(c as i64, r as i64), "seed {seed}");
                }
            }
        }
    }

    #[test]
    fn generators_are_deterministic() {
        let s = SizeParams::default();
        assert_eq!(
            mixed(Level::Medium, &s, 7).unwrap(),
            mixed(Level::Medium, &s, 7).unwrap()
        );
        assert_ne!(
            mixed(Level::Medium, &s, 7).unwrap(),
            mixed(Level::Medium, &s, 8).unwrap()
        );
    }
}
