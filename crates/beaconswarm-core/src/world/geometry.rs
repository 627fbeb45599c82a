//! The world as sensing, physics and coverage meet it: either the paper's grid of
//! 3 m cells ([`GridMap`]) or a fine occupancy raster ([`Raster`], walls at any
//! angle). Both answer the same few questions (a ray's length, a line of sight,
//! a wall at a point); each answers them its own way, and the grid's way is the
//! code it always was, so a grid trial gives the same bits as before rasters came.
//!
//! Both lay the same lattice of 3 m cells over the building (the grid's own cells;
//! over a raster, cells from its top-left corner): the robots' spatial indices
//! and the per-cell coverage measure count in it.

use super::grid::{cell_of, line_of_sight, ray_to_wall, sight_from, walk_from, GridMap, CELL_M};
use super::raster::Raster;
use crate::geom::Vec2;

/// The building a trial flies in.
#[derive(Clone, Debug, PartialEq)]
pub enum World {
    /// The paper's 3 m cells (map text, the generators).
    Grid(GridMap),
    /// A floor plan as an occupancy raster.
    Raster(Raster),
}

/// Where the rays from one point start: a free grid cell, a wall (every ray reads 0),
/// or a raster (which needs no start).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RayOrigin {
    Cell(i64, i64),
    InWall,
    Raster,
}

impl From<GridMap> for World {
    fn from(map: GridMap) -> Self {
        World::Grid(map)
    }
}

impl From<Raster> for World {
    fn from(raster: Raster) -> Self {
        World::Raster(raster)
    }
}

/// Clearance a lattice cell's centre needs to count as open floor over a raster:
/// a robot placed up to 1 m off it, in x and y, still clears every wall (m).
const SPAWN_CLEARANCE_M: f64 = 1.75;

impl World {
    /// The grid, if the world is one.
    pub fn as_grid(&self) -> Option<&GridMap> {
        match self {
            World::Grid(m) => Some(m),
            World::Raster(_) => None,
        }
    }

    /// The raster, if the world is one.
    pub fn as_raster(&self) -> Option<&Raster> {
        match self {
            World::Raster(r) => Some(r),
            World::Grid(_) => None,
        }
    }

    /// Columns and rows of the lattice of 3 m cells laid over the building.
    pub fn lattice(&self) -> (usize, usize) {
        match self {
            World::Grid(m) => (m.width(), m.height()),
            World::Raster(r) => {
                let (w, h) = r.extent_m();
                let cells = |m: f64| ((m / CELL_M).ceil() as usize).max(1);
                (cells(w), cells(h))
            }
        }
    }

    /// Where the base beacon hangs (m): the base cell's centre, or the plan's base point.
    pub fn base_point(&self) -> Vec2 {
        match self {
            World::Grid(m) => {
                let (x, y) = GridMap::cell_centre(m.base().0, m.base().1);
                Vec2::new(x, y)
            }
            World::Raster(r) => r.base(),
        }
    }

    /// Whether the point (x, y) in metres lies in a wall (or outside the building).
    #[inline]
    pub fn is_wall_at(&self, x: f64, y: f64) -> bool {
        match self {
            World::Grid(m) => m.is_wall_at(x, y),
            World::Raster(r) => !r.is_free_at(x, y),
        }
    }

    /// Distance from `from` along unit `dir` to the first wall, up to `max`.
    #[inline]
    pub fn ray(&self, from: Vec2, dir: Vec2, max: f64) -> f64 {
        match self {
            World::Grid(m) => ray_to_wall(m, from, dir, max),
            World::Raster(r) => r.ray(from, dir, max),
        }
    }

    /// Where rays from `from` start ([`World::ray_from`]): on a grid, its cell.
    #[inline]
    pub fn ray_origin(&self, from: Vec2) -> RayOrigin {
        match self {
            World::Grid(m) => {
                let (c, r) = (cell_of(from.x), cell_of(from.y));
                if m.is_free(c, r) {
                    RayOrigin::Cell(c, r)
                } else {
                    RayOrigin::InWall
                }
            }
            World::Raster(_) => RayOrigin::Raster,
        }
    }

    /// [`World::ray`] from `from`, whose [`World::ray_origin`] is `origin`.
    #[inline]
    pub fn ray_from(&self, origin: RayOrigin, from: Vec2, dir: Vec2, max: f64) -> f64 {
        match (self, origin) {
            (World::Grid(m), RayOrigin::Cell(c, r)) => walk_from(m, from, (c, r), dir, max),
            (World::Grid(_), _) => 0.0,
            (World::Raster(r), _) => r.ray(from, dir, max),
        }
    }

    /// [`World::line_of_sight`] from `a`, whose [`World::ray_origin`] is `origin`.
    #[inline]
    pub fn sight_from(&self, origin: RayOrigin, a: Vec2, b: Vec2) -> bool {
        match (self, origin) {
            (World::Grid(m), RayOrigin::Cell(c, r)) => sight_from(m, a, Some((c, r)), b),
            (World::Grid(m), _) => sight_from(m, a, None, b),
            (World::Raster(r), _) => r.line_of_sight(a, b),
        }
    }

    /// Whether the straight segment from `a` to `b` stays on the floor.
    #[inline]
    pub fn line_of_sight(&self, a: Vec2, b: Vec2) -> bool {
        match self {
            World::Grid(m) => line_of_sight(m, a, b),
            World::Raster(r) => r.line_of_sight(a, b),
        }
    }

    /// The lattice cells that are open floor about their centre, row-major: the grid's
    /// free cells; over a raster, cells whose centre has [`SPAWN_CLEARANCE_M`] of floor
    /// around it.
    pub fn free_cells(&self) -> Vec<(usize, usize)> {
        match self {
            World::Grid(m) => m.free_cells(),
            World::Raster(r) => {
                let (w, h) = self.lattice();
                (0..h)
                    .flat_map(|row| (0..w).map(move |c| (c, row)))
                    .filter(|&(c, row)| {
                        let (x, y) = GridMap::cell_centre(c, row);
                        r.safe_at(Vec2::new(x, y)) >= SPAWN_CLEARANCE_M
                    })
                    .collect()
            }
        }
    }
}
