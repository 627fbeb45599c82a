//! Coverage: the share of free floor seen at least once by a beacon's camera,
//! a disc of radius S_r blocked by walls; kept on a fine raster.

use crate::geom::Vec2;
use crate::sensing::line_of_sight;
use crate::world::{GridMap, CELL_M};

/// The coverage raster over the whole map.
#[derive(Clone, Debug)]
pub struct Coverage {
    res_m: f64,
    cols: usize,
    rows: usize,
    free: Vec<bool>,
    seen: Vec<bool>,
    free_count: usize,
    seen_count: usize,
    newly_seen: Vec<u32>,
}

impl Coverage {
    /// A raster of `res_m` squares over `map`, nothing seen yet.
    pub fn new(map: &GridMap, res_m: f64) -> Self {
        let per_cell = (CELL_M / res_m).round() as usize;
        let (cols, rows) = (map.width() * per_cell, map.height() * per_cell);
        let free: Vec<bool> = (0..rows * cols)
            .map(|i| {
                map.is_free(
                    ((i % cols) / per_cell) as i64,
                    ((i / cols) / per_cell) as i64,
                )
            })
            .collect();
        let free_count = free.iter().filter(|&&f| f).count();
        Coverage {
            res_m,
            cols,
            rows,
            free,
            seen: vec![false; rows * cols],
            free_count,
            seen_count: 0,
            newly_seen: Vec::new(),
        }
    }

    /// Marks what a camera at `at` with radius `radius` sees.
    pub fn see_disc(&mut self, map: &GridMap, at: Vec2, radius: f64) {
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
                if (centre - at).norm() <= radius && line_of_sight(map, at, centre) {
                    self.seen[i] = true;
                    self.seen_count += 1;
                    self.newly_seen.push(i as u32);
                }
            }
        }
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
