//! Many trials stepped together for learning (issue 24; the Python
//! `beaconswarm.envs.VecSearchEnv`): N environments, each a stepped trial whose
//! explorers are agents, all stepped in one call on every core. Agent a is robot
//! a + 1; it is active while its robot is a flying explorer whose controller ran at
//! the last tick. Its observation is what that controller received, as the 24
//! numbers of `SearchEnv` (`features.rs`); the reward, the team's, is the floor newly
//! seen (m^2) less `energy_weight` times the swarm's energy spent (J). An episode is
//! one trial; an environment whose trial ends starts the next at once (its seed the
//! last plus the number of environments), and reports the episode's end.

mod features;

pub use features::{features, Bounds, OBS_LEN};

use crate::control::stirling2010::external::External;
use crate::control::stirling2010::learner::Learner;
use crate::geom::Vec2;
use crate::trial::{step_with, EndReason, Life, Steppable, TrialConfig};
use rayon::prelude::*;

/// The most environments one `VecEnv` may hold.
pub const MAX_ENVS: usize = 16_384;

/// Which explorers are agents.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Agents {
    /// Every explorer, the beacons the paper's (`stirling2010_external`).
    All,
    /// Robot 1 only; the other explorers and the beacons the paper's (`stirling2010_learner`).
    Learner,
}

impl Agents {
    /// The algorithm's registry name (what the results name).
    fn algorithm(self) -> &'static str {
        match self {
            Agents::All => "stirling2010_external",
            Agents::Learner => "stirling2010_learner",
        }
    }

    /// A trial of `config` stepped from outside, with this algorithm.
    fn stepped(self, config: TrialConfig) -> Box<dyn Steppable> {
        match self {
            Agents::All => step_with::<External>(config),
            Agents::Learner => step_with::<Learner>(config),
        }
    }
}

/// What every environment is.
#[derive(Clone, Debug)]
pub struct EnvSpec {
    /// The trial of every episode, but for its seed and algorithm.
    pub config: TrialConfig,
    pub agents: Agents,
    /// J of the swarm's energy that weigh as much as 1 m^2 of floor seen.
    pub energy_weight: f64,
    /// Actions are clipped to +- this, per axis (m).
    pub action_limit_m: f64,
}

/// One environment: its trial and its agents' state.
struct Env {
    trial: Box<dyn Steppable>,
    seed: u64,
    active: Vec<bool>,
    /// Agents whose flight as an agent is over: never active again in this episode (every
    /// explorer an agent: a beacon that detaches flies on as no agent, as in `SearchEnv`).
    retired: Vec<bool>,
    /// Floor seen less weighted energy so far (the reward is its change).
    progress: f64,
    episode_return: f64,
    episode_steps: u64,
}

/// What one step (or reset) gives, environment after environment (E environments, A
/// agents, F = [`OBS_LEN`] numbers an observation).
#[derive(Clone, Debug, Default)]
pub struct Step {
    /// [E, A, F]: each agent's observation (an environment that ended: its next episode's first).
    pub obs: Vec<f32>,
    /// [E, A]: the team's reward, to every agent active before or after the step (else 0).
    pub reward: Vec<f32>,
    /// [E, A]: the agent stopped being a flying explorer this step (or its episode ended).
    pub terminated: Vec<u8>,
    /// [E, A]: its episode reached the time cap this step.
    pub truncated: Vec<u8>,
    /// [E, A]: the agent acts in the next step.
    pub active: Vec<u8>,
    /// [E]: the environment's episode ended this step (it has started the next).
    pub done: Vec<u8>,
    /// [E, A, F]: where `done`, the ended episode's last observations.
    pub final_obs: Vec<f32>,
    /// [E]: where `done`, the ended episode's return, steps, end and coverage.
    pub episode_return: Vec<f64>,
    pub episode_steps: Vec<u64>,
    /// 0 complete, 1 finished, 2 exhausted, 3 time_cap (where `done`).
    pub end_reason: Vec<u8>,
    pub coverage: Vec<f64>,
    /// [E]: the seed of each environment's episode now running.
    pub seed: Vec<u64>,
}

/// One environment's part of a [`Step`].
struct Part {
    obs: Vec<f32>,
    reward: Vec<f32>,
    terminated: Vec<u8>,
    truncated: Vec<u8>,
    active: Vec<u8>,
    done: bool,
    final_obs: Vec<f32>,
    episode: (f64, u64, u8, f64),
    seed: u64,
}

fn reason_code(r: EndReason) -> u8 {
    match r {
        EndReason::Complete => 0,
        EndReason::Finished => 1,
        EndReason::Exhausted => 2,
        EndReason::TimeCap => 3,
    }
}

/// N environments stepped together.
pub struct VecEnv {
    spec: EnvSpec,
    bounds: Bounds,
    agents: usize,
    envs: Vec<Env>,
}

impl VecEnv {
    /// `n` environments, environment e's first episode seeded `seed + e`.
    pub fn new(mut spec: EnvSpec, n: usize, seed: u64) -> Result<Self, String> {
        if n == 0 || n > MAX_ENVS {
            return Err(format!("n_envs = {n}: expected 1 to {MAX_ENVS}"));
        }
        spec.config.algorithm = spec.agents.algorithm().to_string();
        let agents = match spec.agents {
            Agents::All => spec.config.robots,
            Agents::Learner => 1,
        };
        let bounds = Bounds::new(&spec.config.model);
        let envs = (0..n as u64)
            .into_par_iter()
            .map(|e| Env::start(&spec, agents, seed.wrapping_add(e)))
            .collect();
        Ok(VecEnv {
            spec,
            bounds,
            agents,
            envs,
        })
    }

    /// Environments.
    pub fn len(&self) -> usize {
        self.envs.len()
    }

    /// Whether there are none (never: `new` refuses none).
    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    /// Agents per environment.
    pub fn agents(&self) -> usize {
        self.agents
    }

    /// Each observation number's bounds.
    pub fn bounds(&self) -> &Bounds {
        &self.bounds
    }

    /// Starts environment `e` over with `seed` (every environment if `e` is None, the
    /// e-th seeded `seed + e`); the observations of all, as a step without rewards.
    pub fn reset(&mut self, e: Option<usize>, seed: u64) -> Result<Step, String> {
        let (spec, agents) = (&self.spec, self.agents);
        match e {
            Some(e) => {
                let count = self.envs.len();
                let env = self
                    .envs
                    .get_mut(e)
                    .ok_or_else(|| format!("environment {e}: there are {count}"))?;
                *env = Env::start(spec, agents, seed);
            }
            None => {
                self.envs.par_iter_mut().enumerate().for_each(|(e, env)| {
                    *env = Env::start(spec, agents, seed.wrapping_add(e as u64))
                })
            }
        }
        let parts: Vec<Part> = self.envs.iter().map(|env| env.part(self)).collect();
        Ok(self.gather(parts))
    }

    /// One step of every environment: `actions` is [E, A, 2] (T_x, T_y in m; an inactive
    /// agent's are ignored); environments step in parallel.
    pub fn step(&mut self, actions: &[f64]) -> Result<Step, String> {
        let per = self.agents * 2;
        if actions.len() != self.envs.len() * per {
            return Err(format!(
                "{} action numbers for {} environments of {} agents: expected {}",
                actions.len(),
                self.envs.len(),
                self.agents,
                self.envs.len() * per
            ));
        }
        let n = self.envs.len() as u64;
        let (spec, agents, bounds) = (&self.spec, self.agents, &self.bounds);
        let parts: Vec<Part> = self
            .envs
            .par_iter_mut()
            .zip(actions.par_chunks(per))
            .map(|(env, a)| env.step(a, spec, agents, bounds, n))
            .collect();
        Ok(self.gather(parts))
    }

    fn gather(&self, parts: Vec<Part>) -> Step {
        let mut s = Step::default();
        for p in parts {
            s.obs.extend(p.obs);
            s.reward.extend(p.reward);
            s.terminated.extend(p.terminated);
            s.truncated.extend(p.truncated);
            s.active.extend(p.active);
            s.done.push(u8::from(p.done));
            s.final_obs.extend(p.final_obs);
            s.episode_return.push(p.episode.0);
            s.episode_steps.push(p.episode.1);
            s.end_reason.push(p.episode.2);
            s.coverage.push(p.episode.3);
            s.seed.push(p.seed);
        }
        s
    }
}

impl Env {
    /// A new episode with `seed`, run on until an agent is active or it ends.
    fn start(spec: &EnvSpec, agents: usize, seed: u64) -> Env {
        let mut config = spec.config.clone();
        config.seed = seed;
        let trial = spec.agents.stepped(config);
        let mut env = Env {
            trial,
            seed,
            active: vec![false; agents],
            retired: vec![false; agents],
            progress: 0.0,
            episode_return: 0.0,
            episode_steps: 0,
        };
        env.progress = env.measure(spec);
        env.advance();
        env
    }

    /// Floor seen less the weighted energy spent, so far.
    fn measure(&self, spec: &EnvSpec) -> f64 {
        let s = self.trial.snapshot();
        s.coverage * s.floor_m2 - spec.energy_weight * s.energy_j.total
    }

    /// Which agents' robots are flying explorers whose controllers ran at the last tick,
    /// retired agents left out.
    fn live(&self) -> Vec<bool> {
        let life = self.trial.snapshot().life;
        (0..self.active.len())
            .map(|a| {
                let i = a + 1;
                !self.retired[a]
                    && life.get(i) == Some(&Life::Flying)
                    && self.trial.observation(i).is_some()
            })
            .collect()
    }

    /// While no agent is active and the trial goes on, runs it on.
    fn advance(&mut self) {
        loop {
            self.active = self.live();
            if self.active.contains(&true) || self.trial.end_reason().is_some() {
                return;
            }
            self.trial.tick();
        }
    }

    fn observe(&self, bounds: &Bounds, out: &mut Vec<f32>) {
        for a in 0..self.active.len() {
            out.extend(features(self.trial.observation(a + 1), bounds));
        }
    }

    /// The environment as a reset shows it.
    fn part(&self, v: &VecEnv) -> Part {
        let mut obs = Vec::with_capacity(v.agents * OBS_LEN);
        self.observe(&v.bounds, &mut obs);
        Part {
            obs,
            reward: vec![0.0; v.agents],
            terminated: vec![0; v.agents],
            truncated: vec![0; v.agents],
            active: self.active.iter().map(|&a| u8::from(a)).collect(),
            done: false,
            final_obs: vec![0.0; v.agents * OBS_LEN],
            episode: (0.0, 0, 0, 0.0),
            seed: self.seed,
        }
    }

    fn step(&mut self, actions: &[f64], spec: &EnvSpec, agents: usize, b: &Bounds, n: u64) -> Part {
        let limit = spec.action_limit_m;
        for a in 0..agents {
            if self.active[a] {
                let t = Vec2::new(
                    actions[2 * a].clamp(-limit, limit),
                    actions[2 * a + 1].clamp(-limit, limit),
                );
                let t = if t.x.is_finite() && t.y.is_finite() {
                    t
                } else {
                    Vec2::default() // a NaN action is no action
                };
                // Robot a + 1 is an explorer of an algorithm that takes actions: no error.
                let _ = self.trial.set_action(a + 1, t);
            }
        }
        let before = self.active.clone();
        self.trial.tick();
        let live = self.live();
        let mut obs = Vec::with_capacity(agents * OBS_LEN);
        self.observe(b, &mut obs);
        let over = self.trial.end_reason();
        let capped = over == Some(EndReason::TimeCap);
        let terminated = (0..agents)
            .map(|a| u8::from(before[a] && (over.is_some() || !live[a]) && !capped))
            .collect();
        let truncated = (0..agents).map(|a| u8::from(before[a] && capped)).collect();
        if matches!(spec.agents, Agents::All) {
            // The learner (robot 1 among the paper's explorers) flies as the agent again
            // after a redeployment: its episode is the whole trial (`LearnerEnv`).
            for a in 0..agents {
                self.retired[a] |= before[a] && !live[a];
            }
        }
        self.active = if over.is_some() {
            vec![false; agents]
        } else {
            live
        };
        if over.is_none() && !self.active.contains(&true) {
            self.advance();
        }
        let now = self.measure(spec);
        let gain = now - self.progress;
        self.progress = now;
        self.episode_return += gain;
        self.episode_steps += 1;
        let reward = (0..agents)
            .map(|a| {
                if before[a] || self.active[a] {
                    gain as f32
                } else {
                    0.0
                }
            })
            .collect();
        let mut part = Part {
            obs,
            reward,
            terminated,
            truncated,
            active: vec![],
            done: false,
            final_obs: vec![0.0; agents * OBS_LEN],
            episode: (0.0, 0, 0, 0.0),
            seed: self.seed,
        };
        if let Some(reason) = self.trial.end_reason() {
            let coverage = self.trial.snapshot().coverage;
            part.done = true;
            part.episode = (
                self.episode_return,
                self.episode_steps,
                reason_code(reason),
                coverage,
            );
            *self = Env::start(spec, agents, self.seed.wrapping_add(n));
            part.final_obs = std::mem::take(&mut part.obs);
            self.observe(b, &mut part.obs);
            part.seed = self.seed;
        }
        part.active = self.active.iter().map(|&a| u8::from(a)).collect();
        part
    }
}
