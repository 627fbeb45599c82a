//! A Python controller pair as the core's batched controller (issue 24). The core
//! calls the bridge object of `beaconswarm/controllers.py` once per role and tick,
//! with the GIL taken for the call only: the batch goes over as bytes (little-endian
//! arrays the bridge views with NumPy, no copy), the decisions come back as bytes.
//! The bridge checks what the user's controller returned and words its errors; this
//! side checks only that each array has the length it must have.

use beaconswarm_core::control::batch::{Act, Batch, BatchController, BeaconOut, ExplorerOut};
use beaconswarm_core::control::{Activity, BeaconReport, Message, Relay};
use beaconswarm_core::geom::Vec2;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyTuple};

/// The bridge object and the error that stopped the trial, if one did.
pub struct PyPair {
    bridge: Py<PyAny>,
    width: usize,
    /// A BaseException that is no Exception (KeyboardInterrupt, SystemExit): re-raised.
    pub interrupt: Option<PyErr>,
}

impl PyPair {
    pub fn new(bridge: Py<PyAny>, width: usize) -> Self {
        PyPair {
            bridge,
            width,
            interrupt: None,
        }
    }

    /// The error's one line; an interrupt is kept to be raised again.
    fn fail(&mut self, py: Python<'_>, e: PyErr) -> String {
        let text = e
            .value(py)
            .str()
            .map(|s| s.to_string())
            .unwrap_or_else(|_| "an error without a message".into());
        if !e.is_instance_of::<PyException>(py) {
            self.interrupt = Some(e);
        }
        text
    }

    /// Calls the bridge's `method` with `args`; its answer, a tuple of bytes.
    fn call<'py>(
        &mut self,
        py: Python<'py>,
        method: &str,
        args: Bound<'py, PyTuple>,
    ) -> Result<Vec<Vec<u8>>, String> {
        let answer = self.bridge.call_method1(py, method, args);
        let answer = answer.map_err(|e| self.fail(py, e))?;
        answer
            .bind(py)
            .extract::<Vec<Vec<u8>>>()
            .map_err(|_| format!("{method} answered something other than arrays"))
    }
}

fn f64_bytes(values: impl Iterator<Item = f64>) -> Vec<u8> {
    values.flat_map(f64::to_le_bytes).collect()
}

fn u32_bytes(values: impl Iterator<Item = u32>) -> Vec<u8> {
    values.flat_map(u32::to_le_bytes).collect()
}

fn f64s(bytes: &[u8]) -> impl Iterator<Item = f64> + '_ {
    bytes
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap_or_default()))
}

/// The message fields a robot sends, as the bridge packs them (6 bytes).
const MSG_FIELDS: usize = 6;
/// The fields of a heard message, as the bridge unpacks them (7 bytes).
const HEARD_FIELDS: usize = 7;

/// The batch as the bridge's arguments: sizes, then one bytes object per array.
fn batch_args<'py>(py: Python<'py>, b: &Batch) -> PyResult<Bound<'py, PyTuple>> {
    // At least one entry per robot (padding if it heard none): no array has a zero axis.
    let (n, k) = (b.len(), b.most_heard().max(1));
    let mut source = Vec::with_capacity(n * k);
    let (mut rel, mut dz, mut msg) = (
        Vec::new(),
        Vec::new(),
        Vec::with_capacity(n * k * HEARD_FIELDS),
    );
    for r in 0..n {
        let heard = b.heard_by(r);
        for j in 0..k {
            let h = heard.get(j);
            source.push(h.map_or(u32::MAX, |h| h.source));
            let at = h.map_or(Vec2::default(), |h| h.rel);
            rel.extend([at.x, at.y]);
            dz.push(h.map_or(0.0, |h| h.dz));
            let m = h.map_or(Message::default(), |h| h.msg);
            msg.extend([
                u8::from(m.beacon),
                u8::from(m.redeploying),
                m.dir,
                m.fwd,
                m.rev,
                m.room_rev,
                m.goal_cm,
            ]);
        }
    }
    let counts = (0..n).map(|r| b.heard_by(r).len() as u32);
    let bytes = |v: Vec<u8>| PyBytes::new(py, &v).into_any();
    let arrays = [
        bytes(u32_bytes(b.source.iter().copied())),
        bytes(f64_bytes(b.ir.iter().flatten().copied())),
        bytes(f64_bytes(b.flown_s.iter().copied())),
        bytes(b.attached.iter().map(|&a| u8::from(a)).collect()),
        bytes(u32_bytes(counts)),
        bytes(u32_bytes(source.into_iter())),
        bytes(f64_bytes(rel.into_iter())),
        bytes(f64_bytes(dz.into_iter())),
        bytes(msg),
        bytes(f64_bytes(b.memory.iter().copied())),
    ];
    let sizes = (b.tick, b.dt, n, k, b.width);
    let mut items = vec![sizes.into_pyobject(py)?.into_any()];
    items.extend(arrays);
    PyTuple::new(py, items)
}

/// Checks that answer `arrays` has one array per name, each of the length given.
fn lengths(method: &str, arrays: &[Vec<u8>], want: &[(&str, usize)]) -> Result<(), String> {
    if arrays.len() != want.len() {
        return Err(format!(
            "{method} answered {} arrays, expected {}",
            arrays.len(),
            want.len()
        ));
    }
    for (a, (name, len)) in arrays.iter().zip(want) {
        if a.len() != *len {
            return Err(format!(
                "{method} answered {} bytes of {name}, expected {len}",
                a.len()
            ));
        }
    }
    Ok(())
}

/// A message from the bridge's 6 fields: redeploying, dir, fwd, rev, room_rev, goal_cm.
fn message(f: &[u8]) -> Message {
    Message {
        beacon: false,
        redeploying: f[0] != 0,
        dir: f[1],
        fwd: f[2],
        rev: f[3],
        room_rev: f[4],
        goal_cm: f[5],
        // The demand launch's request and the crowd hold's bits are not in the bridge's
        // fields (yet): Python pairs cannot run with them (beaconswarm.controllers refuses).
        demand: false,
        crowd: false,
        held: false,
    }
}

fn activity(code: u8) -> Activity {
    match code {
        1 => Activity::Hold,
        2 => Activity::Lost,
        _ => Activity::Travel,
    }
}

fn act(code: u8) -> Result<Act, String> {
    Ok(match code {
        0 => Act::Fly,
        1 => Act::Attach,
        2 => Act::Land,
        3 => Act::LandSpent,
        _ => return Err(format!("explore answered the act {code}, expected 0 to 3")),
    })
}

impl BatchController for PyPair {
    fn width(&self) -> usize {
        self.width
    }

    fn base_memory(&mut self, slot: &mut [f64]) -> Result<(), String> {
        let arrays = Python::attach(|py| self.call(py, "base_memory", PyTuple::empty(py)))?;
        lengths("base_memory", &arrays, &[("memory", slot.len() * 8)])?;
        for (s, v) in slot.iter_mut().zip(f64s(&arrays[0])) {
            *s = v;
        }
        Ok(())
    }

    fn explore(
        &mut self,
        b: &Batch,
        out: &mut Vec<ExplorerOut>,
        mem: &mut [f64],
    ) -> Result<(), String> {
        let arrays = Python::attach(|py| {
            let args = batch_args(py, b).map_err(|e| self.fail(py, e))?;
            self.call(py, "explore", args)
        })?;
        let n = b.len();
        let want = [
            ("t", n * 16),
            ("act", n),
            ("msg", n * MSG_FIELDS),
            ("activity", n),
            ("memory", mem.len() * 8),
        ];
        lengths("explore", &arrays, &want)?;
        let t: Vec<f64> = f64s(&arrays[0]).collect();
        out.clear();
        for r in 0..n {
            out.push(ExplorerOut {
                t: Vec2::new(t[2 * r], t[2 * r + 1]),
                act: act(arrays[1][r])?,
                msg: message(&arrays[2][r * MSG_FIELDS..(r + 1) * MSG_FIELDS]),
                activity: activity(arrays[3][r]),
            });
        }
        for (m, v) in mem.iter_mut().zip(f64s(&arrays[4])) {
            *m = v;
        }
        Ok(())
    }

    fn relay(
        &mut self,
        b: &Batch,
        out: &mut Vec<BeaconOut>,
        mem: &mut [f64],
    ) -> Result<(), String> {
        let arrays = Python::attach(|py| {
            let args = batch_args(py, b).map_err(|e| self.fail(py, e))?;
            self.call(py, "relay", args)
        })?;
        let n = b.len();
        let want = [
            ("msg", n * MSG_FIELDS),
            ("flags", n),
            ("lost", n * 8),
            ("t", n * 16),
            ("report", n),
            ("links", n * 32),
            ("memory", mem.len() * 8),
        ];
        lengths("relay", &arrays, &want)?;
        let climb: Vec<f64> = f64s(&arrays[3]).collect();
        out.clear();
        for r in 0..n {
            let msg = Message {
                beacon: true,
                ..message(&arrays[0][r * MSG_FIELDS..(r + 1) * MSG_FIELDS])
            };
            let flags = arrays[1][r];
            let lost =
                i64::from_le_bytes(arrays[2][r * 8..(r + 1) * 8].try_into().unwrap_or_default());
            let bits = arrays[4][r];
            let link = |d: usize| {
                let at = (4 * r + d) * 8;
                let source =
                    i64::from_le_bytes(arrays[5][at..at + 8].try_into().unwrap_or_default());
                u32::try_from(source).ok()
            };
            out.push(BeaconOut {
                relay: Relay {
                    msg,
                    detach: flags & 1 != 0,
                    pending: flags & 2 != 0,
                    detach_wait: flags & 4 != 0,
                    gave_up: flags & 8 != 0,
                    lost: u32::try_from(lost).ok(),
                },
                climb: Vec2::new(climb[2 * r], climb[2 * r + 1]),
                report: BeaconReport {
                    fwd: msg.fwd,
                    rev: msg.rev,
                    dir: Some(msg.dir),
                    redeploying: msg.redeploying,
                    open_space: bits & 16 != 0,
                    links: std::array::from_fn(link),
                    frontier_dirs: std::array::from_fn(|d| bits >> d & 1 != 0),
                },
            });
        }
        for (m, v) in mem.iter_mut().zip(f64s(&arrays[6])) {
            *m = v;
        }
        Ok(())
    }
}
