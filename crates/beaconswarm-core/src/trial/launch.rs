//! Launch policies: when each robot waiting below the base takes off.
//!
//! The schedule policies (staggered, all at once, one at a time) follow a clock or the
//! robot before. The cue policies (density, demand, gated) follow what the base beacon
//! itself perceived at its last control step ([`BaseCue`]): the explorers its radio heard
//! and its own message. Nothing global enters the decision; a real base robot, with the
//! waiting robots on the ground beneath it, could take it (docs/model.md, "Launching
//! by need").

use super::{Life, Trial};
use crate::control::{dir_vec, Algorithm, Heard, Message};
use crate::geom::Vec2;
use crate::params::{LaunchPolicy, ModelParams};
use crate::world::{GridMap, World};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// Salt of the benchmark launch's RNG seed.
const BENCH_SEED_SALT: u64 = 0x6265_6e63_685f_6c61;

/// What the base beacon perceived at its last control step: the cue policies' input.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BaseCue {
    /// Explorers it heard (robots in the air that send an explorer's message).
    pub explorers: u16,
    /// One of them was within `launch.spot_m` (horizontally) of the take-off spot.
    pub spot_taken: bool,
    /// Its own message carried the demand launch's request.
    pub demand: bool,
    /// Its own message carried the crowd hold (`launch.crowd_k`).
    pub crowd: bool,
    /// Where the request came from: the direction (0 N .. 3 E) of the link that
    /// carried it, or 4 when the base itself asks for a beacon beside it.
    pub request_from: u8,
}

impl BaseCue {
    /// The cue from what the base heard and the message it sent: local perception only.
    pub fn perceive(heard: &[Heard], own: &Message, spot_m: f64) -> BaseCue {
        let explorers = heard.iter().filter(|h| !h.msg.beacon);
        let carrier = heard
            .iter()
            .find(|h| h.msg.beacon && h.msg.demand && h.msg.fwd > own.fwd);
        BaseCue {
            explorers: explorers.clone().count().min(usize::from(u16::MAX)) as u16,
            spot_taken: explorers.into_iter().any(|h| h.rel.norm() < spot_m),
            demand: own.demand,
            crowd: own.crowd,
            request_from: carrier.map_or(4, |h| nearest_cardinal(h.rel)),
        }
    }
}

/// The cue policies' rule, set up once per trial from the parameter tree.
#[derive(Clone, Copy, Debug)]
pub struct CueRule {
    policy: LaunchPolicy,
    density_k: u16,
    demand_k: u16,
    gated_k: u16,
}

impl CueRule {
    /// The rule of the trial's launch policy.
    pub fn from_model(m: &ModelParams) -> CueRule {
        CueRule {
            policy: m.launch.policy,
            density_k: m.launch.density_k,
            demand_k: m.launch.demand_k,
            gated_k: m.launch.gated_k,
        }
    }

    /// The policy's k (None for the schedule policies).
    pub fn k(&self) -> Option<u16> {
        match self.policy {
            LaunchPolicy::Density => Some(self.density_k),
            LaunchPolicy::Demand => Some(self.demand_k),
            LaunchPolicy::Gated => Some(self.gated_k),
            _ => None,
        }
    }

    /// Whether the cue calls for a robot (false for the schedule policies).
    pub fn calling(&self, cue: &BaseCue) -> bool {
        match self.policy {
            LaunchPolicy::Density => cue.explorers < self.density_k,
            LaunchPolicy::Demand => cue.demand,
            LaunchPolicy::Gated => cue.demand && cue.explorers < self.gated_k,
            _ => false,
        }
    }

    /// Whether the next robot takes off now: the cue calls, the take-off spot is clear
    /// and no crowd holds the launches.
    pub fn go(&self, cue: &BaseCue) -> bool {
        self.calling(cue) && !cue.spot_taken && !cue.crowd
    }
}

/// The cardinal direction (0 N .. 3 W) nearest to the bearing of `rel`.
fn nearest_cardinal(rel: Vec2) -> u8 {
    (0..4u8)
        .max_by(|&a, &b| rel.dot(dir_vec(a)).total_cmp(&rel.dot(dir_vec(b))))
        .unwrap_or(0)
}

/// One take-off and why it happened (the results' and the replay's `launches`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Launch {
    /// The robot (1..N).
    pub robot: usize,
    /// When it took off (s).
    pub t_s: f64,
    /// The policy that launched it.
    pub policy: LaunchPolicy,
    /// Explorers the base heard at its last step (the density cue).
    pub heard: u16,
    /// Density and gated: the threshold k the base's count was below; demand: the
    /// request's k (explorers a beacon may hear and still pass it on).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub k: Option<u16>,
    /// Demand and gated: the link the request came through ("N", "E", "S", "W"), or
    /// "base" when the base itself asked; absent under the other policies.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub request_from: Option<&'static str>,
}

impl Launch {
    /// The record of robot `robot` taking off at `t` under `rule`'s policy on `cue`.
    fn new(robot: usize, t: f64, rule: &CueRule, cue: &BaseCue) -> Launch {
        let names = ["N", "E", "S", "W", "base"];
        let policy = rule.policy;
        Launch {
            robot,
            t_s: (t * 1000.0).round() / 1000.0,
            policy,
            heard: cue.explorers,
            k: rule.k(),
            request_from: policy
                .relays_requests()
                .then(|| names[usize::from(cue.request_from.min(4))]),
        }
    }
}

impl LaunchPolicy {
    /// Whether waiting robot `i` (1..N) is due to take off at time `t`;
    /// `before_settled`: robot i - 1 has attached or landed at some time (the base has);
    /// `go`: the base's cue releases the next robot (the cue policies, [`CueRule::go`]).
    pub fn due(self, i: usize, t: f64, ilp_s: f64, before_settled: bool, go: bool) -> bool {
        match self {
            LaunchPolicy::Staggered => t + 1e-9 >= i as f64 * ilp_s,
            LaunchPolicy::AllAtOnce => true,
            LaunchPolicy::OneAtATime => before_settled,
            LaunchPolicy::Density | LaunchPolicy::Demand | LaunchPolicy::Gated => go,
            LaunchPolicy::BenchScatter => false, // all launched at the start
        }
    }

    /// Whether the policy follows the base's cue (one robot per base step, the next in line).
    pub fn cued(self) -> bool {
        matches!(
            self,
            LaunchPolicy::Density | LaunchPolicy::Demand | LaunchPolicy::Gated
        )
    }

    /// Whether the beacons relay the demand launch's request under this policy.
    pub fn relays_requests(self) -> bool {
        matches!(self, LaunchPolicy::Demand | LaunchPolicy::Gated)
    }

    /// The request's thresholds of explorers heard, (asking, relaying): a frontier asks,
    /// and a beacon relays a deeper request, only while it hears fewer; (0, 0): no
    /// requests. Demand holds them back wherever an explorer is heard on the way; gated
    /// only at the asking frontier.
    pub fn request_thresholds(self, p: &crate::params::Launch) -> (u16, u16) {
        match self {
            LaunchPolicy::Demand => (p.demand_k, p.demand_k),
            LaunchPolicy::Gated => (1, u16::MAX),
            _ => (0, 0),
        }
    }

    /// Whether the trial is a search (it may end at complete coverage).
    pub fn is_search(self) -> bool {
        self != LaunchPolicy::BenchScatter
    }

    /// Adjusts the model for the policy: the benchmark's explorers never attach,
    /// never land and never tire (values no config may set: the workload is not a model).
    pub fn shape(self, m: &mut ModelParams) {
        if self == LaunchPolicy::BenchScatter {
            m.explorer.epsilon_m = -1.0;
            m.explorer.lost_land_s = f64::INFINITY;
            m.energy.endurance_s = f64::INFINITY;
        }
    }

    /// Where each robot 1..=n starts in the air under the benchmark policy: over a
    /// random free cell. Its own RNG, so the trial's stream of draws starts as in
    /// any other trial. Empty for the other policies.
    pub fn scatter(self, map: &World, n: usize, seed: u64) -> Vec<Vec2> {
        if self != LaunchPolicy::BenchScatter {
            return Vec::new();
        }
        let free = map.free_cells();
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ BENCH_SEED_SALT);
        (0..n)
            .map(|_| {
                let (c, r) = free[rng.gen_range(0..free.len())];
                let (x, y) = GridMap::cell_centre(c, r);
                Vec2::new(x + rng.gen_range(-1.0..1.0), y + rng.gen_range(-1.0..1.0))
            })
            .collect()
    }
}

impl<A: Algorithm> Trial<A> {
    /// The benchmark policy's start: every robot airborne at once over a random free cell.
    pub(super) fn scatter(&mut self, policy: LaunchPolicy) {
        let spots = policy.scatter(&self.scene.map, self.swarm.len() - 1, self.seed);
        for (k, at) in spots.into_iter().enumerate() {
            let i = k + 1;
            self.swarm.bodies[i].pos.x = at.x;
            self.swarm.bodies[i].pos.y = at.y;
            self.swarm.take_off(i, self.alg.explorer(), self.t);
        }
    }

    /// Takes off every waiting robot that is due and whose take-off spot is clear; under
    /// a cue policy only the next in line, once per base step (its cue is then stale).
    pub(super) fn launch_due(&mut self) {
        if self.msgs[0].says_land_here() {
            return; // the search is over: robots still on the ground stay there
        }
        let policy = self.m.launch.policy;
        let go = policy.cued() && self.cue_rule.go(&self.cue);
        for i in 1..self.swarm.len() {
            if self.swarm.life[i] != Life::Waiting {
                continue;
            }
            let before = self.swarm.settled_once[i - 1];
            if policy.due(i, self.t, self.ilp_s, before, go) && self.spot_clear(i) {
                self.swarm.take_off(i, self.alg.explorer(), self.t);
                self.launches
                    .push(Launch::new(i, self.t, &self.cue_rule, &self.cue));
            }
            if policy.cued() {
                break;
            }
        }
    }

    /// Whether robots still wait to take off and the search goes on: under a cue policy
    /// only while the cue says go or a robot is in the air (its cue may yet change), so
    /// a search that no longer calls for robots can end with some still on the ground.
    pub(super) fn launches_due(&self) -> bool {
        let over = self.msgs[0].says_land_here();
        let policy = self.m.launch.policy;
        let calling = !policy.cued()
            || self.cue_rule.calling(&self.cue)
            || self.swarm.life.iter().any(|l| l.airborne());
        !over && calling && self.swarm.life.contains(&Life::Waiting)
    }

    /// Whether no robot in the air is within `launch.clear_radius_m` of robot `i`'s
    /// take-off spot (always, with the radius 0).
    fn spot_clear(&self, i: usize) -> bool {
        let r = self.m.launch.clear_radius_m;
        let spot = self.swarm.bodies[i].pos.xy();
        r <= 0.0
            || !(0..self.swarm.len()).any(|j| {
                self.swarm.life[j].airborne() && (self.swarm.bodies[j].pos.xy() - spot).norm() < r
            })
    }
}
