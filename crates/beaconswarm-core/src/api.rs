//! The core's JSON-level entry points: what the Python bindings call.
//! Errors are one-line messages for the user.

use crate::world::{self, Kind, Level, SizeParams};

fn parse_kind(kind: &str) -> Result<Kind, String> {
    Kind::parse(kind)
        .ok_or_else(|| format!("unknown building kind {kind:?}; expected corridor, open or mixed"))
}

fn parse_level(what: &str, level: &str) -> Result<Level, String> {
    Level::parse(level)
        .ok_or_else(|| format!("unknown {what} {level:?}; expected low, medium or high"))
}

fn parse_size(params_json: Option<&str>) -> Result<SizeParams, String> {
    match params_json {
        None => Ok(SizeParams::default()),
        Some(s) => serde_json::from_str(s).map_err(|e| format!("bad size parameters: {e}")),
    }
}

/// The level that matters for a kind: obstacle density for open spaces, branching otherwise.
fn level_for(kind: Kind, complexity: &str, obstacles: &str) -> Result<Level, String> {
    match kind {
        Kind::Open => parse_level("obstacle density", obstacles),
        _ => parse_level("complexity", complexity),
    }
}

/// The kind, level and size of a generated building, from the user's words.
fn building(
    kind: &str,
    complexity: &str,
    obstacles: &str,
    params_json: Option<&str>,
) -> Result<(Kind, Level, SizeParams), String> {
    let kind = parse_kind(kind)?;
    Ok((
        kind,
        level_for(kind, complexity, obstacles)?,
        parse_size(params_json)?,
    ))
}

/// A generated building as map text.
pub fn generate_map(
    kind: &str,
    seed: u64,
    complexity: &str,
    obstacles: &str,
    params_json: Option<&str>,
) -> Result<String, String> {
    let (kind, level, size) = building(kind, complexity, obstacles, params_json)?;
    let map = world::generate(kind, level, &size, seed).map_err(|e| e.to_string())?;
    Ok(world::print_map(&map))
}

/// Validates map text; returns it in canonical form or `source:line:col: message`.
pub fn parse_map(text: &str, source: &str) -> Result<String, String> {
    world::parse_map(text)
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
    let (kind, level, size) = building(kind, complexity, obstacles, params_json)?;
    let summary =
        world::stats::summarise(kind, level, &size, samples, seed).map_err(|e| e.to_string())?;
    serde_json::to_string(&summary).map_err(|e| e.to_string())
}

/// A trial's config as JSON (docs/core-api.md).
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct TrialConfigJson {
    map: String,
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
    /// The benchmark workload (docs/performance.md), not part of the model.
    #[serde(default)]
    bench_all_flying: bool,
}

fn default_true() -> bool {
    true
}

fn default_robots() -> usize {
    20
}

fn default_ilp() -> f64 {
    6.0
}

fn default_time_cap() -> f64 {
    3600.0
}

/// Parses and checks a trial config.
fn trial_config(config_json: &str) -> Result<crate::trial::TrialConfig, String> {
    let c: TrialConfigJson =
        serde_json::from_str(config_json).map_err(|e| format!("bad trial config: {e}"))?;
    let map = world::parse_map(&c.map).map_err(|e| format!("<map>:{e}"))?;
    if !(c.ilp_s.is_finite() && c.ilp_s > 0.0) {
        return Err(format!(
            "ilp_s must be a positive number of seconds, not {}",
            c.ilp_s
        ));
    }
    if !(c.time_cap_s.is_finite() && c.time_cap_s > 0.0) {
        return Err(format!("time_cap_s must be positive, not {}", c.time_cap_s));
    }
    if !(c.replay_hz.is_finite() && (0.0..=10.0).contains(&c.replay_hz)) {
        return Err(format!(
            "replay_hz must be between 0 and 10, not {}",
            c.replay_hz
        ));
    }
    Ok(crate::trial::TrialConfig {
        map,
        robots: c.robots,
        ilp_s: c.ilp_s,
        seed: c.seed,
        beacon_mode: c.beacon_mode,
        time_cap_s: c.time_cap_s,
        replay_hz: c.replay_hz,
        stop_at_complete: c.stop_at_complete,
        bench_all_flying: c.bench_all_flying,
        model: crate::trial::ModelParams::default(),
    })
}

/// Runs one trial from its JSON config and returns its metrics as JSON.
pub fn run_trial(config_json: &str) -> Result<String, String> {
    let cfg = trial_config(config_json)?;
    let result = crate::trial::run_trial(cfg);
    serde_json::to_string(&result).map_err(|e| e.to_string())
}

/// Runs many trials on `threads` threads (0: all cores); results in input order.
pub fn run_trials(configs: &[String], threads: usize) -> Result<Vec<String>, String> {
    in_parallel(configs, threads, run_trial)
}

/// Audits one trial from its JSON config (docs/audit.md) and returns the audit as JSON.
pub fn audit_trial(config_json: &str) -> Result<String, String> {
    let cfg = trial_config(config_json)?;
    serde_json::to_string(&crate::audit::audit_trial(cfg)).map_err(|e| e.to_string())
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
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| e.to_string())?;
    pool.install(|| configs.par_iter().map(|c| job(c)).collect())
}
