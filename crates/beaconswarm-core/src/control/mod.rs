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
