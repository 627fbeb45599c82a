//! The robots' life as one state machine: every change of a robot's phase goes
//! through a method here, which keeps its phase, its controller's memory, its
//! body's motion and its energy state in step.
//!
//! waiting -> taking off -> flying -> attaching -> beacon -> detaching -> flying ...
//! and flying -> landing -> landed; any robot but the base -> failed (faults.rs).
//! Per-robot state is kept as arrays (the physics
//! substeps read only the compact phase and target arrays).

use crate::control::{Activity, Algorithm};
use crate::energy::{BeaconMode, EnergyLedger, EnergyState, PowerParams};
use crate::geom::{Vec2, Vec3};
use crate::physics::{Body, Motion};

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
    /// Stopped for good (a fault): off the radio, on the floor where it fell.
    Failed,
}

impl Life {
    /// In the air (motors on).
    pub fn airborne(self) -> bool {
        matches!(
            self,
            Life::TakingOff | Life::Flying | Life::Attaching | Life::Detaching | Life::Landing
        )
    }

    /// On the radio: every robot but those on the ground.
    pub fn heard(self) -> bool {
        !matches!(self, Life::Waiting | Life::Landed | Life::Failed)
    }

    fn energy_state(self) -> EnergyState {
        match self {
            Life::Waiting | Life::Landed => EnergyState::Ground,
            Life::Beacon => EnergyState::Beacon,
            Life::Failed => EnergyState::Off,
            _ => EnergyState::Flight,
        }
    }
}

/// A robot's controller memory: none on the ground, an explorer's or a beacon's.
// A beacon's memory (a few hundred bytes) inline costs less than an allocation
// at every attach and detach.
#[allow(clippy::large_enum_variant)]
pub enum Mind<E, B> {
    Idle,
    Explorer(E),
    Beacon(B),
}

/// Every robot's state but its messages, index 0 the base beacon.
pub struct Swarm<A: Algorithm> {
    pub bodies: Vec<Body>,
    pub life: Vec<Life>,
    pub minds: Vec<Mind<A::Explorer, A::Beacon>>,
    /// The translation vector each robot's flight computer is asked to follow.
    pub targets: Vec<Vec2>,
    /// Each robot's infrared readings: this tick's for a flier, the averaged ones of a beacon.
    pub rays: Vec<[f64; 8]>,
    /// Each beacon's scanner readings where it hangs (empty unless its algorithm asks
    /// for a scanner: `Algorithm::scan_rays`).
    pub scan: Vec<Vec<f64>>,
    /// Seconds of flight each robot's battery has given (carried across sorties).
    pub flown: Vec<f64>,
    /// This control step's altimeter error of each airborne robot (m).
    pub altimeter_noise: Vec<f64>,
    /// This control step's noise force on each free body (`body.noise_kind = "force"`; N).
    pub noise_force: Vec<Vec2>,
    /// Whether each robot has attached or landed at some time (the base has).
    pub settled_once: Vec<bool>,
    /// Whether each robot has detached at some time: its flights since are redeployments.
    pub redeployed: Vec<bool>,
    /// What each explorer's controller said it did in its last step.
    pub activity: Vec<Activity>,
    /// Seconds each climbing robot has held at its perch (its attachment gripping).
    pub gripping: Vec<f64>,
    /// Each robot's battery capacity relative to the nominal one (faults.battery_spread).
    pub capacity: Vec<f64>,
    pub energy: EnergyLedger,
}

impl<A: Algorithm> Swarm<A> {
    /// `n` robots waiting at `ground` below the base, robot 0 the base beacon at `perch`.
    pub fn new(
        base: A::Beacon,
        n: usize,
        ground: Vec3,
        perch: f64,
        power: PowerParams,
        mode: BeaconMode,
    ) -> Self {
        let mut bodies = vec![
            Body {
                pos: ground,
                vel: Vec3::default(),
                motion: Motion::Off
            };
            n
        ];
        bodies[0].pos.z = perch;
        bodies[0].motion = Motion::Fixed;
        let mut life = vec![Life::Waiting; n];
        life[0] = Life::Beacon;
        let mut minds: Vec<_> = (0..n).map(|_| Mind::Idle).collect();
        minds[0] = Mind::Beacon(base);
        let initial = life.iter().map(|l| l.energy_state()).collect();
        Swarm {
            bodies,
            life,
            minds,
            targets: vec![Vec2::default(); n],
            rays: vec![[0.0; 8]; n],
            scan: vec![Vec::new(); n],
            flown: vec![0.0; n],
            altimeter_noise: vec![0.0; n],
            noise_force: vec![Vec2::default(); n],
            settled_once: (0..n).map(|i| i == 0).collect(),
            redeployed: vec![false; n],
            activity: vec![Activity::Travel; n],
            gripping: vec![0.0; n],
            capacity: vec![1.0; n],
            energy: EnergyLedger::new(power, mode, initial),
        }
    }

    /// How many robots there are, the base included.
    pub fn len(&self) -> usize {
        self.life.len()
    }

    fn set_life(&mut self, i: usize, life: Life, t: f64) {
        self.life[i] = life;
        self.energy.set(i, life.energy_state(), t);
    }

    /// A waiting robot takes off as a new explorer.
    pub fn take_off(&mut self, i: usize, mind: A::Explorer, t: f64) {
        self.bodies[i].motion = Motion::Free;
        self.minds[i] = Mind::Explorer(mind);
        self.activity[i] = Activity::Travel;
        self.set_life(i, Life::TakingOff, t);
    }

    /// A robot taking off or descending has reached flight altitude (no energy change).
    pub fn reach_flight_altitude(&mut self, i: usize) {
        self.life[i] = Life::Flying;
    }

    /// An explorer becomes beacon `mind` and climbs to its place.
    pub fn attach(&mut self, i: usize, mind: A::Beacon, t: f64) {
        self.minds[i] = Mind::Beacon(mind);
        self.gripping[i] = 0.0;
        self.set_life(i, Life::Attaching, t);
    }

    /// A climbing beacon has reached its altitude: it hangs there, fixed.
    pub fn settle(&mut self, i: usize, t: f64) {
        self.bodies[i].motion = Motion::Fixed;
        self.bodies[i].vel = Vec3::default();
        self.settled_once[i] = true;
        self.set_life(i, Life::Beacon, t);
    }

    /// A beacon detaches and descends to fly again as explorer `mind`.
    pub fn detach(&mut self, i: usize, mind: A::Explorer, t: f64) {
        self.bodies[i].motion = Motion::Free;
        self.minds[i] = Mind::Explorer(mind);
        self.redeployed[i] = true;
        self.activity[i] = Activity::Travel;
        self.set_life(i, Life::Detaching, t);
    }

    /// An explorer lands where it is.
    pub fn land(&mut self, i: usize, t: f64) {
        self.set_life(i, Life::Landing, t);
    }

    /// A landing robot has touched the floor: it stays there, inert.
    pub fn touch_down(&mut self, i: usize, t: f64) {
        self.bodies[i].motion = Motion::Off;
        self.settled_once[i] = true;
        self.set_life(i, Life::Landed, t);
    }

    /// Robot `i` fails: it stops sensing, sending and acting, and falls to `floor`.
    pub fn fail(&mut self, i: usize, floor: f64, t: f64) {
        let body = &mut self.bodies[i];
        body.motion = Motion::Off;
        body.vel = Vec3::default();
        body.pos.z = floor;
        self.minds[i] = Mind::Idle;
        self.targets[i] = Vec2::default();
        // Done with, as a landed robot is (the one-at-a-time launch waits for no more).
        self.settled_once[i] = true;
        self.set_life(i, Life::Failed, t);
    }

    /// Robot `i`'s battery gauge: seconds of flight so far, in nominal-battery seconds.
    pub fn gauge(&self, i: usize) -> f64 {
        self.flown[i] / self.capacity[i]
    }

    /// How many robots are in phase `life`.
    pub fn count(&self, life: Life) -> usize {
        self.life.iter().filter(|l| **l == life).count()
    }
}
