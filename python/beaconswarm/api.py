"""The typed Python API: a trial's config and result as dataclasses, checked at
the boundary (errors name the key path), results as a pandas DataFrame and
replays as NumPy arrays. docs/core-api.md describes it; docs/python-api.md is a
worked example."""

from __future__ import annotations

import dataclasses
import math
import os
import statistics
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from beaconswarm import checks, core
from beaconswarm.endings import EndReason
from beaconswarm.errors import UserError
from beaconswarm.params import algorithm_model, nested, trial_defaults
from beaconswarm.plans import FloorPlan, load_map_file

if TYPE_CHECKING:
    import pandas as pd

BeaconMode = Literal["ceiling", "hover", "land"]
_DEFAULTS = trial_defaults()


@dataclass(frozen=True)
class TrialConfig:
    """What one trial is asked to do; `run()` runs it. Defaults are the core's.

    Every field is checked when the config is made (`checks.FieldError` naming the field or
    the key path in `model`); the core checks the rest when it runs (or on `check()`). A
    field left None is left out of the core's config (the core's default applies).

    `map` is map text (3 m cells) or a `FloorPlan` (an occupancy raster with its base:
    `from_map_file` reads ROS map YAML, images and polygons)."""

    map: str | FloorPlan
    robots: int = int(_DEFAULTS["robots"])
    ilp_s: float = float(_DEFAULTS["ilp_s"])
    seed: int = 0
    beacon_mode: BeaconMode = "ceiling"
    time_cap_s: float = float(_DEFAULTS["time_cap_s"])
    replay_hz: float = 0.0
    stop_at_complete: bool = True
    algorithm: str = str(_DEFAULTS["algorithm"])
    # The model's parameters that differ from their defaults, by section:
    # {"radio": {"range_m": 5.0}} (`beaconswarm params` lists them).
    model: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    # A named set of model values laid under `model` (`beaconswarm params --profile NAME`);
    # None: the defaults.
    profile: str | None = None

    def __post_init__(self) -> None:
        """Check (and normalise: NumPy scalars, plain dicts) every field."""
        checked = {
            "robots": checks.whole(self.robots, "robots"),
            "ilp_s": checks.number(self.ilp_s, "ilp_s"),
            "seed": core.check_seed(checks.whole(self.seed, "seed", low=0), "seed"),
            "beacon_mode": checks.choice(self.beacon_mode, checks.BEACON_MODES, "beacon_mode"),
            "time_cap_s": checks.number(self.time_cap_s, "time_cap_s"),
            "replay_hz": checks.number(self.replay_hz, "replay_hz", high=checks.MAX_REPLAY_HZ,
                                       low_ok=True),
            "algorithm": checks.algorithm(self.algorithm, "algorithm"),
            "model": checks.model_values(self.model),
        }
        if self.profile is not None:
            names = [p["name"] for p in core.profiles()]
            checked["profile"] = checks.choice(self.profile, names, "profile")
        if not isinstance(self.map, (str, FloorPlan)):
            raise checks.FieldError("map", "expected map text or a FloorPlan, got "
                                    f"{type(self.map).__name__}")
        if not isinstance(self.stop_at_complete, bool):
            raise checks.FieldError("stop_at_complete",
                                    f"expected true or false, got "
                                    f"{checks.short(self.stop_at_complete)}")
        checks.within(checked["robots"], "robots", "robots")
        checks.within(checked["time_cap_s"], "time_cap_s", "time_cap_s")
        for name, value in checked.items():
            object.__setattr__(self, name, value)

    @classmethod
    def generated(cls, kind: str, seed: int, complexity: str | None = None,
                  obstacles: str | None = None, **fields: Any) -> TrialConfig:
        """A trial on a generated building of `kind`, the building's seed also the trial's.

        Size keys (`corridor_cells`, `rooms`, ..., `generator`) go to the generator; one
        that does not apply to the kind is refused, as on the command line."""
        size = {k: fields.pop(k) for k in list(fields) if k in _SIZE_KEYS}
        return cls(map=generated_map(kind, seed, complexity, obstacles, **size), seed=seed,
                   **fields)

    @classmethod
    def from_map_file(cls, path: str | os.PathLike[str],
                      base: tuple[float, float] | None = None,
                      resolution: float | None = None, **fields: Any) -> TrialConfig:
        """A trial on a map file: 3 m-cell text, or a floor plan (ROS map YAML with its
        image, an image with `resolution` m pixels, polygons in JSON or GeoJSON) with its
        base beacon at `base` (x, y in the map's frame, m). docs/floorplans.md."""
        return cls(map=load_map_file(path, base, resolution), **fields)

    def set(self, **values: Any) -> TrialConfig:
        """A copy with model parameters changed: `cfg.set(radio__range_m=5.0)`."""
        pairs = [(f"model.{key.replace('__', '.')}", v, f"{key}={checks.short(v)}")
                 for key, v in values.items()]
        return self.with_model(nested(pairs, "set"))

    def with_model(self, values: Mapping[str, Mapping[str, Any]]) -> TrialConfig:
        """A copy with these model values over the config's own (nested by section)."""
        model = {s: dict(v) for s, v in self.model.items()}
        for section, entries in values.items():
            model.setdefault(section, {}).update(entries)
        return dataclasses.replace(self, model=model)

    def with_profile(self, name: str | None) -> TrialConfig:
        """A copy under profile `name` (`"paper"`: the paper's literal rules); None: none."""
        return dataclasses.replace(self, profile=name)

    def to_dict(self) -> dict[str, Any]:
        """The config as the core's JSON object: fields left None (no profile) and an empty
        `model` are left out; the algorithm's own model defaults (`params.ALGORITHM_MODEL`)
        lie under the config's model values."""
        out = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
               if getattr(self, f.name) is not None}
        if isinstance(self.map, FloorPlan):
            out["map"] = self.map.to_core()
        out["model"] = algorithm_model(self.algorithm, self.model)
        if not out["model"]:
            del out["model"]
        return out

    def check(self) -> None:
        """Raise UserError (naming the key path) if the core would refuse this config."""
        core.check_trial(self.to_dict())

    def run(self) -> TrialResult:
        """Run the trial (a pure function of the config and seed)."""
        return TrialResult.from_dict(core.run_trial(self.to_dict()))


_SIZE_KEYS = (*checks.SIZE_KEYS, "generator")


def generated_map(kind: str, seed: int, complexity: str | None = None,
                  obstacles: str | None = None, name: Callable[[str], str] = str,
                  **size: Any) -> str:
    """A generated building's map text; a setting that does not apply to `kind`, or is
    beyond the limits, is refused (UserError naming it by `name`)."""
    core.check_seed(checks.whole(seed, name("seed"), low=0), name("seed"))
    complexity, obstacles, sizes = checks.building_settings(kind, complexity, obstacles,
                                                            size, name)
    return core.generate_map(kind, seed, complexity, obstacles, **sizes)


@dataclass(frozen=True)
class Energy:
    """A trial's energy (J), by where it went."""

    flight: float
    beacon: float
    ground: float
    total: float


@dataclass(frozen=True)
class BeaconState:
    """One beacon at the end of a trial."""

    id: int
    x: float
    y: float
    fwd: int
    rev: int
    dir: int
    redeploying: bool
    open_space: bool
    links: tuple[int, int, int, int]
    frontier_dirs: tuple[bool, bool, bool, bool]


@dataclass(frozen=True)
class Launch:
    """One take-off and why (docs/model.md, "Launching by need")."""

    robot: int
    t_s: float
    policy: str
    # Explorers the base beacon heard at its last step, and the policy's k (cue policies).
    heard: int
    k: int | None = None
    # Demand and gated: the link the request came through (N, E, S, W) or "base".
    request_from: str | None = None


@dataclass(frozen=True)
class FailedRobot:
    """A robot that failed: when, where it fell, and what it was then."""

    id: int
    t_s: float
    x: float
    y: float
    role: Literal["beacon", "explorer"]
    redeploying: bool = False  # a beacon in its redeployment phase: its place is not refilled


# The flat columns of a trial's faults (results_frame, the study's trial frame), in order.
FAULT_COLUMNS = ("beacon_failures", "explorer_failures", "failures", "failed_share",
                 "detections", "false_detections", "repairs", "repair_s_median",
                 "disconnected_s")


@dataclass(frozen=True)
class Faults:
    """A trial's robot failures, their detection and repair (docs/core-api.md)."""

    beacon_failures: int
    explorer_failures: int
    detections: int  # times a beacon declared a silent lattice link failed
    false_detections: int  # of those, declarations about a robot that had not failed
    repairs: int  # failed beacons whose place a new beacon took
    repair_times_s: tuple[float, ...]  # per repair: from the failure to the replacement attached
    disconnected_s: float  # time during which some attached beacon had no path to the base
    failed: tuple[FailedRobot, ...]

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Faults:
        """The faults from the core's `faults` object."""
        return cls(
            beacon_failures=int(d["beacon_failures"]),
            explorer_failures=int(d["explorer_failures"]),
            detections=int(d["detections"]), false_detections=int(d["false_detections"]),
            repairs=int(d["repairs"]),
            repair_times_s=tuple(float(t) for t in d["repair_times_s"]),
            disconnected_s=float(d["disconnected_s"]),
            failed=tuple(FailedRobot(id=int(f["id"]), t_s=float(f["t_s"]), x=float(f["x"]),
                                     y=float(f["y"]), role=f["role"],
                                     redeploying=bool(f.get("redeploying", False)))
                          for f in d["failed"]))

    @property
    def failures(self) -> int:
        """Robots that failed, beacons and explorers."""
        return self.beacon_failures + self.explorer_failures

    @property
    def repair_s_median(self) -> float:
        """The median time from a failure to its replacement attached (NaN: no repair).

        The one median of repair time: the command line's and `results_frame`'s."""
        times = self.repair_times_s
        return statistics.median(times) if times else math.nan

    def row(self, robots: int) -> dict[str, float | int]:
        """The faults as flat columns (FAULT_COLUMNS); `robots` is the swarm size."""
        return {"beacon_failures": self.beacon_failures,
                "explorer_failures": self.explorer_failures, "failures": self.failures,
                "failed_share": self.failures / robots if robots else math.nan,
                "detections": self.detections, "false_detections": self.false_detections,
                "repairs": self.repairs,
                "repair_s_median": self.repair_s_median,
                "disconnected_s": self.disconnected_s}


def fault_row(faults: Mapping[str, Any] | None, robots: int) -> dict[str, float | int]:
    """A result's `faults` object as flat columns; all NaN where it has none (older cores)."""
    if faults is None:
        return dict.fromkeys(FAULT_COLUMNS, math.nan)
    return Faults.from_dict(faults).row(robots)


@dataclass(frozen=True)
class ReplayArrays:
    """A replay's frames as arrays: F frames of R robots (the base is robot 0)."""

    t: np.ndarray  # (F,) s
    pos: np.ndarray  # (F, R, 3) m, float32
    state: np.ndarray  # (F, R) uint8: 0 ground, 1 explorer, 2 beacon, 3 redeploying,
    #                  4 failed
    dir: np.ndarray  # (F, R) int8: a beacon's desired direction 0-3 N E S W, -1 none
    fwd: np.ndarray  # (F, R) uint8 forwards hop-count (0 unknown or not a beacon)
    rev: np.ndarray  # (F, R) uint8 reverse hop-count
    coverage: np.ndarray  # (F,) share of the floor seen
    collisions: np.ndarray  # (F,) so far
    energy_j: np.ndarray  # (F,) so far
    flying: np.ndarray  # (F,) robots in the air


def replay_arrays(replay: Mapping[str, Any]) -> ReplayArrays:
    """The frames of a core replay (the `replay` of a result) as NumPy arrays."""
    frames = replay["frames"]
    per = lambda key, dtype: np.array([f[key] for f in frames], dtype=dtype)  # noqa: E731
    pos = np.stack([per("x", np.float32), per("y", np.float32), per("z", np.float32)], axis=-1)
    return ReplayArrays(
        t=per("t", np.float64), pos=pos, state=per("state", np.uint8), dir=per("dir", np.int8),
        fwd=per("fwd", np.uint8), rev=per("rev", np.uint8),
        coverage=per("coverage", np.float64), collisions=per("collisions", np.int64),
        energy_j=per("energy_j", np.float64), flying=per("flying", np.int64),
    )


@dataclass(frozen=True)
class TrialResult:
    """A trial's metrics (docs/core-api.md lists every field)."""

    coverage: float
    complete: bool
    coverage_cells: float
    complete_cells: bool
    coverage_time_s: float
    end_reason: EndReason
    flight_time_s: float
    collisions: int
    energy_j: Energy
    robots: int
    ilp_s: float
    seed: int
    beacon_mode: BeaconMode
    sim_time_s: float
    redeployments: int
    beacons_final: int
    landed: int
    spent_landings: int
    frontiers_given_up: int
    wall_violations: int
    ticks: int
    robot_steps: int
    core_version: str
    algorithm: str
    beacons: tuple[BeaconState, ...]
    # Robot failures, detection and repair (None from a core that does not report them).
    faults: Faults | None = None
    # Where the trial's time and its beacons' seconds went, by phase of the search (s):
    # launching, redeploy_wait, searching, patience, settle (None from older cores).
    time_parts_s: Mapping[str, float] | None = None
    beacon_parts_s: Mapping[str, float] | None = None
    # Every take-off, in order, and why (empty from older cores).
    launches: tuple[Launch, ...] = ()
    # The core's replay (None unless the config asked for one); `frames()` gives arrays.
    replay: Mapping[str, Any] | None = None

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> TrialResult:
        """A result from the core's JSON object."""
        fields_ = {f.name for f in dataclasses.fields(cls)}
        values = {k: v for k, v in d.items() if k in fields_}
        values["energy_j"] = Energy(**d["energy_j"])
        values["beacons"] = tuple(
            BeaconState(**{**b, "links": tuple(b["links"]),
                           "frontier_dirs": tuple(b["frontier_dirs"])})
            for b in d["beacons"])
        values.setdefault("algorithm", str(_DEFAULTS["algorithm"]))
        values["launches"] = tuple(Launch(**x) for x in d.get("launches") or ())
        if d.get("faults") is not None:
            values["faults"] = Faults.from_dict(d["faults"])
        return cls(**values)

    def frames(self) -> ReplayArrays:
        """The replay's frames as arrays (the config must have set `replay_hz`)."""
        if self.replay is None:
            raise ValueError("this trial has no replay: run it with replay_hz > 0")
        return replay_arrays(self.replay)

    def to_video(self, path: str | os.PathLike[str], **options: Any) -> Path:
        """Write the replay as an mp4 or a GIF (options: pictures.write_video's); the path."""
        from beaconswarm.pictures import write_video

        return write_video(self._track(), path, **options)

    def to_snapshot(self, path: str | os.PathLike[str], t: float, **options: Any) -> Path:
        """Draw the trial at time t into an SVG, PDF or PNG (options: SceneStyle's); the path."""
        from beaconswarm.pictures import SceneStyle, save_snapshot

        return save_snapshot(self._track(), t, path, SceneStyle(**options))

    def to_mcap(self, path: str | os.PathLike[str]) -> Path:
        """Write the replay as an MCAP file of ROS 2 messages (the robotics extra); the path."""
        return self._export(path, "mcap")

    def to_rrd(self, path: str | os.PathLike[str]) -> Path:
        """Write the replay as a Rerun recording (the robotics extra); the path."""
        return self._export(path, "rrd")

    def _export(self, path: str | os.PathLike[str], kind: str) -> Path:
        """The replay in a robotics file of `kind` (docs/viewer.md, "Robotics tools")."""
        from beaconswarm.robotics import export

        if self.replay is None:
            raise ValueError("this trial has no replay: run it with replay_hz > 0")
        summary = {k: v for k, v in self.row().items() if v is None or isinstance(
            v, (str, int, float, bool))}
        return export(self.replay, path, summary, "path", kind=kind)

    def _track(self) -> Any:
        """The replay as a pictures Track (the config must have set `replay_hz`)."""
        from beaconswarm.pictures import Track

        if self.replay is None:
            raise ValueError("this trial has no replay: run it with replay_hz > 0")
        return Track.from_replay(self.replay)

    def row(self) -> dict[str, Any]:
        """The scalar metrics as one flat row (energy as energy_*_j, faults as FAULT_COLUMNS)."""
        skip = ("energy_j", "beacons", "faults", "replay", "time_parts_s", "beacon_parts_s")
        out = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
               if f.name not in skip}
        for key, value in dataclasses.asdict(self.energy_j).items():
            out[f"energy_{key}_j"] = value
        for name, parts in (("time", self.time_parts_s), ("beacon", self.beacon_parts_s)):
            for key, value in (parts or {}).items():
                out[f"{name}_{key}_s"] = value
        faults = self.faults
        return out | (fault_row(None, self.robots) if faults is None else faults.row(self.robots))


def results_frame(results: Iterable[TrialResult | Mapping[str, Any]]) -> pd.DataFrame:
    """One row per trial: the scalar metrics, energy as energy_*_j, faults as FAULT_COLUMNS."""
    import pandas as pd

    rows = [(r if isinstance(r, TrialResult) else TrialResult.from_dict(r)).row()
            for r in results]
    return pd.DataFrame(rows)


def run_trials(configs: Sequence[TrialConfig], threads: int = 0) -> list[TrialResult]:
    """Run many trials in parallel in the core; results in input order.

    A config the core would refuse is named by its index (`configs[3]: ...`) before any
    trial runs; a trial that fails while running raises `core.TrialsError`, whose
    `results` keep every other trial's TrialResult (None where one failed)."""
    dicts = []
    for i, config in enumerate(configs):
        if not isinstance(config, TrialConfig):
            raise UserError(f"configs[{i}]: expected a TrialConfig, got {type(config).__name__}")
        dicts.append(config.to_dict())
    try:
        out = core.run_trials(dicts, threads)
    except core.TrialsError as exc:
        exc.results = [None if r is None else TrialResult.from_dict(r) for r in exc.results]
        raise
    return [TrialResult.from_dict(d) for d in out]
