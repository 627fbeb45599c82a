//! `audit`: why a trial did not complete. For one trial it runs the trial, the
//! same controllers in an ideal world (the rules' cell-level ideal), and the
//! reach bound of the map, and classifies the trial from its own final network.
//! It uses global knowledge (the map) that the controllers never see.

pub mod classify;
pub mod ideal;

pub use classify::{classify, reach_bound, Class};
pub use ideal::{run_ideal, IdealResult};

use crate::trial::{run_trial, TrialConfig, TrialResult};
use serde::Serialize;

/// A trial is "at the ideal" within this many coverage points (0.02 = 2 points).
pub const IDEAL_SLACK: f64 = 0.02;

/// One trial's audit.
#[derive(Clone, Debug, Serialize)]
pub struct Audit {
    /// The coverage that the base and N robots could give at best (by hops).
    pub reach_bound: f64,
    /// The same controllers in the ideal world.
    pub ideal: IdealResult,
    /// The trial's coverage minus the ideal's.
    pub gap: f64,
    pub classes: Vec<Class>,
    pub trial: TrialResult,
}

/// Audits the trial of `cfg`.
pub fn audit_trial(cfg: TrialConfig) -> Audit {
    let bound = reach_bound(
        &cfg.map,
        cfg.robots,
        cfg.model.coverage.camera_radius_m,
        cfg.model.coverage.raster_m,
    );
    let ideal = run_ideal(&cfg);
    let map = cfg.map.clone();
    let trial = run_trial(cfg);
    let classes = classify(&map, &trial, ideal.coverage, IDEAL_SLACK);
    Audit {
        reach_bound: bound,
        gap: trial.coverage - ideal.coverage,
        ideal,
        classes,
        trial,
    }
}
