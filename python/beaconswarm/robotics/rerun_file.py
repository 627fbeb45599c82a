"""A trial as a Rerun recording (`rerun-sdk`): the building as 3-D boxes, the robots as
points with trails, the beacons' arrows and hop-counts, the coverage, and the scalar
series, on the timeline `sim_time`. docs/viewer.md, "Rerun".
"""

from __future__ import annotations

import os
import sys
import uuid
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from beaconswarm.robotics.publish import coverage_period_s
from beaconswarm.robotics.scene import (
    BEACON,
    COVERAGE_RGBA,
    EXPLORER,
    REDEPLOYING,
    ROBOT_RADIUS_M,
    STATE_RGBA,
    WALL,
    Building,
    Frame,
    building_of,
    replay_frames,
)

TIMELINE = "sim_time"
TRAIL_S = 5.0  # each explorer's last seconds, as the viewer draws them
MOST_SNAPSHOTS = 400  # the coverage grid at most this many times in a recording
WALL_RGB = (43, 48, 59)
FLOOR_RGBA = (248, 246, 241, 255)
ARROW_M = 1.2
ENTITIES = ("building/walls", "building/floor", "robots", "robots/trails", "beacons/arrows",
            "beacons/hops", "coverage", "metrics/coverage", "metrics/energy_j",
            "metrics/flying", "metrics/collisions")


def write_rrd(replay: Mapping[str, Any], path: Path,
              summary: Mapping[str, Any] | None = None) -> None:
    """Write a replay as a Rerun recording (.rrd)."""
    import rerun as rr

    rec = rr.RecordingStream("beaconswarm", recording_id=uuid.uuid4())
    rec.save(path, default_blueprint=blueprint())
    log_replay(rec, replay, summary)
    rec.flush()
    rec.disconnect()


def view(replay: Mapping[str, Any], summary: Mapping[str, Any] | None = None) -> None:
    """Open the replay in a Rerun viewer (spawned; it needs a display)."""
    import rerun as rr
    from rerun.sinks import spawn

    rec = rr.RecordingStream("beaconswarm", recording_id=uuid.uuid4())
    spawn(executable_path=viewer_executable(), default_blueprint=blueprint(), recording=rec)
    log_replay(rec, replay, summary)
    rec.flush()
    rec.disconnect()


def viewer_executable() -> str | None:
    """The Rerun viewer: the one beside this Python (rerun-sdk's, in a virtualenv that is not
    activated), else the first `rerun` on PATH; None if there is none."""
    import shutil

    beside = Path(sys.executable).parent / "rerun"
    return str(beside) if beside.exists() else shutil.which("rerun")


def viewer_problem() -> str | None:
    """Why no Rerun viewer can open here (no executable, no display), None if one can."""
    if viewer_executable() is None:
        return "no Rerun viewer is installed (the rerun-sdk package ships one: " \
               "pip install -e '.[robotics]')"
    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY")
                                                  or os.environ.get("WAYLAND_DISPLAY")):
        return "no display to open the Rerun viewer on (DISPLAY is not set): write a file " \
               "with `beaconswarm replay export REPLAY --out trial.rrd` and open it with " \
               "`rerun trial.rrd` where there is one"
    return None


def blueprint() -> Any:
    """The default layout: the scene in 3-D beside the coverage, energy and flying series."""
    import rerun.blueprint as rrb

    series = [rrb.TimeSeriesView(origin=f"/metrics/{name}", name=name)
              for name in ("coverage", "energy_j", "flying")]
    scene = rrb.Spatial3DView(origin="/", name="trial",
                              contents=["+ /**", "- /metrics/**"])
    return rrb.Blueprint(rrb.Horizontal(scene, rrb.Vertical(*series), column_shares=[3, 1]),
                         collapse_panels=True)


def log_replay(rec: Any, replay: Mapping[str, Any],
               summary: Mapping[str, Any] | None = None) -> None:
    """Log a replay's building, frames, coverage and series into a recording stream."""
    import rerun as rr

    building = building_of(replay)
    frames = list(replay_frames(replay, building))
    rec.log("/", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    _log_building(rec, building)
    times = np.array([f.t for f in frames])
    _log_robots(rec, frames, times)
    _log_trails(rec, frames, times)
    _log_beacons(rec, frames, times, building)
    _log_coverage(rec, frames, building)
    _log_series(rec, frames, times)
    if summary:
        rec.log("trial", rr.TextDocument(_summary_text(summary)), static=True)


def _time(times: np.ndarray) -> Any:
    """The `sim_time` index column of these times (s)."""
    import rerun as rr

    return rr.TimeColumn(TIMELINE, duration=np.asarray(times, dtype=np.float64))


def _log_building(rec: Any, building: Building) -> None:
    """The walls as boxes up to the ceiling, the floor as a grid map (static)."""
    import rerun as rr

    centers, half = wall_boxes(building)
    rec.log("building/walls", rr.Boxes3D(centers=centers, half_sizes=half, colors=WALL_RGB,
                                         fill_mode="solid"), static=True)
    rgba = np.zeros((*building.grid.shape, 4), dtype=np.uint8)
    rgba[building.grid == 0] = FLOOR_RGBA
    rgba[building.grid == WALL] = (*WALL_RGB, 255)
    rec.log("building/floor", _grid_map(rgba, building.res_m, (0.0, 0.0, 0.0)), static=True)


def _grid_map(rgba: np.ndarray, cell: float, corner: tuple[float, float, float]) -> Any:
    """An RGBA raster (rows from the south) as a grid map with its south-west corner."""
    import rerun as rr

    rows, cols = rgba.shape[:2]
    return rr.GridMap(data=np.ascontiguousarray(rgba).tobytes(),
                      format=rr.components.ImageFormat(width=cols, height=rows,
                                                       color_model="RGBA",
                                                       channel_datatype="U8"),
                      cell_size=cell, translation=list(corner))


def wall_boxes(building: Building) -> tuple[np.ndarray, np.ndarray]:
    """The wall cells as boxes (centres, half sizes), runs of a row joined and equal runs
    of consecutive rows stacked."""
    res, height = building.res_m, building.ceiling_m
    boxes = []  # (col0, col1, row0, row1) in cells, exclusive ends
    open_runs: dict[tuple[int, int], int] = {}
    for r, row in enumerate(building.grid):
        runs = set(_runs(row == WALL))
        for run in [k for k in open_runs if k not in runs]:
            boxes.append((*run, open_runs.pop(run), r))
        for run in runs:
            open_runs.setdefault(run, r)
    boxes += [(*run, r0, building.grid.shape[0]) for run, r0 in open_runs.items()]
    b = np.array(boxes, dtype=np.float64).reshape(-1, 4) * res
    centers = np.stack([(b[:, 0] + b[:, 1]) / 2, (b[:, 2] + b[:, 3]) / 2,
                        np.full(len(b), height / 2)], axis=-1)
    half = np.stack([(b[:, 1] - b[:, 0]) / 2, (b[:, 3] - b[:, 2]) / 2,
                     np.full(len(b), height / 2)], axis=-1)
    return centers, half


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """The runs of True in a row, as (start, end) with an exclusive end."""
    edges = np.flatnonzero(np.diff(np.concatenate(([0], mask.astype(np.int8), [0]))))
    return list(zip(edges[::2].tolist(), edges[1::2].tolist(), strict=True))


def _log_robots(rec: Any, frames: list[Frame], times: np.ndarray) -> None:
    """Every robot as a point coloured by its state, each frame (the radius once)."""
    import rerun as rr

    rec.log("robots", rr.Points3D.from_fields(radii=ROBOT_RADIUS_M), static=True)
    if not frames:
        return
    robots = len(frames[0].pos)
    pos = np.concatenate([f.pos for f in frames])
    colors = np.concatenate([STATE_RGBA[f.state] for f in frames])
    rec.send_columns("robots", indexes=[_time(times)],
                     columns=rr.Points3D.columns(positions=pos, colors=colors)
                     .partition([robots] * len(frames)))


def _log_trails(rec: Any, frames: list[Frame], times: np.ndarray) -> None:
    """Each explorer's last TRAIL_S seconds as a line strip, each frame (the strips built as
    one Arrow array: rerun-sdk would convert them one by one)."""
    import rerun as rr

    if not frames:
        return
    pos = np.stack([f.pos for f in frames])
    starts = np.searchsorted(times, times - TRAIL_S - 1e-9)
    pieces, lengths, counts = [], [], []
    for k, frame in enumerate(frames):
        flying = np.flatnonzero(frame.state == EXPLORER)
        pieces.append(pos[starts[k]: k + 1, flying].transpose(1, 0, 2).reshape(-1, 3))
        lengths += [k + 1 - starts[k]] * len(flying)
        counts.append(len(flying))
    if not lengths:
        return
    strips = _strips(np.concatenate(pieces), np.asarray(lengths))
    rec.log("robots/trails", rr.LineStrips3D.from_fields(colors=STATE_RGBA[EXPLORER],
                                                         radii=0.03), static=True)
    rec.send_columns("robots/trails", indexes=[_time(times)],
                     columns=rr.LineStrips3D.columns(strips=strips).partition(counts))


def _strips(points: np.ndarray, lengths: np.ndarray) -> Any:
    """Line strips of these lengths, one after another in `points`, as an Arrow array."""
    import pyarrow as pa
    import rerun as rr
    from rerun.encodings import Vec3DBatch

    inner = Vec3DBatch(points.astype(np.float32)).as_arrow_array()
    offsets = pa.array(np.concatenate(([0], np.cumsum(lengths))), type=pa.int32())
    kind = rr.components.LineStrip3DBatch([]).as_arrow_array().type
    return pa.ListArray.from_arrays(offsets, inner, type=kind)


def _log_beacons(rec: Any, frames: list[Frame], times: np.ndarray, building: Building) -> None:
    """The beacons' desired-direction arrows and hop-count labels (forwards/reverse)."""
    import rerun as rr

    origins, vectors, arrow_counts, spots, labels, label_counts = [], [], [], [], [], []
    for frame in frames:
        beacons = np.flatnonzero((frame.state == BEACON) | (frame.state == REDEPLOYING))
        pointing = beacons[frame.dir[beacons] >= 0]
        origins.append(frame.pos[pointing])
        vectors.append(building.arrows(frame.dir[pointing]) * ARROW_M)
        arrow_counts.append(len(pointing))
        spots.append(frame.pos[beacons] + (0.0, 0.0, 0.45))
        labels += [f"{frame.fwd[i]}/{frame.rev[i]}" for i in beacons.tolist()]
        label_counts.append(len(beacons))
    if sum(arrow_counts):
        rec.send_columns("beacons/arrows", indexes=[_time(times)],
                         columns=rr.Arrows3D.columns(origins=np.concatenate(origins),
                                                     vectors=np.concatenate(vectors))
                         .partition(arrow_counts))
    if sum(label_counts):
        import pyarrow as pa

        rec.log("beacons/hops", rr.Points3D.from_fields(radii=0.02), static=True)
        rec.send_columns("beacons/hops", indexes=[_time(times)],
                         columns=rr.Points3D.columns(positions=np.concatenate(spots),
                                                     labels=pa.array(labels, type=pa.utf8()))
                         .partition(label_counts))


def _log_coverage(rec: Any, frames: list[Frame], building: Building) -> None:
    """The floor seen so far, as a translucent grid map, each coverage period."""
    if not frames:
        return
    cells = building.coverage_cols * building.coverage_rows
    seen = np.zeros(cells, dtype=bool)
    period = max(coverage_period_s(building), (frames[-1].t - frames[0].t) / MOST_SNAPSHOTS)
    due = frames[0].t
    corner = (*building.coverage_origin, 0.02)
    for k, frame in enumerate(frames):
        if frame.cov_new is not None:
            seen[frame.cov_new] = True
        if frame.t + 1e-9 < due and k < len(frames) - 1:
            continue
        rgba = np.zeros((cells, 4), dtype=np.uint8)
        rgba[seen] = COVERAGE_RGBA
        grid = rgba.reshape(building.coverage_rows, building.coverage_cols, 4)[::-1]
        rec.set_time(TIMELINE, duration=frame.t)
        rec.log("coverage", _grid_map(grid, building.coverage_res_m, corner))
        due = frame.t + period


def _log_series(rec: Any, frames: list[Frame], times: np.ndarray) -> None:
    """Coverage, energy, flying robots and collisions on the timeline."""
    import rerun as rr

    if not frames:
        return
    for name in frames[0].scalars():
        values = np.array([f.scalars()[name] for f in frames])
        rec.send_columns(f"metrics/{name}", indexes=[_time(times)],
                         columns=rr.Scalars.columns(scalars=values))


def _summary_text(summary: Mapping[str, Any]) -> str:
    """The trial's metrics, one per line."""
    return "\n".join(f"{k}: {v}" for k, v in summary.items() if k != "replay")
