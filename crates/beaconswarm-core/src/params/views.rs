//! What each part of the simulation reads, derived from the one tree: a figure
//! that two parts need (the body radius, I_r, S_r) is copied here from its one
//! place, and derived figures (the obstacle threshold, the bearing noise in
//! radians) are computed here, never restated.

use super::ModelParams;
use crate::control::stirling2010::{BeaconParams, ExplorerParams};
use crate::physics::BodyParams;
use crate::sensing::SensorParams;

/// The default inter-launch period (s): the paper's shortest corridor ILP and the
/// one default of every entry point.
pub const DEFAULT_ILP_S: f64 = 6.0;

/// The parameter views of one trial.
#[derive(Clone, Debug)]
pub struct Derived {
    pub body: BodyParams,
    pub sensors: SensorParams,
    pub beacon: BeaconParams,
    pub explorer: ExplorerParams,
}

impl Derived {
    /// The views of `m` for a trial with inter-launch period `ilp_s`.
    pub fn new(m: &ModelParams, ilp_s: f64) -> Self {
        Derived {
            body: body(m),
            sensors: sensors(m),
            beacon: beacon(m, ilp_s),
            explorer: explorer(m),
        }
    }
}

fn body(m: &ModelParams) -> BodyParams {
    let b = &m.body;
    BodyParams {
        mass_kg: b.mass_kg,
        radius_m: b.radius_m,
        height_m: b.height_m,
        air_density: b.air_density,
        drag_area_m2: b.drag_area_m2,
        drag_coefficient: b.drag_coefficient,
        gravity: b.gravity,
        ceiling_m: m.building.ceiling_m,
        restitution: b.restitution,
    }
}

fn sensors(m: &ModelParams) -> SensorParams {
    SensorParams {
        ir_range_m: m.sensing.ir_range_m,
        ir_std_m: m.sensing.ir_std_m,
        radio_range_m: m.radio.range_m,
        range_std_m: m.radio.range_std_m,
        bearing_std_rad: m.radio.bearing_std_deg.to_radians(),
        rb_ref_m: m.radio.range_ref_m,
        altitude_std_m: m.sensing.altitude_std_m,
        beacon_wall_samples: m.sensing.beacon_wall_samples,
    }
}

fn beacon(m: &ModelParams, ilp_s: f64) -> BeaconParams {
    let b = &m.beacon;
    BeaconParams {
        // A direction is empty only if a robot fits at I_r along it (docs/model.md, rule 1).
        obstacle_m: b.interspace_m + m.body.radius_m,
        diagonal_free_m: b.diagonal_free_m,
        detach_clearance_m: b.detach_clearance_m,
        ilp_s,
        sector_half_width_deg: b.sector_half_width_deg,
        sector_keep_deg: b.sector_keep_deg,
        interspace_m: b.interspace_m,
        occupied_radius_m: b.occupied_radius_m,
        link_min_readings: b.link_min_readings,
        link_sure_deg: b.link_sure_deg,
        strict_dfs: b.strict_dfs,
        frontier_patience_ilps: b.frontier_patience_ilps,
        frontier_patience_min_s: b.frontier_patience_min_s,
    }
}

fn explorer(m: &ModelParams) -> ExplorerParams {
    let e = &m.explorer;
    ExplorerParams {
        interspace_m: m.beacon.interspace_m,
        epsilon_m: e.epsilon_m,
        avoid_gain: e.avoid_gain,
        avoid_range_m: e.avoid_range_m,
        body_radius_m: m.body.radius_m,
        avoid_dz_m: e.avoid_dz_m,
        filter_alpha: e.filter_alpha,
        lost_land_s: e.lost_land_s,
        ir_range_m: m.sensing.ir_range_m,
        endurance_s: m.energy.endurance_s,
        guide_switch_margin_m: e.guide_switch_margin_m,
        place_taken_m: e.place_taken_m,
    }
}

impl Default for Derived {
    fn default() -> Self {
        Derived::new(&ModelParams::default(), DEFAULT_ILP_S)
    }
}

impl Default for BodyParams {
    fn default() -> Self {
        body(&ModelParams::default())
    }
}

impl Default for SensorParams {
    fn default() -> Self {
        sensors(&ModelParams::default())
    }
}

impl Default for BeaconParams {
    fn default() -> Self {
        beacon(&ModelParams::default(), DEFAULT_ILP_S)
    }
}

impl Default for ExplorerParams {
    fn default() -> Self {
        explorer(&ModelParams::default())
    }
}
