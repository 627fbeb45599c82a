//! Buildings: grid maps, their text format, the random generators and measurements;
//! floor plans as occupancy rasters; and [`World`], either of the two.

pub mod format;
pub mod generate;
pub mod geometry;
pub mod grid;
pub mod grow;
pub mod raster;
pub mod stats;

pub use format::{parse_map, print_map, MapError};
pub use generate::{GenerateError, Generator, Level, SizeParams};
pub use geometry::{RayOrigin, World};
pub use grid::{cell_of, line_of_sight, ray_to_wall, Cell, GridMap, CELL_M, DIRS};
pub use raster::{Raster, RasterError};

/// The three kinds of building of the paper.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Corridor,
    Open,
    Mixed,
}

impl Kind {
    /// Parses `corridor`, `open` or `mixed`.
    pub fn parse(s: &str) -> Option<Kind> {
        match s {
            "corridor" => Some(Kind::Corridor),
            "open" => Some(Kind::Open),
            "mixed" => Some(Kind::Mixed),
            _ => None,
        }
    }
}

/// Generates a building of `kind`; `level` is corridor branching or obstacle density.
pub fn generate(
    kind: Kind,
    level: Level,
    size: &SizeParams,
    seed: u64,
) -> Result<GridMap, GenerateError> {
    match kind {
        Kind::Corridor => generate::corridor(level, size, seed),
        Kind::Open => generate::open(level, size, seed),
        Kind::Mixed => generate::mixed(level, size, seed),
    }
}
