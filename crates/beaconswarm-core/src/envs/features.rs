//! An agent's observation: what its explorer controller received at the last tick, as
//! the 24 numbers of `SearchEnv` (python/beaconswarm/envs/search.py, `OBS_FIELDS`):
//! its 8 infrared readings, its battery, the nearest beacon it hears (relative
//! position, height difference, phase, direction one-hot, hop-counts over their
//! maxima) and the nearest explorer it hears, clipped to their bounds.

use crate::control::message::{HOP_MAX, ROOM_HOP_MAX};
use crate::control::Heard;
use crate::params::ModelParams;
use crate::trial::{Observation, Role};

/// Numbers in an observation.
pub const OBS_LEN: usize = 24;

/// Each number's bounds (`SearchEnv`'s observation space), and what scales them.
#[derive(Clone, Debug)]
pub struct Bounds {
    pub low: [f32; OBS_LEN],
    pub high: [f32; OBS_LEN],
    ir_range: f64,
    endurance_s: f64,
}

impl Bounds {
    /// The bounds for the model's sensors: ranges within 1.5 radio ranges, heights within
    /// the ceiling.
    pub fn new(m: &ModelParams) -> Self {
        let (r, h) = (m.radio.range_m * 1.5, m.building.ceiling_m);
        let ir = m.sensing.ir_range_m;
        let mut low = [0.0f64; OBS_LEN];
        let mut high = [1.0f64; OBS_LEN];
        high[..8].fill(ir);
        low[10..12].fill(-r);
        high[10..12].fill(r);
        low[12] = -h;
        high[12] = h;
        low[22..24].fill(-r);
        high[22..24].fill(r);
        Bounds {
            low: low.map(|v| v as f32),
            high: high.map(|v| v as f32),
            ir_range: ir,
            endurance_s: m.energy.endurance_s,
        }
    }
}

/// The nearest robot heard that is (or is not) a beacon: the first of the nearest.
fn nearest(heard: &[Heard], beacon: bool) -> Option<&Heard> {
    let mut best: Option<(&Heard, f64)> = None;
    for h in heard.iter().filter(|h| h.msg.beacon == beacon) {
        let r = h.rel.x * h.rel.x + h.rel.y * h.rel.y;
        if best.is_none_or(|(_, b)| r < b) {
            best = Some((h, r));
        }
    }
    best.map(|(h, _)| h)
}

/// An agent's observation from what its controller received (`None`, or a beacon's:
/// the readings of a ray that saw nothing, the rest 0).
pub fn features(obs: Option<&Observation>, b: &Bounds) -> [f32; OBS_LEN] {
    let mut v = [0.0f32; OBS_LEN];
    let Some(o) = obs.filter(|o| o.role == Role::Explorer) else {
        v[..8].fill(b.ir_range as f32);
        return clip(v, b);
    };
    for (x, d) in v.iter_mut().zip(&o.dist) {
        *x = *d as f32;
    }
    v[8] = (o.flown_s / b.endurance_s).min(1.0) as f32;
    if let Some(h) = nearest(&o.heard, true) {
        let m = h.msg;
        v[9] = 1.0;
        v[10] = h.rel.x as f32;
        v[11] = h.rel.y as f32;
        v[12] = h.dz as f32;
        v[13] = f32::from(u8::from(m.redeploying));
        v[14 + usize::from(m.dir & 3)] = 1.0;
        v[18] = (f64::from(m.fwd) / f64::from(HOP_MAX)) as f32;
        v[19] = (f64::from(m.rev) / f64::from(HOP_MAX)) as f32;
        v[20] = (f64::from(m.room_rev) / f64::from(ROOM_HOP_MAX)) as f32;
    }
    if let Some(h) = nearest(&o.heard, false) {
        v[21] = 1.0;
        v[22] = h.rel.x as f32;
        v[23] = h.rel.y as f32;
    }
    clip(v, b)
}

fn clip(mut v: [f32; OBS_LEN], b: &Bounds) -> [f32; OBS_LEN] {
    for ((x, lo), hi) in v.iter_mut().zip(&b.low).zip(&b.high) {
        *x = x.clamp(*lo, *hi);
    }
    v
}
