//! Where a trial's time goes: each control tick is booked to one phase of the
//! search, and so are the seconds every attached beacon (the base left out, as in
//! the energy) spends in it. The time parts sum to `sim_time_s`; the beacons' parts
//! sum to the beacon energy over the beacon power (a test checks both).

use serde::Serialize;

/// Seconds by phase of the search, of the trial or summed over its beacons.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct TimeParts {
    /// Robots still wait below the base to take off (the launch schedule runs).
    pub launching: f64,
    /// Every robot has launched and a redeploying beacon waits out its wait before
    /// detaching (or for an explorer near it to leave); robots may be in the air.
    pub redeploy_wait: f64,
    /// Every robot has launched, no beacon waits to detach, and some robot is in the air.
    pub searching: f64,
    /// Nothing is in the air and no beacon wants to detach; a frontier waits, within
    /// its patience, for an explorer (beacon rule 13).
    pub patience: f64,
    /// Nothing can change any more; the trial waits for the messages to settle.
    pub settle: f64,
}

/// The phase of the search a tick belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    Launching,
    Searching,
    RedeployWait,
    Patience,
    Settle,
}

impl Phase {
    /// The phase of a tick, by priority: a launch still due, a beacon waiting to
    /// detach, a robot in the air, a frontier's patience, else the settling. A wait
    /// comes before flight because it is the time the inter-launch period adds after
    /// the launches: a redeploying chain's beacons leave one period apart.
    pub fn of(launching: bool, detach_wait: bool, airborne: bool, pending: bool) -> Phase {
        match () {
            _ if launching => Phase::Launching,
            _ if detach_wait => Phase::RedeployWait,
            _ if airborne => Phase::Searching,
            _ if pending => Phase::Patience,
            _ => Phase::Settle,
        }
    }
}

impl TimeParts {
    /// The sum of the parts (s).
    pub fn total(&self) -> f64 {
        self.launching + self.redeploy_wait + self.searching + self.patience + self.settle
    }

    fn from_ticks(ticks: &[u64; 5], dt: f64) -> TimeParts {
        let s = |p: Phase| ticks[p as usize] as f64 * dt;
        TimeParts {
            launching: s(Phase::Launching),
            redeploy_wait: s(Phase::RedeployWait),
            searching: s(Phase::Searching),
            patience: s(Phase::Patience),
            settle: s(Phase::Settle),
        }
    }
}

/// The trial's ticks and its beacons' ticks, by phase (counted, so that the seconds
/// they give are exact multiples of the tick).
#[derive(Clone, Copy, Debug, Default)]
pub struct Timeline {
    ticks: [u64; 5],
    beacon_ticks: [u64; 5],
}

impl Timeline {
    /// Books one tick in `phase`, with `beacons` beacons attached.
    pub fn book(&mut self, phase: Phase, beacons: usize) {
        self.ticks[phase as usize] += 1;
        self.beacon_ticks[phase as usize] += beacons as u64;
    }

    /// The trial's time by phase, ticks of `dt` seconds.
    pub fn time(&self, dt: f64) -> TimeParts {
        TimeParts::from_ticks(&self.ticks, dt)
    }

    /// The beacons' seconds by phase, ticks of `dt` seconds.
    pub fn beacons(&self, dt: f64) -> TimeParts {
        TimeParts::from_ticks(&self.beacon_ticks, dt)
    }
}
