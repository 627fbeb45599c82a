"""A trial stepped from Python: `Sim(config)`, one control tick (0.1 s) at a time.

Stepping a trial to its end gives the same `TrialResult`, bit for bit, as running
it (`TrialConfig.run`). Between ticks, `state()` is the whole swarm (global: for
the user), `observations(i)` exactly what robot i's controller received at the
last tick (local: all a controller ever sees). With the algorithm
`stirling2010_external`, `set_actions` hands explorers their translation vectors
(docs/core-api.md, "Sim").
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from beaconswarm import _core, checks, core
from beaconswarm.api import Energy, TrialConfig, TrialResult
from beaconswarm.errors import UserError

# The codes of `SimState.life`, in order.
LIFE_STATES = ("waiting", "taking_off", "flying", "attaching", "beacon", "detaching",
               "landing", "landed", "failed")
FLYING = LIFE_STATES.index("flying")
EXTERNAL = "stirling2010_external"  # the algorithm whose explorers take actions
MAX_TICKS = 2**64 - 1  # the most ticks one `step` call hands the core (it takes a u64)


@dataclass(frozen=True)
class SimState:
    """The swarm between two ticks, robot 0 the base beacon (R robots)."""

    t: float  # s
    ticks: int
    pos: np.ndarray  # (R, 3) m
    vel: np.ndarray  # (R, 3) m/s
    life: np.ndarray  # (R,) uint8, an index into LIFE_STATES
    fwd: np.ndarray  # (R,) uint8 a beacon's forwards hop-count (0 for others)
    rev: np.ndarray  # (R,) uint8 a beacon's reverse hop-count
    dir: np.ndarray  # (R,) int8 a beacon's desired direction 0-3 N E S W, -1 none
    target: np.ndarray  # (R, 2) m: the translation vector each flight computer follows
    flown_s: np.ndarray  # (R,) s: each battery's flight so far
    energy_j: Energy  # the swarm's so far, as the result counts it (the base left out)
    flight_time_s: float
    coverage: float  # share of the free floor seen
    floor_m2: float  # the free floor's area
    collisions: int


@dataclass(frozen=True)
class Observation:
    """Exactly what one robot's controller received at one tick (K robots heard)."""

    role: str  # "explorer" or "beacon"
    tick: int  # the tick it was received at (0 the first)
    source: int  # the robot's own radio address
    ir: np.ndarray  # (8,) m: infrared readings N, NE, E, SE, S, SW, W, NW
    dt: float  # s: the control period
    flown_s: float  # s: the battery gauge (explorers; 0 for a beacon)
    heard_source: np.ndarray  # (K,) radio addresses
    heard_rel: np.ndarray  # (K, 2) m: relative positions (range-and-bearing sensor)
    heard_dz: np.ndarray  # (K,) m: height differences
    heard_msg: np.ndarray  # (K,) structured: the messages (MESSAGE_DTYPE)


MESSAGE_DTYPE = np.dtype([("beacon", bool), ("redeploying", bool), ("dir", np.uint8),
                          ("fwd", np.uint8), ("rev", np.uint8), ("room_rev", np.uint8),
                          ("goal_cm", np.uint8)])


def _config_json(config: TrialConfig | Mapping[str, Any]) -> str:
    """A config (typed or the core's dict) as the core's JSON, limits in force."""
    d = config.to_dict() if isinstance(config, TrialConfig) else dict(config)
    return core._trial_json(d)


def _bytes(data: bytes) -> np.ndarray:
    """A byte string from the core (its lists of u8) as a uint8 array."""
    return np.frombuffer(data, dtype=np.uint8).copy()


def _observation(d: Mapping[str, Any]) -> Observation:
    """An observation from the core's dict."""
    heard = d["heard"]
    rel = np.array([(h[1], h[2]) for h in heard], dtype=np.float64).reshape(-1, 2)
    return Observation(
        role=d["role"], tick=d["tick"], source=d["source"],
        ir=np.array(d["dist"], dtype=np.float64), dt=d["dt"], flown_s=d["flown_s"],
        heard_source=np.array([h[0] for h in heard], dtype=np.uint32), heard_rel=rel,
        heard_dz=np.array([h[3] for h in heard], dtype=np.float64),
        heard_msg=np.array([h[4] for h in heard], dtype=MESSAGE_DTYPE),
    )


class Sim:
    """One trial, stepped from Python; `config` a TrialConfig or the core's dict."""

    def __init__(self, config: TrialConfig | Mapping[str, Any]) -> None:
        """Sets the trial up (checked as `run` checks it: UserError naming the key)."""
        self._sim = core._call(_core.Sim, _config_json(config))
        self._config = config
        self._robots = int(self._sim.robots)
        self._result: TrialResult | None = None

    @property
    def config(self) -> TrialConfig | Mapping[str, Any]:
        """The trial's config, as given."""
        return self._config

    def step(self, n: int = 1) -> int:
        """Runs up to `n` control ticks, fewer if the trial ends; returns how many ran.

        Any count is taken (a trial always ends: its time cap), so a huge one runs it out."""
        if isinstance(n, np.integer):
            n = int(n)
        if isinstance(n, bool) or not isinstance(n, int) or n < 0:
            raise UserError(f"n: expected a whole number of ticks >= 0, got {checks.short(n)}")
        return self._sim.step(min(n, MAX_TICKS))

    @property
    def time(self) -> float:
        """Simulated seconds so far."""
        return float(self._sim.time)

    @property
    def done(self) -> bool:
        """Whether the trial has ended."""
        return bool(self._sim.done)

    @property
    def end_reason(self) -> str | None:
        """Why the trial ended (one of `endings.END_REASONS`), None while it runs."""
        return self._sim.end_reason

    @property
    def robots(self) -> int:
        """Robots in the trial, the base beacon (robot 0) included."""
        return self._robots

    def result(self) -> TrialResult:
        """The trial's result; the trial must be done (ValueError before)."""
        if self._result is None:
            if not self.done:
                raise UserError("the trial is not over yet: step it until `done`")
            self._result = TrialResult.from_dict(json.loads(self._sim.result()))
        return self._result

    def result_dict(self) -> dict[str, Any]:
        """The trial's result as the core's JSON object (what `core.run_trial` returns)."""
        self.result()
        return json.loads(self._sim.result())

    def state(self) -> SimState:
        """The whole swarm now (global state; no controller sees it)."""
        d = core._call(self._sim.state)
        return SimState(
            t=d["t"], ticks=d["ticks"],
            pos=np.array(d["pos"], dtype=np.float64).reshape(-1, 3),
            vel=np.array(d["vel"], dtype=np.float64).reshape(-1, 3),
            life=_bytes(d["life"]), fwd=_bytes(d["fwd"]), rev=_bytes(d["rev"]),
            dir=np.array(d["dir"], dtype=np.int8),
            target=np.array(d["target"], dtype=np.float64).reshape(-1, 2),
            flown_s=np.array(d["flown_s"], dtype=np.float64),
            energy_j=Energy(*d["energy_j"]), flight_time_s=d["flight_time_s"],
            coverage=d["coverage"], floor_m2=d["floor_m2"], collisions=d["collisions"],
        )

    def observations(self, i: int) -> Observation | None:
        """What robot `i`'s controller received at the last tick; None if it ran none."""
        d = core._call(self._sim.observation, self._robot(i))
        return None if d is None else _observation(d)

    def observation_dict(self, i: int) -> dict[str, Any] | None:
        """`observations(i)` as the core's dict (no arrays: quicker, for environments).

        Keys: role, tick, source, dist (8 m), dt, flown_s, and heard: a list of
        (source, rel_x, rel_y, dz, (beacon, redeploying, dir, fwd, rev, room_rev, goal_cm)).
        """
        return core._call(self._sim.observation, self._robot(i))

    def set_actions(self, actions: Mapping[int, Any]) -> None:
        """Hands explorers their translation vectors T (m), `{robot: (tx, ty)}`, from the
        next tick on (until set again); only `stirling2010_external` takes them."""
        items = [(self._robot(i), *_action(i, t)) for i, t in actions.items()]
        core._call(self._sim.set_actions, items)  # all or none: the core checks each first

    def fail(self, i: int) -> None:
        """Makes robot i fail now (a beacon, not the base, or a robot in the air): it
        stops sensing, sending and acting, and falls to the floor."""
        core._call(self._sim.fail, self._robot(i))

    def serve(self, host: str = "127.0.0.1", port: int = 8765, speed: float = 1.0,
              wait: bool = True, keys: bool = False) -> TrialResult:
        """Run the trial to its end streamed live through a Foxglove WebSocket server on
        host:port, at `speed` simulated seconds per second; its result, equal to `run()`'s.

        With `wait` it starts when a viewer subscribes; `keys` reads pause (space), step
        (s) and speed (+, -) from stdin. Needs the robotics extra (docs/viewer.md, "Live")."""
        from beaconswarm.robotics.live import serve

        return serve(self, host=host, port=port, speed=speed, wait=wait, keys=keys)

    def _robot(self, i: int) -> int:
        """`i` as a robot index (ValueError naming it if it is none)."""
        if type(i) is not int and (isinstance(i, bool) or not isinstance(i, np.integer)) \
                or not 0 <= i < self._robots:
            raise UserError(f"robot {i!r}: robots are 0..{self._robots - 1}")
        return int(i)


def _action(i: Any, t: Any) -> tuple[float, float]:
    """One action as (tx, ty) floats; UserError naming the robot if it is not two numbers."""
    a = checks.actions(t, (2,), f"robot {i!r}'s action (tx, ty)")
    return float(a[0]), float(a[1])
