//! The core's JSON-level entry points: what the Python bindings call.
//! Errors are one-line messages for the user. Every entry point checks its
//! input against [`Limits`] first, so that no config it accepts can make the
//! core panic or run out of memory (docs/core-api.md).

use crate::params::{ModelParams, Profile, PROFILES};
use crate::trial::registry;
use crate::world::{self, Kind, Level, SizeParams};

mod batched;
mod limits;
mod plan;
mod rays;

pub use batched::{batched_model, run_batched, vec_env};
pub use limits::{default_limits, Limits};
pub use rays::bench_rays;

/// `Err` naming the key, value and limit when `value > limit`.
fn at_most<T: PartialOrd + std::fmt::Display>(
    key: &str,
    value: T,
    limit: T,
    limit_name: &str,
) -> Result<(), String> {
    if value > limit {
        return Err(format!(
            "{key} = {value} is above the limit of {limit} (limits.{limit_name})"
        ));
    }
    Ok(())
}

fn parse_kind(kind: &str) -> Result<Kind, String> {
    Kind::parse(kind)
        .ok_or_else(|| format!("unknown building kind {kind:?}; expected corridor, open or mixed"))
}

fn parse_level(what: &str, level: &str) -> Result<Level, String> {
    Level::parse(level)
        .ok_or_else(|| format!("unknown {what} {level:?}; expected low, medium or high"))
}

/// The smallest grid side the corridor generators can work in (a border and one cell).
pub const MIN_GRID: usize = 3;

/// Size parameters and limits from the JSON the bindings pass; `limits` is an optional key.
fn parse_size(params_json: Option<&str>) -> Result<(SizeParams, Limits), String> {
    let Some(text) = params_json else {
        return Ok((SizeParams::default(), Limits::default()));
    };
    let mut value: serde_json::Value =
        serde_json::from_str(text).map_err(|e| format!("bad size parameters: {e}"))?;
    let limits = match value.as_object_mut().and_then(|o| o.remove("limits")) {
        Some(l) => serde_json::from_value::<Limits>(l)
            .map_err(|e| format!("bad limits: {e}"))?
            .checked()?,
        None => Limits::default(),
    };
    let size: SizeParams =
        serde_json::from_value(value).map_err(|e| format!("bad size parameters: {e}"))?;
    check_size(&size, &limits)?;
    Ok((size, limits))
}

/// Refuses generator sizes beyond the limits, or too small to generate in.
fn check_size(s: &SizeParams, l: &Limits) -> Result<(), String> {
    at_most("corridor_cells", s.corridor_cells, l.cells, "cells")?;
    at_most(
        "mixed_corridor_cells",
        s.mixed_corridor_cells,
        l.cells,
        "cells",
    )?;
    if let Some(g) = s.grid {
        if g < MIN_GRID {
            return Err(format!(
                "grid = {g} is too small: the grid's side must be at least {MIN_GRID} cells"
            ));
        }
        at_most("grid", g, l.grid, "grid")?;
    }
    let room_area = s.room_side.saturating_mul(s.room_side);
    at_most("room_side x room_side", room_area, l.map_cells, "map_cells")?;
    at_most(
        "rooms x room_side x room_side",
        s.rooms.saturating_mul(room_area),
        l.map_cells,
        "map_cells",
    )?;
    let open_area = s.open_width.saturating_mul(s.open_height);
    at_most(
        "open_width x open_height",
        open_area,
        l.open_cells,
        "open_cells",
    )
}

/// The level that matters for a kind: obstacle density for open spaces, branching otherwise.
fn level_for(kind: Kind, complexity: &str, obstacles: &str) -> Result<Level, String> {
    match kind {
        Kind::Open => parse_level("obstacle density", obstacles),
        _ => parse_level("complexity", complexity),
    }
}

/// The kind, level, size and limits of a generated building, from the user's words.
fn building(
    kind: &str,
    complexity: &str,
    obstacles: &str,
    params_json: Option<&str>,
) -> Result<(Kind, Level, SizeParams, Limits), String> {
    let kind = parse_kind(kind)?;
    let level = level_for(kind, complexity, obstacles)?;
    let (size, limits) = parse_size(params_json)?;
    Ok((kind, level, size, limits))
}

/// The floor cells a generated building of these sizes has (about, for open spaces).
fn floor_cells(kind: Kind, s: &SizeParams) -> usize {
    let room_area = s.room_side.saturating_mul(s.room_side);
    match kind {
        Kind::Corridor => s.corridor_cells,
        Kind::Mixed => s
            .mixed_corridor_cells
            .saturating_add(s.rooms.saturating_mul(room_area)),
        Kind::Open => s.open_width.saturating_mul(s.open_height),
    }
}

/// A generated building as map text.
pub fn generate_map(
    kind: &str,
    seed: u64,
    complexity: &str,
    obstacles: &str,
    params_json: Option<&str>,
) -> Result<String, String> {
    let (kind, level, size, _) = building(kind, complexity, obstacles, params_json)?;
    let map = world::generate(kind, level, &size, seed).map_err(|e| e.to_string())?;
    Ok(world::print_map(&map))
}

/// Checks a building's words and sizes against the limits without generating it.
pub fn check_building(
    kind: &str,
    complexity: &str,
    obstacles: &str,
    params_json: Option<&str>,
) -> Result<(), String> {
    building(kind, complexity, obstacles, params_json).map(|_| ())
}

/// Map text without a leading UTF-8 byte-order mark (some editors write one).
fn without_bom(text: &str) -> &str {
    text.strip_prefix('\u{feff}').unwrap_or(text)
}

/// Width and height of the map a text describes (as the parser reads it), without building it.
fn map_extent(text: &str) -> (usize, usize) {
    let (mut width, mut first, mut last) = (0, None, 0);
    for (i, line) in text.lines().enumerate() {
        let content = line.split(';').next().unwrap_or("").trim_end();
        if !content.is_empty() {
            width = width.max(content.chars().count());
            first.get_or_insert(i);
            last = i;
        }
    }
    (width, first.map_or(0, |f| last - f + 1))
}

/// Parses map text after checking its size against the limits; errors give `line:col`.
fn parse_limited(text: &str, limits: &Limits) -> Result<world::GridMap, String> {
    let text = without_bom(text);
    let (w, h) = map_extent(text);
    if w.saturating_mul(h) > limits.map_cells {
        return Err(format!(
            "1:1: the map is {w} x {h} cells, above the limit of {} cells (limits.map_cells)",
            limits.map_cells
        ));
    }
    world::parse_map(text).map_err(|e| e.to_string())
}

/// Validates map text; returns it in canonical form or `source:line:col: message`.
pub fn parse_map(text: &str, source: &str) -> Result<String, String> {
    parse_map_limited(text, source, None)
}

/// [`parse_map`] with limits given as JSON (None: the defaults).
pub fn parse_map_limited(
    text: &str,
    source: &str,
    limits_json: Option<&str>,
) -> Result<String, String> {
    let limits = match limits_json {
        None => Limits::default(),
        Some(s) => serde_json::from_str::<Limits>(s)
            .map_err(|e| format!("bad limits: {e}"))?
            .checked()?,
    };
    parse_limited(text, &limits)
        .map(|m| world::print_map(&m))
        .map_err(|e| format!("{source}:{e}"))
}

/// Statistics over `samples` generated buildings, as JSON.
pub fn map_stats(
    kind: &str,
    samples: usize,
    seed: u64,
    complexity: &str,
    obstacles: &str,
    params_json: Option<&str>,
) -> Result<String, String> {
    let (kind, level, size, limits) = building(kind, complexity, obstacles, params_json)?;
    if samples < 1 {
        return Err("samples must be at least 1".into());
    }
    at_most("samples", samples, limits.samples, "samples")?;
    let floor = floor_cells(kind, &size);
    at_most(
        "samples x floor cells",
        samples.saturating_mul(floor),
        limits.stats_cells,
        "stats_cells",
    )?;
    let summary =
        world::stats::summarise(kind, level, &size, samples, seed).map_err(|e| e.to_string())?;
    serde_json::to_string(&summary).map_err(|e| e.to_string())
}

/// A trial's config as JSON (docs/core-api.md).
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct TrialConfigJson {
    /// Map text (3 m cells), or a floor plan's raster (an object: [`plan::PlanJson`]).
    map: serde_json::Value,
    #[serde(default = "default_robots")]
    robots: usize,
    #[serde(default = "default_ilp")]
    ilp_s: f64,
    #[serde(default)]
    seed: u64,
    #[serde(default)]
    beacon_mode: crate::energy::BeaconMode,
    #[serde(default = "default_time_cap")]
    time_cap_s: f64,
    #[serde(default)]
    replay_hz: f64,
    #[serde(default = "default_true")]
    stop_at_complete: bool,
    /// The controller pair, by registry name.
    #[serde(default = "default_algorithm")]
    algorithm: String,
    /// A named set of model values (`params/profiles.rs`) laid under `model`.
    #[serde(default)]
    profile: Option<String>,
    /// The model's parameters (default: the documented defaults, or the profile's).
    #[serde(default)]
    model: serde_json::Value,
    /// Size limits (default: [`Limits::default`]).
    #[serde(default)]
    limits: Limits,
}

fn default_true() -> bool {
    true
}

/// The default swarm: the paper's 20 robots (3.5).
pub const DEFAULT_ROBOTS: usize = 20;

fn default_robots() -> usize {
    DEFAULT_ROBOTS
}

fn default_ilp() -> f64 {
    crate::params::DEFAULT_ILP_S
}

fn default_time_cap() -> f64 {
    3600.0
}

fn default_algorithm() -> String {
    registry::DEFAULT.to_string()
}

/// The defaults of a trial config's top-level keys, as JSON (the Python layer's one source).
pub fn trial_defaults() -> String {
    serde_json::json!({
        "robots": DEFAULT_ROBOTS,
        "ilp_s": default_ilp(),
        "time_cap_s": default_time_cap(),
        "algorithm": default_algorithm(),
        "algorithms": registry::names(),
    })
    .to_string()
}

/// Every model parameter with its default, unit, source, allowed values and meaning, as JSON.
pub fn model_reference() -> String {
    ModelParams::reference_json()
}

/// Refuses numbers a trial cannot run with: the swarm, its timing and its replay.
fn check_trial_numbers(c: &TrialConfigJson, l: &Limits) -> Result<(), String> {
    if c.robots < 1 {
        return Err("robots must be at least 1".into());
    }
    at_most("robots", c.robots, l.robots, "robots")?;
    if !(c.ilp_s.is_finite() && c.ilp_s > 0.0) {
        return Err(format!(
            "ilp_s must be a positive number of seconds, not {}",
            c.ilp_s
        ));
    }
    if !(c.time_cap_s.is_finite() && c.time_cap_s > 0.0) {
        return Err(format!("time_cap_s must be positive, not {}", c.time_cap_s));
    }
    at_most("time_cap_s", c.time_cap_s, l.time_cap_s, "time_cap_s")?;
    if !(c.replay_hz.is_finite() && (0.0..=10.0).contains(&c.replay_hz)) {
        return Err(format!(
            "replay_hz must be between 0 and 10, not {}",
            c.replay_hz
        ));
    }
    let frames = (c.replay_hz * c.time_cap_s).ceil() as u64 + 1;
    let robot_frames = frames.saturating_mul(c.robots as u64 + 1);
    if c.replay_hz > 0.0 && robot_frames > l.replay_robot_frames {
        return Err(format!(
            "a replay at replay_hz = {} of {} robots over time_cap_s = {} holds {robot_frames} \
             robot-frames, above the limit of {} (limits.replay_robot_frames)",
            c.replay_hz, c.robots, c.time_cap_s, l.replay_robot_frames
        ));
    }
    Ok(())
}

/// Parses and checks a trial config.
fn trial_config(config_json: &str) -> Result<crate::trial::TrialConfig, String> {
    checked_config(config_json, true)
}

/// Parses and checks a trial config; with `registered`, its algorithm must be in the
/// registry (a batched controller's name is only a label: `batched.rs`).
fn checked_config(
    config_json: &str,
    registered: bool,
) -> Result<crate::trial::TrialConfig, String> {
    let c: TrialConfigJson =
        from_json_at(config_json).map_err(|e| format!("bad trial config: {e}"))?;
    let limits = c.limits.checked()?;
    check_trial_numbers(&c, &limits)?;
    let model = model_params(c.profile.as_deref(), c.model)?;
    model.check()?;
    if registered && registry::runner(&c.algorithm).is_none() {
        return Err(format!(
            "algorithm = {:?} is not registered; expected one of {}",
            c.algorithm,
            registry::names().join(", ")
        ));
    }
    let map = trial_map(c.map, &limits, &model)?;
    Ok(crate::trial::TrialConfig {
        map,
        robots: c.robots,
        ilp_s: c.ilp_s,
        seed: c.seed,
        beacon_mode: c.beacon_mode,
        time_cap_s: c.time_cap_s,
        replay_hz: c.replay_hz,
        stop_at_complete: c.stop_at_complete,
        algorithm: c.algorithm,
        model,
    })
}

/// A trial config's building: map text (errors `<map>:line:col: ...`) or a floor plan.
fn trial_map(
    map: serde_json::Value,
    limits: &Limits,
    model: &ModelParams,
) -> Result<world::World, String> {
    match map {
        serde_json::Value::String(text) => parse_limited(&text, limits)
            .map(world::World::Grid)
            .map_err(|e| format!("<map>:{e}")),
        serde_json::Value::Object(_) => {
            plan::raster(map, limits, model.body.radius_m).map(world::World::Raster)
        }
        other => Err(format!(
            "bad trial config: map: expected map text or a floor plan (an object), got {other}"
        )),
    }
}

/// The model of a trial config: its `model` overrides over its profile's values.
fn model_params(
    profile: Option<&str>,
    overrides: serde_json::Value,
) -> Result<ModelParams, String> {
    let overrides = match overrides {
        serde_json::Value::Null => serde_json::Value::Object(Default::default()),
        v => v,
    };
    let name = profile.unwrap_or("default");
    let profile = Profile::named(name).ok_or_else(|| {
        format!(
            "profile = {name:?} is not a profile; expected one of {}",
            Profile::names().join(", ")
        )
    })?;
    let tree = profile.under(overrides);
    serde_path_to_error::deserialize(tree).map_err(|e| {
        let path = e.path().to_string();
        let text = e.into_inner().to_string();
        if path == "." || path.is_empty() {
            format!("bad trial config: model: {text}")
        } else {
            format!("bad trial config: model.{path}: {text}")
        }
    })
}

/// Every profile: its name, description and values, as JSON.
pub fn profiles() -> String {
    let all: Vec<serde_json::Value> = PROFILES.iter().map(Profile::json).collect();
    serde_json::Value::Array(all).to_string()
}

/// Runs one trial from its JSON config and returns its metrics as JSON.
pub fn run_trial(config_json: &str) -> Result<String, String> {
    let cfg = trial_config(config_json)?;
    let result = crate::trial::run_trial(cfg);
    serde_json::to_string(&result).map_err(|e| e.to_string())
}

/// Sets up a trial from its JSON config to be stepped (`trial/step.rs`, the Python `Sim`).
pub fn steppable(config_json: &str) -> Result<Box<dyn crate::trial::Steppable>, String> {
    let cfg = trial_config(config_json)?;
    let step = registry::stepper(&cfg.algorithm).ok_or("the algorithm has no stepper")?;
    Ok(step(cfg))
}

/// Checks a trial config without running it (what `run_trial` would refuse).
pub fn check_trial(config_json: &str) -> Result<(), String> {
    trial_config(config_json).map(|_| ())
}

/// Runs many trials on `threads` threads (0: all cores); results in input order.
pub fn run_trials(configs: &[String], threads: usize) -> Result<Vec<String>, String> {
    in_parallel(configs, threads, run_trial)
}

/// Audits one trial from its JSON config (docs/audit.md) and returns the audit as JSON.
pub fn audit_trial(config_json: &str) -> Result<String, String> {
    let cfg = trial_config(config_json)?;
    serde_json::to_string(&crate::audit::audit_trial(cfg)?).map_err(|e| e.to_string())
}

/// Audits many trials on `threads` threads (0: all cores); audits in input order.
pub fn audit_trials(configs: &[String], threads: usize) -> Result<Vec<String>, String> {
    in_parallel(configs, threads, audit_trial)
}

/// `job` over `configs` on a pool of `threads` threads (0: all cores), in input order.
fn in_parallel(
    configs: &[String],
    threads: usize,
    job: fn(&str) -> Result<String, String>,
) -> Result<Vec<String>, String> {
    use rayon::prelude::*;
    at_most("threads", threads, Limits::default().threads, "threads")?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| e.to_string())?;
    pool.install(|| configs.par_iter().map(|c| job(c)).collect())
}

/// Deserialises JSON, naming the key path of an error (`model.radio.range_m: ...`).
fn from_json_at<T: serde::de::DeserializeOwned>(text: &str) -> Result<T, String> {
    let de = &mut serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        // serde_json's own "at line 1 column N" points into JSON the user never wrote.
        let text = inner.to_string();
        let text = text.split(" at line ").next().unwrap_or(&text).to_string();
        if path == "." || path.is_empty() {
            text
        } else {
            format!("{path}: {text}")
        }
    })
}
