//! The controllers' step: what each robot hears and senses goes to its
//! algorithm, and its answer changes its target, its message or its life.

use super::robot::Mind;
use super::{Life, Trial};
use crate::control::{Algorithm, BeaconObs, Explore, ExplorerObs, Message};

impl<A: Algorithm> Trial<A> {
    /// A beacon relays; while it climbs, it also holds its place.
    pub(super) fn beacon_step(&mut self, i: usize) -> Message {
        let attached = self.swarm.life[i] == Life::Beacon;
        let heard = self.radio.hear(
            i,
            attached,
            &self.scene,
            &self.swarm.bodies,
            &self.msgs,
            &self.d.sensors,
            &mut self.rng,
        );
        let dt = self.m.sim.control_dt_s;
        let Mind::Beacon(mem) = &mut self.swarm.minds[i] else {
            return Message::EXPLORER;
        };
        let out = self.alg.relay(
            mem,
            &BeaconObs {
                dist: &self.swarm.rays[i],
                heard,
                dt,
            },
        );
        self.wants_detach |= out.pending;
        self.counts.frontiers_given_up += u64::from(out.gave_up);
        if !attached {
            let at = self.swarm.bodies[i].pos.xy();
            let dist = self
                .scene
                .read_walls(at, &self.ray_dirs, 1, &self.d.sensors, &mut self.rng);
            let obs = ExplorerObs {
                dist: &dist,
                ray_dirs: &self.ray_dirs,
                heard,
                dt,
                flown_s: self.swarm.flown[i],
            };
            self.swarm.targets[i] = self.alg.climb(mem, &obs);
        } else if out.detach {
            self.counts.redeployments += 1;
            self.swarm.detach(i, self.alg.explorer(), self.t);
            return Message::EXPLORER;
        }
        out.msg
    }

    pub(super) fn explorer_step(&mut self, i: usize) -> Message {
        let heard = self.radio.hear(
            i,
            false,
            &self.scene,
            &self.swarm.bodies,
            &self.msgs,
            &self.d.sensors,
            &mut self.rng,
        );
        let at = self.swarm.bodies[i].pos.xy();
        let dist = self
            .scene
            .read_walls(at, &self.ray_dirs, 1, &self.d.sensors, &mut self.rng);
        let dt = self.m.sim.control_dt_s;
        self.swarm.flown[i] += dt; // the battery gauge counts this step's flight
        let Mind::Explorer(mem) = &mut self.swarm.minds[i] else {
            return Message::EXPLORER;
        };
        let obs = ExplorerObs {
            dist: &dist,
            ray_dirs: &self.ray_dirs,
            heard,
            dt,
            flown_s: self.swarm.flown[i],
        };
        match self.alg.explore(mem, &obs) {
            Explore::Fly { t, msg } => {
                self.swarm.targets[i] = t;
                msg
            }
            Explore::Attach(beacon) => {
                let msg = self.alg.message(&beacon);
                self.swarm.rays[i] = dist;
                self.swarm.attach(i, beacon, self.t);
                msg
            }
            Explore::Land { spent } => {
                self.counts.spent_landings += u64::from(spent);
                self.swarm.land(i, self.t);
                Message::EXPLORER
            }
        }
    }
}
