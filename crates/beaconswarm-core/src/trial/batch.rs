//! The batched control path (issue 24): a trial whose robots are run by a
//! [`BatchController`] (a Python controller pair, `docs/controllers.md`). Each control
//! tick every robot senses first, in index order; then the controller decides for
//! all flying explorers in one call and for all beacons in another; then the
//! decisions are applied in index order and the airborne robots' altimeters read.
//!
//! The per-robot path (`control.rs`) senses and decides robot by robot, drawing
//! the trial's random stream in that order; this path draws the same kinds of noise
//! in another order, so its trials are their own (a pure function of config and
//! seed all the same). The per-robot algorithms never take this path: their trials
//! stay bit for bit what they were.
//!
//! A controller's error, or a decision the trial cannot apply (wrong count, a
//! non-finite vector, a message field out of range), fails the trial with one line
//! naming the algorithm and the tick.

use super::robot::Mind;
use super::{BaseCue, EndReason, Life, Observation, Steppable, Trial, TrialConfig, TrialResult};
use crate::control::batch::{
    Act, Batch, BatchController, BeaconOut, ExplorerOut, PerRobot, MAX_WIDTH,
};
use crate::control::message::{HOP_MAX, ROOM_HOP_MAX};
use crate::control::{
    Algorithm, BeaconObs, BeaconReport, Explore, ExplorerObs, Heard, Message, Relay,
};
use crate::geom::Vec2;
use crate::params::ModelParams;
use crate::sensing::gauss;

/// The per-robot side of a batched trial: no per-robot controller runs; a beacon's
/// memory is what it last reported (its slot lives in [`Batched`]).
pub struct Slots;

impl Algorithm for Slots {
    type Explorer = ();
    type Beacon = BeaconReport;

    fn new(_: &ModelParams, _: f64) -> Self {
        Slots
    }

    fn explorer(&self) {}

    fn base(&self) -> BeaconReport {
        BeaconReport::default()
    }

    /// Never called: the batched path decides for the explorers.
    fn explore(&self, _: &mut (), _: &ExplorerObs<'_>) -> Explore<BeaconReport> {
        Explore::Fly {
            t: Vec2::default(),
            msg: Message::EXPLORER,
        }
    }

    /// Never called: the batched path decides for the beacons.
    fn relay(&self, b: &mut BeaconReport, _: &BeaconObs<'_>) -> Relay {
        Relay {
            msg: self.message(b),
            detach: false,
            pending: false,
            detach_wait: false,
            gave_up: false,
            lost: None,
        }
    }

    /// The base's message before its first tick: a beacon, nothing else known yet.
    fn message(&self, b: &BeaconReport) -> Message {
        Message {
            beacon: true,
            redeploying: b.redeploying,
            dir: b.dir.unwrap_or(0),
            fwd: b.fwd,
            rev: b.rev,
            ..Message::default()
        }
    }

    fn report(&self, b: &BeaconReport) -> BeaconReport {
        *b
    }
}

/// A trial run by a batched controller: the trial, the controller, the robots' slots.
pub struct Batched<C: BatchController> {
    trial: Trial<Slots>,
    ctrl: C,
    width: usize,
    /// Robot i's slot is `memory[i * width..(i + 1) * width]`.
    memory: Vec<f64>,
    explorers: Batch,
    beacons: Batch,
    /// Which robot each batch entry is.
    explorer_ids: Vec<usize>,
    beacon_ids: Vec<usize>,
    /// What the base beacon heard this tick: with its answer, the cue launch policies'
    /// input (as the robot-by-robot path perceives it, trial/control.rs).
    base_heard: Vec<Heard>,
    /// Why the trial failed, when stepped (`Steppable`) and its controller erred.
    failed: Option<String>,
}

impl<C: BatchController> Batched<C> {
    /// Sets the trial up: the base beacon's slot from the controller, every other zero.
    pub fn new(cfg: TrialConfig, mut ctrl: C) -> Result<Self, String> {
        let name = cfg.algorithm.clone();
        let width = ctrl.width();
        if width > MAX_WIDTH {
            return Err(format!(
                "algorithm {name:?}: a memory slot of {width} numbers is above the limit of {MAX_WIDTH}"
            ));
        }
        let trial = Trial::<Slots>::new(cfg);
        let mut memory = vec![0.0; trial.swarm.len() * width];
        ctrl.base_memory(&mut memory[..width])
            .map_err(|e| format!("algorithm {name:?} failed before its first tick: {e}"))?;
        if let Some(bad) = memory[..width].iter().find(|v| !v.is_finite()) {
            return Err(format!(
                "algorithm {name:?} failed before its first tick: the base's memory holds {bad}"
            ));
        }
        Ok(Batched {
            trial,
            ctrl,
            width,
            memory,
            explorers: Batch::default(),
            beacons: Batch::default(),
            explorer_ids: Vec::new(),
            beacon_ids: Vec::new(),
            base_heard: Vec::new(),
            failed: None,
        })
    }

    /// Keeps what each robot's controller receives (for `Steppable::observation`).
    pub fn observe(&mut self) {
        let n = self.trial.swarm.len();
        self.trial.observed = Some(vec![Observation::default(); n]);
    }

    /// One control tick; Err (one line, naming the algorithm and tick) if the controller fails.
    pub fn tick(&mut self) -> Result<(), String> {
        let (tick, t) = (self.trial.counts.ticks, self.trial.t);
        self.control_step().map_err(|e| {
            format!(
                "algorithm {:?} failed at tick {tick} (t = {t:.1} s): {e}",
                self.trial.algorithm
            )
        })?;
        self.trial.after_control();
        Ok(())
    }

    /// Runs the trial to its end; Err if the controller fails.
    pub fn run(mut self) -> Result<TrialResult, String> {
        self.trial.record_frame();
        let reason = loop {
            self.tick()?;
            if let Some(reason) = self.trial.end_reason() {
                break reason;
            }
        };
        Ok(self.trial.conclude(reason))
    }

    fn control_step(&mut self) -> Result<(), String> {
        self.trial.before_decisions();
        self.sense();
        let mut explorer_out = Vec::with_capacity(self.explorers.len());
        let mut explorer_mem = self.explorers.memory.clone();
        if !self.explorers.is_empty() {
            self.ctrl
                .explore(&self.explorers, &mut explorer_out, &mut explorer_mem)
                .map_err(|e| format!("explore: {e}"))?;
            check_count(
                "explore",
                explorer_out.len(),
                explorer_mem.len(),
                self.explorers.len(),
                self.width,
            )?;
        }
        let mut beacon_out = Vec::with_capacity(self.beacons.len());
        let mut beacon_mem = self.beacons.memory.clone();
        if !self.beacons.is_empty() {
            self.ctrl
                .relay(&self.beacons, &mut beacon_out, &mut beacon_mem)
                .map_err(|e| format!("relay: {e}"))?;
            check_count(
                "relay",
                beacon_out.len(),
                beacon_mem.len(),
                self.beacons.len(),
                self.width,
            )?;
        }
        self.check(&explorer_out, &beacon_out, &explorer_mem, &beacon_mem)?;
        for (k, out) in explorer_out.iter().enumerate() {
            self.apply_explorer(k, out, &explorer_mem);
        }
        for (k, out) in beacon_out.iter().enumerate() {
            self.apply_beacon(k, out, &beacon_mem);
        }
        let trial = &mut self.trial;
        for i in 0..trial.swarm.len() {
            if trial.swarm.life[i].airborne() {
                trial.swarm.altimeter_noise[i] =
                    trial.sensors.altitude_std_m * gauss(&mut trial.rng);
            }
        }
        self.trial.after_decisions();
        Ok(())
    }

    /// Every robot that runs a controller senses, in index order.
    fn sense(&mut self) {
        let (tick, dt) = (self.trial.counts.ticks, self.trial.m.sim.control_dt_s);
        self.explorers.reset(tick, dt, self.width);
        self.beacons.reset(tick, dt, self.width);
        self.explorer_ids.clear();
        self.beacon_ids.clear();
        for i in 0..self.trial.swarm.len() {
            let life = self.trial.swarm.life[i];
            if life.airborne() || life == Life::Beacon {
                self.trial.counts.robot_steps += 1;
            }
            self.trial.next_msgs[i] = Message::EXPLORER;
            match life {
                Life::Beacon | Life::Attaching => self.sense_beacon(i, life == Life::Beacon),
                Life::Flying => self.sense_explorer(i),
                _ => {}
            }
        }
    }

    fn sense_explorer(&mut self, i: usize) {
        let t = &mut self.trial;
        t.listen(i, false);
        let dist = t.explorer_rays(i);
        t.swarm.flown[i] += t.m.sim.control_dt_s; // the battery gauge counts this step's flight
        let flown_s = t.swarm.gauge(i);
        let obs = ExplorerObs {
            dist: &dist,
            ray_dirs: &t.ray_dirs,
            heard: t.radio.heard(),
            dt: t.m.sim.control_dt_s,
            flown_s,
            source: i as u32,
        };
        super::step::keep_explorer(&mut t.observed, i, t.counts.ticks, &obs);
        let slot = &self.memory[i * self.width..(i + 1) * self.width];
        let heard = self.trial.radio.heard();
        self.explorers
            .push(i as u32, dist, flown_s, false, heard, slot);
        self.explorer_ids.push(i);
    }

    fn sense_beacon(&mut self, i: usize, attached: bool) {
        let t = &mut self.trial;
        let flown_s = t.swarm.gauge(i);
        t.listen(i, attached);
        let dist = if attached {
            t.swarm.rays[i]
        } else {
            let at = t.swarm.bodies[i].pos.xy();
            t.scene
                .read_walls(at, &t.ray_dirs, 1, &t.sensors, &mut t.rng)
        };
        // A batched pair reads the eight infrared rays only (no scanner's rays).
        let obs = BeaconObs {
            dist: &dist,
            scan: &dist,
            heard: t.radio.heard(),
            dt: t.m.sim.control_dt_s,
            attached,
        };
        super::step::keep_beacon(&mut t.observed, i, t.counts.ticks, &obs);
        let slot = &self.memory[i * self.width..(i + 1) * self.width];
        let heard = self.trial.radio.heard();
        if i == 0 {
            self.base_heard.clear();
            self.base_heard.extend_from_slice(heard);
        }
        self.beacons
            .push(i as u32, dist, flown_s, attached, heard, slot);
        self.beacon_ids.push(i);
    }

    /// Refuses decisions the trial cannot apply, naming the robot.
    fn check(
        &self,
        explorers: &[ExplorerOut],
        beacons: &[BeaconOut],
        explorer_mem: &[f64],
        beacon_mem: &[f64],
    ) -> Result<(), String> {
        for (k, o) in explorers.iter().enumerate() {
            let robot = self.explorer_ids[k];
            finite(o.t, "explore", "t", robot)?;
            check_message(&o.msg, "explore", robot)?;
        }
        for (k, o) in beacons.iter().enumerate() {
            let robot = self.beacon_ids[k];
            finite(o.climb, "relay", "t", robot)?;
            check_message(&o.relay.msg, "relay", robot)?;
            if let Some(lost) = o.relay.lost {
                if lost as usize >= self.trial.swarm.len() {
                    return Err(format!("relay: robot {robot}'s lost {lost} is no robot"));
                }
            }
        }
        for (what, mem, ids) in [
            ("explore", explorer_mem, &self.explorer_ids),
            ("relay", beacon_mem, &self.beacon_ids),
        ] {
            if let Some(p) = mem.iter().position(|v| !v.is_finite()) {
                let robot = ids[p / self.width.max(1)];
                return Err(format!(
                    "{what}: robot {robot}'s memory holds {} (numbers must be finite)",
                    mem[p]
                ));
            }
        }
        Ok(())
    }

    fn store(&mut self, i: usize, k: usize, mem: &[f64]) {
        let w = self.width;
        self.memory[i * w..(i + 1) * w].copy_from_slice(&mem[k * w..(k + 1) * w]);
    }

    fn apply_explorer(&mut self, k: usize, out: &ExplorerOut, mem: &[f64]) {
        let i = self.explorer_ids[k];
        self.store(i, k, mem);
        let t = &mut self.trial;
        t.swarm.activity[i] = out.activity;
        t.next_msgs[i] = match out.act {
            Act::Fly => {
                t.swarm.targets[i] = out.t;
                on_air(false, out.msg)
            }
            Act::Attach => {
                let msg = on_air(true, out.msg);
                t.swarm.rays[i] = self.explorers.ir[k];
                t.swarm.attach(i, report_of(&msg), t.t);
                msg
            }
            Act::Land | Act::LandSpent => {
                t.counts.spent_landings += u64::from(out.act == Act::LandSpent);
                t.swarm.land(i, t.t);
                Message::EXPLORER
            }
        };
    }

    fn apply_beacon(&mut self, k: usize, out: &BeaconOut, mem: &[f64]) {
        let i = self.beacon_ids[k];
        self.store(i, k, mem);
        let attached = self.beacons.attached[k];
        let t = &mut self.trial;
        let relay = out.relay;
        t.wants_detach |= relay.pending;
        t.detach_wait |= relay.detach_wait;
        t.counts.frontiers_given_up += u64::from(relay.gave_up);
        if let Some(source) = relay.lost {
            t.faults.detected(source as usize, &t.swarm.life);
        }
        if let Mind::Beacon(report) = &mut t.swarm.minds[i] {
            *report = out.report;
        }
        if i == 0 {
            t.cue = BaseCue::perceive(&self.base_heard, &relay.msg, t.m.launch.spot_m);
        }
        t.next_msgs[i] = if !attached {
            t.swarm.targets[i] = out.climb;
            on_air(true, relay.msg)
        } else if relay.detach {
            t.counts.redeployments += 1;
            t.swarm.detach(i, (), t.t);
            Message::EXPLORER
        } else {
            on_air(true, relay.msg)
        };
    }
}

/// A message as it goes on the air: the sender's role bit, and only what its 3 bytes
/// carry (an explorer's hop bits are its goal distance, a beacon's its forwards hop-count).
fn on_air(beacon: bool, m: Message) -> Message {
    Message::unpack(Message { beacon, ..m }.pack())
}

/// A new beacon's report from its first message.
fn report_of(m: &Message) -> BeaconReport {
    BeaconReport {
        fwd: m.fwd,
        rev: m.rev,
        dir: Some(m.dir),
        redeploying: m.redeploying,
        ..BeaconReport::default()
    }
}

fn check_count(
    what: &str,
    decisions: usize,
    memory: usize,
    robots: usize,
    width: usize,
) -> Result<(), String> {
    if decisions != robots {
        return Err(format!("{what}: {decisions} decisions for {robots} robots"));
    }
    if memory != robots * width {
        return Err(format!(
            "{what}: {memory} memory numbers for {robots} robots of {width} each"
        ));
    }
    Ok(())
}

fn finite(v: Vec2, what: &str, field: &str, robot: usize) -> Result<(), String> {
    if v.x.is_finite() && v.y.is_finite() {
        return Ok(());
    }
    Err(format!(
        "{what}: robot {robot}'s {field} ({}, {}) is not finite",
        v.x, v.y
    ))
}

/// Refuses a message field that its bits cannot carry (control/message.rs).
fn check_message(m: &Message, what: &str, robot: usize) -> Result<(), String> {
    let fields = [
        ("dir", m.dir, 3),
        ("fwd", m.fwd, HOP_MAX),
        ("rev", m.rev, HOP_MAX),
        ("room_rev", m.room_rev, ROOM_HOP_MAX),
        ("goal_cm", m.goal_cm, HOP_MAX),
    ];
    for (name, value, most) in fields {
        if value > most {
            return Err(format!(
                "{what}: robot {robot}'s message field {name} = {value} is above {most}"
            ));
        }
    }
    Ok(())
}

impl<C: BatchController + 'static> Steppable for Batched<C> {
    fn tick(&mut self) {
        if self.failed.is_none() {
            if let Err(e) = Batched::<C>::tick(self) {
                self.failed = Some(e);
            }
        }
    }

    fn time(&self) -> f64 {
        self.trial.time()
    }

    /// A trial whose controller failed is over (stepped, it reports the time cap).
    fn end_reason(&self) -> Option<EndReason> {
        if self.failed.is_some() {
            return Some(EndReason::TimeCap);
        }
        Steppable::end_reason(&self.trial)
    }

    fn snapshot(&self) -> super::Snapshot {
        self.trial.snapshot()
    }

    fn observation(&self, i: usize) -> Option<&Observation> {
        Steppable::observation(&self.trial, i)
    }

    fn set_action(&mut self, _: usize, _: Vec2) -> Result<(), String> {
        Err(format!(
            "algorithm {:?} takes no actions from outside; use stirling2010_external",
            self.trial.algorithm
        ))
    }

    fn fail(&mut self, i: usize) -> Result<(), String> {
        Trial::fail(&mut self.trial, i)
    }

    fn len(&self) -> usize {
        self.trial.swarm.len()
    }

    fn finish(self: Box<Self>, reason: EndReason) -> TrialResult {
        self.trial.conclude(reason)
    }
}

/// The model as a trial of this config runs it (its launch policy's shaping applied):
/// what a batched controller is configured from.
pub fn shaped_model(m: &ModelParams) -> ModelParams {
    let mut m = m.clone();
    let policy = m.launch.policy;
    policy.shape(&mut m);
    m
}

/// Per-robot algorithm `A` through the batched path (its memories kept by [`PerRobot`]).
fn per_robot<A: Algorithm>(cfg: TrialConfig) -> Batched<PerRobot<A>> {
    let ctrl = PerRobot::<A>::new(&shaped_model(&cfg.model), cfg.ilp_s);
    match Batched::new(cfg, ctrl) {
        Ok(b) => b,
        // PerRobot's slots are empty and its base memory never fails.
        Err(e) => unreachable!("{e}"),
    }
}

/// Runs a trial of per-robot algorithm `A` through the batched path (a registry runner).
pub fn run_batched<A: Algorithm>(cfg: TrialConfig) -> TrialResult {
    match per_robot::<A>(cfg).run() {
        Ok(r) => r,
        // PerRobot decides for every robot it is given, with checked messages.
        Err(e) => unreachable!("{e}"),
    }
}

/// A stepped trial of per-robot algorithm `A` through the batched path (a registry stepper).
pub fn step_batched<A: Algorithm>(cfg: TrialConfig) -> Box<dyn Steppable> {
    let mut b = per_robot::<A>(cfg);
    b.observe();
    b.trial.record_frame();
    Box::new(b)
}
