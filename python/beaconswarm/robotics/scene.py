"""What the robotics files show, in the map's frame of ROS: the building, the frames of a
replay or of a running `Sim`, and the sensors (infrared rays, radio messages) a `Sim` shows.

Frame: x east, y north, z up (m), the origin at the building's south-west corner (the
simulator's y runs south from the north-west corner: y_ros = height - y). A robot's
frame `robot_I` is its position, turned as the map (the robots have no heading).
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from beaconswarm.api import replay_arrays

WALL, FLOOR, OUTSIDE = 100, 0, -1  # OccupancyGrid values
GROUND, EXPLORER, BEACON, REDEPLOYING, FAILED = range(5)  # the replay's robot states
STATE_NAMES = ("ground", "explorer", "beacon", "redeploying", "failed")
# The viewer's colours of the states (viewer.js, pictures.scene), as RGBA 0-1.
STATE_RGBA = np.array([(0x8A, 0x92, 0x9E, 255), (0x1C, 0x7E, 0xD6, 255),
                       (0x7C, 0x3A, 0xED, 255), (0xF0, 0x8C, 0x00, 255),
                       (0x3D, 0x41, 0x48, 255)], dtype=np.float32) / 255
COVERAGE_RGBA = (32, 170, 160, 110)
MOST_PX = 4096  # a floor plan's grid is shrunk to at most this many pixels a side
CEILING_M = 3.0  # the model's default ceiling (model.building.ceiling_m)
ROBOT_RADIUS_M = 0.25
IR_RANGE_M = 3.5  # the infrared rays' range (readings saturate there)
# The infrared readings come N, NE, E, SE, S, SW, W, NW; a LaserScan's rays turn
# counter-clockwise from angle_min: S, SE, E, NE, N, NW, W, SW from -90 degrees.
SCAN_ORDER = np.array([4, 3, 2, 1, 0, 7, 6, 5])
SCAN_ANGLE_MIN = -math.pi / 2
SCAN_STEP = math.pi / 4
# The life codes of `Sim.state()` (sim.LIFE_STATES) that are in the air.
AIRBORNE = (1, 2, 3, 5, 6)
LIFE_BEACON, LIFE_DETACHING, LIFE_FAILED = 4, 5, 8


@dataclass(frozen=True)
class Building:
    """The building as an occupancy grid (rows from the south) and its frame."""

    grid: np.ndarray  # (rows, cols) int8: 100 wall, 0 floor, -1 beyond a short map line
    res_m: float
    width_m: float
    height_m: float  # y_ros = height_m - y
    coverage_cols: int
    coverage_rows: int
    coverage_res_m: float
    directions: int = 4
    ceiling_m: float = CEILING_M

    def to_ros(self, pos: np.ndarray) -> np.ndarray:
        """Positions (..., 3) in the simulator's frame as float64 in the map's frame."""
        out = np.array(pos, dtype=np.float64)
        out[..., 1] = self.height_m - out[..., 1]
        return out

    def arrows(self, dirs: np.ndarray) -> np.ndarray:
        """Unit vectors (N, 3) of desired directions (0 north, clockwise, of `directions`)."""
        angle = dirs.astype(np.float64) * (2 * math.pi / self.directions)
        return np.stack([np.sin(angle), np.cos(angle), np.zeros_like(angle)], axis=-1)

    @property
    def coverage_origin(self) -> tuple[float, float]:
        """The coverage raster's south-west corner (it starts at the map's north-west)."""
        return 0.0, self.height_m - self.coverage_rows * self.coverage_res_m


def building_of(replay: Mapping[str, Any]) -> Building:
    """The building of a replay (or of the replay header `building_of_config` makes)."""
    grid_info = replay["coverage_grid"]
    raster = replay.get("raster")
    if raster is not None:
        grid, res, width_m, height_m = _plan_grid(raster)
    else:
        grid, res = _text_grid(list(replay["map"])), float(replay["cell_m"])
        width_m, height_m = grid.shape[1] * res, grid.shape[0] * res
    ceiling = max(CEILING_M, _highest(replay) + 0.3)
    return Building(grid=grid[::-1].copy(), res_m=res, width_m=width_m, height_m=height_m,
                    coverage_cols=int(grid_info["cols"]), coverage_rows=int(grid_info["rows"]),
                    coverage_res_m=float(grid_info["res_m"]),
                    directions=int(replay.get("directions", 4)), ceiling_m=ceiling)


def _text_grid(rows: list[str]) -> np.ndarray:
    """Map text rows (north first) as occupancy: '#' wall, past a line's end -1, else floor."""
    width = max((len(r) for r in rows), default=1)
    grid = np.full((max(len(rows), 1), width), OUTSIDE, dtype=np.int8)
    for k, row in enumerate(rows):
        chars = np.frombuffer(row.encode("latin-1", "replace"), dtype=np.uint8)
        grid[k, : len(chars)] = np.where(chars == ord("#"), WALL, FLOOR)
    return grid


def _plan_grid(raster: Mapping[str, Any]) -> tuple[np.ndarray, float, float, float]:
    """A floor plan's raster (north first), shrunk to MOST_PX a side; resolution, extent."""
    from beaconswarm.plans import free_of_runs, shrunk

    width, height, res = int(raster["width"]), int(raster["height"]), raster["resolution_m"]
    free = shrunk(free_of_runs(raster["runs"], width, height), MOST_PX)
    factor = math.ceil(width / free.shape[1]) if free.shape[1] else 1
    grid = np.where(free, FLOOR, WALL).astype(np.int8)
    return grid, float(res) * factor, width * float(res), height * float(res)


def _highest(replay: Mapping[str, Any]) -> float:
    """The highest robot of a replay (m), 0 without frames."""
    return max((max(f["z"], default=0.0) for f in replay.get("frames", ())), default=0.0)


def building_of_config(config: Any) -> Building:
    """The building of a trial config (for a live trial: no replay yet)."""
    from beaconswarm import core
    from beaconswarm.plans import FloorPlan

    cfg = config.to_dict() if hasattr(config, "to_dict") else dict(config)
    plan = cfg["map"]
    if isinstance(plan, FloorPlan):
        plan = plan.to_core()
    if isinstance(plan, str):
        rows = core.parse_map(plan).splitlines()
        width_m, height_m, raster = max(map(len, rows)) * 3.0, len(rows) * 3.0, None
    else:
        rows, raster = [], plan
        width_m = plan["width"] * plan["resolution_m"]
        height_m = plan["height"] * plan["resolution_m"]
    # A running Sim shows no coverage raster: its size here is a placeholder (0.5 m cells).
    header = {"map": rows, "cell_m": 3.0, "raster": raster, "frames": [],
              "coverage_grid": {"res_m": 0.5, "cols": math.ceil(width_m / 0.5),
                                "rows": math.ceil(height_m / 0.5)}}
    return building_of(header)


@dataclass(frozen=True)
class Frame:
    """The swarm at one time, positions in the map's frame (R robots, the base first)."""

    t: float
    pos: np.ndarray  # (R, 3) float64
    state: np.ndarray  # (R,) uint8, GROUND .. FAILED
    dir: np.ndarray  # (R,) int8, -1 none
    fwd: np.ndarray  # (R,) uint8
    rev: np.ndarray  # (R,) uint8
    coverage: float
    collisions: int
    energy_j: float
    flying: int
    cov_new: np.ndarray | None = None  # flat coverage-raster indices newly seen; None unknown

    def scalars(self) -> dict[str, float]:
        """The scalar series at this frame."""
        return {"coverage": self.coverage, "energy_j": self.energy_j,
                "flying": float(self.flying), "collisions": float(self.collisions)}


def replay_frames(replay: Mapping[str, Any], building: Building) -> Iterator[Frame]:
    """The frames of a replay."""
    a = replay_arrays(replay)
    pos = building.to_ros(replay_positions(replay))
    for k, raw in enumerate(replay["frames"]):
        yield Frame(t=float(a.t[k]), pos=pos[k], state=a.state[k], dir=a.dir[k], fwd=a.fwd[k],
                    rev=a.rev[k], coverage=float(a.coverage[k]),
                    collisions=int(a.collisions[k]), energy_j=float(a.energy_j[k]),
                    flying=int(a.flying[k]),
                    cov_new=np.asarray(raw["cov_new"], dtype=np.int64))


def replay_positions(replay: Mapping[str, Any]) -> np.ndarray:
    """A replay's positions (F, R, 3) as float64, as the core wrote them (the simulator's
    frame; `ReplayArrays.pos` holds them as float32)."""
    frames = replay["frames"]
    return np.stack([np.array([f[k] for f in frames], dtype=np.float64).reshape(len(frames), -1)
                     for k in ("x", "y", "z")], axis=-1)


@dataclass(frozen=True)
class Radio:
    """One radio message as the robots received it at one tick."""

    sender: int
    bits: int  # the 24 bits of docs/model.md's layout (the scanner's direction bits 25-27)
    receivers: tuple[int, ...]


@dataclass(frozen=True)
class SensorSample:
    """The infrared rays of the flying robots and the radio messages received at one tick."""

    t: float
    rays: dict[int, np.ndarray]  # robot -> its 8 readings (m) in SCAN_ORDER
    radio: tuple[Radio, ...]


@dataclass
class Sensors:
    """The sensor samples of a trial, in time order."""

    samples: list[SensorSample] = field(default_factory=list)


def message_bits(msg: tuple[Any, ...]) -> int:
    """A heard message's fields (beacon, redeploying, dir, fwd, rev, room_rev, goal_cm) as
    its bits (control/message.rs: role 1 | phase 1 | direction 2 | forwards or the goal 7 |
    reverse 7 | room reverse 6; a direction of K > 4 sends its higher bits in 25-27)."""
    beacon, redeploying, direction, fwd, rev, room_rev, goal_cm = msg
    hop = fwd if beacon else goal_cm
    return (int(beacon) | int(redeploying) << 1 | (direction & 3) << 2 | (hop & 0x7F) << 4
            | (rev & 0x7F) << 11 | (room_rev & 0x3F) << 18 | (direction >> 2 & 7) << 25)


def observed(sim: Any) -> tuple[SensorSample, dict[int, bool]]:
    """The sensors of a `Sim`'s last tick, and which heard beacons said they redeploy."""
    rays: dict[int, np.ndarray] = {}
    heard: dict[int, tuple[Any, ...]] = {}
    receivers: dict[int, list[int]] = {}
    for i in range(sim.robots):
        o = sim.observation_dict(i)
        if o is None:
            continue
        if o["role"] == "explorer":
            rays[i] = np.asarray(o["dist"], dtype=np.float32)[SCAN_ORDER]
        for source, _x, _y, _dz, msg in o["heard"]:
            heard[source] = msg
            receivers.setdefault(source, []).append(i)
    radio = tuple(Radio(s, message_bits(heard[s]), tuple(receivers[s])) for s in sorted(heard))
    redeploying = {s: bool(m[0] and m[1]) for s, m in heard.items()}
    return SensorSample(t=sim.time, rays=rays, radio=radio), redeploying


def sim_frame(sim: Any, building: Building,
              redeploying: Mapping[int, bool] | None = None) -> Frame:
    """A `Sim`'s swarm now as a frame (states as the replay codes them: a beacon is
    redeploying when its own message, as some robot heard it, says so)."""
    s = sim.state()
    life = s.life
    state = np.full(len(life), GROUND, dtype=np.uint8)
    state[np.isin(life, AIRBORNE)] = EXPLORER
    state[life == LIFE_BEACON] = BEACON
    state[life == LIFE_DETACHING] = REDEPLOYING
    state[life == LIFE_FAILED] = FAILED
    for i, yes in (redeploying or {}).items():
        if yes and life[i] == LIFE_BEACON:
            state[i] = REDEPLOYING
    return Frame(t=s.t, pos=building.to_ros(s.pos), state=state, dir=s.dir, fwd=s.fwd,
                 rev=s.rev, coverage=float(s.coverage), collisions=int(s.collisions),
                 energy_j=float(s.energy_j.total), flying=int(np.isin(life, AIRBORNE).sum()))
