//! The random-walk baseline: an explorer flies straight; a wall or robot ahead
//! turns it to a random free heading; it attaches where it hears no beacon within
//! I_r (after a short flight, so it leaves the base). Beacons never detach.
//! A common uninformed baseline; coverage by the beacons' cameras, as the paper's.

use super::{beacon_message, seeded_by_noise, still_beacon};
use crate::control::stirling2010::{explorer, ExplorerParams};
use crate::control::{Algorithm, BeaconObs, Explore, ExplorerObs, Message, Relay};
use crate::geom::Vec2;
use crate::params::{ModelParams, RandomWalk as Params};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// The random-walk algorithm, configured.
pub struct RandomWalk {
    p: Params,
    avoid: ExplorerParams,
}

/// A walker's memory: its random stream and heading.
#[derive(Clone, Debug, Default)]
pub struct Walker {
    rng: Option<ChaCha8Rng>,
    heading: Vec2,
}

/// How many random headings a walker tries before it turns back.
const TRIES: usize = 16;

impl RandomWalk {
    /// Whether something is within the turn clearance ahead along `h`: a ray within
    /// 45 degrees of it, or a robot heard in front.
    fn blocked(&self, obs: &ExplorerObs<'_>, h: Vec2) -> bool {
        let r = self.avoid.body_radius_m;
        let near = self.p.turn_clearance_m;
        let wall = obs
            .dist
            .iter()
            .zip(obs.ray_dirs)
            .any(|(d, u)| u.dot(h) > 0.7 && d - r < near);
        let robot = obs.heard.iter().any(|o| {
            let ahead = o.rel.dot(h) > 0.0;
            ahead && o.dz.abs() < self.avoid.avoid_dz_m && o.rel.norm() - 2.0 * r < near
        });
        wall || robot
    }

    /// A new random heading that is not blocked (else straight back).
    fn turn(&self, rng: &mut ChaCha8Rng, obs: &ExplorerObs<'_>, old: Vec2) -> Vec2 {
        for _ in 0..TRIES {
            let a: f64 = rng.gen_range(0.0..std::f64::consts::TAU);
            let h = Vec2::new(a.cos(), a.sin());
            if !self.blocked(obs, h) {
                return h;
            }
        }
        old * -1.0
    }
}

impl Algorithm for RandomWalk {
    type Explorer = Walker;
    type Beacon = ();

    fn new(m: &ModelParams, _ilp_s: f64) -> Self {
        RandomWalk {
            p: m.random_walk.clone(),
            avoid: ExplorerParams::from_model(m),
        }
    }

    fn explorer(&self) -> Walker {
        Walker::default()
    }

    fn base(&self) {}

    fn explore(&self, w: &mut Walker, obs: &ExplorerObs<'_>) -> Explore<()> {
        if obs.flown_s > self.avoid.endurance_s {
            return Explore::Land { spent: true };
        }
        let rng = w
            .rng
            .get_or_insert_with(|| seeded_by_noise(obs.dist, obs.heard, obs.flown_s));
        let alone = !obs
            .heard
            .iter()
            .any(|h| h.msg.beacon && h.rel.norm() < self.avoid.interspace_m);
        if alone && obs.flown_s >= self.p.min_flight_s {
            return Explore::Attach(());
        }
        if w.heading == Vec2::default() || self.blocked(obs, w.heading) {
            w.heading = self.turn(rng, obs, w.heading);
        }
        let c = explorer::wall_avoidance(obs, &self.avoid)
            + explorer::robot_avoidance(obs, 127, self.avoid.give_way, &self.avoid);
        Explore::Fly {
            t: w.heading * self.p.speed_m + c,
            msg: Message::EXPLORER,
        }
    }

    fn relay(&self, _: &mut (), _: &BeaconObs<'_>) -> Relay {
        still_beacon()
    }

    fn message(&self, _: &()) -> Message {
        beacon_message()
    }
}
