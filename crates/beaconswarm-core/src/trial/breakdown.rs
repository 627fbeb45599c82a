//! Where the flight time goes: each control tick, every airborne robot's tick is
//! booked to one part by its phase and, while it flies as an explorer, by what its
//! controller says it is doing. The parts sum to `flight_time_s` (a test checks).

use super::robot::{Life, Swarm};
use crate::control::{Activity, Algorithm};
use serde::Serialize;

/// Flight time by part (s), of one robot or summed over the swarm.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct FlightParts {
    /// Taking off to flight altitude.
    pub take_off: f64,
    /// Flying towards a place, before the robot's first attachment.
    pub travel: f64,
    /// Near a place but not attaching: held off by robots, or the place taken.
    pub hold: f64,
    /// Hearing no beacon.
    pub lost: f64,
    /// Climbing to attach.
    pub attach: f64,
    /// Descending after a detach and flying again (redeployment flights).
    pub redeploy: f64,
    /// Landing.
    pub landing: f64,
}

impl FlightParts {
    /// The sum of the parts (s).
    pub fn total(&self) -> f64 {
        self.take_off
            + self.travel
            + self.hold
            + self.lost
            + self.attach
            + self.redeploy
            + self.landing
    }

    fn add(&mut self, o: &FlightParts) {
        self.take_off += o.take_off;
        self.travel += o.travel;
        self.hold += o.hold;
        self.lost += o.lost;
        self.attach += o.attach;
        self.redeploy += o.redeploy;
        self.landing += o.landing;
    }

    /// The part a robot's tick belongs to.
    fn part(&mut self, life: Life, activity: Activity, redeployed: bool) -> Option<&mut f64> {
        Some(match (life, activity) {
            (Life::TakingOff, _) => &mut self.take_off,
            (Life::Attaching, _) => &mut self.attach,
            (Life::Landing, _) => &mut self.landing,
            (Life::Detaching, _) => &mut self.redeploy,
            (Life::Flying, Activity::Lost) => &mut self.lost,
            (Life::Flying, Activity::Hold) => &mut self.hold,
            (Life::Flying, Activity::Travel) if redeployed => &mut self.redeploy,
            (Life::Flying, Activity::Travel) => &mut self.travel,
            _ => return None,
        })
    }
}

/// The breakdown of every robot's flight.
pub struct Breakdown {
    pub per_robot: Vec<FlightParts>,
}

impl Breakdown {
    /// An empty breakdown of `n` robots.
    pub fn new(n: usize) -> Self {
        Breakdown {
            per_robot: vec![FlightParts::default(); n],
        }
    }

    /// Books one tick of `dt` seconds to every airborne robot.
    pub fn book<A: Algorithm>(&mut self, swarm: &Swarm<A>, dt: f64) {
        for (i, parts) in self.per_robot.iter_mut().enumerate() {
            let life = swarm.life[i];
            if !life.airborne() {
                continue;
            }
            if let Some(part) = parts.part(life, swarm.activity[i], swarm.redeployed[i]) {
                *part += dt;
            }
        }
    }

    /// The swarm's total, the base (never airborne) included as zero.
    pub fn total(&self) -> FlightParts {
        let mut sum = FlightParts::default();
        for p in &self.per_robot {
            sum.add(p);
        }
        sum
    }
}
