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

/// Audits the trial of `cfg`, on a grid of 3 m cells (the rules' ideal and the
/// failure classes are stated in cells; a floor plan's raster is refused).
pub fn audit_trial(cfg: TrialConfig) -> Result<Audit, String> {
    let Some(map) = cfg.map.as_grid().cloned() else {
        return Err(
            "audit works on maps of 3 m cells only (its ideal and classes are \
                    stated in cells), not on a floor plan's raster"
                .into(),
        );
    };
    let bound = reach_bound(
        &map,
        cfg.robots,
        cfg.model.coverage.camera_radius_m,
        cfg.model.coverage.raster_m,
    );
    let ideal = run_ideal(&cfg);
    let trial = run_trial(cfg);
    let classes = classify(&map, &trial, ideal.coverage, IDEAL_SLACK);
    Ok(Audit {
        reach_bound: bound,
        gap: trial.coverage - ideal.coverage,
        ideal,
        classes,
        trial,
    })
}
