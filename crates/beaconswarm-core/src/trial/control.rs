//! The controllers' step: what each robot hears and senses goes to its
//! algorithm, and its answer changes its target, its message or its life.

use super::robot::Mind;
use super::{Life, Trial};
use crate::control::{Algorithm, BeaconObs, Explore, ExplorerObs, Message};
use crate::params::RobotAvoidance;

impl<A: Algorithm> Trial<A> {
    /// Robot `i` listens: the radio holds what it heard until the next robot listens.
    pub(super) fn listen(&mut self, i: usize, attached: bool) {
        let (s, p) = (&self.swarm, &self.sensors);
        self.radio.hear(
            i,
            attached,
            &self.scene,
            &s.bodies,
            &self.msgs,
            p,
            &mut self.rng,
        );
    }

    /// A beacon relays; while it climbs, it also holds its place.
    pub(super) fn beacon_step(&mut self, i: usize) -> Message {
        let attached = self.swarm.life[i] == Life::Beacon;
        let flown_s = self.swarm.gauge(i);
        self.listen(i, attached);
        let dt = self.m.sim.control_dt_s;
        let Mind::Beacon(mem) = &mut self.swarm.minds[i] else {
            return Message::EXPLORER;
        };
        let heard = self.radio.heard();
        let dist = &self.swarm.rays[i];
        let scan = &self.swarm.scan[i];
        let obs = BeaconObs {
            dist,
            scan: if self.scan_dirs.is_empty() {
                dist
            } else {
                scan
            },
            heard,
            dt,
            attached,
        };
        super::step::keep_beacon(&mut self.observed, i, self.counts.ticks, &obs);
        let out = self.alg.relay(mem, &obs);
        if i == 0 {
            // The base beacon's own perception: the cue launch policies' input.
            let spot_m = self.m.launch.spot_m;
            self.cue = super::BaseCue::perceive(self.radio.heard(), &out.msg, spot_m);
        }
        self.wants_detach |= out.pending;
        self.detach_wait |= out.detach_wait;
        self.counts.frontiers_given_up += u64::from(out.gave_up);
        if let Some(source) = out.lost {
            self.faults.detected(source as usize, &self.swarm.life);
        }
        if !attached {
            let at = self.swarm.bodies[i].pos.xy();
            let p = &self.sensors;
            let dist = self
                .scene
                .read_walls(at, &self.ray_dirs, 1, p, &mut self.rng);
            let (ray_dirs, heard) = (&self.ray_dirs, self.radio.heard());
            let obs = ExplorerObs {
                dist: &dist,
                ray_dirs,
                heard,
                dt,
                flown_s,
                source: i as u32,
            };
            self.swarm.targets[i] = self.alg.climb(mem, &obs);
        } else if out.detach {
            self.counts.redeployments += 1;
            self.swarm.detach(i, self.alg.explorer(), self.t);
            return Message::EXPLORER;
        }
        out.msg
    }

    /// An explorer's infrared readings: walls, and robots' bodies if the sensors see them.
    pub(super) fn explorer_rays(&mut self, i: usize) -> [f64; 8] {
        if !self.m.sensing.sees_robots && self.m.explorer.avoid_robots != RobotAvoidance::Rays {
            return self.read_walls(i, 1);
        }
        let at = self.swarm.bodies[i].pos;
        let (reach, band) = (self.sensors.ir_range_m, self.m.body.height_m);
        let radius = self.m.body.radius_m;
        // A body whose centre is farther than the range plus its radius cannot cut a
        // ray short: leaving it out changes no reading.
        let cut = (reach + radius) * (reach + radius);
        let mut near = std::mem::take(&mut self.ray_bodies);
        near.clear();
        let bodies = &self.swarm.bodies;
        self.radio.near_fliers(at.xy(), reach, |j| {
            let c = bodies[j].pos;
            let off = c.xy() - at.xy();
            if j != i && (c.z - at.z).abs() < band && off.dot(off) < cut {
                near.push(c.xy());
            }
        });
        let (dirs, p) = (&self.ray_dirs, &self.sensors);
        let out = self
            .scene
            .read_rays(at.xy(), dirs, 1, &near, radius, p, &mut self.rng);
        self.ray_bodies = near;
        out
    }

    /// An explorer flies, attaches or lands.
    pub(super) fn explorer_step(&mut self, i: usize) -> Message {
        self.listen(i, false);
        let dist = self.explorer_rays(i);
        let dt = self.m.sim.control_dt_s;
        self.swarm.flown[i] += dt; // the battery gauge counts this step's flight
        let flown_s = self.swarm.gauge(i);
        let Mind::Explorer(mem) = &mut self.swarm.minds[i] else {
            return Message::EXPLORER;
        };
        let (ray_dirs, heard) = (&self.ray_dirs, self.radio.heard());
        let obs = ExplorerObs {
            dist: &dist,
            ray_dirs,
            heard,
            dt,
            flown_s,
            source: i as u32,
        };
        super::step::keep_explorer(&mut self.observed, i, self.counts.ticks, &obs);
        let action = self.alg.explore(mem, &obs);
        self.swarm.activity[i] = self.alg.activity(mem);
        match action {
            Explore::Fly { t, msg } => {
                self.swarm.targets[i] = t;
                msg
            }
            Explore::Attach(beacon) => {
                let msg = self.alg.message(&beacon);
                self.swarm.rays[i] = dist;
                self.read_scan(i, 1);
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
