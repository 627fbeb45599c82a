//! `VecEnv`: many trials stepped together for learning (issue 24; core `envs`). One
//! `step` call steps every environment in parallel on all cores with the GIL
//! released; arrays cross as little-endian bytes that the Python layer views with
//! NumPy (`beaconswarm/envs/vec.py`).

use beaconswarm_core::api;
use beaconswarm_core::envs::{self, Step};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyTuple};
use std::sync::Mutex;

/// N environments whose explorers are agents.
#[pyclass(module = "beaconswarm._core")]
pub struct VecEnv {
    inner: Mutex<envs::VecEnv>,
    n_envs: usize,
    agents: usize,
    low: Vec<f32>,
    high: Vec<f32>,
}

fn err(e: String) -> PyErr {
    PyValueError::new_err(e)
}

/// A step's arrays as bytes, in `Step`'s order.
fn step_bytes<'py>(py: Python<'py>, s: Step) -> PyResult<Bound<'py, PyTuple>> {
    let b = |v: Vec<u8>| PyBytes::new(py, &v).into_any();
    let f32s = |v: Vec<f32>| b(v.into_iter().flat_map(f32::to_le_bytes).collect());
    let f64s = |v: Vec<f64>| b(v.into_iter().flat_map(f64::to_le_bytes).collect());
    let u64s = |v: Vec<u64>| b(v.into_iter().flat_map(u64::to_le_bytes).collect());
    PyTuple::new(
        py,
        [
            f32s(s.obs),
            f32s(s.reward),
            b(s.terminated),
            b(s.truncated),
            b(s.active),
            b(s.done),
            f32s(s.final_obs),
            f64s(s.episode_return),
            u64s(s.episode_steps),
            b(s.end_reason),
            f64s(s.coverage),
            u64s(s.seed),
        ],
    )
}

#[pymethods]
impl VecEnv {
    /// `n_envs` environments of the trial config (JSON); `learner`: robot 1 the one agent.
    #[new]
    fn new(
        py: Python<'_>,
        config_json: &str,
        n_envs: usize,
        seed: u64,
        learner: bool,
        energy_weight: f64,
        action_limit_m: f64,
    ) -> PyResult<Self> {
        let env = py
            .detach(|| {
                api::vec_env(
                    config_json,
                    n_envs,
                    seed,
                    learner,
                    energy_weight,
                    action_limit_m,
                )
            })
            .map_err(err)?;
        Ok(VecEnv {
            n_envs: env.len(),
            agents: env.agents(),
            low: env.bounds().low.to_vec(),
            high: env.bounds().high.to_vec(),
            inner: Mutex::new(env),
        })
    }

    /// Environments.
    #[getter]
    fn n_envs(&self) -> usize {
        self.n_envs
    }

    /// Agents per environment.
    #[getter]
    fn agents(&self) -> usize {
        self.agents
    }

    /// The observation's lower and upper bounds (24 numbers each).
    #[getter]
    fn bounds(&self) -> (Vec<f32>, Vec<f32>) {
        (self.low.clone(), self.high.clone())
    }

    /// Starts environment `env` over with `seed` (all if None, the e-th `seed + e`).
    #[pyo3(signature = (env, seed))]
    fn reset<'py>(
        &self,
        py: Python<'py>,
        env: Option<usize>,
        seed: u64,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let out = py.detach(|| {
            let mut inner = self.inner.lock().unwrap_or_else(|e| e.into_inner());
            inner.reset(env, seed)
        });
        step_bytes(py, out.map_err(err)?)
    }

    /// One step of every environment; `actions` the bytes of [E, A, 2] little-endian f64.
    fn step<'py>(&self, py: Python<'py>, actions: &[u8]) -> PyResult<Bound<'py, PyTuple>> {
        let actions: Vec<f64> = actions
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap_or_default()))
            .collect();
        let out = py.detach(|| {
            let mut inner = self.inner.lock().unwrap_or_else(|e| e.into_inner());
            inner.step(&actions)
        });
        step_bytes(py, out.map_err(err)?)
    }
}
