//! The entry points of trials run by a batched controller (issue 24,
//! `trial/batch.rs`): the config is checked as any trial's, but its `algorithm` is
//! the controller's name, a label the registry need not know.

use super::checked_config;
use crate::control::batch::BatchController;
use crate::trial::{shaped_model, Batched};

/// The model a batched controller of this config is configured from, as JSON: the
/// config's profile and values over the defaults, its launch policy's shaping applied.
pub fn batched_model(config_json: &str) -> Result<String, String> {
    let cfg = checked_config(config_json, false)?;
    serde_json::to_string(&shaped_model(&cfg.model)).map_err(|e| e.to_string())
}

/// Runs one trial of `ctrl` to its end: the result as JSON, or the one-line error of a
/// controller that failed (naming the algorithm and the tick).
pub fn run_batched(config_json: &str, ctrl: &mut dyn BatchController) -> Result<String, String> {
    let cfg = checked_config(config_json, false)?;
    let result = Batched::new(cfg, ctrl)?.run()?;
    serde_json::to_string(&result).map_err(|e| e.to_string())
}
