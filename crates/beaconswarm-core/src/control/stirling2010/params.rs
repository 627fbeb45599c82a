//! The paper's controllers' view of the parameter tree: I_r, S_r, the body
//! radius and the endurance copied from their one place, the obstacle threshold
//! derived.

use super::{BeaconParams, ExplorerParams};
use crate::params::{
    CorridorTest, DetachCue, ModelParams, OpenSpacePhase, RedeployDirection, RobotAvoidance,
    SearchOver, SearchedRule, WaitStart, DEFAULT_ILP_S,
};

impl BeaconParams {
    /// The beacon rules' settings for a trial with inter-launch period `ilp_s`.
    pub fn from_model(m: &ModelParams, ilp_s: f64) -> Self {
        let b = &m.beacon;
        BeaconParams {
            // A direction is empty only if a robot fits at I_r along it (docs/model.md, rule 1).
            obstacle_m: b.interspace_m + m.body.radius_m,
            diagonal_free_m: b.diagonal_free_m,
            detach_clearance_m: b.detach_clearance_m,
            ilp_s,
            scan_range_m: m.sensing.ir_range_m,
            spot_clearance_m: m.body.radius_m,
            path_clearance: false,
            path_between_rays: false,
            points_back_steps: 0,
            sector_half_width_cos: cos_deg(b.sector_half_width_deg),
            sector_keep_cos: cos_deg(b.sector_keep_deg),
            interspace_m: b.interspace_m,
            occupied_radius_m: b.occupied_radius_m,
            link_min_readings: b.link_min_readings,
            link_sure_cos: cos_deg(b.link_sure_deg),
            strict_dfs: b.strict_dfs,
            wait_from_phase: b.detach_wait_from == WaitStart::Phase,
            redeploy_home: b.redeploy_direction == RedeployDirection::Home,
            room_phase: b.open_space_phase == OpenSpacePhase::Room,
            searched_points_back: b.searched_rule == SearchedRule::PointsBack,
            opposing_walls_test: b.corridor_test == CorridorTest::OpposingWalls,
            occupied_label: b.occupied_label,
            skip_pointing_back: b.skip_pointing_back,
            detach_needs_frontier: b.detach_needs_frontier,
            frontier_patience_ilps: b.frontier_patience_ilps,
            frontier_patience_min_s: b.frontier_patience_min_s,
            silence_timeout_s: b.silence_timeout_s,
            repair: b.repair,
            ask_k: m.launch.policy.request_thresholds(&m.launch).0,
            relay_k: m.launch.policy.request_thresholds(&m.launch).1,
            quiet_detach: b.detach_cue == DetachCue::Quiet,
            quiet_announce_s: b.quiet_announce_s,
            crowd_k: m.launch.crowd_k,
        }
    }
}

impl ExplorerParams {
    /// The explorer rules' settings.
    pub fn from_model(m: &ModelParams) -> Self {
        let e = &m.explorer;
        ExplorerParams {
            interspace_m: m.beacon.interspace_m,
            directions: 4,
            epsilon_m: e.epsilon_m,
            avoid_gain: e.avoid_gain,
            avoid_range_m: e.avoid_range_m,
            body_radius_m: m.body.radius_m,
            avoid_dz_m: e.avoid_dz_m,
            filter_alpha: e.filter_alpha,
            lost_land_s: e.lost_land_s,
            robots_by_rays: e.avoid_robots == RobotAvoidance::Rays,
            ir_range_m: m.sensing.ir_range_m,
            endurance_s: m.energy.endurance_s,
            guide_switch_margin_m: e.guide_switch_margin_m,
            place_taken_m: e.place_taken_m,
            hold_radius_m: e.hold_radius_m,
            give_way: e.give_way,
            give_way_after_s: e.give_way_after_s,
            attach_rule: e.attach_rule,
            guide_commit: e.guide_commit,
            climb_station: e.climb_station,
            return_home: e.search_over == SearchOver::ReturnToBase,
            guide_hold_s: guide_hold_s(m.radio.packet_loss, m.sim.control_dt_s),
            taken_within_m: f64::INFINITY,
            bridge_frontiers_only: false,
            via_radius_m: if e.via_guide {
                e.via_radius_m
            } else {
                f64::NAN
            },
            keep_told_over: e.keep_search_over,
            over_without_frontier: false,
            attach_clear: false,
            over_still_land_s: f64::INFINITY,
        }
    }
}

impl BeaconParams {
    /// The scanner's beacon rules (docs/model.md, "Scanner beacons"): the cardinal ones
    /// with the scanner's sectors, occupied radius and D ~ -N tolerance.
    pub fn scanner(m: &ModelParams, ilp_s: f64) -> Self {
        let s = &m.scanner;
        BeaconParams {
            sector_half_width_cos: cos_deg(s.sector_half_width_deg),
            sector_keep_cos: cos_deg(s.sector_keep_deg),
            link_sure_cos: cos_deg(s.link_sure_deg),
            occupied_radius_m: s.occupied_radius_m,
            points_back_steps: s.points_back_steps,
            path_clearance: s.path_fits,
            path_between_rays: s.path_between_rays,
            ..BeaconParams::from_model(m, ilp_s)
        }
    }
}

impl ExplorerParams {
    /// The explorer rules of the scanner: the cardinal ones, directions of K.
    pub fn scanner(m: &ModelParams) -> Self {
        ExplorerParams {
            directions: m.scanner.directions,
            guide_commit: m.scanner.guide_commit,
            taken_within_m: if m.scanner.bridge_gaps {
                m.radio.range_m
            } else {
                f64::INFINITY
            },
            bridge_frontiers_only: m.scanner.bridge_frontiers_only,
            give_way: m.scanner.give_way,
            via_radius_m: if m.scanner.via_guide {
                m.explorer.via_radius_m
            } else {
                f64::NAN
            },
            keep_told_over: m.scanner.keep_search_over,
            over_without_frontier: m.scanner.over_without_frontier,
            attach_clear: m.scanner.attach_clear,
            over_still_land_s: m.scanner.over_still_land_s,
            ..ExplorerParams::from_model(m)
        }
    }
}

/// How long an explorer keeps a silent guide on a radio that loses `loss` of its
/// messages: the ticks after which so long a silence has odds below 1 in 1,000 of
/// being lost messages (0 on a perfect radio; 3 ticks at 10 % loss, 6 at 30 %).
fn guide_hold_s(loss: f64, dt: f64) -> f64 {
    if loss <= 0.0 {
        return 0.0;
    }
    let ticks = (1e-3f64.ln() / loss.min(0.99).ln()).ceil();
    ticks * dt
}

/// The cosine of an angle given in degrees.
fn cos_deg(deg: f64) -> f64 {
    deg.to_radians().cos()
}

impl Default for BeaconParams {
    fn default() -> Self {
        BeaconParams::from_model(&ModelParams::default(), DEFAULT_ILP_S)
    }
}

impl Default for ExplorerParams {
    fn default() -> Self {
        ExplorerParams::from_model(&ModelParams::default())
    }
}
