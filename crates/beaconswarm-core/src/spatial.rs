//! A uniform bucket grid over the building's cells: which robots are near which.
//! Rebuilt by counting sort each step into reused buffers (no allocation once warm).

use crate::geom::Vec2;
use crate::world::CELL_M;

/// Robots bucketed by the 3 m map cell they are in.
#[derive(Debug, Default)]
pub struct SpatialGrid {
    width: i64,
    height: i64,
    start: Vec<u32>,
    items: Vec<u32>,
    cell_of: Vec<u32>,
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
        }
    }

    fn cell_index(&self, p: Vec2) -> u32 {
        let c = ((p.x / CELL_M).floor() as i64).clamp(0, self.width - 1);
        let r = ((p.y / CELL_M).floor() as i64).clamp(0, self.height - 1);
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
        let mut fill = self.start.clone();
        for (i, &cell) in self.cell_of.iter().enumerate().take(n) {
            if cell != u32::MAX {
                self.items[fill[cell as usize] as usize] = i as u32;
                fill[cell as usize] += 1;
            }
        }
    }

    /// Calls `f(j)` for every bucketed robot within `reach` cells of point `p` (in index order per cell).
    pub fn for_each_near(&self, p: Vec2, reach: i64, mut f: impl FnMut(usize)) {
        let c = ((p.x / CELL_M).floor() as i64).clamp(0, self.width - 1);
        let r = ((p.y / CELL_M).floor() as i64).clamp(0, self.height - 1);
        for rr in (r - reach).max(0)..=(r + reach).min(self.height - 1) {
            for cc in (c - reach).max(0)..=(c + reach).min(self.width - 1) {
                let cell = (rr * self.width + cc) as usize;
                for &j in &self.items[self.start[cell] as usize..self.start[cell + 1] as usize] {
                    f(j as usize);
                }
            }
        }
    }
}
