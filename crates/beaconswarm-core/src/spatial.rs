//! A uniform bucket grid over the building's cells: which robots are near which.
//! Rebuilt by counting sort each step into reused buffers (no allocation once warm).

use crate::geom::Vec2;
use crate::world::cell_of;

/// Robots bucketed by the 3 m map cell they are in.
#[derive(Debug, Default)]
pub struct SpatialGrid {
    width: i64,
    height: i64,
    start: Vec<u32>,
    items: Vec<u32>,
    cell_of: Vec<u32>,
    fill: Vec<u32>,
}

impl SpatialGrid {
    /// An empty grid for a map of `width` x `height` cells.
    pub fn new(width: usize, height: usize) -> Self {
        SpatialGrid {
            width: width as i64,
            height: height as i64,
            start: vec![0; width * height + 1],
            items: Vec::new(),
            cell_of: Vec::new(),
            fill: Vec::new(),
        }
    }

    fn cell_index(&self, p: Vec2) -> u32 {
        let c = cell_of(p.x).clamp(0, self.width - 1);
        let r = cell_of(p.y).clamp(0, self.height - 1);
        (r * self.width + c) as u32
    }

    /// Rebuilds the buckets from the robots' positions; `include[i]` false leaves robot i out.
    pub fn rebuild(&mut self, positions: impl ExactSizeIterator<Item = (Vec2, bool)>) {
        let n = positions.len();
        self.cell_of.clear();
        self.start.iter_mut().for_each(|s| *s = 0);
        for (p, include) in positions {
            let cell = if include {
                self.cell_index(p)
            } else {
                u32::MAX
            };
            self.cell_of.push(cell);
            if cell != u32::MAX {
                self.start[cell as usize + 1] += 1;
            }
        }
        for i in 1..self.start.len() {
            self.start[i] += self.start[i - 1];
        }
        self.items.clear();
        self.items
            .resize(self.start[self.start.len() - 1] as usize, 0);
        self.fill.clear();
        self.fill.extend_from_slice(&self.start);
        for (i, &cell) in self.cell_of.iter().enumerate().take(n) {
            if cell != u32::MAX {
                self.items[self.fill[cell as usize] as usize] = i as u32;
                self.fill[cell as usize] += 1;
            }
        }
    }

    /// Calls `f(j)` for every bucketed robot in a cell that the square of half-side
    /// `radius` around `p` touches: a superset of the robots within `radius` of `p`,
    /// row by row, in index order per cell (at most 4 x 4 cells for the radio's 4 m).
    #[inline]
    pub fn for_each_within(&self, p: Vec2, radius: f64, mut f: impl FnMut(usize)) {
        let (c0, c1) = (
            cell_of(p.x - radius).max(0),
            cell_of(p.x + radius).min(self.width - 1),
        );
        let (r0, r1) = (
            cell_of(p.y - radius).max(0),
            cell_of(p.y + radius).min(self.height - 1),
        );
        if c0 > c1 {
            return;
        }
        for rr in r0..=r1 {
            let row = rr * self.width;
            // The cells of one row are contiguous in `items`: one slice per row.
            let first = self.start[(row + c0) as usize] as usize;
            let last = self.start[(row + c1 + 1) as usize] as usize;
            for &j in &self.items[first..last] {
                f(j as usize);
            }
        }
    }
}
