//! Thin PyO3 bindings: JSON strings in, JSON strings out; the GIL is released
//! while the core works, so Python threads run trials in parallel. `Sim` (sim.rs)
//! is a trial stepped from Python.

mod controller;
mod sim;
mod vec_env;

use beaconswarm_core::api;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

fn to_py<T>(r: Result<T, String>) -> PyResult<T> {
    r.map_err(PyValueError::new_err)
}

/// A generated building as map text.
#[pyfunction]
#[pyo3(signature = (kind, seed, complexity="medium", obstacles="medium", params_json=None))]
fn generate_map(
    py: Python<'_>,
    kind: &str,
    seed: u64,
    complexity: &str,
    obstacles: &str,
    params_json: Option<&str>,
) -> PyResult<String> {
    to_py(py.detach(|| api::generate_map(kind, seed, complexity, obstacles, params_json)))
}

/// Validates map text and returns it in canonical form.
#[pyfunction]
#[pyo3(signature = (text, source="<map>", limits_json=None))]
fn parse_map(text: &str, source: &str, limits_json: Option<&str>) -> PyResult<String> {
    to_py(api::parse_map_limited(text, source, limits_json))
}

/// The core's size limits as JSON: `{"default": {...}, "ceiling": {...}}`.
#[pyfunction]
fn default_limits() -> String {
    api::default_limits()
}

/// JSON statistics over generated buildings.
#[pyfunction]
#[pyo3(signature = (kind, samples, seed, complexity="medium", obstacles="medium", params_json=None))]
fn map_stats(
    py: Python<'_>,
    kind: &str,
    samples: usize,
    seed: u64,
    complexity: &str,
    obstacles: &str,
    params_json: Option<&str>,
) -> PyResult<String> {
    to_py(py.detach(|| api::map_stats(kind, samples, seed, complexity, obstacles, params_json)))
}

/// Runs one trial; config and result are JSON strings.
#[pyfunction]
fn run_trial(py: Python<'_>, config_json: &str) -> PyResult<String> {
    to_py(py.detach(|| api::run_trial(config_json)))
}

/// One outcome per job: `(true, output)`, or `(false, the error)` (a panic included).
type Outcomes = Vec<(bool, String)>;

/// `job` over every config on `threads` threads (0: all cores), in input order. Each
/// config gets its own outcome, so one bad config (or a panic) loses no other result.
fn each_in_parallel(
    configs: &[String],
    threads: usize,
    job: fn(&str) -> Result<String, String>,
) -> Result<Outcomes, String> {
    use rayon::prelude::*;
    let most = api::Limits::default().threads;
    if threads > most {
        return Err(format!(
            "threads = {threads} is above the limit of {most} (limits.threads)"
        ));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| e.to_string())?;
    let one = |c: &String| match std::panic::catch_unwind(|| job(c)) {
        Ok(Ok(out)) => (true, out),
        Ok(Err(e)) => (false, e),
        Err(panic) => (false, format!("the core panicked: {}", panic_text(&panic))),
    };
    Ok(pool.install(|| configs.par_iter().map(one).collect()))
}

/// A panic's message, where it has one.
fn panic_text(panic: &Box<dyn std::any::Any + Send>) -> String {
    panic
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "no message".into())
}

/// Runs many trials in parallel: per config, `(true, result)` or `(false, error)`.
#[pyfunction]
#[pyo3(signature = (config_jsons, threads=0))]
fn run_trials(py: Python<'_>, config_jsons: Vec<String>, threads: usize) -> PyResult<Outcomes> {
    to_py(py.detach(|| each_in_parallel(&config_jsons, threads, api::run_trial)))
}

/// Audits one trial: the trial, the rules' ideal, the reach bound and failure classes (JSON).
#[pyfunction]
fn audit_trial(py: Python<'_>, config_json: &str) -> PyResult<String> {
    to_py(py.detach(|| api::audit_trial(config_json)))
}

/// Audits many trials in parallel: per config, `(true, audit)` or `(false, error)`.
#[pyfunction]
#[pyo3(signature = (config_jsons, threads=0))]
fn audit_trials(py: Python<'_>, config_jsons: Vec<String>, threads: usize) -> PyResult<Outcomes> {
    to_py(py.detach(|| each_in_parallel(&config_jsons, threads, api::audit_trial)))
}

/// Checks a trial config without running it; raises what `run_trial` would.
#[pyfunction]
fn check_trial(config_json: &str) -> PyResult<()> {
    to_py(api::check_trial(config_json))
}

/// Runs one trial of a Python controller pair (`bridge`, beaconswarm/controllers.py) whose
/// robots keep `width` numbers of memory each; the result as JSON. A controller that
/// fails raises ValueError with the trial's one line; an interrupt is raised again.
#[pyfunction]
fn run_batched(
    py: Python<'_>,
    config_json: &str,
    bridge: Py<PyAny>,
    width: usize,
) -> PyResult<String> {
    let mut pair = controller::PyPair::new(bridge, width);
    let out = py.detach(|| api::run_batched(config_json, &mut pair));
    if let Some(interrupt) = pair.interrupt.take() {
        return Err(interrupt);
    }
    to_py(out)
}

/// The model a batched controller of this config is configured from, as JSON.
#[pyfunction]
fn batched_model(config_json: &str) -> PyResult<String> {
    to_py(api::batched_model(config_json))
}

/// Every model parameter (key, default, unit, source, allowed, meaning) as JSON.
#[pyfunction]
fn model_reference() -> String {
    api::model_reference()
}

/// Every profile (name, description, values with the paper's words), as JSON.
#[pyfunction]
fn profiles() -> String {
    api::profiles()
}

/// The defaults of a trial config's top-level keys and the registered algorithms, as JSON.
#[pyfunction]
fn trial_defaults() -> String {
    api::trial_defaults()
}

/// Times ray casts on a building (`beaconswarm bench`): JSON in, JSON out.
#[pyfunction]
fn bench_rays(py: Python<'_>, json: &str) -> PyResult<String> {
    to_py(py.detach(|| api::bench_rays(json)))
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(bench_rays, m)?)?;
    m.add_function(wrap_pyfunction!(generate_map, m)?)?;
    m.add_function(wrap_pyfunction!(parse_map, m)?)?;
    m.add_function(wrap_pyfunction!(map_stats, m)?)?;
    m.add_function(wrap_pyfunction!(run_trial, m)?)?;
    m.add_function(wrap_pyfunction!(run_trials, m)?)?;
    m.add_function(wrap_pyfunction!(audit_trial, m)?)?;
    m.add_function(wrap_pyfunction!(audit_trials, m)?)?;
    m.add_function(wrap_pyfunction!(default_limits, m)?)?;
    m.add_function(wrap_pyfunction!(check_trial, m)?)?;
    m.add_function(wrap_pyfunction!(model_reference, m)?)?;
    m.add_function(wrap_pyfunction!(trial_defaults, m)?)?;
    m.add_function(wrap_pyfunction!(profiles, m)?)?;
    m.add_function(wrap_pyfunction!(run_batched, m)?)?;
    m.add_function(wrap_pyfunction!(batched_model, m)?)?;
    m.add_class::<sim::Sim>()?;
    m.add_class::<vec_env::VecEnv>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // A panic reaches Python as this BaseException; the Python layer catches it by name.
    m.add(
        "PanicException",
        m.py().get_type::<pyo3::panic::PanicException>(),
    )?;
    Ok(())
}
