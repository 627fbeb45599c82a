//! Algorithms by name: the `algorithm` key of a trial config picks one. A new
//! controller pair is one new module implementing [`Algorithm`] plus one line in
//! [`BUILT_IN`]; code outside the core (a test, an example) can [`register`] its own.

use super::{run_batched, run_with, step_batched, step_with, Steppable, TrialConfig, TrialResult};
use crate::control::{baselines, stirling2010, Algorithm};
use std::sync::{LazyLock, RwLock};

/// Runs one trial to its end with one algorithm.
pub type Runner = fn(TrialConfig) -> TrialResult;

/// Sets up one trial of one algorithm to be stepped from outside (trial/step.rs).
pub type Stepper = fn(TrialConfig) -> Box<dyn Steppable>;

/// The algorithm a config without an `algorithm` key runs: the paper's.
pub const DEFAULT: &str = "stirling2010";

/// The algorithms every build has: name, runner and stepper (both of one algorithm).
const BUILT_IN: &[(&str, Runner, Stepper)] = &[
    (
        DEFAULT,
        run_with::<stirling2010::Stirling2010>,
        step_with::<stirling2010::Stirling2010>,
    ),
    ("stirling2010_scanner", run_scanner, step_scanner),
    (
        "stirling2010_external",
        run_with::<stirling2010::external::External>,
        step_with::<stirling2010::external::External>,
    ),
    (
        "stirling2010_learner",
        run_with::<stirling2010::learner::Learner>,
        step_with::<stirling2010::learner::Learner>,
    ),
    (
        "stirling2010_batched",
        run_batched::<stirling2010::Stirling2010>,
        step_batched::<stirling2010::Stirling2010>,
    ),
    (
        "random_walk",
        run_with::<baselines::random_walk::RandomWalk>,
        step_with::<baselines::random_walk::RandomWalk>,
    ),
    (
        "potential_field",
        run_with::<baselines::potential_field::PotentialField>,
        step_with::<baselines::potential_field::PotentialField>,
    ),
];

/// The scanner generalisation (Sect. 5) at `model.scanner.directions` K.
fn run_scanner(cfg: TrialConfig) -> TrialResult {
    use stirling2010::Scanner;
    match cfg.model.scanner.directions {
        4 => run_with::<Scanner<4>>(cfg),
        8 => run_with::<Scanner<8>>(cfg),
        32 => run_with::<Scanner<32>>(cfg),
        _ => run_with::<Scanner<16>>(cfg),
    }
}

/// The scanner's stepper (as [`run_scanner`]).
fn step_scanner(cfg: TrialConfig) -> Box<dyn Steppable> {
    use stirling2010::Scanner;
    match cfg.model.scanner.directions {
        4 => step_with::<Scanner<4>>(cfg),
        8 => step_with::<Scanner<8>>(cfg),
        32 => step_with::<Scanner<32>>(cfg),
        _ => step_with::<Scanner<16>>(cfg),
    }
}

type Table = Vec<(String, Runner, Stepper)>;

static REGISTRY: LazyLock<RwLock<Table>> = LazyLock::new(|| {
    RwLock::new(
        BUILT_IN
            .iter()
            .map(|(n, r, s)| (n.to_string(), *r, *s))
            .collect(),
    )
});

/// Adds (or replaces) algorithm `A` under `name`.
pub fn register<A: Algorithm>(name: &str) {
    let mut table = REGISTRY.write().unwrap_or_else(|e| e.into_inner());
    table.retain(|(n, _, _)| n != name);
    table.push((name.to_string(), run_with::<A>, step_with::<A>));
}

/// The runner of algorithm `name`, if there is one.
pub fn runner(name: &str) -> Option<Runner> {
    let table = REGISTRY.read().unwrap_or_else(|e| e.into_inner());
    table.iter().find(|(n, _, _)| n == name).map(|(_, r, _)| *r)
}

/// The stepper of algorithm `name`, if there is one.
pub fn stepper(name: &str) -> Option<Stepper> {
    let table = REGISTRY.read().unwrap_or_else(|e| e.into_inner());
    table.iter().find(|(n, _, _)| n == name).map(|(_, _, s)| *s)
}

/// Every registered algorithm's name, in registration order.
pub fn names() -> Vec<String> {
    let table = REGISTRY.read().unwrap_or_else(|e| e.into_inner());
    table.iter().map(|(n, _, _)| n.clone()).collect()
}
