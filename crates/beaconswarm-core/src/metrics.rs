//! Coverage: the share of free floor seen at least once by a beacon's camera,
//! a disc of radius S_r blocked by walls; kept on a fine raster (the area
//! measure), and per 3 m cell: a cell counts once some part of it was seen
//! (the cell measure). docs/model.md says which the paper probably used.
//!
//! Over a floor plan (a raster world) the squares are laid from its top-left corner
//! and a square is floor where its centre is: the free area sampled at the squares'
//! centres. The cells are those of the 3 m lattice over the plan; a cell is floor
//! where one of its sample points is.

use crate::geom::Vec2;
use crate::params::{Cameras, Coverage as CoverageParams};
use crate::world::{cell_of, World, CELL_M};

/// The coverage raster over the whole map.
#[derive(Clone, Debug)]
pub struct Coverage {
    res_m: f64,
    per_cell: usize,
    cols: usize,
    rows: usize,
    free: Vec<bool>,
    seen: Vec<bool>,
    free_count: usize,
    seen_count: usize,
    newly_seen: Vec<u32>,
    cells: CellCoverage,
}

/// Side of the points a cell is sampled at when no raster square of it was seen (m).
/// A seen sliver of a cell narrower than half of this can be missed.
pub const CELL_SAMPLE_M: f64 = 0.1;

/// The cell measure: which free 3 m cells have had some part seen.
#[derive(Clone, Debug)]
struct CellCoverage {
    width: usize,
    height: usize,
    /// Cells with floor in them: a grid's free cells, a raster's cells with a free sample point.
    floor: Vec<bool>,
    seen: Vec<bool>,
    free_count: usize,
    seen_count: usize,
}

impl CellCoverage {
    fn new(map: &World) -> Self {
        let (width, height) = map.lattice();
        let floor: Vec<bool> = match map {
            World::Grid(grid) => (0..width * height)
                .map(|i| grid.is_free((i % width) as i64, (i / width) as i64))
                .collect(),
            World::Raster(_) => (0..width * height)
                .map(|i| samples(i % width, i / width).any(|p| !map.is_wall_at(p.x, p.y)))
                .collect(),
        };
        CellCoverage {
            width,
            height,
            free_count: floor.iter().filter(|&&f| f).count(),
            floor,
            seen: vec![false; width * height],
            seen_count: 0,
        }
    }

    fn is_floor(&self, c: usize, r: usize) -> bool {
        self.floor[r * self.width + c]
    }

    fn is_seen(&self, c: usize, r: usize) -> bool {
        self.seen[r * self.width + c]
    }

    fn mark(&mut self, c: usize, r: usize) {
        let i = r * self.width + c;
        if !self.seen[i] {
            self.seen[i] = true;
            self.seen_count += 1;
        }
    }
}

/// The sample points of cell (c, r): the centres of a `CELL_SAMPLE_M` lattice of squares.
fn samples(c: usize, r: usize) -> impl Iterator<Item = Vec2> {
    let n = (CELL_M / CELL_SAMPLE_M).round() as usize;
    let step = CELL_M / n as f64;
    let (x0, y0) = (c as f64 * CELL_M, r as f64 * CELL_M);
    (0..n).flat_map(move |j| {
        let y = y0 + (j as f64 + 0.5) * step;
        (0..n).map(move |i| Vec2::new(x0 + (i as f64 + 0.5) * step, y))
    })
}

/// Whether some sample point of cell (c, r) on the floor lies within `radius` of
/// `at` with line of sight (on a grid every sample point of a free cell is floor).
fn cell_part_seen(map: &World, c: usize, r: usize, at: Vec2, radius: f64) -> bool {
    let (x0, y0) = (c as f64 * CELL_M, r as f64 * CELL_M);
    let nearest = Vec2::new(at.x.clamp(x0, x0 + CELL_M), at.y.clamp(y0, y0 + CELL_M));
    if (nearest - at).norm() > radius {
        return false;
    }
    let raster = map.as_raster().is_some();
    samples(c, r).any(|p| {
        (p - at).norm() <= radius
            && !(raster && map.is_wall_at(p.x, p.y))
            && map.line_of_sight(at, p)
    })
}

impl Coverage {
    /// A raster of `res_m` squares over `map`, nothing seen yet.
    pub fn new(map: &World, res_m: f64) -> Self {
        let per_cell = (CELL_M / res_m).round() as usize;
        let (width, height) = map.lattice();
        let (cols, rows) = (width * per_cell, height * per_cell);
        let free: Vec<bool> = match map {
            World::Grid(grid) => (0..rows * cols)
                .map(|i| {
                    grid.is_free(
                        ((i % cols) / per_cell) as i64,
                        ((i / cols) / per_cell) as i64,
                    )
                })
                .collect(),
            World::Raster(_) => (0..rows * cols)
                .map(|i| {
                    let x = ((i % cols) as f64 + 0.5) * res_m;
                    !map.is_wall_at(x, ((i / cols) as f64 + 0.5) * res_m)
                })
                .collect(),
        };
        let free_count = free.iter().filter(|&&f| f).count();
        Coverage {
            res_m,
            per_cell,
            cols,
            rows,
            free,
            seen: vec![false; rows * cols],
            free_count,
            seen_count: 0,
            newly_seen: Vec::new(),
            cells: CellCoverage::new(map),
        }
    }

    /// Marks what a camera at `at` with radius `radius` sees, in both measures.
    pub fn see_disc(&mut self, map: &World, at: Vec2, radius: f64) {
        self.see_squares(map, at, radius);
        self.see_cell_slivers(map, at, radius);
    }

    /// The area measure: raster squares whose centre is seen (their cells too).
    fn see_squares(&mut self, map: &World, at: Vec2, radius: f64) {
        let r = self.res_m;
        let c0 = ((at.x - radius) / r).floor().max(0.0) as usize;
        let c1 = (((at.x + radius) / r).ceil() as usize).min(self.cols);
        let r0 = ((at.y - radius) / r).floor().max(0.0) as usize;
        let r1 = (((at.y + radius) / r).ceil() as usize).min(self.rows);
        for row in r0..r1 {
            for col in c0..c1 {
                let i = row * self.cols + col;
                if !self.free[i] || self.seen[i] {
                    continue;
                }
                let centre = Vec2::new((col as f64 + 0.5) * r, (row as f64 + 0.5) * r);
                if (centre - at).norm() <= radius && map.line_of_sight(at, centre) {
                    self.seen[i] = true;
                    self.seen_count += 1;
                    self.newly_seen.push(i as u32);
                    self.cells.mark(col / self.per_cell, row / self.per_cell);
                }
            }
        }
    }

    /// The cell measure's finer test, for free cells within reach of which no
    /// raster square's centre has been seen (a seen part thinner than that).
    fn see_cell_slivers(&mut self, map: &World, at: Vec2, radius: f64) {
        let span = |lo: f64, hi: f64, n: usize| {
            let a = cell_of(lo).max(0) as usize;
            let b = (cell_of(hi).max(-1) + 1) as usize;
            a..b.min(n)
        };
        for r in span(at.y - radius, at.y + radius, self.cells.height) {
            for c in span(at.x - radius, at.x + radius, self.cells.width) {
                if self.cells.is_floor(c, r)
                    && !self.cells.is_seen(c, r)
                    && cell_part_seen(map, c, r, at, radius)
                {
                    self.cells.mark(c, r);
                }
            }
        }
    }

    /// Share of the free 3 m cells of which some part has been seen.
    pub fn cell_fraction(&self) -> f64 {
        self.cells.seen_count as f64 / self.cells.free_count.max(1) as f64
    }

    /// Whether some part of every free 3 m cell has been seen.
    pub fn cells_complete(&self) -> bool {
        self.cells.seen_count == self.cells.free_count
    }

    /// Share of the free floor seen so far.
    pub fn fraction(&self) -> f64 {
        self.seen_count as f64 / self.free_count.max(1) as f64
    }

    /// Whether every free raster square has been seen.
    pub fn complete(&self) -> bool {
        self.seen_count == self.free_count
    }

    /// Raster squares seen since the last call (for the replay).
    pub fn take_newly_seen(&mut self) -> Vec<u32> {
        std::mem::take(&mut self.newly_seen)
    }

    /// Raster size: (resolution m, columns, rows, free squares).
    pub fn shape(&self) -> (f64, usize, usize, usize) {
        (self.res_m, self.cols, self.rows, self.free_count)
    }
}

/// Coverage as an observer of the trial: it watches robots attach (and, if the
/// metric's setting says so, every robot in the air) and marks what their
/// cameras see. The controllers know nothing of it.
#[derive(Clone, Debug)]
pub struct CoverageObserver {
    pub coverage: Coverage,
    cameras: Cameras,
    radius_m: f64,
}

impl CoverageObserver {
    /// The metric of `map` by setting `p`; the base's camera at `base` sees from the start.
    pub fn new(map: &World, p: &CoverageParams, base: Vec2) -> Self {
        let mut coverage = Coverage::new(map, p.raster_m);
        coverage.see_disc(map, base, p.camera_radius_m);
        CoverageObserver {
            coverage,
            cameras: p.cameras,
            radius_m: p.camera_radius_m,
        }
    }

    /// A robot has attached at `at`: its camera sees.
    pub fn attached(&mut self, map: &World, at: Vec2) {
        self.coverage.see_disc(map, at, self.radius_m);
    }

    /// One control tick: with every robot's camera counting, the airborne ones see.
    pub fn tick(&mut self, map: &World, airborne: impl Iterator<Item = Vec2>) {
        if self.cameras == Cameras::All {
            for at in airborne {
                self.coverage.see_disc(map, at, self.radius_m);
            }
        }
    }
}
