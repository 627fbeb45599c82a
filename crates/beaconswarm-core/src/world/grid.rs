//! The building as a grid of 3 m x 3 m cells: walls, free floor and the base cell.
//!
//! Coordinates: column `c` grows east, row `r` grows south; row 0 is the north edge.
//! World metres use the same axes (x east, y south), origin at the top-left corner.

use crate::geom::Vec2;
use serde::Serialize;

/// Side of one grid cell in metres (the paper's 3 m cells).
pub const CELL_M: f64 = 3.0;

/// The column (or row) of the cell that a coordinate in metres falls in: floor(m / CELL_M).
/// Done by hand because `f64::floor` is a libm call on baseline x86-64 (no SSE4.1).
#[inline]
pub fn cell_of(m: f64) -> i64 {
    // A product, not a quotient (a division's latency is ~4 products'): exact on
    // multiples of CELL_M, at most one ulp off elsewhere.
    floor_to_int(m * (1.0 / CELL_M))
}

/// 1.5 x 2^52: adding it to a number of magnitude below 2^51 rounds that number to
/// the nearest integer, which then stands in the sum's low mantissa bits.
const ROUNDER: f64 = 6_755_399_441_055_744.0;

/// floor(q) for |q| < 2^51 (coordinates in cells: always), without a float-to-integer
/// conversion: `q as i64` saturates and checks NaN, and this runs at every cell look-up.
/// Beyond that range (or NaN) the result is some cell far outside any building: a wall.
#[inline]
pub fn floor_to_int(q: f64) -> i64 {
    let sum = q + ROUNDER;
    let nearest = sum.to_bits() as i64 - ROUNDER.to_bits() as i64;
    nearest - i64::from(sum - ROUNDER > q)
}

/// One cell of the building.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Cell {
    Wall,
    Free,
}

/// A building: a rectangle of cells; everything outside it is wall.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GridMap {
    width: usize,
    height: usize,
    cells: Vec<Cell>,
    base: (usize, usize),
}

/// The four cardinal directions in clockwise order from North.
pub const DIRS: [(i64, i64); 4] = [(0, -1), (1, 0), (0, 1), (-1, 0)];

impl GridMap {
    /// A map of the given size, all wall, with the base at `base` (made free).
    pub fn new_walled(width: usize, height: usize, base: (usize, usize)) -> Self {
        let mut m = GridMap {
            width,
            height,
            cells: vec![Cell::Wall; width * height],
            base,
        };
        m.set(base.0, base.1, Cell::Free);
        m
    }

    /// Builds a map from cells given row by row.
    pub fn from_cells(width: usize, height: usize, cells: Vec<Cell>, base: (usize, usize)) -> Self {
        assert_eq!(cells.len(), width * height);
        GridMap {
            width,
            height,
            cells,
            base,
        }
    }

    /// Width in cells.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in cells.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The base beacon's cell (column, row).
    pub fn base(&self) -> (usize, usize) {
        self.base
    }

    /// Moves the base to a free cell.
    pub fn set_base(&mut self, base: (usize, usize)) {
        assert!(self.is_free(base.0 as i64, base.1 as i64));
        self.base = base;
    }

    /// The cell at (c, r); outside the rectangle is wall.
    pub fn get(&self, c: i64, r: i64) -> Cell {
        if c < 0 || r < 0 || c >= self.width as i64 || r >= self.height as i64 {
            Cell::Wall
        } else {
            self.cells[r as usize * self.width + c as usize]
        }
    }

    /// Whether (c, r) is free floor.
    pub fn is_free(&self, c: i64, r: i64) -> bool {
        self.get(c, r) == Cell::Free
    }

    /// Sets the cell at (c, r), which must be inside the rectangle.
    pub fn set(&mut self, c: usize, r: usize, cell: Cell) {
        self.cells[r * self.width + c] = cell;
    }

    /// All free cells in row-major order.
    pub fn free_cells(&self) -> Vec<(usize, usize)> {
        (0..self.height)
            .flat_map(|r| (0..self.width).map(move |c| (c, r)))
            .filter(|&(c, r)| self.is_free(c as i64, r as i64))
            .collect()
    }

    /// Number of free cells.
    pub fn free_count(&self) -> usize {
        self.cells.iter().filter(|&&c| c == Cell::Free).count()
    }

    /// Number of free 4-neighbours of (c, r).
    pub fn free_degree(&self, c: i64, r: i64) -> usize {
        DIRS.iter()
            .filter(|(dc, dr)| self.is_free(c + dc, r + dr))
            .count()
    }

    /// Whether (c, r) has a free quadrant: two adjacent cardinal neighbours and
    /// the diagonal between them all free. A beacon there is an open-space beacon.
    pub fn has_free_quadrant(&self, c: i64, r: i64) -> bool {
        (0..4).any(|i| {
            let (a, b) = (DIRS[i], DIRS[(i + 1) % 4]);
            self.is_free(c + a.0, r + a.1)
                && self.is_free(c + b.0, r + b.1)
                && self.is_free(c + a.0 + b.0, r + a.1 + b.1)
        })
    }

    /// Breadth-first distances (in cells) from `from` over free cells; `u32::MAX` if unreachable.
    pub fn bfs_distances(&self, from: (usize, usize)) -> Vec<u32> {
        let mut dist = vec![u32::MAX; self.width * self.height];
        let mut queue = std::collections::VecDeque::new();
        dist[from.1 * self.width + from.0] = 0;
        queue.push_back(from);
        while let Some((c, r)) = queue.pop_front() {
            let d = dist[r * self.width + c];
            for (dc, dr) in DIRS {
                let (nc, nr) = (c as i64 + dc, r as i64 + dr);
                if self.is_free(nc, nr) {
                    let i = nr as usize * self.width + nc as usize;
                    if dist[i] == u32::MAX {
                        dist[i] = d + 1;
                        queue.push_back((nc as usize, nr as usize));
                    }
                }
            }
        }
        dist
    }

    /// Free cells that cannot be reached from the base.
    pub fn unreachable_cells(&self) -> Vec<(usize, usize)> {
        let dist = self.bfs_distances(self.base);
        self.free_cells()
            .into_iter()
            .filter(|&(c, r)| dist[r * self.width + c] == u32::MAX)
            .collect()
    }

    /// Whether every free cell is reachable from the base.
    pub fn is_connected(&self) -> bool {
        self.unreachable_cells().is_empty()
    }

    /// Centre of cell (c, r) in world metres.
    pub fn cell_centre(c: usize, r: usize) -> (f64, f64) {
        ((c as f64 + 0.5) * CELL_M, (r as f64 + 0.5) * CELL_M)
    }

    /// Whether the point (x, y) in metres lies in a wall cell.
    pub fn is_wall_at(&self, x: f64, y: f64) -> bool {
        self.get(cell_of(x), cell_of(y)) == Cell::Wall
    }

    /// The same building cut to its free cells' bounding box plus a one-cell wall border.
    pub fn cropped(&self) -> GridMap {
        let free = self.free_cells();
        let c0 = free.iter().map(|p| p.0).min().unwrap_or(0);
        let c1 = free.iter().map(|p| p.0).max().unwrap_or(0);
        let r0 = free.iter().map(|p| p.1).min().unwrap_or(0);
        let r1 = free.iter().map(|p| p.1).max().unwrap_or(0);
        let (w, h) = (c1 - c0 + 3, r1 - r0 + 3);
        let mut cells = vec![Cell::Wall; w * h];
        for &(c, r) in &free {
            cells[(r - r0 + 1) * w + (c - c0 + 1)] = Cell::Free;
        }
        GridMap::from_cells(w, h, cells, (self.base.0 + 1 - c0, self.base.1 + 1 - r0))
    }
}

/// Distance from `from` along unit `dir` to the first wall, up to `max` (grid DDA).
pub fn ray_to_wall(map: &GridMap, from: Vec2, dir: Vec2, max: f64) -> f64 {
    let start = (cell_of(from.x), cell_of(from.y));
    if !map.is_free(start.0, start.1) {
        return 0.0;
    }
    walk_from(map, from, start, dir, max)
}

/// [`ray_to_wall`] from `from` in the free cell `start` (its cell, worked out once for
/// the rays a sensor ring casts from one point).
pub fn walk_from(map: &GridMap, from: Vec2, start: (i64, i64), dir: Vec2, max: f64) -> f64 {
    let (mut c, mut r) = start;
    let step_c = if dir.x > 0.0 { 1 } else { -1 };
    let step_r = if dir.y > 0.0 { 1 } else { -1 };
    let next_boundary = |p: f64, cell: i64, step: i64| {
        let edge = if step > 0 {
            (cell + 1) as f64 * CELL_M
        } else {
            cell as f64 * CELL_M
        };
        edge - p
    };
    let mut t_max_c = if dir.x.abs() < 1e-12 {
        f64::INFINITY
    } else {
        next_boundary(from.x, c, step_c) / dir.x
    };
    let mut t_max_r = if dir.y.abs() < 1e-12 {
        f64::INFINITY
    } else {
        next_boundary(from.y, r, step_r) / dir.y
    };
    let t_delta_c = if dir.x.abs() < 1e-12 {
        f64::INFINITY
    } else {
        CELL_M / dir.x.abs()
    };
    let t_delta_r = if dir.y.abs() < 1e-12 {
        f64::INFINITY
    } else {
        CELL_M / dir.y.abs()
    };
    loop {
        let t = if t_max_c < t_max_r {
            c += step_c;
            let t = t_max_c;
            t_max_c += t_delta_c;
            t
        } else {
            r += step_r;
            let t = t_max_r;
            t_max_r += t_delta_r;
            t
        };
        if t >= max {
            return max;
        }
        if !map.is_free(c, r) {
            return t;
        }
    }
}

/// Whether the straight segment from `a` to `b` stays in free cells.
pub fn line_of_sight(map: &GridMap, a: Vec2, b: Vec2) -> bool {
    let ca = (cell_of(a.x), cell_of(a.y));
    sight_from(map, a, map.is_free(ca.0, ca.1).then_some(ca), b)
}

/// [`line_of_sight`] from `a`, whose cell is `start` if free (None: `a` is in a wall).
pub fn sight_from(map: &GridMap, a: Vec2, start: Option<(i64, i64)>, b: Vec2) -> bool {
    let d = b - a;
    let len = d.norm();
    if len < 1e-9 {
        return true;
    }
    let Some(ca) = start else {
        return false; // from a wall nothing is in sight but the point itself
    };
    if ca == (cell_of(b.x), cell_of(b.y)) {
        return true;
    }
    walk_from(map, a, ca, d * (1.0 / len), len) >= len
}

#[cfg(test)]
mod floor_tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn floor_to_int_is_floor_on_every_coordinate_a_building_has() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let edges = [
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.5,
            -1.5,
            2.5,
            1.0 - 1e-16,
            -1e-300,
            3.0,
            -3.0,
        ];
        let near_integers = (-1000..1000).flat_map(|i| {
            let x = f64::from(i);
            [
                x,
                x.next_up(),
                x.next_down(),
                x + 0.5,
                (x + 0.5).next_down(),
            ]
        });
        let random = (0..100_000).map(|_| rng.gen_range(-1e6..1e6));
        for q in edges.into_iter().chain(near_integers).chain(random) {
            assert_eq!(floor_to_int(q), q.floor() as i64, "floor of {q:e}");
        }
        assert_eq!(cell_of(-0.01), -1);
        assert_eq!(cell_of(5.99), 1);
        assert_eq!(cell_of(6.0), 2);
    }
}
