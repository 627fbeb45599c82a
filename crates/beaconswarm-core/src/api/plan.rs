//! A floor plan in a trial config: an occupancy raster as run lengths, its pixel
//! size and the base beacon's place (docs/core-api.md). The Python layer reads
//! the map files (ROS map YAML and its image, images, polygons) into this form.

use super::{at_most, Limits};
use crate::geom::Vec2;
use crate::world::Raster;
use serde::Deserialize;

/// The finest and the coarsest pixel a plan may have (m).
const RESOLUTION_RANGE_M: (f64, f64) = (0.001, 3.0);

/// A floor plan as the trial config's `map` object.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PlanJson {
    /// Side of a pixel (m).
    resolution_m: f64,
    /// Pixels per row and rows.
    width: usize,
    height: usize,
    /// Row-major run lengths from the north-west corner, alternating wall and floor,
    /// walls first (a first run of 0 when the corner is floor).
    runs: Vec<u64>,
    /// The base beacon's place (m, x east and y south of the north-west corner).
    base: [f64; 2],
}

/// The raster of a config's `map` object, checked against the limits; the base must
/// leave room for a robot's body (`radius_m`).
pub(super) fn raster(
    map: serde_json::Value,
    limits: &Limits,
    radius_m: f64,
) -> Result<Raster, String> {
    let bad = |e: String| format!("bad trial config: map.{e}");
    let plan: PlanJson = serde_path_to_error::deserialize(map).map_err(|e| {
        let path = e.path().to_string();
        let text = e.into_inner().to_string();
        if path == "." || path.is_empty() {
            format!("bad trial config: map: {text}")
        } else {
            bad(format!("{path}: {text}"))
        }
    })?;
    let (lo, hi) = RESOLUTION_RANGE_M;
    if !(plan.resolution_m.is_finite() && (lo..=hi).contains(&plan.resolution_m)) {
        return Err(bad(format!(
            "resolution_m: expected {lo} to {hi} m, got {}",
            plan.resolution_m
        )));
    }
    let cells = plan.width.saturating_mul(plan.height);
    at_most(
        "map.width x map.height",
        cells,
        limits.raster_cells,
        "raster_cells",
    )?;
    let base = Vec2::new(plan.base[0], plan.base[1]);
    let raster = Raster::from_runs(plan.resolution_m, plan.width, plan.height, &plan.runs, base)
        .map_err(|e| bad(e.to_string()))?;
    let room = raster.nearest_wall(base, radius_m);
    if let Some((d, _)) = room {
        return Err(bad(format!(
            "base: ({:.2}, {:.2}) m is {d:.2} m from a wall: a robot of radius {radius_m} m \
             does not fit there",
            base.x, base.y
        )));
    }
    Ok(raster)
}
