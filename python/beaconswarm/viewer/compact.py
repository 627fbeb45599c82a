"""Compact encoding of a core replay for embedding in the viewer page.

The core's replay (docs/core-api.md) lists every robot in every frame. The page
only needs what changes, so the encoding keeps, per frame:

* ``pos``: ``[i, dx, dy, dz, ...]`` for robots whose position (in whole
  centimetres) changed since the previous frame (frame 0 against zeros);
* ``st``: ``[i, state, dir, fwd, rev, ...]`` for robots whose state, desired
  direction or hop-counts changed (frame 0 lists every robot);
* ``cov``: the newly seen raster cells, sorted, delta-encoded;
* ``launches``: every take-off and why, as the core lists them (newer replays only);

and the per-frame scalars as delta-encoded integers: ``t`` in ms, ``coverage``
in units of 1e-5, ``collisions``, ``energy`` in 0.1 J and ``flying``.
viewer.js decodes it back.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

FORMAT_VERSION = 1
_ROBOT_KEYS = ("x", "y", "z", "state", "dir", "fwd", "rev")
_FRAME_KEYS = (*_ROBOT_KEYS, "t", "cov_new", "coverage", "collisions", "energy_j", "flying")
_TOP_KEYS = ("version", "hz", "cell_m", "map", "coverage_grid", "robots", "frames")
_GRID_KEYS = ("res_m", "cols", "rows", "free")
_RASTER_KEYS = ("resolution_m", "width", "height", "runs")
# The numbers of a frame that readers take as integers, and their range (the arrays'
# types in api.replay_arrays); the others must be finite.
_FRAME_INTEGERS = {"state": (0, 255), "dir": (-128, 127), "fwd": (0, 255), "rev": (0, 255),
                   "collisions": (0, 2**53), "flying": (0, 2**53)}


def _require(mapping: dict[str, Any], keys: Iterable[str], where: str) -> None:
    """Raise ValueError naming the first missing key."""
    for key in keys:
        if key not in mapping:
            raise ValueError(f"replay {where} lacks '{key}'")


def _check_frame(frame: dict[str, Any], index: int, robots: int, cells: int) -> None:
    """Raise ValueError if one frame breaks the replay contract."""
    _require(frame, _FRAME_KEYS, f"frame {index}")
    for key in _ROBOT_KEYS:
        if len(frame[key]) != robots:
            raise ValueError(
                f"replay frame {index}: '{key}' has {len(frame[key])} values, expected {robots}"
            )
    for cell in frame["cov_new"]:
        if not 0 <= cell < cells:
            raise ValueError(f"replay frame {index}: cov_new index {cell} outside the raster")


def _check_sizes(replay: dict[str, Any]) -> int:
    """Raise ValueError (a FieldError) unless the replay's scalars are numbers and its
    sizes within the limits in force (before an array is made of them); its raster cells."""
    from beaconswarm import checks

    checks.number(replay["hz"], "hz")
    checks.number(replay["cell_m"], "cell_m")
    checks.number(replay.get("camera_radius_m", 3.5), "camera_radius_m", low_ok=True)
    robots = checks.whole(replay["robots"], "robots", 0)
    checks.within(robots, "robots", "robots")
    if not isinstance(replay["map"], list) or not all(isinstance(r, str) for r in replay["map"]):
        raise ValueError("replay map: expected a list of rows of text")
    if not isinstance(replay.get("launches", []), list):
        raise ValueError("replay launches: expected a list")
    grid = replay["coverage_grid"]
    checks.number(grid["res_m"], "coverage_grid.res_m")
    cells = (checks.whole(grid["cols"], "coverage_grid.cols", 0)
             * checks.whole(grid["rows"], "coverage_grid.rows", 0))
    checks.within(cells, "raster_cells", "coverage_grid")
    if not isinstance(replay["frames"], list) or not replay["frames"]:
        raise ValueError("replay has no frames")
    checks.within(len(replay["frames"]) * max(robots, 1), "replay_robot_frames", "frames")
    return cells


def _check_numbers(frames: list[dict[str, Any]]) -> None:
    """Raise ValueError unless every frame's values are finite numbers, those that are
    integers whole and in their type's range."""
    import numpy as np

    for key in (*_ROBOT_KEYS, "t", "coverage", "collisions", "energy_j", "flying"):
        try:
            values = np.array([f[key] for f in frames], dtype=np.float64)
        except (ValueError, TypeError, OverflowError):  # text, a list, a 400-digit integer
            raise ValueError(f"replay frames: '{key}' holds a value that is no number, or "
                             "a list of another length") from None
        if not np.isfinite(values).all():
            raise ValueError(f"replay frames: '{key}' holds a value that is no finite number")
        low, high = _FRAME_INTEGERS.get(key, (-np.inf, np.inf))
        if key in _FRAME_INTEGERS and ((values != np.round(values)).any()
                                       or values.min(initial=low) < low
                                       or values.max(initial=high) > high):
            raise ValueError(f"replay frames: '{key}' holds a value that is no integer from "
                             f"{low} to {high}")


def validate_replay(replay: dict[str, Any]) -> None:
    """Raise ValueError if a replay does not follow the core's replay contract."""
    _require(replay, _TOP_KEYS, "")
    if replay["version"] != FORMAT_VERSION:
        raise ValueError(f"replay version {replay['version']} is not supported (expected 1)")
    _require(replay["coverage_grid"], _GRID_KEYS, "coverage_grid")
    cells = _check_sizes(replay)
    for index, frame in enumerate(replay["frames"]):
        if not isinstance(frame, dict):
            raise ValueError(f"replay frame {index}: expected an object")
        _check_frame(frame, index, int(replay["robots"]), cells)
    _check_numbers(replay["frames"])
    if replay.get("raster") is not None:
        _check_raster(replay["raster"])
    k = int(replay.get("directions", 4))
    if k < 1:
        raise ValueError(f"replay directions {k}: must be at least 1")
    for index, frame in enumerate(replay["frames"]):
        if any(d >= k for d in frame["dir"]):
            raise ValueError(f"replay frame {index}: a direction of {k} outside 0..{k - 1}")


def _check_raster(raster: dict[str, Any]) -> None:
    """Raise ValueError if a floor plan's raster is not whole: its runs cover its pixels."""
    _require(raster, _RASTER_KEYS, "raster")
    pixels = int(raster["width"]) * int(raster["height"])
    if sum(raster["runs"]) != pixels:
        raise ValueError(f"replay raster: the runs cover {sum(raster['runs'])} pixels, "
                         f"not {pixels}")


def _deltas(values: Iterable[float], scale: float) -> list[int]:
    """Quantise values to integers (value * scale) and delta-encode them."""
    out: list[int] = []
    previous = 0
    for value in values:
        current = round(value * scale)
        out.append(current - previous)
        previous = current
    return out


def _positions(frames: Sequence[dict[str, Any]], robots: int) -> list[list[int]]:
    """Per-frame position changes in centimetres."""
    previous = [(0, 0, 0)] * robots
    out: list[list[int]] = []
    for frame in frames:
        changes: list[int] = []
        current = list(zip(*(_centimetres(frame[k]) for k in ("x", "y", "z")), strict=True))
        for i, (now, before) in enumerate(zip(current, previous, strict=True)):
            if now != before:
                changes += [i, now[0] - before[0], now[1] - before[1], now[2] - before[2]]
        out.append(changes)
        previous = current
    return out


def _centimetres(values: Iterable[float]) -> list[int]:
    """Metres rounded to whole centimetres."""
    return [round(v * 100) for v in values]


def _states(frames: Sequence[dict[str, Any]], robots: int) -> list[list[int]]:
    """Per-frame changes of (state, dir, fwd, rev); frame 0 lists every robot."""
    previous: list[tuple[int, ...] | None] = [None] * robots
    out: list[list[int]] = []
    for frame in frames:
        changes: list[int] = []
        columns = (frame["state"], frame["dir"], frame["fwd"], frame["rev"])
        current = [tuple(int(v) for v in row) for row in zip(*columns, strict=True)]
        for i, (now, before) in enumerate(zip(current, previous, strict=True)):
            if now != before:
                changes += [i, *now]
        out.append(changes)
        previous = list(current)
    return out


def _coverage_cells(frames: Sequence[dict[str, Any]]) -> list[list[int]]:
    """Per-frame newly seen raster cells, sorted and delta-encoded."""
    return [_deltas(sorted(int(c) for c in frame["cov_new"]), 1) for frame in frames]


def thin_frames(frames: Sequence[dict[str, Any]], step: int) -> list[dict[str, Any]]:
    """Keep every step-th frame and the last one; kept frames gather the cells seen in between."""
    if step <= 1:
        return list(frames)
    kept: list[dict[str, Any]] = []
    pending: list[int] = []
    last = len(frames) - 1
    for k, frame in enumerate(frames):
        pending += frame["cov_new"]
        if k % step == 0 or k == last:
            kept.append(dict(frame, cov_new=pending))
            pending = []
    return kept


def compact_replay(replay: dict[str, Any], step: int = 1) -> dict[str, Any]:
    """Return the compact encoding of a validated core replay, keeping every step-th frame."""
    validate_replay(replay)
    frames = thin_frames(replay["frames"], step)
    robots = int(replay["robots"])
    grid = replay["coverage_grid"]
    return {
        "v": FORMAT_VERSION,
        "hz": float(replay["hz"]) / step,
        "cell_m": float(replay["cell_m"]),
        # Older replays have no camera radius: the model's default then.
        "camera_m": float(replay.get("camera_radius_m", 3.5)),
        "map": list(replay["map"]),
        "grid": {key: grid[key] for key in _GRID_KEYS},
        "robots": robots,
        "n": len(frames),
        "step": step,
        "t": _deltas((f["t"] for f in frames), 1000),
        "pos": _positions(frames, robots),
        "st": _states(frames, robots),
        "cov": _coverage_cells(frames),
        "coverage": _deltas((f["coverage"] for f in frames), 1e5),
        "collisions": _deltas((f["collisions"] for f in frames), 1),
        "energy": _deltas((f["energy_j"] for f in frames), 10),
        "flying": _deltas((f["flying"] for f in frames), 1),
        "launches": list(replay.get("launches", [])),
    } | _raster_of(replay) | _directions_of(replay)


def _directions_of(replay: dict[str, Any]) -> dict[str, Any]:
    """How many directions a beacon's `dir` is one of, if not the paper's four (the scanner's K)."""
    k = int(replay.get("directions", 4))
    return {} if k == 4 else {"directions": k}


def _raster_of(replay: dict[str, Any]) -> dict[str, Any]:
    """A floor plan's raster as the page takes it (nothing for a map of 3 m cells)."""
    raster = replay.get("raster")
    return {} if raster is None else {"raster": {k: raster[k] for k in _RASTER_KEYS}}


def _undelta(values: Sequence[int], scale: float) -> list[float]:
    """Undo _deltas: running sums divided by scale."""
    out: list[float] = []
    total = 0
    for value in values:
        total += value
        out.append(total / scale)
    return out


def _expand_frames(c: dict[str, Any]) -> list[dict[str, Any]]:
    """The per-robot columns of every frame from the compact position and state changes."""
    robots = int(c["robots"])
    pos = [[0, 0, 0] for _ in range(robots)]
    st = [[0, -1, 0, 0] for _ in range(robots)]
    frames = []
    for p, q in zip(c["pos"], c["st"], strict=True):
        for j in range(0, len(p), 4):
            for axis in range(3):
                pos[p[j]][axis] += p[j + 1 + axis]
        for j in range(0, len(q), 5):
            st[q[j]] = list(q[j + 1 : j + 5])
        frame: dict[str, Any] = {key: [r[a] / 100 for r in pos] for a, key in enumerate("xyz")}
        for a, key in enumerate(("state", "dir", "fwd", "rev")):
            frame[key] = [r[a] for r in st]
        frames.append(frame)
    return frames


def expand_replay(c: dict[str, Any]) -> dict[str, Any]:
    """The core replay (docs/core-api.md) back from its compact encoding (the viewer's page)."""
    if c.get("v") != FORMAT_VERSION:
        raise ValueError(f"compact replay version {c.get('v')!r} is not supported (expected 1)")
    frames = _expand_frames(c)
    scalars = {"t": _undelta(c["t"], 1000), "coverage": _undelta(c["coverage"], 1e5),
               "collisions": _undelta(c["collisions"], 1), "energy_j": _undelta(c["energy"], 10),
               "flying": _undelta(c["flying"], 1)}
    for k, frame in enumerate(frames):
        frame["cov_new"] = [int(v) for v in _undelta(c["cov"][k], 1)]
        for key, values in scalars.items():
            frame[key] = values[k]
        frame["collisions"], frame["flying"] = int(frame["collisions"]), int(frame["flying"])
    replay = {"version": FORMAT_VERSION, "hz": float(c["hz"]), "cell_m": float(c["cell_m"]),
              "camera_radius_m": float(c.get("camera_m", 3.5)), "map": list(c["map"]),
              "coverage_grid": dict(c["grid"]), "robots": int(c["robots"]), "frames": frames}
    if c.get("launches"):
        replay["launches"] = list(c["launches"])
    if "raster" in c:
        replay["raster"] = dict(c["raster"])
    if "directions" in c:
        replay["directions"] = int(c["directions"])
    validate_replay(replay)
    return replay
