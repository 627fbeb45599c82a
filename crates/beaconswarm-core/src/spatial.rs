//! Which robots are near which. `SpatialGrid` buckets moving robots by the 3 m
//! map cell they are in, rebuilt by counting sort each step into reused buffers
//! (no allocation once warm). `StaticIndex` holds robots that stay put (attached
//! beacons) and is rebuilt on arrival and departure only, so a still network
//! costs nothing per step.

use crate::geom::Vec2;
use crate::world::cell_of;

/// The map's cell rectangle: which cells a point or a square around it falls in.
#[derive(Clone, Copy, Debug, Default)]
struct Cells {
    width: i64,
    height: i64,
}

impl Cells {
    fn index(self, p: Vec2) -> u32 {
        let c = cell_of(p.x).clamp(0, self.width - 1);
        let r = cell_of(p.y).clamp(0, self.height - 1);
        (r * self.width + c) as u32
    }

    /// The cells that the square of half-side `radius` around `p` touches.
    #[inline]
    fn around(self, p: Vec2, radius: f64) -> Block {
        Block {
            c0: cell_of(p.x - radius).max(0),
            c1: cell_of(p.x + radius).min(self.width - 1),
            r0: cell_of(p.y - radius).max(0),
            r1: cell_of(p.y + radius).min(self.height - 1),
        }
    }
}

/// A block of cells (columns and rows inclusive): what a query visits. Any grid of
/// the same map can be asked about it, so two grids share one block's arithmetic.
#[derive(Clone, Copy, Debug)]
pub struct Block {
    c0: i64,
    c1: i64,
    r0: i64,
    r1: i64,
}

/// Robots bucketed by the 3 m map cell they are in.
#[derive(Debug, Default)]
pub struct SpatialGrid {
    cells: Cells,
    start: Vec<u32>,
    items: Vec<u32>,
    cell_of: Vec<u32>,
    /// The cells of the build before (to tell whether anyone changed cell).
    spare: Vec<u32>,
    /// Whether the buckets have been built at all.
    built: bool,
    fill: Vec<u32>,
}

impl SpatialGrid {
    /// An empty grid for a map of `width` x `height` cells.
    pub fn new(width: usize, height: usize) -> Self {
        SpatialGrid {
            cells: Cells {
                width: width as i64,
                height: height as i64,
            },
            start: vec![0; width * height + 1],
            ..SpatialGrid::default()
        }
    }

    /// Rebuilds the buckets from the robots' positions; `include[i]` false leaves robot i out.
    /// If every robot is in the cell it was in at the last build, the buckets stand.
    pub fn rebuild(&mut self, positions: impl ExactSizeIterator<Item = (Vec2, bool)>) {
        let mut cell_of = std::mem::take(&mut self.spare);
        cell_of.clear();
        cell_of.extend(positions.map(|(p, include)| {
            if include {
                self.cells.index(p)
            } else {
                u32::MAX
            }
        }));
        self.spare = std::mem::replace(&mut self.cell_of, cell_of);
        if self.built && self.cell_of == self.spare {
            return;
        }
        self.built = true;
        self.start.fill(0);
        for &cell in &self.cell_of {
            if cell != u32::MAX {
                self.start[cell as usize + 1] += 1;
            }
        }
        let mut total = 0;
        for s in &mut self.start {
            total += *s;
            *s = total;
        }
        self.items.clear();
        self.items
            .resize(self.start[self.start.len() - 1] as usize, 0);
        self.fill.clear();
        self.fill.extend_from_slice(&self.start);
        for (i, &cell) in self.cell_of.iter().enumerate() {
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
    pub fn for_each_within(&self, p: Vec2, radius: f64, f: impl FnMut(usize)) {
        self.for_each_in(self.block(p, radius), f);
    }

    /// The block of cells that the square of half-side `radius` around `p` touches.
    #[inline]
    pub fn block(&self, p: Vec2, radius: f64) -> Block {
        self.cells.around(p, radius)
    }

    /// Calls `f(j)` for every bucketed robot in `block`, row by row, in index order per cell.
    #[inline]
    pub fn for_each_in(&self, block: Block, mut f: impl FnMut(usize)) {
        let Block { c0, c1, r0, r1 } = block;
        if c0 > c1 {
            return;
        }
        for rr in r0..=r1 {
            let row = rr * self.cells.width;
            // The cells of one row are contiguous in `items`: one slice per row.
            let first = self.start[(row + c0) as usize] as usize;
            let last = self.start[(row + c1 + 1) as usize] as usize;
            for &j in &self.items[first..last] {
                f(j as usize);
            }
        }
    }
}

/// Robots that stay put: a `SpatialGrid` rebuilt only when one arrives or leaves.
#[derive(Debug, Default)]
pub struct StaticIndex {
    grid: SpatialGrid,
    member: Vec<bool>,
    dirty: bool,
}

impl StaticIndex {
    /// An empty index for a map of `width` x `height` cells.
    pub fn new(width: usize, height: usize) -> Self {
        StaticIndex {
            grid: SpatialGrid::new(width, height),
            member: Vec::new(),
            dirty: false,
        }
    }

    /// Puts robot `i` in the index if `inside`, else takes it out; true if that changed.
    /// Queries see the change after the next `refresh`.
    pub fn set(&mut self, i: usize, inside: bool) -> bool {
        if self.member.len() <= i {
            self.member.resize(i + 1, false);
        }
        let changed = self.member[i] != inside;
        self.member[i] = inside;
        self.dirty |= changed;
        changed
    }

    /// Rebuilds the buckets if membership changed; `position(i)` is robot i's place.
    pub fn refresh(&mut self, position: impl Fn(usize) -> Vec2) {
        if std::mem::take(&mut self.dirty) {
            let member = &self.member;
            self.grid
                .rebuild(member.iter().enumerate().map(|(i, &m)| (position(i), m)));
        }
    }

    /// Calls `f(j)` for every indexed robot in a cell that the square of half-side
    /// `radius` around `p` touches, in index order per cell.
    #[inline]
    pub fn for_each_within(&self, p: Vec2, radius: f64, f: impl FnMut(usize)) {
        self.grid.for_each_within(p, radius, f);
    }

    /// Calls `f(j)` for every indexed robot in `block`.
    #[inline]
    pub fn for_each_in(&self, block: Block, f: impl FnMut(usize)) {
        self.grid.for_each_in(block, f);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn queries_find_every_robot_in_reach_and_the_index_follows_arrivals() {
        let at = [
            Vec2::new(1.0, 1.0),
            Vec2::new(7.5, 1.0),
            Vec2::new(20.0, 20.0),
        ];
        let mut grid = SpatialGrid::new(10, 10);
        grid.rebuild(at.iter().map(|&p| (p, true)));
        let mut near = Vec::new();
        grid.for_each_within(Vec2::new(4.0, 1.0), 4.0, |j| near.push(j));
        assert_eq!(near, vec![0, 1]);
        let mut index = StaticIndex::new(10, 10);
        assert!(index.set(2, true));
        assert!(!index.set(2, true), "already in");
        index.refresh(|i| at[i]);
        let mut found = Vec::new();
        index.for_each_within(Vec2::new(19.0, 19.0), 1.0, |j| found.push(j));
        assert_eq!(found, vec![2]);
        assert!(index.set(2, false));
        index.refresh(|i| at[i]);
        found.clear();
        index.for_each_within(Vec2::new(19.0, 19.0), 1.0, |j| found.push(j));
        assert!(found.is_empty());
    }

    #[test]
    fn a_rebuild_follows_moves_across_cells_and_in_and_out() {
        let mut grid = SpatialGrid::new(10, 10);
        let found = |grid: &SpatialGrid, p: Vec2| {
            let mut v = Vec::new();
            grid.for_each_within(p, 1.0, |j| v.push(j));
            v
        };
        let (a, b) = (Vec2::new(1.0, 1.0), Vec2::new(1.0, 4.0));
        grid.rebuild([(a, true), (b, true)].into_iter());
        assert_eq!(found(&grid, Vec2::new(1.5, 1.5)), vec![0]);
        // Within its cell: the buckets stand and still answer.
        grid.rebuild([(a + Vec2::new(0.5, 0.5), true), (b, true)].into_iter());
        assert_eq!(found(&grid, Vec2::new(1.5, 1.5)), vec![0]);
        // Robot 1 into robot 0's cell, then robot 0 left out.
        grid.rebuild([(a, true), (Vec2::new(2.0, 2.0), true)].into_iter());
        assert_eq!(found(&grid, Vec2::new(1.5, 1.5)), vec![0, 1]);
        assert!(found(&grid, Vec2::new(1.5, 4.5)).is_empty());
        grid.rebuild([(a, false), (Vec2::new(2.0, 2.0), true)].into_iter());
        assert_eq!(found(&grid, Vec2::new(1.5, 1.5)), vec![1]);
    }
}
