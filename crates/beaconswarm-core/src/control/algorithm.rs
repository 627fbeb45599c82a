//! The plug-in boundary: what a controller pair (explorer and beacon) receives
//! and what it may answer. A trial runs any [`Algorithm`]; the registry
//! (`trial/registry.rs`) picks one by name. Everything here is local to one robot.

use super::{Heard, Message};
use crate::geom::Vec2;
use crate::params::ModelParams;

/// What an explorer senses in one control step.
pub struct ExplorerObs<'a> {
    /// Infrared readings N, NE, E, SE, S, SW, W, NW (m).
    pub dist: &'a [f64; 8],
    /// Unit vectors of those rays.
    pub ray_dirs: &'a [Vec2; 8],
    /// Every robot heard: beacons and explorers (relative positions, heights, messages).
    pub heard: &'a [Heard],
    /// Control period (s).
    pub dt: f64,
    /// Seconds of flight the robot's battery has given, all sorties (its charge gauge).
    pub flown_s: f64,
    /// The robot's own radio source address (what its neighbours hear it as).
    pub source: u32,
}

/// What a beacon senses in one control step.
pub struct BeaconObs<'a> {
    /// Infrared readings N, NE, E, SE, S, SW, W, NW (m).
    pub dist: &'a [f64; 8],
    /// The beacon's scanner: [`Algorithm::scan_rays`] readings clockwise from North,
    /// evenly spaced, read where it hangs (m); an algorithm that asks for none gets
    /// its eight infrared readings here (the same as `dist`).
    pub scan: &'a [f64],
    /// Every robot heard this tick (beacons and explorers).
    pub heard: &'a [Heard],
    /// Control period (s).
    pub dt: f64,
    /// Attached to the ceiling (false while it still climbs to its place).
    pub attached: bool,
}

/// What an explorer does next.
#[derive(Clone, Debug, PartialEq)]
pub enum Explore<B> {
    /// Fly by translation vector T (m) and broadcast `msg`.
    Fly { t: Vec2, msg: Message },
    /// Climb to the beacon altitude and become this beacon.
    Attach(B),
    /// Land where it is; `spent` if the battery is what ended the flight.
    Land { spent: bool },
}

/// What a flying explorer is doing, as its controller sees it (for the flight-time
/// breakdown only; it changes nothing).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Activity {
    /// Flying towards a place.
    #[default]
    Travel,
    /// Near its place but not attaching: held off by robots, or the place is taken.
    Hold,
    /// No beacon heard.
    Lost,
}

/// What a beacon decided this step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Relay {
    /// The message to broadcast.
    pub msg: Message,
    /// Detach now and fly again as an explorer.
    pub detach: bool,
    /// The beacon may still change the network (the search is not finished).
    pub pending: bool,
    /// Of that: the beacon wants to detach and is waiting out its wait (or for a near
    /// explorer to leave); the rest of `pending` is a frontier's patience.
    pub detach_wait: bool,
    /// This step the beacon gave a frontier's empty places up (no explorer came).
    pub gave_up: bool,
    /// This step the beacon declared the neighbour with this radio source failed
    /// (heard nothing from it for longer than its timeout).
    pub lost: Option<u32>,
}

/// A beacon's state as the results and the viewer show it (what it would tell an
/// operator; a controller without such state reports the default).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BeaconReport {
    pub fwd: u8,
    pub rev: u8,
    /// Desired direction (0 N .. 3 W; of K, [`Algorithm::directions`]), if it has one.
    pub dir: Option<u8>,
    pub redeploying: bool,
    pub open_space: bool,
    /// Radio source of the lattice neighbour in each direction N, E, S, W (of K: the
    /// link in each cardinal direction).
    pub links: [Option<u32>; 4],
    /// Directions where this beacon, a frontier, wants a new beacon (of K: each folded
    /// to its nearest cardinal, ties clockwise).
    pub frontier_dirs: [bool; 4],
}

/// A beacon/explorer controller pair. Its memories live inline in the trial's
/// robots; its settings come from the parameter tree.
pub trait Algorithm: Sized + Send + Sync + 'static {
    /// An explorer's memory.
    type Explorer: Send;
    /// A beacon's memory.
    type Beacon: Send;

    /// The algorithm configured from the trial's parameter tree and inter-launch period.
    fn new(m: &ModelParams, ilp_s: f64) -> Self;
    /// A robot that has just taken off, or detached to fly again.
    fn explorer(&self) -> Self::Explorer;
    /// The pre-deployed base beacon.
    fn base(&self) -> Self::Beacon;
    /// One control step of a flying explorer.
    fn explore(&self, mem: &mut Self::Explorer, obs: &ExplorerObs<'_>) -> Explore<Self::Beacon>;
    /// One control step of a beacon (also while it climbs to its place).
    fn relay(&self, mem: &mut Self::Beacon, obs: &BeaconObs<'_>) -> Relay;
    /// The translation that holds a climbing new beacon on its place (default: none).
    fn climb(&self, _mem: &mut Self::Beacon, _obs: &ExplorerObs<'_>) -> Vec2 {
        Vec2::default()
    }
    /// What an explorer did in its last step (default: travelling).
    fn activity(&self, _mem: &Self::Explorer) -> Activity {
        Activity::Travel
    }
    /// How many rays a beacon's scanner reads, evenly spaced clockwise from North, where
    /// it hangs (0, the default: none; its scan is its eight infrared readings).
    fn scan_rays(&self) -> usize {
        0
    }
    /// How many directions a beacon's desired direction is one of (the viewer's arrows).
    fn directions(&self) -> usize {
        4
    }
    /// The message a beacon sends when it has just attached.
    fn message(&self, mem: &Self::Beacon) -> Message;
    /// What the results and the viewer show of a beacon.
    fn report(&self, _mem: &Self::Beacon) -> BeaconReport {
        BeaconReport::default()
    }
    /// Hands explorer `source` its translation vector T (m) from outside the
    /// simulation (trial/step.rs); false if this algorithm's explorers take none.
    fn act(&mut self, _source: u32, _t: Vec2) -> bool {
        false
    }
}
