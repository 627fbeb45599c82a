//! The paper's controller pair (Stirling, Wischmann & Floreano 2010): beacons
//! that label, relay hop-count gradients and redeploy (Figs. 2-3), explorers
//! that fly by L = N + D + C and attach where |T| <= epsilon (Fig. 4). The same rules
//! over K directions are the scanner generalisation of Sect. 5 ([`Scanner`],
//! `stirling2010_scanner`; docs/model.md, "Scanner beacons").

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

/// The paper's algorithm, configured: `K` labelled directions (4: the paper's), and
/// `SCAN` for the scanner's settings and rays (`model.scanner`; false: the paper's
/// four directions from the infrared ring).
pub struct Stirling2010<const K: usize = 4, const SCAN: bool = false> {
    explorer: ExplorerParams,
    beacon: BeaconParams,
}

/// The scanner generalisation (Sect. 5): K directions, scanned by 2K rays.
pub type Scanner<const K: usize> = Stirling2010<K, true>;

/// A Stirling beacon: its memory and, while it climbs, the place it holds.
#[derive(Clone, Debug)]
pub struct Beacon<const K: usize = 4> {
    pub mem: BeaconMemory<K>,
    station: Option<Station>,
}

impl<const K: usize, const SCAN: bool> Algorithm for Stirling2010<K, SCAN> {
    type Explorer = ExplorerMemory;
    type Beacon = Beacon<K>;

    fn new(m: &ModelParams, ilp_s: f64) -> Self {
        if SCAN {
            assert_eq!(
                m.scanner.directions, K,
                "the scanner built for K directions"
            );
            Stirling2010 {
                explorer: ExplorerParams::scanner(m),
                beacon: BeaconParams::scanner(m, ilp_s),
            }
        } else {
            Stirling2010 {
                explorer: ExplorerParams::from_model(m),
                beacon: BeaconParams::from_model(m, ilp_s),
            }
        }
    }

    fn scan_rays(&self) -> usize {
        // At K = 4 the scanner's 2K rays are the infrared ring's eight.
        if SCAN && K != 4 {
            2 * K
        } else {
            0
        }
    }

    fn directions(&self) -> usize {
        K
    }

    fn explorer(&self) -> ExplorerMemory {
        ExplorerMemory::default()
    }

    fn base(&self) -> Beacon<K> {
        Beacon {
            mem: BeaconMemory::new(true, 1),
            station: None,
        }
    }

    fn explore(&self, mem: &mut ExplorerMemory, obs: &ExplorerObs<'_>) -> Explore<Beacon<K>> {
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

    fn relay(&self, b: &mut Beacon<K>, obs: &BeaconObs<'_>) -> Relay {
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

    fn climb(&self, b: &mut Beacon<K>, obs: &ExplorerObs<'_>) -> Vec2 {
        match b.station.as_mut() {
            Some(s) if self.explorer.climb_station => s.steer(obs, &self.explorer),
            _ => Vec2::default(),
        }
    }

    fn activity(&self, mem: &ExplorerMemory) -> Activity {
        mem.activity
    }

    fn message(&self, b: &Beacon<K>) -> Message {
        b.mem.message()
    }

    fn report(&self, b: &Beacon<K>) -> BeaconReport {
        let m = &b.mem;
        let mut frontier_dirs = [false; 4];
        for (d, &e) in m.empty.iter().enumerate() {
            // Folded to the nearest cardinal, ties clockwise (at K = 4: itself).
            frontier_dirs[(4 * d + K / 2) / K % 4] |= e;
        }
        BeaconReport {
            fwd: m.fwd,
            rev: m.rev,
            dir: Some(m.dir),
            redeploying: m.redeploying,
            open_space: m.open_space,
            links: std::array::from_fn(|c| {
                let l = m.links[c * K / 4];
                (l != u32::MAX).then_some(l)
            }),
            frontier_dirs,
        }
    }
}
