//! `Sim`: a trial stepped from Python (docs/core-api.md, "Sim"). The trial is
//! `Send` and sits behind a mutex, so a `Sim` is an ordinary (sendable) pyclass
//! that may move between Python threads; `step` and `result` release the GIL.
//!
//! No thread ever waits for the mutex while it holds the GIL: a method that finds
//! the trial busy (another thread stepping or finishing it, with the GIL released)
//! waits with the GIL released too, so the busy thread can take the GIL back when
//! it is done, and no two threads can wait for each other.

use beaconswarm_core::api;
use beaconswarm_core::geom::Vec2;
use beaconswarm_core::trial::{EndReason, Life, Role, Snapshot, Steppable};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::{Mutex, MutexGuard, TryLockError};

/// A trial running, or its result once it was finished (with its last state).
enum Stepped {
    Running(Box<dyn Steppable>),
    Done {
        result: String,
        last: Box<Snapshot>,
        reason: EndReason,
    },
}

/// One trial, stepped one control tick at a time.
#[pyclass(module = "beaconswarm._core")]
pub struct Sim {
    inner: Mutex<Stepped>,
}

fn err(message: impl Into<String>) -> PyErr {
    PyValueError::new_err(message.into())
}

/// A life state's code in `state()["life"]` (the order of `Life`'s variants).
fn life_code(l: Life) -> u8 {
    [
        Life::Waiting,
        Life::TakingOff,
        Life::Flying,
        Life::Attaching,
        Life::Beacon,
        Life::Detaching,
        Life::Landing,
        Life::Landed,
        Life::Failed,
    ]
    .iter()
    .position(|x| *x == l)
    .unwrap_or(0) as u8
}

impl Sim {
    /// The trial, locked; while another thread holds it, waits with the GIL released.
    fn lock(&self, py: Python<'_>) -> MutexGuard<'_, Stepped> {
        loop {
            match self.inner.try_lock() {
                Ok(guard) => return guard,
                Err(TryLockError::Poisoned(e)) => return e.into_inner(),
                Err(TryLockError::WouldBlock) => {
                    // Wait until the holder lets go, without the GIL, then try again.
                    py.detach(|| drop(self.inner.lock()));
                }
            }
        }
    }

    fn running(guard: &mut Stepped) -> PyResult<&mut Box<dyn Steppable>> {
        match guard {
            Stepped::Running(t) => Ok(t),
            Stepped::Done { .. } => Err(err("the trial is over and finished: make a new Sim")),
        }
    }

    /// The trial, still running: refused once it has ended (its result is then fixed).
    fn live<'a>(guard: &'a mut Stepped, what: &str) -> PyResult<&'a mut Box<dyn Steppable>> {
        let trial = Self::running(guard)?;
        if trial.end_reason().is_some() {
            return Err(err(format!(
                "the trial is over: {what} would change its result; make a new Sim"
            )));
        }
        Ok(trial)
    }
}

#[pymethods]
impl Sim {
    /// A trial from its JSON config (checked as `run_trial` checks it).
    #[new]
    fn new(py: Python<'_>, config_json: &str) -> PyResult<Self> {
        let trial = py.detach(|| api::steppable(config_json)).map_err(err)?;
        Ok(Sim {
            inner: Mutex::new(Stepped::Running(trial)),
        })
    }

    /// Runs up to `n` control ticks, fewer if the trial ends; returns how many ran.
    #[pyo3(signature = (n=1))]
    fn step(&self, py: Python<'_>, n: u64) -> u64 {
        py.detach(|| {
            let mut guard = self.inner.lock().unwrap_or_else(|e| e.into_inner());
            let Stepped::Running(trial) = &mut *guard else {
                return 0;
            };
            let mut ran = 0;
            while ran < n && trial.end_reason().is_none() {
                trial.tick();
                ran += 1;
            }
            ran
        })
    }

    /// Whether the trial has ended.
    #[getter]
    fn done(&self, py: Python<'_>) -> bool {
        match &*self.lock(py) {
            Stepped::Running(t) => t.end_reason().is_some(),
            Stepped::Done { .. } => true,
        }
    }

    /// Why the trial ended ("complete", "finished", "time_cap"), None while it runs.
    #[getter]
    fn end_reason(&self, py: Python<'_>) -> Option<String> {
        let reason = match &*self.lock(py) {
            Stepped::Running(t) => t.end_reason()?,
            Stepped::Done { reason, .. } => *reason,
        };
        serde_json::to_value(reason)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
    }

    /// Simulated seconds so far.
    #[getter]
    fn time(&self, py: Python<'_>) -> f64 {
        match &*self.lock(py) {
            Stepped::Running(t) => t.time(),
            Stepped::Done { last, .. } => last.t,
        }
    }

    /// Robots in the trial, the base beacon (robot 0) included.
    #[getter]
    fn robots(&self, py: Python<'_>) -> usize {
        match &*self.lock(py) {
            Stepped::Running(t) => t.len(),
            Stepped::Done { last, .. } => last.life.len(),
        }
    }

    /// The trial's result as JSON; the trial must be over.
    fn result(&self, py: Python<'_>) -> PyResult<String> {
        let mut guard = self.lock(py);
        if let Stepped::Done { result, .. } = &*guard {
            return Ok(result.clone());
        }
        let trial = Self::running(&mut guard)?;
        let reason = trial
            .end_reason()
            .ok_or_else(|| err("the trial is not over yet: step it until done"))?;
        let last = Box::new(trial.snapshot());
        let Stepped::Running(trial) = std::mem::replace(
            &mut *guard,
            Stepped::Done {
                result: String::new(),
                last: Box::default(),
                reason,
            },
        ) else {
            unreachable!("checked above")
        };
        let result = py.detach(|| serde_json::to_string(&trial.finish(reason)));
        let result = result.map_err(|e| err(e.to_string()))?;
        *guard = Stepped::Done {
            result: result.clone(),
            last,
            reason,
        };
        Ok(result)
    }

    /// The swarm now: flat lists the Python layer turns into arrays.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = match &*self.lock(py) {
            Stepped::Running(t) => t.snapshot(),
            Stepped::Done { last, .. } => (**last).clone(),
        };
        let d = PyDict::new(py);
        d.set_item("t", s.t)?;
        d.set_item("ticks", s.ticks)?;
        d.set_item("pos", s.pos.concat())?;
        d.set_item("vel", s.vel.concat())?;
        d.set_item(
            "life",
            s.life.iter().map(|l| life_code(*l)).collect::<Vec<_>>(),
        )?;
        d.set_item("fwd", s.fwd)?;
        d.set_item("rev", s.rev)?;
        d.set_item("dir", s.dir)?;
        d.set_item("target", s.target.concat())?;
        d.set_item("flown_s", s.flown_s)?;
        let e = s.energy_j;
        d.set_item("energy_j", (e.flight, e.beacon, e.ground, e.total))?;
        d.set_item("flight_time_s", s.flight_time_s)?;
        d.set_item("coverage", s.coverage)?;
        d.set_item("floor_m2", s.floor_m2)?;
        d.set_item("collisions", s.collisions)?;
        Ok(d)
    }

    /// What robot `i`'s controller received at the last tick, or None if it ran none.
    fn observation<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Option<Bound<'py, PyDict>>> {
        let mut guard = self.lock(py);
        let trial = Self::running(&mut guard)?;
        if i >= trial.len() {
            return Err(err(format!("robot {i}: robots are 0..{}", trial.len())));
        }
        let Some(o) = trial.observation(i) else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        let role = match o.role {
            Role::Explorer => "explorer",
            Role::Beacon => "beacon",
            Role::Idle => "idle",
        };
        d.set_item("role", role)?;
        d.set_item("tick", o.tick)?;
        d.set_item("source", o.source)?;
        d.set_item("dist", o.dist.to_vec())?;
        d.set_item("dt", o.dt)?;
        d.set_item("flown_s", o.flown_s)?;
        let heard: Vec<_> = o
            .heard
            .iter()
            .map(|h| {
                let m = h.msg;
                let msg = (
                    m.beacon,
                    m.redeploying,
                    m.dir,
                    m.fwd,
                    m.rev,
                    m.room_rev,
                    m.goal_cm,
                );
                (h.source, h.rel.x, h.rel.y, h.dz, msg)
            })
            .collect();
        d.set_item("heard", heard)?;
        Ok(Some(d))
    }

    /// Hands explorers their translation vectors: `(robot, tx, ty)` each (m). All or
    /// none: every action is checked before any is handed over.
    fn set_actions(&self, py: Python<'_>, actions: Vec<(usize, f64, f64)>) -> PyResult<()> {
        let mut guard = self.lock(py);
        let trial = Self::live(&mut guard, "an action")?;
        let robots = trial.len();
        for &(i, x, y) in &actions {
            if i == 0 || i >= robots {
                return Err(err(format!(
                    "robot {i} is not an explorer slot: robots are 1..={}",
                    robots - 1
                )));
            }
            if !(x.is_finite() && y.is_finite()) {
                return Err(err(format!("robot {i}'s action ({x}, {y}) is not finite")));
            }
        }
        for (i, x, y) in actions {
            trial.set_action(i, Vec2::new(x, y)).map_err(err)?;
        }
        Ok(())
    }

    /// Robot `i` fails now: a beacon (not the base) or a robot in the air.
    fn fail(&self, py: Python<'_>, i: usize) -> PyResult<()> {
        let mut guard = self.lock(py);
        Self::live(&mut guard, "a failure")?.fail(i).map_err(err)
    }
}
