//! The batched plug-in boundary (issue 24): a controller pair that decides for every
//! robot of one role at once. Each control tick the trial (`trial/batch.rs`) hands
//! it what every flying explorer sensed, then what every beacon sensed, as flat
//! arrays in robot order ([`Batch`]), and takes back one decision per robot. What a
//! robot's entry holds is what [`ExplorerObs`] / [`BeaconObs`] hold for it, plus its
//! own memory slot: `width` numbers the controller keeps from one tick to the next
//! (the only state a robot carries; the controller sees no other robot's slot).
//!
//! The Python controllers (`docs/controllers.md`) cross the boundary here; so does
//! [`PerRobot`], which runs a per-robot [`Algorithm`] through it (the paper's pair as
//! `stirling2010_batched`, the reference a batched port is checked against).

use super::Relay;
use super::{Activity, Algorithm, BeaconObs, BeaconReport, Explore, ExplorerObs, Heard, Message};
use crate::geom::Vec2;
use crate::params::ModelParams;
use crate::sensing::ray_dirs;

/// The widest memory slot a batched controller may ask for (numbers per robot).
pub const MAX_WIDTH: usize = 4096;

/// What every robot of one role sensed at one control tick, in robot order.
#[derive(Clone, Debug, Default)]
pub struct Batch {
    /// The control tick (0 the first).
    pub tick: u64,
    /// Control period (s).
    pub dt: f64,
    /// Numbers in each robot's memory slot.
    pub width: usize,
    /// Each robot's radio source address.
    pub source: Vec<u32>,
    /// Infrared readings N, NE, E, SE, S, SW, W, NW (m): an explorer's this tick; an
    /// attached beacon's averaged ones; a climbing beacon's this tick (walls only).
    pub ir: Vec<[f64; 8]>,
    /// The battery gauge: seconds of flight so far, all sorties.
    pub flown_s: Vec<f64>,
    /// A beacon attached to the ceiling (false while it climbs; false for explorers).
    pub attached: Vec<bool>,
    /// Every robot heard, robot after robot: robot k heard `heard[at[k]..at[k + 1]]`.
    pub heard: Vec<Heard>,
    pub at: Vec<usize>,
    /// The memory slots, robot after robot (`width` numbers each).
    pub memory: Vec<f64>,
}

impl Batch {
    /// An empty batch for tick `tick`.
    pub fn reset(&mut self, tick: u64, dt: f64, width: usize) {
        self.tick = tick;
        self.dt = dt;
        self.width = width;
        self.source.clear();
        self.ir.clear();
        self.flown_s.clear();
        self.attached.clear();
        self.heard.clear();
        self.at.clear();
        self.at.push(0);
        self.memory.clear();
    }

    /// Adds one robot's senses and memory slot.
    pub fn push(
        &mut self,
        source: u32,
        ir: [f64; 8],
        flown_s: f64,
        attached: bool,
        heard: &[Heard],
        memory: &[f64],
    ) {
        self.source.push(source);
        self.ir.push(ir);
        self.flown_s.push(flown_s);
        self.attached.push(attached);
        self.heard.extend_from_slice(heard);
        self.at.push(self.heard.len());
        self.memory.extend_from_slice(memory);
    }

    /// How many robots the batch holds.
    pub fn len(&self) -> usize {
        self.source.len()
    }

    /// Whether the batch holds no robot.
    pub fn is_empty(&self) -> bool {
        self.source.is_empty()
    }

    /// What robot `k` of the batch heard.
    pub fn heard_by(&self, k: usize) -> &[Heard] {
        &self.heard[self.at[k]..self.at[k + 1]]
    }

    /// The most robots any robot of the batch heard.
    pub fn most_heard(&self) -> usize {
        self.at.windows(2).map(|w| w[1] - w[0]).max().unwrap_or(0)
    }
}

/// What an explorer does next.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Act {
    /// Fly by the translation vector T.
    Fly,
    /// Climb to the beacon altitude and become a beacon (its memory slot goes with it).
    Attach,
    /// Land where it is.
    Land,
    /// Land where it is: the battery is spent.
    LandSpent,
}

/// One explorer's decision.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExplorerOut {
    /// Translation vector T (m), for `Act::Fly`.
    pub t: Vec2,
    pub act: Act,
    /// The message to broadcast (on `Attach`: the new beacon's first message).
    pub msg: Message,
    /// What it is doing (the flight-time breakdown only).
    pub activity: Activity,
}

/// One beacon's decision.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BeaconOut {
    /// Message, detach and the trial's bookkeeping flags (`detach` is ignored while it climbs).
    pub relay: Relay,
    /// While it climbs: the translation that holds it on its place (m).
    pub climb: Vec2,
    /// What the results and the viewer show of it.
    pub report: BeaconReport,
}

/// A controller pair that decides for every robot of a role at once. `memory` comes
/// in as a copy of the batch's slots and goes out as the robots' new slots.
pub trait BatchController: Send {
    /// Numbers in each robot's memory slot (at most [`MAX_WIDTH`]).
    fn width(&self) -> usize;
    /// Fills the pre-deployed base beacon's slot (default: zeros, as every other robot's).
    fn base_memory(&mut self, _slot: &mut [f64]) -> Result<(), String> {
        Ok(())
    }
    /// One decision per flying explorer of `batch`, in its order.
    fn explore(
        &mut self,
        batch: &Batch,
        out: &mut Vec<ExplorerOut>,
        memory: &mut [f64],
    ) -> Result<(), String>;
    /// One decision per beacon of `batch` (also those still climbing), in its order.
    fn relay(
        &mut self,
        batch: &Batch,
        out: &mut Vec<BeaconOut>,
        memory: &mut [f64],
    ) -> Result<(), String>;
}

/// A robot's memory as a per-robot algorithm keeps it.
enum Held<E, B> {
    None,
    Explorer(E),
    Beacon(B),
}

/// A per-robot [`Algorithm`] through the batched boundary: it keeps each robot's
/// memory by radio source itself (its slots are empty) and decides robot by robot.
pub struct PerRobot<A: Algorithm> {
    alg: A,
    held: Vec<Held<A::Explorer, A::Beacon>>,
    ray_dirs: [Vec2; 8],
}

impl<A: Algorithm> PerRobot<A> {
    /// The algorithm configured from `m` (as the trial shaped it) and the ILP.
    pub fn new(m: &ModelParams, ilp_s: f64) -> Self {
        PerRobot {
            alg: A::new(m, ilp_s),
            held: Vec::new(),
            ray_dirs: ray_dirs(),
        }
    }

    fn take(&mut self, source: u32) -> Held<A::Explorer, A::Beacon> {
        let i = source as usize;
        if self.held.len() <= i {
            self.held.resize_with(i + 1, || Held::None);
        }
        std::mem::replace(&mut self.held[i], Held::None)
    }

    fn obs<'a>(&'a self, b: &'a Batch, k: usize) -> ExplorerObs<'a> {
        ExplorerObs {
            dist: &b.ir[k],
            ray_dirs: &self.ray_dirs,
            heard: b.heard_by(k),
            dt: b.dt,
            flown_s: b.flown_s[k],
            source: b.source[k],
        }
    }

    fn explore_one(&mut self, b: &Batch, k: usize) -> ExplorerOut {
        let mut mem = match self.take(b.source[k]) {
            Held::Explorer(e) => e,
            _ => self.alg.explorer(),
        };
        let action = self.alg.explore(&mut mem, &self.obs(b, k));
        let activity = self.alg.activity(&mem);
        let (t, act, msg, held) = match action {
            Explore::Fly { t, msg } => (t, Act::Fly, msg, Held::Explorer(mem)),
            Explore::Attach(beacon) => {
                let msg = self.alg.message(&beacon);
                (Vec2::default(), Act::Attach, msg, Held::Beacon(beacon))
            }
            Explore::Land { spent } => {
                let act = if spent { Act::LandSpent } else { Act::Land };
                (Vec2::default(), act, Message::EXPLORER, Held::None)
            }
        };
        self.held[b.source[k] as usize] = held;
        ExplorerOut {
            t,
            act,
            msg,
            activity,
        }
    }

    fn relay_one(&mut self, b: &Batch, k: usize) -> BeaconOut {
        let mut mem = match self.take(b.source[k]) {
            Held::Beacon(m) => m,
            _ => self.alg.base(), // only the base hangs with no memory of an explorer's
        };
        // The batched protocol carries the eight infrared rays only: no scanner.
        let obs = BeaconObs {
            dist: &b.ir[k],
            scan: &b.ir[k],
            heard: b.heard_by(k),
            dt: b.dt,
            attached: b.attached[k],
        };
        let relay = self.alg.relay(&mut mem, &obs);
        let climb = if b.attached[k] {
            Vec2::default()
        } else {
            let obs = self.obs(b, k);
            // `climb` reads only the observation; the memory is this robot's own.
            let alg = &self.alg;
            alg.climb(&mut mem, &obs)
        };
        let report = self.alg.report(&mem);
        let detaching = b.attached[k] && relay.detach;
        self.held[b.source[k] as usize] = if detaching {
            Held::Explorer(self.alg.explorer())
        } else {
            Held::Beacon(mem)
        };
        BeaconOut {
            relay,
            climb,
            report,
        }
    }
}

impl<A: Algorithm> BatchController for PerRobot<A> {
    fn width(&self) -> usize {
        0
    }

    fn explore(
        &mut self,
        b: &Batch,
        out: &mut Vec<ExplorerOut>,
        _: &mut [f64],
    ) -> Result<(), String> {
        out.clear();
        for k in 0..b.len() {
            let o = self.explore_one(b, k);
            out.push(o);
        }
        Ok(())
    }

    fn relay(&mut self, b: &Batch, out: &mut Vec<BeaconOut>, _: &mut [f64]) -> Result<(), String> {
        out.clear();
        for k in 0..b.len() {
            let o = self.relay_one(b, k);
            out.push(o);
        }
        Ok(())
    }
}

impl<C: BatchController + ?Sized> BatchController for &mut C {
    fn width(&self) -> usize {
        (**self).width()
    }

    fn base_memory(&mut self, slot: &mut [f64]) -> Result<(), String> {
        (**self).base_memory(slot)
    }

    fn explore(
        &mut self,
        b: &Batch,
        out: &mut Vec<ExplorerOut>,
        m: &mut [f64],
    ) -> Result<(), String> {
        (**self).explore(b, out, m)
    }

    fn relay(&mut self, b: &Batch, out: &mut Vec<BeaconOut>, m: &mut [f64]) -> Result<(), String> {
        (**self).relay(b, out, m)
    }
}
