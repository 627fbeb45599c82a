//! A floor plan in a trial config: an occupancy raster as run lengths, its pixel
//! size, where it lies in the map's frame and the base beacon's place there
//! (docs/core-api.md). The Python layer reads the map files (ROS map YAML and its
//! image, images, polygons) into this form.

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
    /// Pixels per row, and rows.
    width: usize,
    height: usize,
    /// Row-major run lengths from the north-west corner, alternating wall and floor,
    /// walls first (a first run of 0 when the corner is floor).
    runs: Vec<u64>,
    /// The base beacon's place in the map's frame (m; x east, y north, as ROS maps).
    base: [f64; 2],
    /// The map-frame point of the plan's south-west corner (ROS's `origin`; default 0, 0).
    #[serde(default)]
    origin: [f64; 2],
}

/// The raster of a config's `map` object, checked against the limits, its base placed;
/// the base must leave room for a robot's body (`radius_m`).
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
    at_most(
        "map.width x map.height",
        plan.width.saturating_mul(plan.height),
        limits.raster_cells,
        "raster_cells",
    )?;
    let mut raster = Raster::from_runs(plan.resolution_m, plan.width, plan.height, &plan.runs)
        .map_err(|e| bad(e.to_string()))?;
    let at = sim_point(&plan, &raster).ok_or_else(|| {
        bad(format!(
            "base: {} is not a finite point",
            words(plan.base[0], plan.base[1])
        ))
    })?;
    let (w, h) = raster.extent_m();
    let [ox, oy] = plan.origin;
    let [x, y] = plan.base;
    if !(0.0..w).contains(&at.x) || !(0.0..h).contains(&at.y) {
        return Err(bad(format!(
            "base: {} is outside the plan, which spans x {ox:.2} to {:.2} and y {oy:.2} to {:.2} m",
            words(x, y),
            ox + w,
            oy + h
        )));
    }
    if !raster.is_free_at(at.x, at.y) {
        return Err(bad(format!("base: {} is inside a wall", words(x, y))));
    }
    if let Some((d, _)) = raster.nearest_wall(at, radius_m) {
        return Err(bad(format!(
            "base: {} is {d:.2} m from a wall: a robot of radius {radius_m} m does not fit there",
            words(x, y)
        )));
    }
    raster.place_base(at).map_err(|e| bad(e.to_string()))?;
    Ok(raster)
}

/// The simulator's point (x east, y south of the north-west corner) of the plan's base.
fn sim_point(plan: &PlanJson, raster: &Raster) -> Option<Vec2> {
    let [x, y] = plan.base;
    let [ox, oy] = plan.origin;
    let p = Vec2::new(x - ox, raster.extent_m().1 - (y - oy));
    (p.x.is_finite() && p.y.is_finite()).then_some(p)
}

/// A map-frame point as the messages give it.
fn words(x: f64, y: f64) -> String {
    format!("({x:.2}, {y:.2}) m")
}
