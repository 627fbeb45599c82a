//! One trial: the loop that ties world, physics, sensing, controllers, energy
//! and metrics together. A trial is a pure function of its config and seed.

use crate::control::beacon::{self, BeaconMemory, BeaconObs, BeaconParams};
use crate::control::explorer::{
    self, ExplorerAction, ExplorerMemory, ExplorerObs, ExplorerParams, Station,
};
use crate::control::flight::{control_force, FlightParams};
use crate::control::{Heard, Message};
use crate::energy::{BeaconMode, EnergyLedger, EnergyState, EnergyTotals, PowerParams};
use crate::geom::{Vec2, Vec3};
use crate::metrics::Coverage;
use crate::physics::point_mass::PointMass;
use crate::physics::{Body, BodyParams, Engine, Motion};
use crate::replay::{Frame, Recorder, Replay};
use crate::sensing::{self, gauss, ray_dirs, OpenCells, SensorParams, OPEN_REACH_M};
use crate::spatial::{SpatialGrid, StaticIndex};
use crate::world::GridMap;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// Every model figure of a trial; `Default` gives the documented defaults (docs/model.md).
#[derive(Clone, Debug)]
pub struct ModelParams {
    pub body: BodyParams,
    pub sensors: SensorParams,
    pub beacon: BeaconParams,
    pub explorer: ExplorerParams,
    pub flight: FlightParams,
    pub power: PowerParams,
    /// Controller period (s): the paper's 10 Hz.
    pub control_dt_s: f64,
    /// Physics steps per control step.
    pub physics_substeps: usize,
    /// Explorers' flight altitude (m).
    pub flight_altitude_m: f64,
    /// Altitude at which hover-mode beacons hold (m).
    pub hover_altitude_m: f64,
    /// Std of the Gaussian body noise per control step and horizontal axis (m).
    pub body_noise_m: f64,
    /// Radius of a beacon's camera disc (m).
    pub camera_radius_m: f64,
    /// Side of a coverage raster square (m).
    pub coverage_res_m: f64,
    /// The network must be quiet (no message changing) this long before the trial
    /// counts as finished: gradients still counting down are not a finished search (s).
    pub finish_settle_s: f64,
}

impl Default for ModelParams {
    fn default() -> Self {
        ModelParams {
            body: BodyParams::default(),
            sensors: SensorParams::default(),
            beacon: BeaconParams::default(),
            explorer: ExplorerParams::default(),
            flight: FlightParams::default(),
            power: PowerParams::default(),
            control_dt_s: 0.1,
            physics_substeps: 5,
            flight_altitude_m: 1.5,
            hover_altitude_m: 2.4,
            body_noise_m: 0.025,
            camera_radius_m: 3.5,
            coverage_res_m: 0.5,
            finish_settle_s: 2.0,
        }
    }
}

/// What a trial is asked to do.
#[derive(Clone, Debug)]
pub struct TrialConfig {
    pub map: GridMap,
    pub robots: usize,
    pub ilp_s: f64,
    pub seed: u64,
    pub beacon_mode: BeaconMode,
    pub time_cap_s: f64,
    pub replay_hz: f64,
    /// End the trial as soon as coverage is complete (the paper's coverage time);
    /// false runs on until the algorithm has finished.
    pub stop_at_complete: bool,
    /// Benchmark workload, not part of the model (docs/performance.md): every robot
    /// takes off at once from a random spot of the building, and none ever attaches
    /// or lands; the trial runs to its time cap.
    pub bench_all_flying: bool,
    pub model: ModelParams,
}

impl TrialConfig {
    /// The paper's trial on `map`: ILP 6 s, ceiling beacons, one-hour cap, no replay.
    pub fn paper(map: GridMap, robots: usize, seed: u64) -> Self {
        TrialConfig {
            map,
            robots,
            ilp_s: 6.0,
            seed,
            beacon_mode: BeaconMode::Ceiling,
            time_cap_s: 3600.0,
            replay_hz: 0.0,
            stop_at_complete: true,
            bench_all_flying: false,
            model: ModelParams::default(),
        }
    }
}

/// Why a trial ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EndReason {
    /// Every free square was seen.
    Complete,
    /// No robot can change the network any more.
    Finished,
    /// The simulated-time cap was reached first.
    TimeCap,
}

/// A trial's metrics (DESIGN.md's `run --json` fields and a few more).
#[derive(Clone, Debug, Serialize)]
pub struct TrialResult {
    pub coverage: f64,
    pub complete: bool,
    /// Share of free 3 m cells of which some part was seen (metrics.rs).
    pub coverage_cells: f64,
    /// Whether some part of every free 3 m cell was seen.
    pub complete_cells: bool,
    pub coverage_time_s: f64,
    pub end_reason: EndReason,
    pub flight_time_s: f64,
    pub collisions: u64,
    pub energy_j: EnergyTotals,
    pub robots: usize,
    pub ilp_s: f64,
    pub seed: u64,
    pub beacon_mode: BeaconMode,
    pub sim_time_s: f64,
    /// Beacons that detached to fly again.
    pub redeployments: u64,
    /// Beacons at the end, the base included.
    pub beacons_final: usize,
    /// Robots that landed: the search was over, they were lost, or their battery was spent.
    pub landed: usize,
    /// Explorers that landed because their battery was spent (a sign of a stuck search).
    pub spent_landings: u64,
    /// Times a frontier gave its empty places up because no explorer came.
    pub frontiers_given_up: u64,
    /// Physics steps that found a robot's centre inside a wall (should be 0).
    pub wall_violations: u64,
    /// Control ticks simulated (0.1 s each by default).
    pub ticks: u64,
    /// Robot-steps simulated: robots airborne or attached as beacons, summed over ticks.
    pub robot_steps: u64,
    pub core_version: &'static str,
    /// The beacon network at the end, the base first.
    pub beacons: Vec<BeaconState>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub replay: Option<Replay>,
}

/// One beacon at the end of a trial.
#[derive(Clone, Debug, Serialize)]
pub struct BeaconState {
    /// The robot's index (0 is the base).
    pub id: usize,
    pub x: f64,
    pub y: f64,
    pub fwd: u8,
    pub rev: u8,
    pub dir: u8,
    pub redeploying: bool,
    pub open_space: bool,
    /// The lattice neighbour's id in each direction N, E, S, W (-1: none).
    pub links: [i64; 4],
    /// The directions where this beacon, a frontier, wants a new beacon.
    pub frontier_dirs: [bool; 4],
}

/// Where a robot is in its life.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Life {
    Waiting,
    TakingOff,
    Flying,
    Attaching,
    Beacon,
    Detaching,
    Landing,
    Landed,
}

impl Life {
    fn airborne(self) -> bool {
        matches!(
            self,
            Life::TakingOff | Life::Flying | Life::Attaching | Life::Detaching | Life::Landing
        )
    }

    fn heard(self) -> bool {
        !matches!(self, Life::Waiting | Life::Landed)
    }

    fn energy_state(self) -> EnergyState {
        match self {
            Life::Waiting | Life::Landed => EnergyState::Ground,
            Life::Beacon => EnergyState::Beacon,
            _ => EnergyState::Flight,
        }
    }
}

// One brain per robot in a Vec, switched at every attach and detach: a beacon's
// memory (about 250 bytes) inline costs less than an allocation per switch.
#[allow(clippy::large_enum_variant)]
enum Brain {
    Idle,
    Explorer(ExplorerMemory),
    Beacon(BeaconMemory),
}

/// A running trial.
pub struct Trial {
    map: GridMap,
    m: ModelParams,
    robots: usize,
    ilp_s: f64,
    seed: u64,
    mode: BeaconMode,
    time_cap_s: f64,
    stop_at_complete: bool,
    rng: ChaCha8Rng,
    engine: Box<dyn Engine>,
    bodies: Vec<Body>,
    life: Vec<Life>,
    brains: Vec<Brain>,
    msgs: Vec<Message>,
    next_msgs: Vec<Message>,
    targets: Vec<Vec2>,
    /// Where each climbing new beacon holds itself (Some while attaching).
    stations: Vec<Option<Station>>,
    rays: Vec<[f64; 8]>,
    /// Seconds of flight each robot's battery has given (carried across sorties).
    flown: Vec<f64>,
    altimeter_noise: Vec<f64>,
    forces: Vec<Vec3>,
    /// Robots heard that move (all but attached beacons), rebuilt each tick.
    flying: SpatialGrid,
    /// Attached beacons, updated when one attaches or detaches.
    beacons: StaticIndex,
    /// Per attached beacon: the attached beacons it hears (in range, line of sight).
    /// Neither moves, so this is worked out once, when either attaches.
    beacon_links: Vec<Vec<u32>>,
    coverage: Coverage,
    energy: EnergyLedger,
    recorder: Option<Recorder>,
    collisions: u64,
    wall_violations: u64,
    redeployments: u64,
    spent_landings: u64,
    frontiers_given_up: u64,
    /// A beacon may still change the network (waiting to detach, or a frontier
    /// waiting for an explorer): the search is not finished.
    wants_detach: bool,
    /// Consecutive ticks in which no robot's message changed.
    quiet_ticks: u64,
    t: f64,
    ticks: u64,
    robot_steps: u64,
    /// Where rays and radio links cannot meet a wall (None if the ranges are too long).
    open: Option<OpenCells>,
    near_buf: Vec<usize>,
    added_buf: Vec<usize>,
    heard_buf: Vec<Heard>,
    ray_dirs: [Vec2; 8],
}

impl Trial {
    /// Sets up a trial: the base beacon pre-deployed, every robot waiting beneath it.
    pub fn new(cfg: TrialConfig) -> Self {
        let n = cfg.robots + 1;
        let bench = cfg.bench_all_flying;
        let m = if bench {
            bench_model(cfg.model)
        } else {
            cfg.model
        };
        let base = GridMap::cell_centre(cfg.map.base().0, cfg.map.base().1);
        let floor = m.body.height_m / 2.0;
        let mut bodies = vec![
            Body {
                pos: Vec3::new(base.0, base.1, floor),
                vel: Vec3::default(),
                motion: Motion::Off
            };
            n
        ];
        let mut life = vec![Life::Waiting; n];
        let mut brains: Vec<Brain> = (0..n).map(|_| Brain::Idle).collect();
        bodies[0].pos.z = beacon_altitude(&m, cfg.beacon_mode);
        bodies[0].motion = Motion::Fixed;
        life[0] = Life::Beacon;
        brains[0] = Brain::Beacon(BeaconMemory::new(true, 1));
        let mut initial = vec![EnergyState::Ground; n];
        initial[0] = EnergyState::Beacon;
        let mut coverage = Coverage::new(&cfg.map, m.coverage_res_m);
        coverage.see_disc(&cfg.map, Vec2::new(base.0, base.1), m.camera_radius_m);
        let recorder =
            (cfg.replay_hz > 0.0).then(|| Recorder::new(&cfg.map, &coverage, n, cfg.replay_hz));
        let mut msgs = vec![Message::default(); n];
        msgs[0] = Message {
            beacon: true,
            fwd: 1,
            ..Message::default()
        };
        let mut beacon_params = m.beacon.clone();
        beacon_params.ilp_s = cfg.ilp_s;
        let m = ModelParams {
            beacon: beacon_params,
            ..m
        };
        let mut trial = Trial {
            engine: Box::new(PointMass::new(
                m.body.clone(),
                cfg.map.width(),
                cfg.map.height(),
            )),
            flying: SpatialGrid::new(cfg.map.width(), cfg.map.height()),
            beacons: StaticIndex::new(cfg.map.width(), cfg.map.height()),
            beacon_links: vec![Vec::new(); n],
            energy: EnergyLedger::new(m.power.clone(), cfg.beacon_mode, initial),
            rng: ChaCha8Rng::seed_from_u64(cfg.seed),
            robots: cfg.robots,
            ilp_s: cfg.ilp_s,
            seed: cfg.seed,
            mode: cfg.beacon_mode,
            time_cap_s: cfg.time_cap_s,
            stop_at_complete: cfg.stop_at_complete && !bench,
            next_msgs: msgs.clone(),
            msgs,
            targets: vec![Vec2::default(); n],
            stations: vec![None; n],
            rays: vec![[0.0; 8]; n],
            flown: vec![0.0; n],
            altimeter_noise: vec![0.0; n],
            forces: vec![Vec3::default(); n],
            bodies,
            life,
            brains,
            coverage,
            recorder,
            collisions: 0,
            wall_violations: 0,
            redeployments: 0,
            spent_landings: 0,
            frontiers_given_up: 0,
            wants_detach: false,
            quiet_ticks: 0,
            t: 0.0,
            ticks: 0,
            robot_steps: 0,
            open: (m.sensors.ir_range_m <= OPEN_REACH_M && m.sensors.radio_range_m <= OPEN_REACH_M)
                .then(|| OpenCells::new(&cfg.map)),
            near_buf: Vec::new(),
            added_buf: Vec::new(),
            heard_buf: Vec::new(),
            ray_dirs: ray_dirs(),
            map: cfg.map,
            m,
        };
        trial.rays[0] = trial.read_rays(0);
        if bench {
            trial.launch_all_spread();
        }
        trial
    }

    /// The benchmark launch: every robot airborne at once, each over a random free cell.
    /// Its own RNG, so the trial's stream of draws starts as in any other trial.
    fn launch_all_spread(&mut self) {
        let free = self.map.free_cells();
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed ^ BENCH_SEED_SALT);
        for i in 1..self.bodies.len() {
            let (c, r) = free[rng.gen_range(0..free.len())];
            let (x, y) = GridMap::cell_centre(c, r);
            self.bodies[i].pos.x = x + rng.gen_range(-1.0..1.0);
            self.bodies[i].pos.y = y + rng.gen_range(-1.0..1.0);
            self.bodies[i].motion = Motion::Free;
            self.brains[i] = Brain::Explorer(ExplorerMemory::default());
            self.set_life(i, Life::TakingOff);
        }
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
        if let Some(rec) = self.recorder.as_mut() {
            rec.force_next();
        }
        self.record_frame();
        self.finish(reason)
    }

    /// One control tick: every robot senses, talks and decides, then the physics
    /// substeps move them (public for the benchmarks).
    pub fn tick(&mut self) {
        self.control_step();
        for _ in 0..self.m.physics_substeps {
            self.physics_step();
        }
        self.ticks += 1;
        self.t = self.ticks as f64 * self.m.control_dt_s;
        self.record_frame();
    }

    fn end_reason(&self) -> Option<EndReason> {
        if self.coverage.complete() && self.stop_at_complete {
            return Some(EndReason::Complete);
        }
        let base_says_over = self.msgs[0].says_land_here();
        let busy = self
            .life
            .iter()
            .any(|l| l.airborne() || (*l == Life::Waiting && !base_says_over));
        let settled =
            self.quiet_ticks as f64 * self.m.control_dt_s + 1e-9 >= self.m.finish_settle_s;
        if !busy && !self.wants_detach && settled {
            return Some(EndReason::Finished);
        }
        (self.t >= self.time_cap_s - 1e-9).then_some(EndReason::TimeCap)
    }

    fn finish(mut self, reason: EndReason) -> TrialResult {
        let (energy, flight_time) = self.swarm_energy();
        let replay = self.recorder.take().map(|r| r.finish());
        let beacons = self.beacon_states();
        TrialResult {
            coverage: self.coverage.fraction(),
            complete: self.coverage.complete(),
            coverage_cells: self.coverage.cell_fraction(),
            complete_cells: self.coverage.cells_complete(),
            coverage_time_s: self.t,
            end_reason: reason,
            flight_time_s: flight_time,
            collisions: self.collisions,
            energy_j: energy,
            robots: self.robots,
            ilp_s: self.ilp_s,
            seed: self.seed,
            beacon_mode: self.mode,
            sim_time_s: self.t,
            redeployments: self.redeployments,
            beacons_final: self.life.iter().filter(|l| **l == Life::Beacon).count(),
            landed: self.life.iter().filter(|l| **l == Life::Landed).count(),
            spent_landings: self.spent_landings,
            frontiers_given_up: self.frontiers_given_up,
            wall_violations: self.wall_violations,
            ticks: self.ticks,
            robot_steps: self.robot_steps,
            core_version: concat!(
                env!("CARGO_PKG_VERSION"),
                "+",
                env!("BEACONSWARM_SOURCE_HASH")
            ),
            beacons,
            replay,
        }
    }

    fn beacon_states(&self) -> Vec<BeaconState> {
        let attached = |i: &usize| self.life[*i] == Life::Beacon;
        (0..self.bodies.len())
            .filter(attached)
            .filter_map(|i| match &self.brains[i] {
                Brain::Beacon(m) => Some(BeaconState {
                    id: i,
                    x: self.bodies[i].pos.x,
                    y: self.bodies[i].pos.y,
                    fwd: m.fwd,
                    rev: m.rev,
                    dir: m.dir,
                    redeploying: m.redeploying,
                    open_space: m.open_space,
                    links: m
                        .links
                        .map(|l| if l == u32::MAX { -1 } else { i64::from(l) }),
                    frontier_dirs: m.empty,
                }),
                _ => None,
            })
            .collect()
    }

    /// The swarm's energy and flight time so far. The base beacon is pre-deployed
    /// infrastructure, not one of the swarm's robots: its beacon energy is left out.
    fn swarm_energy(&self) -> (EnergyTotals, f64) {
        let (mut energy, flight_time) = self.energy.totals_at(self.t);
        let base = self.m.power.power(EnergyState::Beacon, self.mode) * self.t;
        energy.beacon -= base;
        energy.total -= base;
        (energy, flight_time)
    }

    /// Robot `i`'s eight infrared readings, each the mean of `samples` noisy readings
    /// (one for a flying robot; a new beacon averages its first second's).
    fn read_walls(&mut self, i: usize, samples: usize) -> [f64; 8] {
        let at = self.bodies[i].pos.xy();
        if self.is_open(at) {
            return [self.m.sensors.ir_range_m; 8]; // what noisy_distance gives a clear ray
        }
        let k = samples.max(1);
        let mut out = [0.0; 8];
        for (o, d) in out.iter_mut().zip(self.ray_dirs) {
            let truth = sensing::ray_to_wall(&self.map, at, d, self.m.sensors.ir_range_m);
            let sum: f64 = (0..k)
                .map(|_| sensing::noisy_distance(truth, &self.m.sensors, &mut self.rng))
                .sum();
            *o = sum / k as f64;
        }
        out
    }

    fn read_rays(&mut self, i: usize) -> [f64; 8] {
        self.read_walls(i, 1)
    }

    /// Fills `heard_buf` with what robot `i` hears: robots in radio range with line of sight.
    /// An attached beacon hears the attached ones from its cached links.
    fn hear(&mut self, i: usize) {
        self.heard_buf.clear();
        self.near_buf.clear();
        let at = self.bodies[i].pos;
        let range = self.m.sensors.radio_range_m;
        let near = &mut self.near_buf;
        let block = self.flying.block(at.xy(), range);
        let cached = if self.life[i] == Life::Beacon {
            near.extend(self.beacon_links[i].iter().map(|&j| j as usize));
            near.len()
        } else {
            self.beacons.for_each_in(block, |j| near.push(j));
            0
        };
        self.flying.for_each_in(block, |j| near.push(j));
        for k in 0..self.near_buf.len() {
            let j = self.near_buf[k];
            if k >= cached && (j == i || !self.in_radio_reach(at, self.bodies[j].pos)) {
                continue;
            }
            let other = self.bodies[j].pos;
            let rel = sensing::noisy_relative(other.xy() - at.xy(), &self.m.sensors, &mut self.rng);
            self.heard_buf.push(Heard {
                source: j as u32,
                rel,
                dz: other.z - at.z,
                msg: self.msgs[j],
            });
        }
    }

    fn in_radio_reach(&self, a: Vec3, b: Vec3) -> bool {
        (b - a).norm() <= self.m.sensors.radio_range_m
            && (self.is_open(a.xy()) || sensing::line_of_sight(&self.map, a.xy(), b.xy()))
    }

    fn is_open(&self, p: Vec2) -> bool {
        self.open.as_ref().is_some_and(|o| o.at(p))
    }

    /// Brings the beacon index and links up to date with who is attached.
    fn sync_beacons(&mut self) {
        let mut added = std::mem::take(&mut self.added_buf);
        added.clear();
        for i in 0..self.life.len() {
            let attached = self.life[i] == Life::Beacon;
            if self.beacons.set(i, attached) {
                if attached {
                    added.push(i);
                } else {
                    self.unlink_beacon(i);
                }
            }
        }
        let bodies = &self.bodies;
        self.beacons.refresh(|i| bodies[i].pos.xy());
        for &i in &added {
            self.link_beacon(i, &added);
        }
        self.added_buf = added;
    }

    /// Links new beacon `i` with the beacons it hears; `added` (sorted) link themselves.
    fn link_beacon(&mut self, i: usize, added: &[usize]) {
        let at = self.bodies[i].pos;
        let mut near = std::mem::take(&mut self.near_buf);
        near.clear();
        let range = self.m.sensors.radio_range_m;
        self.beacons
            .for_each_within(at.xy(), range, |j| near.push(j));
        for &j in &near {
            if j != i && self.in_radio_reach(at, self.bodies[j].pos) {
                self.beacon_links[i].push(j as u32);
                if added.binary_search(&j).is_err() {
                    self.beacon_links[j].push(i as u32);
                }
            }
        }
        self.near_buf = near;
    }

    fn unlink_beacon(&mut self, i: usize) {
        let mut links = std::mem::take(&mut self.beacon_links[i]);
        for &j in &links {
            self.beacon_links[j as usize].retain(|&k| k as usize != i);
        }
        links.clear();
        self.beacon_links[i] = links;
    }

    fn set_life(&mut self, i: usize, life: Life) {
        self.life[i] = life;
        self.energy.set(i, life.energy_state(), self.t);
    }

    fn launch_due(&mut self) {
        if self.msgs[0].says_land_here() {
            return; // the search is over: robots still on the ground stay there
        }
        for i in 1..self.life.len() {
            if self.life[i] == Life::Waiting && self.t + 1e-9 >= i as f64 * self.ilp_s {
                self.bodies[i].motion = Motion::Free;
                self.brains[i] = Brain::Explorer(ExplorerMemory::default());
                self.set_life(i, Life::TakingOff);
            }
        }
    }

    fn control_step(&mut self) {
        self.launch_due();
        self.sync_beacons();
        let positions = self
            .bodies
            .iter()
            .zip(&self.life)
            .map(|(b, l)| (b.pos.xy(), l.heard() && *l != Life::Beacon));
        self.flying.rebuild(positions);
        self.wants_detach = false;
        for i in 0..self.bodies.len() {
            if self.life[i].airborne() || self.life[i] == Life::Beacon {
                self.robot_steps += 1;
            }
            self.next_msgs[i] = match self.life[i] {
                Life::Beacon | Life::Attaching => self.beacon_step(i),
                Life::Flying => self.explorer_step(i),
                _ => Message::EXPLORER,
            };
            if self.life[i].airborne() {
                self.altimeter_noise[i] = self.m.sensors.altitude_std_m * gauss(&mut self.rng);
            }
        }
        self.quiet_ticks = if self.msgs == self.next_msgs {
            self.quiet_ticks + 1
        } else {
            0
        };
        std::mem::swap(&mut self.msgs, &mut self.next_msgs);
        self.apply_body_noise();
    }

    fn beacon_step(&mut self, i: usize) -> Message {
        self.hear(i);
        let Brain::Beacon(mem) = &mut self.brains[i] else {
            unreachable!("a beacon has a beacon brain")
        };
        let obs = BeaconObs {
            dist: &self.rays[i],
            heard: &self.heard_buf,
            dt: self.m.control_dt_s,
        };
        let out = beacon::step(mem, &obs, &self.m.beacon);
        self.wants_detach |= out.pending;
        self.frontiers_given_up += u64::from(out.gave_up);
        if self.life[i] == Life::Attaching {
            self.hold_station(i);
        }
        if out.detach && self.life[i] == Life::Beacon {
            self.redeployments += 1;
            self.bodies[i].motion = Motion::Free;
            self.brains[i] = Brain::Explorer(ExplorerMemory::resuming(self.flown[i]));
            self.set_life(i, Life::Detaching);
            return Message::EXPLORER;
        }
        out.msg
    }

    /// A climbing new beacon steers to hold its place relative to its guide.
    fn hold_station(&mut self, i: usize) {
        let dist = self.read_rays(i);
        let obs = ExplorerObs {
            dist: &dist,
            ray_dirs: &self.ray_dirs,
            heard: &self.heard_buf,
            dt: self.m.control_dt_s,
        };
        if let Some(station) = self.stations[i].as_mut() {
            self.targets[i] = station.steer(&obs, &self.m.explorer);
        }
    }

    fn explorer_step(&mut self, i: usize) -> Message {
        self.hear(i);
        let dist = self.read_rays(i);
        let Brain::Explorer(mem) = &mut self.brains[i] else {
            unreachable!("an explorer has an explorer brain")
        };
        let obs = ExplorerObs {
            dist: &dist,
            ray_dirs: &self.ray_dirs,
            heard: &self.heard_buf,
            dt: self.m.control_dt_s,
        };
        match explorer::step(mem, &obs, &self.m.explorer) {
            ExplorerAction::Fly { t, goal_m } => {
                self.targets[i] = t;
                Message::explorer(goal_m)
            }
            ExplorerAction::Attach { fwd, station } => {
                if let Brain::Explorer(m) = &self.brains[i] {
                    self.flown[i] = m.flown_s(); // the battery goes on with the robot
                }
                self.rays[i] = dist;
                self.stations[i] = Some(station);
                let mem = BeaconMemory::new(false, fwd);
                let msg = mem.message();
                self.brains[i] = Brain::Beacon(mem);
                self.set_life(i, Life::Attaching);
                msg
            }
            ExplorerAction::Land => {
                self.set_life(i, Life::Landing);
                Message::EXPLORER
            }
            ExplorerAction::LandSpent => {
                self.spent_landings += 1;
                self.set_life(i, Life::Landing);
                Message::EXPLORER
            }
        }
    }

    fn apply_body_noise(&mut self) {
        let s = self.m.body_noise_m;
        for b in self.bodies.iter_mut().filter(|b| b.motion == Motion::Free) {
            b.pos.x += s * gauss(&mut self.rng);
            b.pos.y += s * gauss(&mut self.rng);
        }
    }

    fn physics_step(&mut self) {
        let dt = self.m.control_dt_s / self.m.physics_substeps as f64;
        let weight = self.m.body.mass_kg * self.m.body.gravity;
        let floor = self.m.body.height_m / 2.0;
        let perch = beacon_altitude(&self.m, self.mode);
        for i in 0..self.bodies.len() {
            let (t, z) = match self.life[i] {
                Life::Flying => (self.targets[i], self.m.flight_altitude_m),
                Life::TakingOff | Life::Detaching => (Vec2::default(), self.m.flight_altitude_m),
                Life::Attaching => (self.targets[i], perch),
                Life::Landing => (Vec2::default(), floor),
                _ => {
                    self.forces[i] = Vec3::default();
                    continue;
                }
            };
            let b = &self.bodies[i];
            let reading = b.pos.z + self.altimeter_noise[i];
            self.forces[i] = control_force(&self.m.flight, t, b.vel, reading, z, weight);
        }
        let report = self
            .engine
            .step(&self.map, &mut self.bodies, &self.forces, dt);
        self.collisions += report.collisions;
        self.wall_violations += report.wall_violations;
        self.altitude_transitions(perch, floor);
    }

    fn altitude_transitions(&mut self, perch: f64, floor: f64) {
        let alt = self.m.flight_altitude_m;
        for i in 0..self.bodies.len() {
            let z = self.bodies[i].pos.z;
            match self.life[i] {
                Life::TakingOff | Life::Detaching if (z - alt).abs() < 0.1 => {
                    self.life[i] = Life::Flying
                }
                Life::Attaching if (z - perch).abs() < 0.05 => {
                    self.bodies[i].motion = Motion::Fixed;
                    self.bodies[i].vel = Vec3::default();
                    self.set_life(i, Life::Beacon);
                    self.stations[i] = None;
                    // Walls read where the beacon now hangs, averaged over its first
                    // readings (it watches them continuously; neither moves).
                    self.rays[i] = self.read_walls(i, self.m.sensors.beacon_wall_samples);
                    let at = self.bodies[i].pos.xy();
                    self.coverage
                        .see_disc(&self.map, at, self.m.camera_radius_m);
                }
                Life::Landing if z <= floor + 0.02 => {
                    self.bodies[i].motion = Motion::Off;
                    self.set_life(i, Life::Landed);
                }
                _ => {}
            }
        }
    }

    fn record_frame(&mut self) {
        if !self.recorder.as_ref().is_some_and(|rec| rec.due(self.t)) {
            return;
        }
        let (energy, _) = self.swarm_energy();
        let mut frame = Frame::new(self.t, self.coverage.take_newly_seen());
        for i in 0..self.bodies.len() {
            let (state, dir, fwd, rev) = match (&self.brains[i], self.life[i]) {
                (Brain::Beacon(m), Life::Beacon) => {
                    (if m.redeploying { 3 } else { 2 }, m.dir as i8, m.fwd, m.rev)
                }
                (_, Life::Detaching) => (3, -1, 0, 0),
                (_, l) if l.airborne() => (1, -1, 0, 0),
                _ => (0, -1, 0, 0),
            };
            frame.push_robot(self.bodies[i].pos, state, dir, fwd, rev);
        }
        frame.coverage = self.coverage.fraction();
        frame.collisions = self.collisions;
        frame.energy_j = energy.total;
        frame.flying = self.life.iter().filter(|l| l.airborne()).count() as u32;
        if let Some(rec) = self.recorder.as_mut() {
            rec.push(frame);
        }
    }
}

/// Salt of the benchmark launch's RNG seed.
const BENCH_SEED_SALT: u64 = 0x6265_6e63_685f_6c61;

/// The benchmark workload's model: explorers that never attach, never land.
fn bench_model(mut m: ModelParams) -> ModelParams {
    m.explorer.epsilon_m = -1.0;
    m.explorer.lost_land_s = f64::INFINITY;
    m.explorer.endurance_s = f64::INFINITY;
    m
}

/// The altitude at which a beacon holds its place in `mode` (m).
pub(crate) fn beacon_altitude(m: &ModelParams, mode: BeaconMode) -> f64 {
    match mode {
        BeaconMode::Ceiling => m.body.ceiling_m - m.body.height_m / 2.0,
        BeaconMode::Hover => m.hover_altitude_m,
        BeaconMode::Land => m.body.height_m / 2.0,
    }
}

/// Runs one trial to its end.
pub fn run_trial(cfg: TrialConfig) -> TrialResult {
    Trial::new(cfg).run()
}
