//! The rules' cell-level ideal: the same beacon and explorer controllers as a
//! trial, driven through an ideal world. Beacons sit exactly on cell centres,
//! every reading is exact (no noise, no drift), and explorers are kinematic
//! points that fly straight along their translation vector at the model's top
//! speed, pass through one another, and hang their beacon on the centre of the
//! cell where their controller decides to attach. A beacon that detaches takes
//! `DESCENT_S` to come down to flight altitude, as a real one does, before its
//! explorer controller runs (heard meanwhile as an explorer). What the controllers decide
//! here is what their rules reach when placement is perfect; the gap between a
//! trial and this is what noise, drift and interference cost.

use crate::control::stirling2010::{
    beacon, explorer, BeaconMemory, ExplorerAction, ExplorerMemory,
};
use crate::control::stirling2010::{BeaconParams, ExplorerParams};
use crate::control::{BeaconObs, ExplorerObs, Heard, Message};
use crate::geom::{Vec2, Vec3};
use crate::metrics::Coverage;
use crate::params::ModelParams;
use crate::sensing::ray_dirs;
use crate::sensing::SensorParams;
use crate::trial::{beacon_altitude, EndReason, TrialConfig};
use crate::world::{cell_of, GridMap, World};
use serde::Serialize;
use std::collections::HashMap;

/// What the controllers reach in the ideal world.
#[derive(Clone, Debug, Serialize)]
pub struct IdealResult {
    pub coverage: f64,
    pub complete: bool,
    pub end_reason: EndReason,
    pub time_s: f64,
    /// Beacons at the end, the base included.
    pub beacons: usize,
    pub redeployments: u64,
}

/// How long a detached beacon takes to descend to flight altitude (s): the altitude
/// controller's 1.2 m descent in a trial takes 1.2-1.5 s. Without it, a detached
/// robot starts exactly on its old place while its neighbours' last messages
/// still point there, and it attaches again at once, for ever.
const DESCENT_S: f64 = 1.5;

// Inline like the trial's robots' brains: a handful of robots, switched often.
#[allow(clippy::large_enum_variant)]
enum Role {
    Waiting,
    /// Descending after detaching: the seconds left before it flies.
    Detaching(f64),
    Explorer(ExplorerMemory),
    Beacon(BeaconMemory),
    Landed,
}

struct Robot {
    role: Role,
    pos: Vec3,
    rays: [f64; 8],
    flown_s: f64,
}

/// The ideal world of one trial's config.
struct IdealWorld<'a> {
    map: &'a World,
    m: &'a ModelParams,
    sensors: SensorParams,
    beacon: BeaconParams,
    explorer: ExplorerParams,
    robots: Vec<Robot>,
    msgs: Vec<Message>,
    coverage: Coverage,
    ilp_s: f64,
    perch: f64,
    top_speed: f64,
    /// Line of sight between two cells' centres (beacons only ever sit there).
    los: HashMap<(i64, i64, i64, i64), bool>,
    ray_dirs: [Vec2; 8],
    redeployments: u64,
}

/// Runs `cfg`'s trial in the ideal world (its seed is not used: nothing is random).
pub fn run_ideal(cfg: &TrialConfig) -> IdealResult {
    let mut w = IdealWorld::new(cfg);
    let dt = cfg.model.sim.control_dt_s;
    let (mut ticks, mut quiet) = (0u64, 0u64);
    loop {
        let wants_detach = w.tick(ticks as f64 * dt);
        quiet = if wants_detach.1 { 0 } else { quiet + 1 };
        ticks += 1;
        let t = ticks as f64 * dt;
        let reason = w.end_reason(cfg, t, wants_detach.0, quiet as f64 * dt);
        if let Some(end_reason) = reason {
            return IdealResult {
                coverage: w.coverage.fraction(),
                complete: w.coverage.complete(),
                end_reason,
                time_s: t,
                beacons: w
                    .robots
                    .iter()
                    .filter(|r| matches!(r.role, Role::Beacon(_)))
                    .count(),
                redeployments: w.redeployments,
            };
        }
    }
}

/// The top speed: the flight computer's largest force against drag, k v^2 = F_max (m/s).
/// The centre of the cell holding `p`.
fn cell_centre_of(p: Vec2) -> Vec2 {
    let (x, y) = GridMap::cell_centre(cell_of(p.x) as usize, cell_of(p.y) as usize);
    Vec2::new(x, y)
}

impl<'a> IdealWorld<'a> {
    fn new(cfg: &'a TrialConfig) -> Self {
        let m = &cfg.model;
        let Vec2 { x: bx, y: by } = cfg.map.base_point();
        let perch = beacon_altitude(m, cfg.beacon_mode);
        let mut robots: Vec<Robot> = (0..=cfg.robots)
            .map(|_| Robot {
                role: Role::Waiting,
                pos: Vec3::new(bx, by, m.flight.altitude_m),
                rays: [0.0; 8],
                flown_s: 0.0,
            })
            .collect();
        robots[0].role = Role::Beacon(BeaconMemory::new(true, 1));
        robots[0].pos.z = perch;
        let mut msgs = vec![Message::EXPLORER; robots.len()];
        msgs[0] = Message {
            beacon: true,
            fwd: 1,
            ..Message::default()
        };
        let mut coverage = Coverage::new(&cfg.map, m.coverage.raster_m);
        coverage.see_disc(&cfg.map, Vec2::new(bx, by), m.coverage.camera_radius_m);
        let mut w = IdealWorld {
            map: &cfg.map,
            m,
            top_speed: crate::physics::top_speed(m),
            sensors: SensorParams::from_model(m),
            beacon: BeaconParams::from_model(m, cfg.ilp_s),
            explorer: ExplorerParams::from_model(m),
            robots,
            msgs,
            coverage,
            ilp_s: cfg.ilp_s,
            perch,
            los: HashMap::new(),
            ray_dirs: ray_dirs(),
            redeployments: 0,
        };
        w.robots[0].rays = w.exact_rays(Vec2::new(bx, by));
        w
    }

    fn exact_rays(&self, at: Vec2) -> [f64; 8] {
        let range = self.sensors.ir_range_m;
        self.ray_dirs.map(|d| self.map.ray(at, d, range))
    }

    fn is_beacon(&self, i: usize) -> bool {
        matches!(self.robots[i].role, Role::Beacon(_))
    }

    /// Whether robot `i` is in the air as an explorer (flying or descending to fly).
    fn is_explorer(&self, i: usize) -> bool {
        matches!(self.robots[i].role, Role::Explorer(_) | Role::Detaching(_))
    }

    /// Exact line of sight, cached between beacons (they sit on cell centres).
    fn sees(&mut self, i: usize, j: usize) -> bool {
        let (a, b) = (self.robots[i].pos.xy(), self.robots[j].pos.xy());
        if !(self.is_beacon(i) && self.is_beacon(j)) {
            return self.map.line_of_sight(a, b);
        }
        let key = (cell_of(a.x), cell_of(a.y), cell_of(b.x), cell_of(b.y));
        let map = self.map;
        *self
            .los
            .entry(key)
            .or_insert_with(|| map.line_of_sight(a, b))
    }

    /// What robot `i` hears, exactly: beacons always; explorers only if `i` is a
    /// beacon (explorers here neither see nor avoid one another).
    fn hear(&mut self, i: usize) -> Vec<Heard> {
        let listener_is_beacon = self.is_beacon(i);
        let mut heard = Vec::new();
        for j in 0..self.robots.len() {
            let audible = self.is_beacon(j) || (listener_is_beacon && self.is_explorer(j));
            if j == i || !audible {
                continue;
            }
            let d = self.robots[j].pos - self.robots[i].pos;
            if d.norm() <= self.sensors.radio_range_m && self.sees(i, j) {
                heard.push(Heard {
                    source: j as u32,
                    rel: d.xy(),
                    dz: d.z,
                    msg: self.msgs[j],
                });
            }
        }
        heard
    }

    /// One control tick at time `t`: launches, then every robot's controller.
    /// Returns (a beacon wants to detach, some message changed).
    fn tick(&mut self, t: f64) -> (bool, bool) {
        let over = self.msgs[0].says_land_here();
        for i in 1..self.robots.len() {
            if matches!(self.robots[i].role, Role::Waiting)
                && !over
                && t + 1e-9 >= i as f64 * self.ilp_s
            {
                self.robots[i].role = Role::Explorer(ExplorerMemory::default());
            }
        }
        let mut next = self.msgs.clone();
        let mut wants_detach = false;
        for (i, msg) in next.iter_mut().enumerate() {
            *msg = if self.is_beacon(i) {
                let (m, wants) = self.beacon_tick(i);
                wants_detach |= wants;
                m
            } else if let Role::Detaching(left) = self.robots[i].role {
                self.descend(i, left);
                Message::EXPLORER
            } else if self.is_explorer(i) {
                self.explorer_tick(i)
            } else {
                Message::EXPLORER
            };
        }
        let changed = next != self.msgs;
        self.msgs = next;
        (wants_detach, changed)
    }

    fn beacon_tick(&mut self, i: usize) -> (Message, bool) {
        let heard = self.hear(i);
        let robot = &mut self.robots[i];
        let Role::Beacon(mem) = &mut robot.role else {
            return (Message::EXPLORER, false);
        };
        let obs = BeaconObs {
            dist: &robot.rays,
            scan: &robot.rays,
            heard: &heard,
            dt: self.m.sim.control_dt_s,
            attached: true,
        };
        let out = beacon::step(mem, &obs, &self.beacon);
        if out.detach && i != 0 {
            robot.role = Role::Detaching(DESCENT_S);
            robot.pos.z = self.m.flight.altitude_m;
            self.redeployments += 1;
            return (Message::EXPLORER, out.pending);
        }
        (out.msg, out.pending)
    }

    fn explorer_tick(&mut self, i: usize) -> Message {
        let heard = self.hear(i);
        let at = self.robots[i].pos.xy();
        let dist = self.exact_rays(at);
        let dt = self.m.sim.control_dt_s;
        let robot = &mut self.robots[i];
        let Role::Explorer(mem) = &mut robot.role else {
            return Message::EXPLORER;
        };
        robot.flown_s += dt; // the battery gauge
        let obs = ExplorerObs {
            dist: &dist,
            ray_dirs: &self.ray_dirs,
            heard: &heard,
            dt,
            flown_s: robot.flown_s,
            source: i as u32,
        };
        match explorer::step(mem, &obs, &self.explorer) {
            ExplorerAction::Fly { t, goal_m } => {
                self.fly(i, t);
                Message::explorer(goal_m)
            }
            ExplorerAction::Attach { fwd, .. } => self.attach(i, fwd),
            ExplorerAction::Land | ExplorerAction::LandSpent => {
                self.robots[i].role = Role::Landed;
                Message::EXPLORER
            }
        }
    }

    /// One tick of a detached beacon's descent; then it flies as an explorer.
    fn descend(&mut self, i: usize, left: f64) {
        let robot = &mut self.robots[i];
        let left = left - self.m.sim.control_dt_s;
        robot.role = if left > 1e-9 {
            Role::Detaching(left)
        } else {
            Role::Explorer(ExplorerMemory::default())
        };
    }

    /// Kinematic flight: the velocity the flight computer settles at for T, capped
    /// at the top speed; a wall cell stops the move along that axis.
    fn fly(&mut self, i: usize, t: Vec2) {
        let f = &self.m.flight;
        let v = (t * (f.kp_xy / f.kd_xy)).clamp_norm(self.top_speed);
        let dt = self.m.sim.control_dt_s;
        let p = &mut self.robots[i].pos;
        let nx = p.x + v.x * dt;
        if !self.map.is_wall_at(nx, p.y) {
            p.x = nx;
        }
        let ny = p.y + v.y * dt;
        if !self.map.is_wall_at(p.x, ny) {
            p.y = ny;
        }
    }

    /// The explorer hangs its beacon on its cell's centre, unless a beacon is there.
    fn attach(&mut self, i: usize, fwd: u8) -> Message {
        let centre = cell_centre_of(self.robots[i].pos.xy());
        let taken = (0..self.robots.len())
            .any(|j| self.is_beacon(j) && cell_centre_of(self.robots[j].pos.xy()) == centre);
        if taken {
            return Message::EXPLORER;
        }
        let rays = self.exact_rays(centre);
        let robot = &mut self.robots[i];
        robot.pos = Vec3::new(centre.x, centre.y, self.perch);
        robot.rays = rays;
        let mem = BeaconMemory::new(false, fwd);
        let msg = mem.message();
        robot.role = Role::Beacon(mem);
        self.coverage
            .see_disc(self.map, centre, self.m.coverage.camera_radius_m);
        msg
    }

    fn end_reason(
        &self,
        cfg: &TrialConfig,
        t: f64,
        wants_detach: bool,
        quiet_s: f64,
    ) -> Option<EndReason> {
        if self.coverage.complete() && cfg.stop_at_complete {
            return Some(EndReason::Complete);
        }
        let over = self.msgs[0].says_land_here();
        let busy = self.robots.iter().any(|r| match r.role {
            Role::Explorer(_) | Role::Detaching(_) => true,
            Role::Waiting => !over,
            _ => false,
        });
        if !busy && !wants_detach && quiet_s + 1e-9 >= self.m.sim.finish_settle_s {
            return Some(EndReason::Finished);
        }
        (t >= cfg.time_cap_s - 1e-9).then_some(EndReason::TimeCap)
    }
}
