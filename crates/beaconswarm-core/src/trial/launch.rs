//! Launch policies: when each robot waiting below the base takes off.

use super::{Life, Trial};
use crate::control::Algorithm;
use crate::geom::Vec2;
use crate::params::{LaunchPolicy, ModelParams};
use crate::world::{GridMap, World};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Salt of the benchmark launch's RNG seed.
const BENCH_SEED_SALT: u64 = 0x6265_6e63_685f_6c61;

impl LaunchPolicy {
    /// Whether waiting robot `i` (1..N) is due to take off at time `t`;
    /// `before_settled`: robot i - 1 has attached or landed at some time (the base has).
    pub fn due(self, i: usize, t: f64, ilp_s: f64, before_settled: bool) -> bool {
        match self {
            LaunchPolicy::Staggered => t + 1e-9 >= i as f64 * ilp_s,
            LaunchPolicy::AllAtOnce => true,
            LaunchPolicy::OneAtATime => before_settled,
            LaunchPolicy::BenchScatter => false, // all launched at the start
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

    /// Takes off every waiting robot that is due and whose take-off spot is clear.
    pub(super) fn launch_due(&mut self) {
        if self.msgs[0].says_land_here() {
            return; // the search is over: robots still on the ground stay there
        }
        for i in 1..self.swarm.len() {
            let before = self.swarm.settled_once[i - 1];
            if self.swarm.life[i] == Life::Waiting
                && self.m.launch.policy.due(i, self.t, self.ilp_s, before)
                && self.spot_clear(i)
            {
                self.swarm.take_off(i, self.alg.explorer(), self.t);
            }
        }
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
