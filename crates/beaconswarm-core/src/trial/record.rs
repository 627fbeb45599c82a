//! What a trial reports: replay frames as it runs, its metrics at the end.

use super::robot::{Life, Mind};
use super::{BeaconState, EndReason, Trial, TrialResult};
use crate::control::Algorithm;
use crate::energy::{EnergyState, EnergyTotals};
use crate::replay::Frame;

/// A robot's state as the viewer draws it.
const GROUND: u8 = 0;
const EXPLORER: u8 = 1;
const BEACON: u8 = 2;
const REDEPLOYING: u8 = 3;
const FAILED: u8 = 4;

impl<A: Algorithm> Trial<A> {
    /// Records a replay frame if one is due.
    pub(super) fn record_frame(&mut self) {
        if !self.recorder.as_ref().is_some_and(|rec| rec.due(self.t)) {
            return;
        }
        let (energy, _) = self.swarm_energy();
        let mut frame = Frame::new(self.t, self.coverage.coverage.take_newly_seen());
        let s = &self.swarm;
        for i in 0..s.len() {
            let (state, dir, fwd, rev) = match (&s.minds[i], s.life[i]) {
                (Mind::Beacon(b), Life::Beacon) => {
                    let r = self.alg.report(b);
                    let state = if r.redeploying { REDEPLOYING } else { BEACON };
                    (state, r.dir.map_or(-1, |d| d as i8), r.fwd, r.rev)
                }
                (_, Life::Detaching) => (REDEPLOYING, -1, 0, 0),
                (_, Life::Failed) => (FAILED, -1, 0, 0),
                (_, l) if l.airborne() => (EXPLORER, -1, 0, 0),
                _ => (GROUND, -1, 0, 0),
            };
            frame.push_robot(s.bodies[i].pos, state, dir, fwd, rev);
        }
        frame.coverage = self.coverage.coverage.fraction();
        frame.collisions = self.counts.collisions;
        frame.energy_j = energy.total;
        frame.flying = s.life.iter().filter(|l| l.airborne()).count() as u32;
        if let Some(rec) = self.recorder.as_mut() {
            rec.push(frame);
        }
    }

    /// The trial's metrics, ended for `reason`.
    pub(super) fn finish(mut self, reason: EndReason) -> TrialResult {
        let (energy, flight_time) = self.swarm_energy();
        let launches = std::mem::take(&mut self.launches);
        let replay = self.recorder.take().map(|r| r.finish(&launches));
        let beacons = self.beacon_states();
        let cov = &self.coverage.coverage;
        let c = self.counts;
        TrialResult {
            coverage: cov.fraction(),
            complete: cov.complete(),
            coverage_cells: cov.cell_fraction(),
            complete_cells: cov.cells_complete(),
            coverage_time_s: self.t,
            end_reason: reason,
            time_parts_s: self.timeline.time(self.m.sim.control_dt_s),
            beacon_parts_s: self.timeline.beacons(self.m.sim.control_dt_s),
            flight_time_s: flight_time,
            flight_parts_s: self.breakdown.total(),
            robot_flight_parts_s: std::mem::take(&mut self.breakdown.per_robot),
            collisions: c.collisions,
            energy_j: energy,
            robots: self.robots,
            ilp_s: self.ilp_s,
            seed: self.seed,
            beacon_mode: self.mode,
            sim_time_s: self.t,
            redeployments: c.redeployments,
            beacons_final: self.swarm.count(Life::Beacon),
            landed: self.swarm.count(Life::Landed),
            spent_landings: c.spent_landings,
            frontiers_given_up: c.frontiers_given_up,
            faults: std::mem::take(&mut self.faults.report),
            wall_violations: c.wall_violations,
            ticks: c.ticks,
            robot_steps: c.robot_steps,
            core_version: concat!(
                env!("CARGO_PKG_VERSION"),
                "+",
                env!("BEACONSWARM_SOURCE_HASH")
            ),
            algorithm: std::mem::take(&mut self.algorithm),
            beacons,
            launches,
            replay,
        }
    }

    /// The attached beacons at the end, the base first.
    fn beacon_states(&self) -> Vec<BeaconState> {
        let s = &self.swarm;
        (0..s.len())
            .filter(|&i| s.life[i] == Life::Beacon)
            .filter_map(|i| match &s.minds[i] {
                Mind::Beacon(b) => {
                    let r = self.alg.report(b);
                    Some(BeaconState {
                        id: i,
                        x: s.bodies[i].pos.x,
                        y: s.bodies[i].pos.y,
                        fwd: r.fwd,
                        rev: r.rev,
                        dir: r.dir.unwrap_or(0),
                        redeploying: r.redeploying,
                        open_space: r.open_space,
                        links: r.links.map(|l| l.map_or(-1, i64::from)),
                        frontier_dirs: r.frontier_dirs,
                    })
                }
                _ => None,
            })
            .collect()
    }

    /// The swarm's energy and flight time so far. The base beacon is pre-deployed
    /// infrastructure, not one of the swarm's robots: its beacon energy is left out.
    pub(super) fn swarm_energy(&self) -> (EnergyTotals, f64) {
        let (mut energy, flight_time) = self.swarm.energy.totals_at(self.t);
        let base = self.m.energy.power(EnergyState::Beacon, self.mode) * self.t;
        energy.beacon -= base;
        energy.total -= base;
        (energy, flight_time)
    }
}
