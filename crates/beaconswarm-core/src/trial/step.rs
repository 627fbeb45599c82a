//! A trial stepped from outside (the Python `Sim`): one control tick at a time,
//! a snapshot of the swarm between ticks, what each robot's controller received
//! at the last tick, and translation vectors handed to externally controlled
//! explorers. Stepping to the end gives the same result, bit for bit, as
//! [`Trial::run`]: the same calls in the same order, and nothing here draws from
//! the trial's random stream.

use super::robot::Mind;
use super::{EndReason, Life, Trial, TrialConfig, TrialResult};
use crate::control::{Algorithm, BeaconObs, ExplorerObs, Heard};
use crate::energy::EnergyTotals;
use crate::geom::Vec2;

/// Which controller a robot ran at a control step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Role {
    /// None (on the ground, taking off, descending or landing).
    #[default]
    Idle,
    /// The explorer controller ([`ExplorerObs`]).
    Explorer,
    /// The beacon controller ([`BeaconObs`]; also while it climbs to its place).
    Beacon,
}

/// Exactly what one robot's controller received at one control step.
#[derive(Clone, Debug, Default)]
pub struct Observation {
    pub role: Role,
    /// The control tick it was received at (0 the first).
    pub tick: u64,
    /// The robot's radio source address.
    pub source: u32,
    /// Infrared readings N, NE, E, SE, S, SW, W, NW (m).
    pub dist: [f64; 8],
    /// Every robot heard (relative position, height difference, message).
    pub heard: Vec<Heard>,
    /// Control period (s).
    pub dt: f64,
    /// The battery gauge: seconds of flight so far (explorers only; 0 for a beacon).
    pub flown_s: f64,
}

/// The swarm between two ticks, robot 0 the base beacon (global state: for the
/// user and the environments, never for a controller).
#[derive(Clone, Debug, Default)]
pub struct Snapshot {
    pub t: f64,
    pub ticks: u64,
    pub pos: Vec<[f64; 3]>,
    pub vel: Vec<[f64; 3]>,
    pub life: Vec<Life>,
    /// A beacon's forwards and reverse hop-counts (0 for others).
    pub fwd: Vec<u8>,
    pub rev: Vec<u8>,
    /// A beacon's desired direction 0-3 N E S W, -1 none.
    pub dir: Vec<i8>,
    /// The translation vector each robot's flight computer follows (m).
    pub target: Vec<[f64; 2]>,
    /// Each robot's battery gauge (s of flight, all sorties).
    pub flown_s: Vec<f64>,
    /// The swarm's energy so far (as the result counts it: the base left out).
    pub energy_j: EnergyTotals,
    pub flight_time_s: f64,
    /// Share of the free floor seen, and the free floor's area (m^2).
    pub coverage: f64,
    pub floor_m2: f64,
    pub collisions: u64,
}

/// A trial that can be stepped: the object the Python `Sim` holds.
pub trait Steppable: Send {
    /// One control tick.
    fn tick(&mut self);
    /// Simulated seconds so far.
    fn time(&self) -> f64;
    /// Why the trial is over, if it is (never before the first tick, as in `run`).
    fn end_reason(&self) -> Option<EndReason>;
    /// The swarm's state now.
    fn snapshot(&self) -> Snapshot;
    /// What robot `i`'s controller received at the last tick (None if it ran none).
    fn observation(&self, i: usize) -> Option<&Observation>;
    /// Hands explorer `i` its translation vector T (m) from the next tick on;
    /// Err if the trial's algorithm takes no external actions or `i` is no robot.
    fn set_action(&mut self, i: usize, t: Vec2) -> Result<(), String>;
    /// Robot `i` fails now (a beacon, not the base, or a robot in the air; Err otherwise).
    fn fail(&mut self, i: usize) -> Result<(), String>;
    /// Robots in the trial, the base beacon included.
    fn len(&self) -> usize;
    /// Whether the trial has no robots (never: the base is one).
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The trial's result, ended for `reason` (what [`Steppable::end_reason`] said).
    fn finish(self: Box<Self>, reason: EndReason) -> TrialResult;
}

/// A stepped trial of algorithm `A` (the registry's second constructor).
pub fn step_with<A: Algorithm>(cfg: TrialConfig) -> Box<dyn Steppable> {
    let mut trial = Trial::<A>::new(cfg);
    trial.observed = Some(vec![Observation::default(); trial.swarm.len()]);
    trial.record_frame(); // as `run` does before its first tick
    Box::new(trial)
}

impl<A: Algorithm> Trial<A> {
    /// The end of a run: the last replay frame and the metrics.
    pub(super) fn conclude(mut self, reason: EndReason) -> TrialResult {
        if let Some(rec) = self.recorder.as_mut() {
            rec.force_next();
        }
        self.record_frame();
        self.finish(reason)
    }
}

impl<A: Algorithm> Steppable for Trial<A> {
    fn tick(&mut self) {
        Trial::tick(self);
    }

    fn time(&self) -> f64 {
        self.t
    }

    fn end_reason(&self) -> Option<EndReason> {
        (self.counts.ticks > 0)
            .then(|| Trial::end_reason(self))
            .flatten()
    }

    fn snapshot(&self) -> Snapshot {
        let s = &self.swarm;
        let (energy_j, flight_time_s) = self.swarm_energy();
        let (res, _, _, free) = self.coverage.coverage.shape();
        let reports: Vec<_> = (0..s.len())
            .map(|i| match (&s.minds[i], s.life[i]) {
                (Mind::Beacon(b), Life::Beacon | Life::Attaching) => {
                    let r = self.alg.report(b);
                    (r.fwd, r.rev, r.dir.map_or(-1, |d| d as i8))
                }
                _ => (0, 0, -1),
            })
            .collect();
        Snapshot {
            t: self.t,
            ticks: self.counts.ticks,
            pos: s
                .bodies
                .iter()
                .map(|b| [b.pos.x, b.pos.y, b.pos.z])
                .collect(),
            vel: s
                .bodies
                .iter()
                .map(|b| [b.vel.x, b.vel.y, b.vel.z])
                .collect(),
            life: s.life.clone(),
            fwd: reports.iter().map(|r| r.0).collect(),
            rev: reports.iter().map(|r| r.1).collect(),
            dir: reports.iter().map(|r| r.2).collect(),
            target: s.targets.iter().map(|t| [t.x, t.y]).collect(),
            flown_s: s.flown.clone(),
            energy_j,
            flight_time_s,
            coverage: self.coverage.coverage.fraction(),
            floor_m2: free as f64 * res * res,
            collisions: self.counts.collisions,
        }
    }

    fn observation(&self, i: usize) -> Option<&Observation> {
        let obs = self.observed.as_ref()?.get(i)?;
        let last = self.counts.ticks.checked_sub(1)?;
        (obs.role != Role::Idle && obs.tick == last).then_some(obs)
    }

    fn set_action(&mut self, i: usize, t: Vec2) -> Result<(), String> {
        if i == 0 || i >= self.swarm.len() {
            return Err(format!(
                "robot {i} is not an explorer slot: robots are 1..={}",
                self.swarm.len() - 1
            ));
        }
        if !(t.x.is_finite() && t.y.is_finite()) {
            return Err(format!(
                "robot {i}'s action ({}, {}) is not finite",
                t.x, t.y
            ));
        }
        if !self.alg.act(i as u32, t) {
            return Err(format!(
                "algorithm {:?} takes no actions from outside; use stirling2010_external",
                self.algorithm
            ));
        }
        Ok(())
    }

    fn fail(&mut self, i: usize) -> Result<(), String> {
        Trial::fail(self, i)
    }

    fn len(&self) -> usize {
        self.swarm.len()
    }

    fn finish(self: Box<Self>, reason: EndReason) -> TrialResult {
        self.conclude(reason)
    }
}

/// Keeps what explorer `i`'s controller receives at `tick` (a stepped trial only).
pub(super) fn keep_explorer(
    kept: &mut Option<Vec<Observation>>,
    i: usize,
    tick: u64,
    obs: &ExplorerObs<'_>,
) {
    if let Some(o) = kept.as_mut().and_then(|k| k.get_mut(i)) {
        o.role = Role::Explorer;
        o.flown_s = obs.flown_s;
        keep(o, tick, obs.source, obs.dist, obs.heard, obs.dt);
    }
}

/// Keeps what beacon `i`'s controller receives at `tick` (a stepped trial only).
pub(super) fn keep_beacon(
    kept: &mut Option<Vec<Observation>>,
    i: usize,
    tick: u64,
    obs: &BeaconObs<'_>,
) {
    if let Some(o) = kept.as_mut().and_then(|k| k.get_mut(i)) {
        o.role = Role::Beacon;
        o.flown_s = 0.0;
        keep(o, tick, i as u32, obs.dist, obs.heard, obs.dt);
    }
}

fn keep(o: &mut Observation, tick: u64, source: u32, dist: &[f64; 8], heard: &[Heard], dt: f64) {
    o.tick = tick;
    o.source = source;
    o.dist = *dist;
    o.heard.clear();
    o.heard.extend_from_slice(heard);
    o.dt = dt;
}
