//! The physics substeps: the flight computer's forces, the engine, body noise,
//! and the altitude changes that end a take-off, a climb or a landing.

use super::{beacon_altitude, Life, Trial};
use crate::control::flight::control_force;
use crate::control::Algorithm;
use crate::geom::{Vec2, Vec3};
use crate::params::BodyNoise;
use crate::physics::Motion;
use crate::sensing::gauss;

impl<A: Algorithm> Trial<A> {
    /// The body noise of App. B for the next control step: a jump of each free body's
    /// position, or (`body.noise_kind = "force"`, Eq. 1's noise term) a force held over
    /// the step whose displacement over it, 1/2 (F / m) dt^2, has std `noise_m`.
    pub(super) fn apply_body_noise(&mut self) {
        let s = self.m.body.noise_m;
        let force = self.m.body.noise_kind == BodyNoise::Force;
        let dt = self.m.sim.control_dt_s;
        let per_n = 2.0 * self.m.body.mass_kg / (dt * dt);
        let swarm = &mut self.swarm;
        for (b, f) in swarm.bodies.iter_mut().zip(swarm.noise_force.iter_mut()) {
            if b.motion != Motion::Free {
                *f = Vec2::default();
                continue;
            }
            let jump = Vec2::new(s * gauss(&mut self.rng), s * gauss(&mut self.rng));
            if force {
                *f = jump * per_n;
            } else {
                b.pos.x += jump.x;
                b.pos.y += jump.y;
            }
        }
    }

    /// Lists the robots in the air before the substeps; every other one's force is 0.
    pub(super) fn list_airborne(&mut self) {
        self.airborne.clear();
        for (i, life) in self.swarm.life.iter().enumerate() {
            if life.airborne() {
                self.airborne.push(i as u32);
            } else {
                self.forces[i] = Vec3::default();
            }
        }
    }

    pub(super) fn physics_step(&mut self) {
        let dt = self.m.sim.control_dt_s / self.m.sim.physics_substeps as f64;
        let weight = self.m.body.mass_kg * self.m.body.gravity;
        let floor = self.m.body.height_m / 2.0;
        let perch = beacon_altitude(&self.m, self.mode);
        let s = &self.swarm;
        for &i in &self.airborne {
            let i = i as usize;
            let (t, z) = match s.life[i] {
                Life::Flying => (s.targets[i], self.m.flight.altitude_m),
                Life::TakingOff | Life::Detaching => (Vec2::default(), self.m.flight.altitude_m),
                Life::Attaching => (s.targets[i], perch),
                Life::Landing => (Vec2::default(), floor),
                _ => {
                    self.forces[i] = Vec3::default();
                    continue;
                }
            };
            let b = &s.bodies[i];
            let reading = b.pos.z + s.altimeter_noise[i];
            let noise = s.noise_force[i];
            self.forces[i] = control_force(&self.m.flight, t, b.vel, reading, z, weight)
                + Vec3::new(noise.x, noise.y, 0.0);
        }
        let report = self
            .engine
            .step(&self.scene.map, &mut self.swarm.bodies, &self.forces, dt);
        self.counts.collisions += report.collisions;
        self.counts.wall_violations += report.wall_violations;
        self.altitude_transitions(perch, floor, dt);
    }

    pub(super) fn altitude_transitions(&mut self, perch: f64, floor: f64, dt: f64) {
        let alt = self.m.flight.altitude_m;
        let airborne = std::mem::take(&mut self.airborne);
        for &i in &airborne {
            let i = i as usize;
            let z = self.swarm.bodies[i].pos.z;
            let life = self.swarm.life[i];
            match life {
                Life::TakingOff | Life::Detaching if (z - alt).abs() < 0.1 => {
                    self.swarm.reach_flight_altitude(i)
                }
                Life::Attaching if (z - perch).abs() < 0.05 && self.gripped(i, dt) => {
                    self.swarm.settle(i, self.t);
                    // Walls read where the beacon now hangs, averaged over its first
                    // readings (it watches them continuously; neither moves).
                    self.swarm.rays[i] = self.read_walls(i, self.sensors.beacon_wall_samples);
                    self.read_scan(i, self.sensors.beacon_wall_samples);
                    let at = self.swarm.bodies[i].pos.xy();
                    self.coverage.attached(&self.scene.map, at);
                    self.faults.attached(at, self.t);
                }
                Life::Landing if z <= floor + 0.02 => self.swarm.touch_down(i, self.t),
                _ => {}
            }
        }
        self.airborne = airborne;
    }

    /// Whether robot `i`, at its perch, has held there long enough for its attachment
    /// to grip (`model.beacon.attach_s`; 0: at once). Counts this substep of `dt`.
    fn gripped(&mut self, i: usize, dt: f64) -> bool {
        let need = self.m.beacon.attach_s;
        if need <= 0.0 {
            return true;
        }
        self.swarm.gripping[i] += dt;
        self.swarm.gripping[i] + 1e-9 >= need
    }
}
