//! Faults (docs/model.md, "Failures and repair"): robots that fail at random,
//! battery capacities that differ, and what the trial measures of the failures
//! and of their repair. The draws come from the trial seed's own fault stream, so
//! a trial without faults draws nothing from it and is, bit for bit, the trial it
//! was. The measuring is global (which robot failed, whether the network still
//! reaches the base); the controllers see none of it: a beacon learns of a failure
//! only from its neighbour's silence.

use super::{Life, Trial};
use crate::control::Algorithm;
use crate::geom::Vec2;
use crate::params::ModelParams;
use crate::sensing::gauss;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// The random stream of the faults (the trial's own is stream 0, the radio's losses 2).
const FAULT_STREAM: u64 = 1;

/// What a robot was doing when it failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FailedRole {
    /// Attached as a beacon.
    Beacon,
    /// In the air (taking off, flying, climbing, descending or landing).
    Explorer,
}

/// One robot that failed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FailedRobot {
    pub id: usize,
    pub t_s: f64,
    pub x: f64,
    pub y: f64,
    pub role: FailedRole,
}

/// What a trial measured of its faults (`run --json`'s `faults`).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct FaultReport {
    /// Beacons that failed (the base never does).
    pub beacon_failures: u64,
    /// Robots that failed in the air.
    pub explorer_failures: u64,
    /// Times a beacon declared a silent lattice link failed.
    pub detections: u64,
    /// Of those, declarations about a robot that had not failed.
    pub false_detections: u64,
    /// Failed beacons whose place a new beacon took.
    pub repairs: u64,
    /// Per repair: seconds from the failure to the replacement attached.
    pub repair_times_s: Vec<f64>,
    /// Seconds during which some attached beacon had no radio path to the base.
    pub disconnected_s: f64,
    /// Every robot that failed, in order.
    pub failed: Vec<FailedRobot>,
}

/// The trial's faults: when robots fail, and the measures.
pub(super) struct Faults {
    /// Probability per control tick that an attached beacon fails.
    p_beacon: f64,
    /// Probability per control tick that a robot in the air fails.
    p_flier: f64,
    rng: ChaCha8Rng,
    pub report: FaultReport,
    /// Failed beacons' places no new beacon has taken yet, with when they failed.
    unfilled: Vec<(Vec2, f64)>,
    /// A new beacon this close to a failed one's place replaces it (m): I_r / 2.
    replace_radius_m: f64,
    reached: Vec<bool>,
    stack: Vec<usize>,
}

impl Faults {
    /// The faults of a trial with model `m` and `seed`.
    pub fn new(m: &ModelParams, seed: u64) -> Self {
        let dt = m.sim.control_dt_s;
        let per_tick = |per_h: f64| 1.0 - (-per_h / 3600.0 * dt).exp();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(FAULT_STREAM);
        Faults {
            p_beacon: per_tick(m.faults.beacon_per_h),
            p_flier: per_tick(m.faults.explorer_per_h),
            rng,
            report: FaultReport::default(),
            unfilled: Vec::new(),
            replace_radius_m: m.beacon.interspace_m / 2.0,
            reached: Vec::new(),
            stack: Vec::new(),
        }
    }

    /// Each of `n` robots' battery capacity relative to the nominal one.
    pub fn capacities(&mut self, spread: f64, n: usize) -> Vec<f64> {
        let mut draw = || (1.0 + spread * gauss(&mut self.rng)).clamp(0.1, 1.9);
        (0..n)
            .map(|_| if spread > 0.0 { draw() } else { 1.0 })
            .collect()
    }

    fn random(&self) -> bool {
        self.p_beacon > 0.0 || self.p_flier > 0.0
    }

    /// Whether a robot in phase `life` fails this tick.
    fn strikes(&mut self, life: Life) -> bool {
        let p = match life {
            Life::Beacon => self.p_beacon,
            l if l.airborne() => self.p_flier,
            _ => return false,
        };
        p > 0.0 && self.rng.gen::<f64>() < p
    }

    fn record(&mut self, id: usize, life: Life, at: Vec2, t: f64) {
        let role = if life == Life::Beacon {
            self.report.beacon_failures += 1;
            self.unfilled.push((at, t));
            FailedRole::Beacon
        } else {
            self.report.explorer_failures += 1;
            FailedRole::Explorer
        };
        self.report.failed.push(FailedRobot {
            id,
            t_s: t,
            x: at.x,
            y: at.y,
            role,
        });
    }

    /// A beacon declared the link with robot `source` failed.
    pub fn detected(&mut self, source: usize, life: &[Life]) {
        self.report.detections += 1;
        self.report.false_detections += u64::from(life.get(source) != Some(&Life::Failed));
    }

    /// A robot attached at `at` at `t`: it replaces the nearest failed beacon within reach.
    pub fn attached(&mut self, at: Vec2, t: f64) {
        let r = self.replace_radius_m;
        let nearest = self
            .unfilled
            .iter()
            .enumerate()
            .map(|(k, (p, _))| (k, (*p - at).norm()))
            .filter(|&(_, d)| d <= r)
            .min_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((k, _)) = nearest {
            let (_, failed_at) = self.unfilled.swap_remove(k);
            self.report.repairs += 1;
            self.report.repair_times_s.push(t - failed_at);
        }
    }

    /// Counts `dt` as disconnected if some attached beacon has no radio path to the
    /// base (`links(i)`: the attached beacons attached beacon `i` hears). Looked at
    /// only once a beacon has failed: without failures the network stays connected.
    fn watch<'a>(&mut self, life: &[Life], links: impl Fn(usize) -> &'a [u32], dt: f64) {
        if self.report.beacon_failures == 0 {
            return;
        }
        self.reached.clear();
        self.reached.resize(life.len(), false);
        self.reached[0] = true;
        self.stack.clear();
        self.stack.push(0);
        while let Some(i) = self.stack.pop() {
            for &j in links(i) {
                let j = j as usize;
                if !self.reached[j] {
                    self.reached[j] = true;
                    self.stack.push(j);
                }
            }
        }
        let cut_off = (0..life.len()).any(|i| life[i] == Life::Beacon && !self.reached[i]);
        if cut_off {
            self.report.disconnected_s += dt;
        }
    }
}

impl<A: Algorithm> Trial<A> {
    /// The robots that fail this tick fail, in index order (never the base).
    pub(super) fn inject_faults(&mut self) {
        if !self.faults.random() {
            return;
        }
        for i in 1..self.swarm.len() {
            if self.faults.strikes(self.swarm.life[i]) {
                self.fail_robot(i);
            }
        }
    }

    /// Robot `i` fails now: it must be attached as a beacon (not the base) or in the air.
    pub(super) fn fail(&mut self, i: usize) -> Result<(), String> {
        let life = *self.swarm.life.get(i).ok_or(format!("no robot {i}"))?;
        if i == 0 || !(life == Life::Beacon || life.airborne()) {
            return Err(format!(
                "robot {i} cannot fail: only a beacon (not the base) or a robot in the air can (it is {life:?})"
            ));
        }
        self.fail_robot(i);
        Ok(())
    }

    fn fail_robot(&mut self, i: usize) {
        let at = self.swarm.bodies[i].pos.xy();
        self.faults.record(i, self.swarm.life[i], at, self.t);
        self.swarm.fail(i, self.m.body.height_m / 2.0, self.t);
    }

    /// Measures whether the beacon network still reaches the base this tick.
    pub(super) fn watch_network(&mut self) {
        let radio = &self.radio;
        let dt = self.m.sim.control_dt_s;
        self.faults
            .watch(&self.swarm.life, |i| radio.beacon_links(i), dt);
    }
}
