//! The paper's random buildings (Sect. 3.5): corridors, open spaces and mixed.
//!
//! Each generator is a pure function of its parameters and seed (ChaCha8, portable).
//! docs/model.md explains every choice and the measured statistics.

use super::grid::{Cell, GridMap, DIRS};
use super::grow::{self, Plan};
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

/// Junctions per 40 corridor cells: mean and spread of a rounded normal, per generator.
/// A building of T-junctions with J junctions and L loops has 2J + 1 - L
/// branches, so these set the paper's branch counts 3.56 (1.23), 5.82 (1.07),
/// 9.5 (1.63); tuned in docs/model.md.
fn junction_distribution(generator: Generator, level: Level) -> (f64, f64) {
    match (generator, level) {
        (Generator::Tree, Level::Low) => (1.28, 0.54),
        (Generator::Tree, Level::Medium) => (2.41, 0.45),
        (Generator::Tree, Level::High) => (4.25, 0.76),
        (Generator::Compact, Level::Low) => (1.53, 0.49),
        (Generator::Compact, Level::Medium) => (2.66, 0.37),
        (Generator::Compact, Level::High) => (4.5, 0.74),
    }
}

/// Probability that a compact building's core is a ring (one loop; assumed, docs/model.md).
pub const LOOP_PROB: f64 = 0.5;

/// Which corridor generator grows corridor and mixed buildings.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Generator {
    /// Compact buildings with loops (the default; docs/model.md).
    #[default]
    Compact,
    /// The first generator: trees with random branch places and lengths.
    Tree,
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
    /// The corridor generator (`compact` or `tree`).
    pub generator: Generator,
    /// Swarm size N for the statistics' `reach_share`; `None`: the paper's
    /// (20; in open spaces 15, 18, 20 by obstacle density). Not used to generate.
    pub robots: Option<usize>,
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
            generator: Generator::Compact,
            robots: None,
        }
    }
}

/// Upper bounds that keep a building's grid in memory (about 25 million cells).
const MAX_CELLS: usize = 1_000_000;
const MAX_SIDE: usize = 5_000;

impl SizeParams {
    /// Checks the parameters a generator of `kind` uses; the error names the bad one.
    pub fn validate(&self, kind: super::Kind) -> Result<(), GenerateError> {
        if self.robots == Some(0) {
            return bad("robots must be at least 1".into());
        }
        match kind {
            super::Kind::Open => self.validate_open(),
            super::Kind::Corridor => {
                self.validate_corridors("corridor_cells", self.corridor_cells, 0)
            }
            super::Kind::Mixed => {
                check_range("rooms", self.rooms, 0, 1_000)?;
                check_range("room_side", self.room_side, 1, 100)?;
                let room_cells = self.rooms * self.room_side * self.room_side;
                self.validate_corridors(
                    "mixed_corridor_cells",
                    self.mixed_corridor_cells,
                    room_cells,
                )
            }
        }
    }

    fn validate_open(&self) -> Result<(), GenerateError> {
        check_range("open_width", self.open_width, 1, MAX_SIDE)?;
        check_range("open_height", self.open_height, 1, MAX_SIDE)?;
        let area = self.open_width * self.open_height;
        match self.obstacle_count {
            Some(n) if n >= area => bad(format!(
                "obstacle_count {n} must be below the open space's {area} cells"
            )),
            _ => Ok(()),
        }
    }

    fn validate_corridors(
        &self,
        key: &str,
        cells: usize,
        room_cells: usize,
    ) -> Result<(), GenerateError> {
        check_range(key, cells, 2, MAX_CELLS)?;
        let Some(g) = self.grid else { return Ok(()) };
        check_range("grid", g, 3, MAX_SIDE)?;
        let inside = (g - 2) * (g - 2);
        if inside < cells + room_cells {
            return bad(format!(
                "grid {g} is too small: its inside holds {inside} cells, the building needs {}",
                cells + room_cells
            ));
        }
        Ok(())
    }
}

fn bad(message: String) -> Result<(), GenerateError> {
    Err(GenerateError(message))
}

/// An error unless `lo <= value <= hi`, naming the parameter.
fn check_range(key: &str, value: usize, lo: usize, hi: usize) -> Result<(), GenerateError> {
    if value < lo || value > hi {
        return bad(format!("{key} must be between {lo} and {hi}, not {value}"));
    }
    Ok(())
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

/// Layouts tried for one drawn plan before a compact building's plan is drawn anew.
const PLAN_TRIES: usize = 200;

/// A random corridor building.
pub fn corridor(level: Level, size: &SizeParams, seed: u64) -> Result<GridMap, GenerateError> {
    size.validate(super::Kind::Corridor)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let cells = size.corridor_cells;
    let side = size.grid.unwrap_or_else(|| default_grid_side(cells));
    grow_building(size.generator, level, side, cells, &mut rng, |map, rng| {
        place_base(map, rng);
        true
    })
    .ok_or_else(|| {
        GenerateError(format!(
            "could not fit {cells} corridor cells in a {side} x {side} grid"
        ))
    })
}

/// Grows corridors of `cells` cells in a `side` x `side` grid until `finish`
/// accepts one (it may add rooms and the base), or gives up.
/// The tree generator draws its junctions anew for every layout (as it always
/// has); the compact one keeps its plan for `PLAN_TRIES` layouts, so that plans
/// that are harder to lay out are not made rarer than drawn.
fn grow_building(
    generator: Generator,
    level: Level,
    side: usize,
    cells: usize,
    rng: &mut ChaCha8Rng,
    mut finish: impl FnMut(&mut GridMap, &mut ChaCha8Rng) -> bool,
) -> Option<GridMap> {
    let mut plan: Option<Plan> = None;
    for attempt in 0..MAX_ATTEMPTS {
        let grown = match generator {
            Generator::Tree => {
                let junctions = sample_junctions(generator, level, cells, rng);
                grow::tree(side, side, cells, junctions, rng)
            }
            Generator::Compact => {
                if attempt % PLAN_TRIES == 0 {
                    plan = None;
                }
                let p = *plan.get_or_insert_with(|| compact_plan(level, cells, rng));
                grow::compact(side, side, cells, p, rng)
            }
        };
        if let Some(mut map) = grown {
            if finish(&mut map, rng) {
                return Some(map);
            }
        }
    }
    None
}

/// A compact building's plan: its junctions, and whether its core is a ring
/// (with `LOOP_PROB`, where a ring fits; a ring alone holds an even number of
/// cells, so a lone ring of an odd count gets one arm).
fn compact_plan(level: Level, cells: usize, rng: &mut ChaCha8Rng) -> Plan {
    let junctions = sample_junctions(Generator::Compact, level, cells, rng);
    let ring = rng.gen::<f64>() < LOOP_PROB && cells >= grow::MIN_RING;
    let junctions = if ring && junctions == 0 && cells % 2 == 1 {
        1
    } else {
        junctions
    };
    Plan { junctions, ring }
}

/// A random open space with obstacles.
pub fn open(level: Level, size: &SizeParams, seed: u64) -> Result<GridMap, GenerateError> {
    size.validate(super::Kind::Open)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (w, h) = (size.open_width, size.open_height);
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
    size.validate(super::Kind::Mixed)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let cells = size.mixed_corridor_cells;
    let room_cells = size.rooms * size.room_side * size.room_side;
    let side = size
        .grid
        .unwrap_or_else(|| default_grid_side(cells + 2 * room_cells));
    let rooms = (size.rooms, size.room_side);
    grow_building(size.generator, level, side, cells, &mut rng, |map, rng| {
        let fits = (0..rooms.0).all(|_| attach_room(map, rooms.1, rng));
        if fits {
            place_base(map, rng);
        }
        fits
    })
    .ok_or_else(|| {
        GenerateError(format!(
            "could not fit the mixed building in a {side} x {side} grid"
        ))
    })
}

/// Side of the bounded square grid for `cells` free cells (border included).
fn default_grid_side(cells: usize) -> usize {
    ((5.0 * cells as f64).sqrt().ceil() as usize).max(8) + 2
}

/// Junctions for `cells` corridor cells: the level's rate per 40 cells.
fn sample_junctions(
    generator: Generator,
    level: Level,
    cells: usize,
    rng: &mut ChaCha8Rng,
) -> usize {
    let (mean, std) = junction_distribution(generator, level);
    let scale = cells as f64 / 40.0;
    let normal = Normal::new(mean * scale, std * scale.sqrt()).expect("valid normal");
    let max = cells.saturating_sub(1) / 3;
    (normal.sample(rng).round().max(0.0) as usize).min(max)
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
}
