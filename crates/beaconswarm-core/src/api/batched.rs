//! The entry points of issue 24: trials run by a batched controller (`trial/batch.rs`),
//! whose config is checked as any trial's but whose `algorithm` is the controller's
//! name, a label the registry need not know; and environments for learning (`envs`),
//! whose algorithm the environment sets.

use super::checked_config;
use crate::control::batch::BatchController;
use crate::envs::{Agents, EnvSpec, VecEnv};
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

/// `n_envs` environments of this config for learning (`envs::VecEnv`), the e-th first
/// seeded `seed + e`: every explorer an agent, or (`learner`) robot 1 only.
pub fn vec_env(
    config_json: &str,
    n_envs: usize,
    seed: u64,
    learner: bool,
    energy_weight: f64,
    action_limit_m: f64,
) -> Result<VecEnv, String> {
    let config = checked_config(config_json, false)?;
    if !(energy_weight.is_finite() && energy_weight >= 0.0) {
        return Err(format!(
            "energy_weight = {energy_weight}: expected a finite number >= 0"
        ));
    }
    if !(action_limit_m.is_finite() && action_limit_m > 0.0) {
        return Err(format!(
            "action_limit_m = {action_limit_m}: expected a finite number > 0"
        ));
    }
    let agents = if learner {
        Agents::Learner
    } else {
        Agents::All
    };
    let spec = EnvSpec {
        config,
        agents,
        energy_weight,
        action_limit_m,
    };
    VecEnv::new(spec, n_envs, seed)
}
