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

/// A generated building as map text.
pub fn generate_map(
    kind: &str,
    seed: u64,
    complexity: &str,
    obstacles: &str,
    params_json: Option<&str>,
) -> Result<String, String> {
    let kind = parse_kind(kind)?;
    let level = level_for(kind, complexity, obstacles)?;
    let size = parse_size(params_json)?;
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
    let kind = parse_kind(kind)?;
    let level = level_for(kind, complexity, obstacles)?;
    let size = parse_size(params_json)?;
    let summary =
        world::stats::summarise(kind, level, &size, samples, seed).map_err(|e| e.to_string())?;
    serde_json::to_string(&summary).map_err(|e| e.to_string())
}
