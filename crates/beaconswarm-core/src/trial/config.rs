//! What a trial is asked to do, and what it reports.

use super::registry;
use crate::energy::{BeaconMode, EnergyTotals};
use crate::params::{ModelParams, DEFAULT_ILP_S};
use crate::replay::Replay;
use crate::world::World;
use serde::Serialize;

/// What a trial is asked to do.
#[derive(Clone, Debug)]
pub struct TrialConfig {
    /// The building: a grid of 3 m cells or a floor plan's raster.
    pub map: World,
    pub robots: usize,
    pub ilp_s: f64,
    pub seed: u64,
    pub beacon_mode: BeaconMode,
    pub time_cap_s: f64,
    pub replay_hz: f64,
    /// End the trial as soon as coverage is complete (the paper's coverage time);
    /// false runs on until the algorithm has finished.
    pub stop_at_complete: bool,
    /// The controller pair, by its registry name (`trial/registry.rs`).
    pub algorithm: String,
    pub model: ModelParams,
}

impl TrialConfig {
    /// The paper's trial on `map`: ILP 6 s, ceiling beacons, one-hour cap, no replay.
    pub fn paper(map: impl Into<World>, robots: usize, seed: u64) -> Self {
        TrialConfig {
            map: map.into(),
            robots,
            ilp_s: DEFAULT_ILP_S,
            seed,
            beacon_mode: BeaconMode::Ceiling,
            time_cap_s: 3600.0,
            replay_hz: 0.0,
            stop_at_complete: true,
            algorithm: registry::DEFAULT.to_string(),
            model: ModelParams::default(),
        }
    }
}

/// Why a trial ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EndReason {
    /// Every free square was seen.
    Complete,
    /// No robot can change the network any more, and no frontier is left.
    Finished,
    /// No robot can change the network any more, but frontiers still want beacons:
    /// every robot is placed or landed and none can detach (the swarm is spent).
    Exhausted,
    /// The simulated-time cap was reached first.
    TimeCap,
}

/// A trial's metrics (the fields of `run --json`; docs/core-api.md lists them).
#[derive(Clone, Debug, Serialize)]
pub struct TrialResult {
    pub coverage: f64,
    pub complete: bool,
    /// Share of free 3 m cells of which some part was seen (metrics.rs).
    pub coverage_cells: f64,
    /// Whether some part of every free 3 m cell was seen.
    pub complete_cells: bool,
    pub coverage_time_s: f64,
    pub end_reason: EndReason,
    /// Where the trial's time went, by phase of the search (s; sums to `sim_time_s`).
    pub time_parts_s: super::TimeParts,
    /// Where the beacons' seconds went, by the same phases (s; the base left out).
    pub beacon_parts_s: super::TimeParts,
    pub flight_time_s: f64,
    /// Where the flight time went, summed over the swarm (s; the parts sum to `flight_time_s`).
    pub flight_parts_s: super::FlightParts,
    /// The same per robot, the base first (always zero).
    pub robot_flight_parts_s: Vec<super::FlightParts>,
    pub collisions: u64,
    pub energy_j: EnergyTotals,
    pub robots: usize,
    pub ilp_s: f64,
    pub seed: u64,
    pub beacon_mode: BeaconMode,
    pub sim_time_s: f64,
    /// Beacons that detached to fly again.
    pub redeployments: u64,
    /// Beacons at the end, the base included.
    pub beacons_final: usize,
    /// Robots that landed: the search was over, they were lost, or their battery was spent.
    pub landed: usize,
    /// Explorers that landed because their battery was spent (a sign of a stuck search).
    pub spent_landings: u64,
    /// Times a frontier gave its empty places up because no explorer came.
    pub frontiers_given_up: u64,
    /// Robots that failed, and the failures' detection and repair (all 0 without faults).
    pub faults: super::FaultReport,
    /// Physics steps that found a robot's centre inside a wall (should be 0).
    pub wall_violations: u64,
    /// Control ticks simulated (0.1 s each by default).
    pub ticks: u64,
    /// Robot-steps simulated: robots airborne or attached as beacons, summed over ticks.
    pub robot_steps: u64,
    pub core_version: &'static str,
    /// The controller pair that ran.
    pub algorithm: String,
    /// The beacon network at the end, the base first.
    pub beacons: Vec<BeaconState>,
    /// Every take-off, in order, and why (docs/model.md, "Launching by need").
    pub launches: Vec<super::Launch>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub replay: Option<Replay>,
}

/// One beacon at the end of a trial.
#[derive(Clone, Debug, Serialize)]
pub struct BeaconState {
    /// The robot's index (0 is the base).
    pub id: usize,
    pub x: f64,
    pub y: f64,
    pub fwd: u8,
    pub rev: u8,
    pub dir: u8,
    pub redeploying: bool,
    pub open_space: bool,
    /// The lattice neighbour's id in each direction N, E, S, W (-1: none).
    pub links: [i64; 4],
    /// The directions where this beacon, a frontier, wants a new beacon.
    pub frontier_dirs: [bool; 4],
}
