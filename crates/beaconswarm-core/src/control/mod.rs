//! The robots' controllers: pure functions of what a robot's own sensors and
//! radio report. Nothing here can reach the world: the types below are all a
//! controller ever receives (no map, no positions, no other robot's state).
//!
//! A controller pair is a plug-in ([`Algorithm`]); `stirling2010` is the paper's,
//! and the trial's registry (`trial/registry.rs`) picks one by name.

pub mod algorithm;
pub mod baselines;
pub mod batch;
pub mod flight;
pub mod message;
pub mod stirling2010;

pub use algorithm::{Activity, Algorithm, BeaconObs, BeaconReport, Explore, ExplorerObs, Relay};
pub use message::{Dir, Message};

use crate::geom::Vec2;

/// One robot heard this tick: its relative position (noisy range and bearing)
/// and the message it sent on the previous tick.
#[derive(Clone, Copy, Debug)]
pub struct Heard {
    /// Radio source address (tells messages apart; no position in it).
    pub source: u32,
    /// Relative horizontal position, from the range-and-bearing sensor (m).
    pub rel: Vec2,
    /// Height difference to the sender, from the same sensor's elevation (m).
    pub dz: f64,
    /// The sender's last message.
    pub msg: Message,
}

/// The unit vector of cardinal direction `d` (0 N, 1 E, 2 S, 3 W; y grows south).
pub fn dir_vec(d: Dir) -> Vec2 {
    match d & 3 {
        0 => Vec2::new(0.0, -1.0),
        1 => Vec2::new(1.0, 0.0),
        2 => Vec2::new(0.0, 1.0),
        _ => Vec2::new(-1.0, 0.0),
    }
}

/// The unit vector of direction `d` of `k`, clockwise from North 360/k degrees apart
/// (y grows south). Directions on a cardinal are [`dir_vec`]'s exact vectors, so at
/// k = 4 this is [`dir_vec`] bit for bit.
pub fn unit_dir(d: usize, k: usize) -> Vec2 {
    let d = d % k;
    if (4 * d).is_multiple_of(k) {
        return dir_vec((4 * d / k) as Dir);
    }
    match UNIT_DIRS.get_or_init(unit_dir_tables).get(k) {
        Some(table) => table[d],
        None => unit_dir_computed(d, k),
    }
}

/// How many directions [`unit_dir`] keeps tables for (the scanner's K and twice it).
const UNIT_DIR_TABLES: usize = 65;

/// Each k's unit vectors, worked out once: a beacon's step asks for its 2K ray
/// directions many times over, and each would be a sine and a cosine.
static UNIT_DIRS: std::sync::OnceLock<Vec<Vec<Vec2>>> = std::sync::OnceLock::new();

fn unit_dir_tables() -> Vec<Vec<Vec2>> {
    (0..UNIT_DIR_TABLES)
        .map(|k| (0..k).map(|d| unit_dir_computed(d, k)).collect())
        .collect()
}

fn unit_dir_computed(d: usize, k: usize) -> Vec2 {
    if (4 * d).is_multiple_of(k) {
        return dir_vec((4 * d / k) as Dir);
    }
    let a = std::f64::consts::TAU * d as f64 / k as f64;
    Vec2::new(a.sin(), -a.cos())
}

#[cfg(test)]
mod unit_dir_tests {
    use super::*;

    #[test]
    fn cardinals_are_exact_and_the_rest_clockwise() {
        for d in 0..4u8 {
            assert_eq!(unit_dir(d as usize, 4), dir_vec(d));
            assert_eq!(unit_dir(4 * d as usize, 16), dir_vec(d));
        }
        // 45 degrees: north-east (x east, y south).
        let ne = unit_dir(2, 16);
        assert!((ne.x - ne.y.abs()).abs() < 1e-12 && ne.x > 0.0 && ne.y < 0.0);
        for k in [8, 16, 32] {
            for d in 0..k {
                assert!((unit_dir(d, k).norm() - 1.0).abs() < 1e-12);
            }
        }
    }
}
