//! One trial: the loop that ties world, physics, sensing, controllers, energy
//! and metrics together. A trial is a pure function of its config and seed.
//!
//! The robots' life is `robot.rs`, the launch policies `launch.rs`, results and
//! replay frames `record.rs`; the radio is `sensing/radio.rs`, the controllers
//! a plug-in (`control/algorithm.rs`).

mod batch;
mod breakdown;
mod config;
mod control;
mod faults;
mod launch;
mod motion;
mod record;
pub mod registry;
mod robot;
mod step;
mod timeline;

pub use batch::{run_batched, shaped_model, step_batched, Batched, Slots};
pub use breakdown::FlightParts;
pub use config::{BeaconState, EndReason, TrialConfig, TrialResult};
pub use faults::{FailedRobot, FailedRole, FaultReport};
pub use launch::{BaseCue, CueRule, Launch};
pub use robot::Life;
pub use step::{step_with, Observation, Role, Snapshot, Steppable};
pub use timeline::TimeParts;

use crate::control::{Algorithm, Message};
use crate::energy::BeaconMode;
use crate::geom::{Vec2, Vec3};
use crate::metrics::CoverageObserver;
use crate::params::ModelParams;
use crate::physics::point_mass::PointMass;
use crate::physics::{BodyParams, Engine};
use crate::replay::Recorder;
use crate::sensing::radio::{Radio, Scene};
use crate::sensing::{gauss, ray_dirs, SensorParams};
use breakdown::Breakdown;
use faults::Faults;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use robot::Swarm;
use timeline::{Phase, Timeline};

/// What a trial counts as it runs.
#[derive(Clone, Copy, Debug, Default)]
struct Counters {
    collisions: u64,
    wall_violations: u64,
    redeployments: u64,
    spent_landings: u64,
    frontiers_given_up: u64,
    /// Control ticks simulated.
    ticks: u64,
    /// Robots airborne or attached as beacons, summed over ticks.
    robot_steps: u64,
}

/// A running trial of algorithm `A`.
pub struct Trial<A: Algorithm> {
    m: ModelParams,
    sensors: SensorParams,
    alg: A,
    algorithm: String,
    robots: usize,
    ilp_s: f64,
    seed: u64,
    mode: BeaconMode,
    time_cap_s: f64,
    stop_at_complete: bool,
    rng: ChaCha8Rng,
    scene: Scene,
    engine: Box<dyn Engine>,
    swarm: Swarm<A>,
    msgs: Vec<Message>,
    next_msgs: Vec<Message>,
    forces: Vec<Vec3>,
    /// The robots in the air as the tick's physics begins, in index order: only they
    /// can move or change altitude in its substeps (no robot takes off within a tick).
    airborne: Vec<u32>,
    radio: Radio,
    coverage: CoverageObserver,
    recorder: Option<Recorder>,
    counts: Counters,
    breakdown: Breakdown,
    faults: Faults,
    /// A beacon may still change the network: the search is not finished.
    wants_detach: bool,
    /// Of those, a beacon waits to detach (this tick).
    detach_wait: bool,
    timeline: Timeline,
    /// Consecutive ticks in which no robot's message changed.
    quiet_ticks: u64,
    /// What the base beacon perceived at its last step (the cue launch policies' input).
    cue: BaseCue,
    cue_rule: CueRule,
    /// Every take-off so far, and why.
    launches: Vec<Launch>,
    t: f64,
    ray_dirs: [Vec2; 8],
    /// The beacons' scanner rays (none unless the algorithm asks: `Algorithm::scan_rays`).
    scan_dirs: Vec<Vec2>,
    /// What each robot's controller received last (kept only for a stepped trial).
    observed: Option<Vec<Observation>>,
    /// The bodies near the explorer whose rays are being cast (a buffer kept between
    /// calls: `sensing.sees_robots`).
    ray_bodies: Vec<Vec2>,
}

impl<A: Algorithm> Trial<A> {
    /// Sets up a trial: the base beacon pre-deployed, every robot waiting beneath it.
    pub fn new(cfg: TrialConfig) -> Self {
        let n = cfg.robots + 1;
        let mut m = cfg.model;
        let policy = m.launch.policy;
        policy.shape(&mut m);
        let alg = A::new(&m, cfg.ilp_s);
        let sensors = SensorParams::from_model(&m);
        let base = cfg.map.base_point();
        let ground = Vec3::new(base.x, base.y, m.body.height_m / 2.0);
        let perch = beacon_altitude(&m, cfg.beacon_mode);
        let base_beacon = alg.base();
        let mut msgs = vec![Message::default(); n];
        msgs[0] = alg.message(&base_beacon);
        let mut swarm = Swarm::new(
            base_beacon,
            n,
            ground,
            perch,
            m.energy.clone(),
            cfg.beacon_mode,
        );
        let mut faults = Faults::new(&m, cfg.seed);
        swarm.capacity = faults.capacities(m.faults.battery_spread, n);
        let coverage = CoverageObserver::new(&cfg.map, &m.coverage, base);
        let recorder = (cfg.replay_hz > 0.0).then(|| {
            Recorder::new(
                &cfg.map,
                &coverage.coverage,
                m.coverage.camera_radius_m,
                n,
                cfg.replay_hz,
            )
        });
        let (width, height) = cfg.map.lattice();
        let mut trial = Trial {
            engine: Box::new(PointMass::new(BodyParams::from_model(&m), width, height)),
            radio: Radio::new(
                &cfg.map,
                n,
                sensors.radio_range_m,
                m.radio.packet_loss,
                cfg.seed,
            ),
            rng: ChaCha8Rng::seed_from_u64(cfg.seed),
            scene: Scene::new(cfg.map, &sensors),
            algorithm: cfg.algorithm,
            robots: cfg.robots,
            ilp_s: cfg.ilp_s,
            seed: cfg.seed,
            mode: cfg.beacon_mode,
            time_cap_s: cfg.time_cap_s,
            stop_at_complete: cfg.stop_at_complete && policy.is_search(),
            next_msgs: msgs.clone(),
            msgs,
            forces: vec![Vec3::default(); n],
            airborne: Vec::with_capacity(n),
            swarm,
            coverage,
            recorder,
            counts: Counters::default(),
            breakdown: Breakdown::new(n),
            faults,
            wants_detach: false,
            detach_wait: false,
            timeline: Timeline::default(),
            quiet_ticks: 0,
            cue: BaseCue::default(),
            cue_rule: CueRule::from_model(&m),
            launches: Vec::new(),
            t: 0.0,
            ray_dirs: ray_dirs(),
            scan_dirs: {
                let k = alg.scan_rays();
                (0..k).map(|j| crate::control::unit_dir(j, k)).collect()
            },
            observed: None,
            ray_bodies: Vec::new(),
            alg,
            sensors,
            m,
        };
        if let Some(rec) = trial.recorder.as_mut() {
            rec.set_directions(trial.alg.directions());
        }
        trial.swarm.rays[0] = trial.read_walls(0, 1);
        trial.read_scan(0, trial.sensors.beacon_wall_samples);
        trial.scatter(policy);
        trial
    }

    /// Runs the trial to its end and returns its metrics.
    pub fn run(mut self) -> TrialResult {
        self.record_frame();
        let reason = loop {
            self.tick();
            if let Some(reason) = self.end_reason() {
                break reason;
            }
        };
        self.conclude(reason)
    }

    /// One control tick: every robot senses, talks and decides, then the physics
    /// substeps move them (public for the benchmarks).
    pub fn tick(&mut self) {
        self.control_step();
        self.after_control();
    }

    /// The rest of a tick once every robot has decided: the physics substeps and the
    /// tick's bookkeeping (the batched control path, `batch.rs`, shares it).
    fn after_control(&mut self) {
        self.list_airborne();
        for _ in 0..self.m.sim.physics_substeps {
            self.physics_step();
        }
        let dt = self.m.sim.control_dt_s;
        self.breakdown.book(&self.swarm, dt);
        self.book_phase();
        self.counts.ticks += 1;
        self.t = self.counts.ticks as f64 * self.m.sim.control_dt_s;
        let (scene, swarm) = (&self.scene, &self.swarm);
        let airborne = (0..swarm.len())
            .filter(|&i| swarm.life[i].airborne())
            .map(|i| swarm.bodies[i].pos.xy());
        self.coverage.tick(&scene.map, airborne);
        self.record_frame();
    }

    /// Books this tick's time, and its beacons' seconds, to its phase of the search.
    fn book_phase(&mut self) {
        let airborne = self.swarm.life.iter().any(|l| l.airborne());
        let phase = Phase::of(
            self.launches_due(),
            self.detach_wait,
            airborne,
            self.wants_detach,
        );
        // The base is infrastructure: its seconds are not the swarm's (as in the energy).
        let beacons = self.swarm.count(Life::Beacon).saturating_sub(1);
        self.timeline.book(phase, beacons);
    }

    fn end_reason(&self) -> Option<EndReason> {
        if self.coverage.coverage.complete() && self.stop_at_complete {
            return Some(EndReason::Complete);
        }
        let busy = self.launches_due() || self.swarm.life.iter().any(|l| l.airborne());
        let quiet_s = self.quiet_ticks as f64 * self.m.sim.control_dt_s;
        if !busy && !self.wants_detach && quiet_s + 1e-9 >= self.m.sim.finish_settle_s {
            return Some(if self.frontier_left() {
                EndReason::Exhausted
            } else {
                EndReason::Finished
            });
        }
        (self.t >= self.time_cap_s - 1e-9).then_some(EndReason::TimeCap)
    }

    /// Whether some attached beacon still wants a new beacon beside it.
    fn frontier_left(&self) -> bool {
        let s = &self.swarm;
        (0..s.len()).any(|i| match (&s.minds[i], s.life[i]) {
            (robot::Mind::Beacon(b), Life::Beacon) => {
                self.alg.report(b).frontier_dirs.contains(&true)
            }
            _ => false,
        })
    }

    /// Robot `i`'s eight infrared readings, each the mean of `samples` noisy ones.
    pub(super) fn read_walls(&mut self, i: usize, samples: usize) -> [f64; 8] {
        let at = self.swarm.bodies[i].pos.xy();
        self.scene
            .read_walls(at, &self.ray_dirs, samples, &self.sensors, &mut self.rng)
    }

    /// Robot `i`'s scanner readings where it is, each the mean of `samples` noisy
    /// ones (nothing, and no random draw, unless the algorithm asks for a scanner).
    pub(super) fn read_scan(&mut self, i: usize, samples: usize) {
        if self.scan_dirs.is_empty() {
            return;
        }
        let at = self.swarm.bodies[i].pos.xy();
        let out = &mut self.swarm.scan[i];
        let (dirs, p) = (&self.scan_dirs, &self.sensors);
        self.scene
            .read_scan(at, dirs, samples, p, &mut self.rng, out);
    }

    fn control_step(&mut self) {
        self.before_decisions();
        for i in 0..self.swarm.len() {
            let life = self.swarm.life[i];
            if life.airborne() || life == Life::Beacon {
                self.counts.robot_steps += 1;
            }
            self.next_msgs[i] = match life {
                Life::Beacon | Life::Attaching => self.beacon_step(i),
                Life::Flying => self.explorer_step(i),
                _ => Message::EXPLORER,
            };
            if self.swarm.life[i].airborne() {
                self.swarm.altimeter_noise[i] = self.sensors.altitude_std_m * gauss(&mut self.rng);
            }
        }
        self.after_decisions();
    }

    /// A control step's start: launches, faults, the radio's picture of who is where.
    fn before_decisions(&mut self) {
        self.launch_due();
        self.inject_faults();
        let life = &self.swarm.life;
        let (scene, bodies, sensors) = (&self.scene, &self.swarm.bodies, &self.sensors);
        self.radio
            .sync_beacons(scene, bodies, sensors, |i| life[i] == Life::Beacon);
        let moving = self.swarm.bodies.iter().zip(life);
        self.radio
            .place_flying(moving.map(|(b, l)| (b.pos.xy(), l.heard() && *l != Life::Beacon)));
        self.watch_network();
        self.wants_detach = false;
        self.detach_wait = false;
    }

    /// A control step's end: this tick's messages go out, and the bodies drift.
    fn after_decisions(&mut self) {
        self.quiet_ticks = if self.msgs == self.next_msgs {
            self.quiet_ticks + 1
        } else {
            0
        };
        std::mem::swap(&mut self.msgs, &mut self.next_msgs);
        self.apply_body_noise();
    }
}

/// The altitude at which a beacon holds its place in `mode` (m).
pub(crate) fn beacon_altitude(m: &ModelParams, mode: BeaconMode) -> f64 {
    match mode {
        BeaconMode::Ceiling => m.building.ceiling_m - m.body.height_m / 2.0,
        BeaconMode::Hover => m.flight.hover_altitude_m,
        BeaconMode::Land => m.body.height_m / 2.0,
    }
}

/// Runs one trial of algorithm `A` to its end.
pub fn run_with<A: Algorithm>(cfg: TrialConfig) -> TrialResult {
    Trial::<A>::new(cfg).run()
}

/// Runs one trial to its end with the algorithm its config names.
///
/// # Panics
/// If no algorithm of that name is registered (the JSON entry points refuse such a config).
pub fn run_trial(cfg: TrialConfig) -> TrialResult {
    let run = registry::runner(&cfg.algorithm)
        .unwrap_or_else(|| panic!("no algorithm {:?} is registered", cfg.algorithm));
    run(cfg)
}
