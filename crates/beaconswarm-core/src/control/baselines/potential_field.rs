//! The potential-field baseline (Howard, Mataric & Sukhatme 2002b, "social
//! potential fields"): every robot is pushed away from the walls its infrared
//! rays see and from the robots it hears, each by k / r^2, and keeps flying until
//! its battery is spent. No robot attaches, so coverage counts every robot's
//! camera (`model.coverage.cameras = "all"` in the baseline study) and all the
//! energy is flight.

use super::{beacon_message, still_beacon};
use crate::control::{Algorithm, BeaconObs, Explore, ExplorerObs, Message, Relay};
use crate::geom::Vec2;
use crate::params::{ModelParams, PotentialField as Params};

/// The potential-field algorithm, configured.
pub struct PotentialField {
    p: Params,
    ir_range_m: f64,
    endurance_s: f64,
}

impl PotentialField {
    /// T = sum of the pushes away from walls and robots, capped at `max_t_m`.
    fn push(&self, obs: &ExplorerObs<'_>) -> Vec2 {
        let mut t = Vec2::default();
        for (&d, &u) in obs.dist.iter().zip(obs.ray_dirs) {
            if d < self.ir_range_m {
                t += u * (-self.p.wall_gain_m3 / (d * d).max(0.01));
            }
        }
        for h in obs.heard {
            let r = h.rel.norm();
            if r > 1e-6 {
                t += h.rel * (-self.p.robot_gain_m3 / (r * r * r).max(1e-3));
            }
        }
        t.clamp_norm(self.p.max_t_m)
    }
}

impl Algorithm for PotentialField {
    type Explorer = ();
    type Beacon = ();

    fn new(m: &ModelParams, _ilp_s: f64) -> Self {
        PotentialField {
            p: m.potential_field.clone(),
            ir_range_m: m.sensing.ir_range_m,
            endurance_s: m.energy.endurance_s,
        }
    }

    fn explorer(&self) {}

    fn base(&self) {}

    fn explore(&self, _: &mut (), obs: &ExplorerObs<'_>) -> Explore<()> {
        if obs.flown_s > self.endurance_s {
            return Explore::Land { spent: true };
        }
        Explore::Fly {
            t: self.push(obs),
            msg: Message::EXPLORER,
        }
    }

    fn relay(&self, _: &mut (), _: &BeaconObs<'_>) -> Relay {
        still_beacon()
    }

    fn message(&self, _: &()) -> Message {
        beacon_message()
    }
}
