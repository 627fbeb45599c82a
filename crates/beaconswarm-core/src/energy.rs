//! The paper's power model (Appendix C): motors 110 W while airborne; electronics
//! 0.5 W on the ground, 5 W as a beacon, 10 W flying. Energy is integrated per
//! robot over the intervals it spends in each state, so still robots cost nothing
//! per step.

use serde::{Deserialize, Serialize};

/// How beacons hold their place.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum BeaconMode {
    /// Attached to the ceiling, motors off (the paper's robots).
    #[default]
    Ceiling,
    /// Hovering in place, motors on (the paper's comparison).
    Hover,
    /// Landed on the floor, motors off.
    Land,
}

/// Power figures (W): the parameter tree's `energy` section.
pub use crate::params::Energy as PowerParams;

/// Where a robot's energy goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EnergyState {
    /// Waiting on the ground, or landed.
    Ground,
    /// Airborne as an explorer (take-off, flight, attaching, detaching, landing).
    Flight,
    /// A beacon (power depends on the beacon mode).
    Beacon,
    /// A failed robot: nothing draws power.
    Off,
}

impl PowerParams {
    /// Power drawn in `state` (W).
    pub fn power(&self, state: EnergyState, mode: BeaconMode) -> f64 {
        match state {
            EnergyState::Ground => self.ground_electronics_w,
            EnergyState::Off => 0.0,
            EnergyState::Flight => self.motors_w + self.flying_electronics_w,
            EnergyState::Beacon => match mode {
                BeaconMode::Hover => self.motors_w + self.beacon_electronics_w,
                _ => self.beacon_electronics_w,
            },
        }
    }
}

/// Energy totals (J) and flight time (s), summed over the swarm.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct EnergyTotals {
    pub flight: f64,
    pub beacon: f64,
    pub ground: f64,
    pub total: f64,
}

/// Per-robot energy intervals: closes an interval whenever a robot changes state.
#[derive(Clone, Debug)]
pub struct EnergyLedger {
    power: PowerParams,
    mode: BeaconMode,
    state: Vec<EnergyState>,
    since: Vec<f64>,
    closed: EnergyTotals,
    flight_time_s: f64,
}

impl EnergyLedger {
    /// A ledger for robots all starting in `initial` at time 0.
    pub fn new(power: PowerParams, mode: BeaconMode, initial: Vec<EnergyState>) -> Self {
        let n = initial.len();
        EnergyLedger {
            power,
            mode,
            state: initial,
            since: vec![0.0; n],
            closed: EnergyTotals::default(),
            flight_time_s: 0.0,
        }
    }

    fn add(
        totals: &mut EnergyTotals,
        flight_time: &mut f64,
        state: EnergyState,
        joules: f64,
        secs: f64,
    ) {
        match state {
            EnergyState::Ground => totals.ground += joules,
            EnergyState::Flight => {
                totals.flight += joules;
                *flight_time += secs;
            }
            EnergyState::Beacon => totals.beacon += joules,
            EnergyState::Off => {}
        }
        totals.total += joules;
    }

    /// Robot `i` enters `state` at time `t`.
    pub fn set(&mut self, i: usize, state: EnergyState, t: f64) {
        if self.state[i] == state {
            return;
        }
        let secs = t - self.since[i];
        let joules = self.power.power(self.state[i], self.mode) * secs;
        Self::add(
            &mut self.closed,
            &mut self.flight_time_s,
            self.state[i],
            joules,
            secs,
        );
        self.state[i] = state;
        self.since[i] = t;
    }

    /// Totals and flight time as of time `t` (open intervals included).
    pub fn totals_at(&self, t: f64) -> (EnergyTotals, f64) {
        let (mut totals, mut flight) = (self.closed, self.flight_time_s);
        for (s, since) in self.state.iter().zip(&self.since) {
            let secs = t - since;
            Self::add(
                &mut totals,
                &mut flight,
                *s,
                self.power.power(*s, self.mode) * secs,
                secs,
            );
        }
        (totals, flight)
    }
}
