//! Timing the world's ray casts, for `beaconswarm bench`: the infrared sensor's
//! rays from seeded points on the floor, on a grid or a floor plan's raster.

use super::{from_json_at, trial_map, Limits};
use crate::geom::Vec2;
use crate::params::ModelParams;
use crate::sensing::ray_dirs;
use crate::world::{World, CELL_M};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

/// Points the rays start from (spread over the floor's lattice cells).
const POINTS: usize = 256;

/// The most rays one call casts (a few minutes at the slowest).
const MAX_CASTS: u64 = 1_000_000_000;

/// What to time: the building (map text or a plan object) and how many rays.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct RaysJson {
    map: serde_json::Value,
    casts: u64,
    #[serde(default)]
    limits: Limits,
}

/// Casts `casts` rays of the infrared range (3.5 m) from seeded floor points in the
/// eight directions and times them: `{casts, seconds, casts_per_s, mean_m}` as JSON.
pub fn bench_rays(json: &str) -> Result<String, String> {
    let c: RaysJson = from_json_at(json).map_err(|e| format!("bad ray benchmark: {e}"))?;
    let limits = c.limits.checked()?;
    if c.casts > MAX_CASTS {
        return Err(format!("casts = {} is above {MAX_CASTS}", c.casts));
    }
    let model = ModelParams::default();
    let world = trial_map(c.map, &limits, &model)?;
    let points = floor_points(&world, POINTS);
    if points.is_empty() {
        return Err("the building has no open floor to cast rays from".into());
    }
    let (dirs, range) = (ray_dirs(), model.sensing.ir_range_m);
    let start = Instant::now();
    let mut total = 0.0;
    for k in 0..c.casts as usize {
        let p = points[(k / 8) % points.len()];
        total += world.ray(std::hint::black_box(p), dirs[k % 8], range);
    }
    let seconds = start.elapsed().as_secs_f64();
    Ok(serde_json::json!({
        "casts": c.casts,
        "seconds": seconds,
        "casts_per_s": c.casts as f64 / seconds.max(1e-12),
        "mean_m": total / c.casts.max(1) as f64,
    })
    .to_string())
}

/// `n` seeded points on the floor, drawn uniformly over the lattice laid on the building
/// (the same points on a grid and on a raster of the same walls).
fn floor_points(world: &World, n: usize) -> Vec<Vec2> {
    let (w, h) = world.lattice();
    let (w, h) = (w as f64 * CELL_M, h as f64 * CELL_M);
    let mut rng = ChaCha8Rng::seed_from_u64(22);
    let mut out = Vec::with_capacity(n);
    for _ in 0..n * 1000 {
        if out.len() == n {
            break;
        }
        let p = Vec2::new(rng.gen_range(0.0..w), rng.gen_range(0.0..h));
        if !world.is_wall_at(p.x, p.y) {
            out.push(p);
        }
    }
    out
}
