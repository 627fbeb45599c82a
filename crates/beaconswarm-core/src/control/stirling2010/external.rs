//! The paper's beacons with explorers steered from outside (issue 12): each
//! explorer flies by the translation vector T that the trial's user last handed
//! its action slot (`Sim.set_actions` in Python), T = 0 until one is given.
//!
//! The rest of an explorer's rules are the paper's, applied to the given T:
//! - it attaches when |T| <= epsilon and its guide (the nearest beacon heard) is
//!   more than I_r / 2 away (Sect. 3.4.1's rule on its own T), with the guide's
//!   forwards hop-count plus one, where it is (it holds no station while it climbs);
//! - it lands where it is when its guide says the search is over, when it has
//!   heard no beacon for `lost_land_s`, or when its battery is spent.
//!
//! The given T is followed as is: no collision avoidance is added to it.

use super::explorer::{choose_guide, next_hop, ExplorerMemory};
use super::{Beacon, BeaconMemory, Stirling2010};
use crate::control::algorithm::{Algorithm, BeaconObs, BeaconReport, Explore, ExplorerObs, Relay};
use crate::control::Message;
use crate::geom::Vec2;
use crate::params::ModelParams;

/// The paper's algorithm with explorers' T from outside.
pub struct External {
    paper: Stirling2010,
    /// Each robot's action slot, by radio source address.
    actions: Vec<Vec2>,
}

/// An external explorer's memory: how long it has heard no beacon.
#[derive(Clone, Debug, Default)]
pub struct Lost {
    lost_s: f64,
}

impl Algorithm for External {
    type Explorer = Lost;
    type Beacon = Beacon;

    fn new(m: &ModelParams, ilp_s: f64) -> Self {
        External {
            paper: Stirling2010::new(m, ilp_s),
            actions: Vec::new(),
        }
    }

    fn explorer(&self) -> Lost {
        Lost::default()
    }

    fn base(&self) -> Beacon {
        self.paper.base()
    }

    fn explore(&self, mem: &mut Lost, obs: &ExplorerObs<'_>) -> Explore<Beacon> {
        let p = &self.paper.explorer;
        if obs.flown_s > p.endurance_s {
            return Explore::Land { spent: true };
        }
        let t = self
            .actions
            .get(obs.source as usize)
            .copied()
            .unwrap_or_default();
        let fly = Explore::Fly {
            t,
            msg: Message::EXPLORER,
        };
        let Some(guide) = choose_guide(&ExplorerMemory::default(), obs.heard, p) else {
            mem.lost_s += obs.dt;
            return if mem.lost_s > p.lost_land_s {
                Explore::Land { spent: false }
            } else {
                fly
            };
        };
        mem.lost_s = 0.0;
        if guide.msg.says_search_over() {
            return Explore::Land { spent: false };
        }
        if t.norm() <= p.epsilon_m && guide.rel.norm() > p.interspace_m / 2.0 {
            return Explore::Attach(Beacon {
                mem: BeaconMemory::new(false, next_hop(guide.msg)),
                station: None,
            });
        }
        fly
    }

    fn relay(&self, b: &mut Beacon, obs: &BeaconObs<'_>) -> Relay {
        self.paper.relay(b, obs)
    }

    fn climb(&self, b: &mut Beacon, obs: &ExplorerObs<'_>) -> Vec2 {
        self.paper.climb(b, obs)
    }

    fn message(&self, b: &Beacon) -> Message {
        self.paper.message(b)
    }

    fn report(&self, b: &Beacon) -> BeaconReport {
        self.paper.report(b)
    }

    fn act(&mut self, source: u32, t: Vec2) -> bool {
        let i = source as usize;
        if self.actions.len() <= i {
            self.actions.resize(i + 1, Vec2::default());
        }
        self.actions[i] = t;
        true
    }
}
