//! The paper's pair with one explorer steered from outside (issue 24): robot 1, the
//! first to take off, flies by the translation vector handed to its action slot, as
//! every explorer of `stirling2010_external` does (external.rs: the paper's attach
//! and land rules on the given T, no collision avoidance added); every other
//! explorer, and every beacon, is the paper's. The single-agent environment
//! (`beaconswarm.envs.LearnerEnv`) runs it: one learner among the paper's explorers.

use super::explorer::ExplorerMemory;
use super::external::{External, Lost};
use super::{Beacon, Stirling2010};
use crate::control::algorithm::{
    Activity, Algorithm, BeaconObs, BeaconReport, Explore, ExplorerObs, Relay,
};
use crate::control::Message;
use crate::geom::Vec2;
use crate::params::ModelParams;

/// The radio source of the robot steered from outside.
pub const LEARNER: u32 = 1;

/// The paper's pair, robot 1's explorer steered from outside.
pub struct Learner {
    paper: Stirling2010,
    steered: External,
}

/// An explorer's memory: the paper's, and the steered explorer's (whichever it is).
#[derive(Clone, Debug, Default)]
pub struct Either {
    paper: ExplorerMemory,
    steered: Lost,
}

impl Algorithm for Learner {
    type Explorer = Either;
    type Beacon = Beacon;

    fn new(m: &ModelParams, ilp_s: f64) -> Self {
        Learner {
            paper: Stirling2010::new(m, ilp_s),
            steered: External::new(m, ilp_s),
        }
    }

    fn explorer(&self) -> Either {
        Either::default()
    }

    fn base(&self) -> Beacon {
        self.paper.base()
    }

    fn explore(&self, mem: &mut Either, obs: &ExplorerObs<'_>) -> Explore<Beacon> {
        if obs.source == LEARNER {
            self.steered.explore(&mut mem.steered, obs)
        } else {
            self.paper.explore(&mut mem.paper, obs)
        }
    }

    fn relay(&self, b: &mut Beacon, obs: &BeaconObs<'_>) -> Relay {
        self.paper.relay(b, obs)
    }

    fn climb(&self, b: &mut Beacon, obs: &ExplorerObs<'_>) -> Vec2 {
        self.paper.climb(b, obs)
    }

    fn activity(&self, mem: &Either) -> Activity {
        self.paper.activity(&mem.paper)
    }

    fn message(&self, b: &Beacon) -> Message {
        self.paper.message(b)
    }

    fn report(&self, b: &Beacon) -> BeaconReport {
        self.paper.report(b)
    }

    fn act(&mut self, source: u32, t: Vec2) -> bool {
        source == LEARNER && self.steered.act(source, t)
    }
}
