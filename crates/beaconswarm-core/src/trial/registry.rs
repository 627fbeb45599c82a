//! Algorithms by name: the `algorithm` key of a trial config picks one. A new
//! controller pair is one new module implementing [`Algorithm`] plus one line in
//! [`BUILT_IN`]; code outside the core (a test, an example) can [`register`] its own.

use super::{run_with, TrialConfig, TrialResult};
use crate::control::{baselines, stirling2010, Algorithm};
use std::sync::{LazyLock, RwLock};

/// Runs one trial to its end with one algorithm.
pub type Runner = fn(TrialConfig) -> TrialResult;

/// The algorithm a config without an `algorithm` key runs: the paper's.
pub const DEFAULT: &str = "stirling2010";

/// The algorithms every build has.
const BUILT_IN: &[(&str, Runner)] = &[
    (DEFAULT, run_with::<stirling2010::Stirling2010>),
    (
        "random_walk",
        run_with::<baselines::random_walk::RandomWalk>,
    ),
    (
        "potential_field",
        run_with::<baselines::potential_field::PotentialField>,
    ),
];

static REGISTRY: LazyLock<RwLock<Vec<(String, Runner)>>> =
    LazyLock::new(|| RwLock::new(BUILT_IN.iter().map(|(n, r)| (n.to_string(), *r)).collect()));

/// Adds (or replaces) algorithm `A` under `name`.
pub fn register<A: Algorithm>(name: &str) {
    let mut table = REGISTRY.write().unwrap_or_else(|e| e.into_inner());
    table.retain(|(n, _)| n != name);
    table.push((name.to_string(), run_with::<A>));
}

/// The runner of algorithm `name`, if there is one.
pub fn runner(name: &str) -> Option<Runner> {
    let table = REGISTRY.read().unwrap_or_else(|e| e.into_inner());
    table.iter().find(|(n, _)| n == name).map(|(_, r)| *r)
}

/// Every registered algorithm's name, in registration order.
pub fn names() -> Vec<String> {
    let table = REGISTRY.read().unwrap_or_else(|e| e.into_inner());
    table.iter().map(|(n, _)| n.clone()).collect()
}
