//! The paper's controller pair (Stirling, Wischmann & Floreano 2010): beacons
//! that label, relay hop-count gradients and redeploy (Figs. 2-3), explorers
//! that fly by L = N + D + C and attach where |T| <= epsilon (Fig. 4).

pub mod beacon;
pub mod explorer;
pub mod external;
pub mod learner;
mod params;

pub use beacon::{BeaconDecision, BeaconMemory, BeaconParams};
pub use explorer::{ExplorerAction, ExplorerMemory, ExplorerParams, Station};

use super::algorithm::{Activity, Algorithm, BeaconObs, BeaconReport, Explore, ExplorerObs, Relay};
use super::Message;
use crate::geom::Vec2;
use crate::params::ModelParams;

/// The paper's algorithm, configured.
pub struct Stirling2010 {
    explorer: ExplorerParams,
    beacon: BeaconParams,
}

/// A Stirling beacon: its memory and, while it climbs, the place it holds.
#[derive(Clone, Debug)]
pub struct Beacon {
    pub mem: BeaconMemory,
    station: Option<Station>,
}

impl Algorithm for Stirling2010 {
    type Explorer = ExplorerMemory;
    type Beacon = Beacon;

    fn new(m: &ModelParams, ilp_s: f64) -> Self {
        Stirling2010 {
            explorer: ExplorerParams::from_model(m),
            beacon: BeaconParams::from_model(m, ilp_s),
        }
    }

    fn explorer(&self) -> ExplorerMemory {
        ExplorerMemory::default()
    }

    fn base(&self) -> Beacon {
        Beacon {
            mem: BeaconMemory::new(true, 1),
            station: None,
        }
    }

    fn explore(&self, mem: &mut ExplorerMemory, obs: &ExplorerObs<'_>) -> Explore<Beacon> {
        match explorer::step(mem, obs, &self.explorer) {
            ExplorerAction::Fly { t, goal_m } => Explore::Fly {
                t,
                msg: Message::explorer(goal_m),
            },
            ExplorerAction::Attach { fwd, station } => Explore::Attach(Beacon {
                mem: BeaconMemory::new(false, fwd),
                station: Some(station),
            }),
            ExplorerAction::Land => Explore::Land { spent: false },
            ExplorerAction::LandSpent => Explore::Land { spent: true },
        }
    }

    fn relay(&self, b: &mut Beacon, obs: &BeaconObs<'_>) -> Relay {
        let out = beacon::step(&mut b.mem, obs, &self.beacon);
        Relay {
            msg: out.msg,
            detach: out.detach,
            pending: out.pending,
            detach_wait: out.wants_detach,
            gave_up: out.gave_up,
            lost: out.lost,
        }
    }

    fn climb(&self, b: &mut Beacon, obs: &ExplorerObs<'_>) -> Vec2 {
        match b.station.as_mut() {
            Some(s) if self.explorer.climb_station => s.steer(obs, &self.explorer),
            _ => Vec2::default(),
        }
    }

    fn activity(&self, mem: &ExplorerMemory) -> Activity {
        mem.activity
    }

    fn message(&self, b: &Beacon) -> Message {
        b.mem.message()
    }

    fn report(&self, b: &Beacon) -> BeaconReport {
        let m = &b.mem;
        BeaconReport {
            fwd: m.fwd,
            rev: m.rev,
            dir: Some(m.dir),
            redeploying: m.redeploying,
            open_space: m.open_space,
            links: m.links.map(|l| (l != u32::MAX).then_some(l)),
            frontier_dirs: m.empty,
        }
    }
}
