"""One trial drawn from above with matplotlib: walls, the seen floor, beacons with their
desired-direction arrows and hop-counts, explorers with fading trails.

A `Scene` draws into one axes and is moved to any time with `show(t)`: snapshots, the
sequence figure and every video frame use it, so they look alike.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.collections import LineCollection, PolyCollection  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
from matplotlib.path import Path as MplPath  # noqa: E402

from beaconswarm.api import replay_arrays  # noqa: E402
from beaconswarm.errors import UserError, writing  # noqa: E402

WAITING, EXPLORER, BEACON, REDEPLOYING, FAILED = range(5)
DIRS = np.array([(0.0, -1.0), (1.0, 0.0), (0.0, 1.0), (-1.0, 0.0)])  # N E S W; y grows south
# The viewer's colours (viewer.js), so that pictures and the page agree.
COLORS = {
    "background": "#e3e7ed", "floor": "#f8f6f1", "wall": "#2b303b", "base_cell": "#ece8fb",
    "grid": (43 / 255, 48 / 255, 59 / 255, 0.07), "coverage": (32, 170, 160, 80),
    "waiting": "#8a929e", "explorer": "#1c7ed6", "beacon": "#7c3aed",
    "redeploying": "#f08c00", "failed": "#3d4148", "failed_cross": "#e03131",
    "base_ring": "#1f2430", "arrow": (31 / 255, 36 / 255, 48 / 255, 0.85), "label": "#1f2430",
}
STATE_COLORS = (COLORS["waiting"], COLORS["explorer"], COLORS["beacon"],
                COLORS["redeploying"], COLORS["failed"])
STATE_RGBA = matplotlib.colors.to_rgba_array(STATE_COLORS)
EDGE_RGBA = matplotlib.colors.to_rgba_array(["white", COLORS["base_ring"]])  # others, the base
VECTOR_SUFFIXES = (".svg", ".pdf")
SNAPSHOT_SUFFIXES = (*VECTOR_SUFFIXES, ".png")
Hops = Literal["none", "fwd", "rev"]
# A light box behind a hop-count (a stroke would turn the text into a path in SVG and PDF).
LABEL_BOX = {"boxstyle": "round,pad=0.12", "facecolor": (1, 1, 1, 0.75), "edgecolor": "none"}


@dataclass(frozen=True)
class SceneStyle:
    """What a scene draws: trails (seconds of each explorer's past; 0 none), arrows, hop-counts.

    Hop-count labels are left out while more than `labels_max` beacons stand (they would
    cover the building).
    """

    trail_s: float = 5.0
    arrows: bool = True
    hops: Hops = "fwd"
    coverage: bool = True
    labels_max: int = 150


@dataclass
class Track:
    """A replay as arrays with what pictures need: the map, the raster, when cells were seen."""

    arrays: Any  # beaconswarm.api.ReplayArrays
    map: list[str]
    cell_m: float
    res_m: float
    cols: int
    rows: int
    seen_at: np.ndarray  # (rows * cols,) the frame each raster cell was first seen, -1 never
    summary: Mapping[str, Any] = field(default_factory=dict)
    # A floor plan's floor (rows of pixels, north first; shrunk for drawing) and its
    # extent (m); None on a map of 3 m cells.
    plan: np.ndarray | None = None
    plan_m: tuple[float, float] = (0.0, 0.0)
    # How many directions a beacon's `dir` is one of (4: the paper's; the scanner's K).
    directions: int = 4

    @classmethod
    def from_replay(cls, replay: Mapping[str, Any],
                    summary: Mapping[str, Any] | None = None) -> Track:
        """A track of a core replay (a result's `replay`, or one read by load_replay)."""
        grid = replay["coverage_grid"]
        cols, rows = int(grid["cols"]), int(grid["rows"])
        seen_at = np.full(cols * rows, -1, dtype=np.int32)
        for k in range(len(replay["frames"]) - 1, -1, -1):  # backwards: the first sighting wins
            cells = np.asarray(replay["frames"][k]["cov_new"], dtype=np.int64)
            seen_at[cells] = k
        plan, plan_m = _plan_of(replay.get("raster"))
        return cls(arrays=replay_arrays(replay), map=list(replay["map"]),
                   cell_m=float(replay["cell_m"]), res_m=float(grid["res_m"]), cols=cols,
                   rows=rows, seen_at=seen_at, summary=dict(summary or {}), plan=plan,
                   plan_m=plan_m, directions=int(replay.get("directions", 4)))

    @property
    def start(self) -> float:
        """The first frame's time (s)."""
        return float(self.arrays.t[0])

    @property
    def end(self) -> float:
        """The last frame's time (s)."""
        return float(self.arrays.t[-1])

    @property
    def size_m(self) -> tuple[float, float]:
        """The map's width and height (m)."""
        if self.plan is not None:
            return self.plan_m
        width = max((len(row) for row in self.map), default=1)
        return width * self.cell_m, len(self.map) * self.cell_m

    def view_box_m(self) -> tuple[float, float, float, float]:
        """What to show (x0, y0, x1, y1 in m): the non-wall cells and one cell of wall around
        (a floor plan: its floor and a metre around)."""
        if self.plan is not None:
            return _floor_box(self.plan, self.plan_m)
        cells = [(col, row) for row, line in enumerate(self.map)
                 for col, ch in enumerate(line) if ch != "#"]
        w_m, h_m = self.size_m
        if not cells:
            return 0.0, 0.0, w_m, h_m
        cols, rows = zip(*cells, strict=True)
        c = self.cell_m
        return (max(0.0, (min(cols) - 1) * c), max(0.0, (min(rows) - 1) * c),
                min(w_m, (max(cols) + 2) * c), min(h_m, (max(rows) + 2) * c))

    def frame_at(self, t: float) -> int:
        """The last frame at or before time t (clamped to the replay)."""
        k = int(np.searchsorted(self.arrays.t, t + 1e-9, side="right")) - 1
        return min(max(k, 0), len(self.arrays.t) - 1)

    def positions(self, t: float) -> np.ndarray:
        """Every robot's (x, y, z) at time t, interpolated between frames (as the viewer does)."""
        a, k = self.arrays, self.frame_at(t)
        if k + 1 >= len(a.t) or t <= a.t[k]:
            return a.pos[k].astype(np.float64)
        w = (t - a.t[k]) / (a.t[k + 1] - a.t[k])
        return (1 - w) * a.pos[k] + w * a.pos[k + 1].astype(np.float64)

    def trails(self, t: float, seconds: float) -> tuple[np.ndarray, np.ndarray]:
        """The last `seconds` of every robot flying at t: segments (S, 2, 2) and their ages (S,)."""
        a, k = self.arrays, self.frame_at(t)
        flying = np.flatnonzero(a.state[k] == EXPLORER)
        k0 = self.frame_at(t - seconds)
        if seconds <= 0 or not len(flying) or k0 >= k and t <= a.t[k]:
            return np.zeros((0, 2, 2)), np.zeros(0)
        points = a.pos[k0 : k + 1, flying, :2].astype(np.float64)
        times = a.t[k0 : k + 1]
        if t > a.t[k]:
            points = np.concatenate([points, self.positions(t)[None, flying, :2]])
            times = np.append(times, t)
        segments = np.stack([points[:-1], points[1:]], axis=2)  # (m, n, 2, 2)
        ages = np.repeat(t - times[1:], len(flying))
        return segments.reshape(-1, 2, 2), ages

    def caption(self, t: float) -> str:
        """A line about the swarm at time t: time, coverage, robots flying, beacons."""
        a, k = self.arrays, self.frame_at(t)
        beacons = int(np.isin(a.state[k], (BEACON, REDEPLOYING)).sum())
        return (f"t = {t:.1f} s · coverage {100 * a.coverage[k]:.1f} % · "
                f"{int(a.flying[k])} flying · {beacons} beacons")


PLAN_MOST_PX = 2048  # a plan is drawn from at most this many pixels a side (as the viewer)


def _plan_of(raster: Mapping[str, Any] | None) -> tuple[np.ndarray | None, tuple[float, float]]:
    """A replay's floor plan as a floor raster shrunk for drawing, and its extent (m)."""
    if raster is None:
        return None, (0.0, 0.0)
    from beaconswarm.plans import free_of_runs, shrunk

    width, height, res = int(raster["width"]), int(raster["height"]), raster["resolution_m"]
    free = free_of_runs(raster["runs"], width, height)
    return shrunk(free, PLAN_MOST_PX), (width * res, height * res)


def _floor_box(floor: np.ndarray, size_m: tuple[float, float]) -> tuple[float, ...]:
    """The floor's bounding box and a metre around it, within the plan (m)."""
    rows, cols = np.nonzero(floor)
    if not len(rows):
        return 0.0, 0.0, *size_m
    px = size_m[0] / floor.shape[1]
    return (max(0.0, cols.min() * px - 1), max(0.0, rows.min() * px - 1),
            min(size_m[0], (cols.max() + 1) * px + 1), min(size_m[1], (rows.max() + 1) * px + 1))


def _runs(line: str, wall: bool) -> list[tuple[int, int]]:
    """Runs (start column, length) of wall cells (or of floor cells) in one map row."""
    runs: list[tuple[int, int]] = []
    for col, ch in enumerate(line):
        if (ch == "#") != wall:
            continue
        if runs and runs[-1][0] + runs[-1][1] == col:
            runs[-1] = (runs[-1][0], runs[-1][1] + 1)
        else:
            runs.append((col, 1))
    return runs


def _rect(x: float, y: float, w: float, h: float) -> np.ndarray:
    """A rectangle's four corners."""
    return np.array([(x, y), (x + w, y), (x + w, y + h), (x, y + h)])


def _cell_rects(track: Track, wall: bool) -> list[np.ndarray]:
    """The map's wall (or floor) cells as rectangles, one per run of a row (m)."""
    c = track.cell_m
    return [_rect(col * c, row * c, n * c, c)
            for row, line in enumerate(track.map) for col, n in _runs(line, wall)]


ARROW_START, ARROW_END = 0.2, 0.42  # an arrow from the beacon, in cells


def direction_vector(direction: int, k: int = 4) -> tuple[float, float]:
    """The unit vector of direction `direction` of `k`, clockwise from North (y down)."""
    if k == 4:
        return tuple(DIRS[direction])
    a = 2 * np.pi * direction / k
    return float(np.sin(a)), float(-np.cos(a))


def arrow_marker(direction: int, k: int = 4) -> Path:
    """A marker of a desired-direction arrow: from ARROW_START to ARROW_END (in cells) away
    from the marker's centre, the beacon, towards direction `direction` of `k` (N, E, S, W
    at k = 4; y down, as on the map)."""
    length, start = ARROW_END, ARROW_START
    head, half, shaft = 0.32 * length, 0.16 * length, 0.045 * length
    along = np.array([start, length - head, length - head, length, length - head,
                      length - head, start, start])
    across = np.array([shaft, shaft, half, 0.0, -half, -shaft, -shaft, shaft])
    dx, dy = direction_vector(direction, k)
    px, py = -dy, dx
    # marker coordinates grow upwards: flip the map's southward y
    verts = np.stack([along * dx + across * px, -(along * dy + across * py)], axis=1)
    return MplPath(verts, closed=True)


class Scene:
    """A trial from above in one matplotlib axes; `show(t)` moves it to time t."""

    def __init__(self, ax: Axes, track: Track, style: SceneStyle | None = None) -> None:
        """Draw the building into `ax` and make the artists that `show` moves."""
        self.ax, self.track, self.style = ax, track, style or SceneStyle()
        self._covered = -2
        self._setup_axes()
        self._draw_building()
        self._cover = np.zeros((track.rows, track.cols, 4), dtype=np.uint8)
        self._cover[..., :3] = COLORS["coverage"][:3]
        w_m, h_m = track.cols * track.res_m, track.rows * track.res_m
        self._cover_img = ax.imshow(self._cover, extent=(0, w_m, h_m, 0), zorder=1.5,
                                    interpolation="nearest", visible=self.style.coverage)
        self._trails = LineCollection([], linewidths=1.4, zorder=2.5, capstyle="round")
        self._arrows = [ax.scatter([], [], marker=arrow_marker(d, track.directions),
                                   c=[COLORS["arrow"]], linewidths=0, zorder=4)
                        for d in range(track.directions)]
        self._ceiling = ax.scatter([], [], zorder=3, linewidths=1.0)
        self._others = ax.scatter([], [], zorder=6, linewidths=0.8)
        self._crosses = ax.scatter([], [], marker="x", c=COLORS["failed_cross"], zorder=6.5)
        ax.add_collection(self._trails)
        self._labels: list[Any] = []

    def _setup_axes(self) -> None:
        """Limits in metres (north up, the viewer's crop), equal aspect, no ticks."""
        x0, y0, x1, y1 = self.track.view_box_m()
        ax = self.ax
        ax.set_xlim(x0, x1)
        ax.set_ylim(y1, y0)
        ax.set_aspect("equal", adjustable="box")
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_facecolor(COLORS["background"])
        for spine in ax.spines.values():
            spine.set_visible(False)

    def _draw_plan(self) -> None:
        """A floor plan's floor under the coverage and its walls over it, as images."""
        t = self.track
        w_m, h_m = t.plan_m
        for colour, where, z in (("floor", t.plan, 1), ("wall", ~t.plan, 2)):
            img = np.zeros((*t.plan.shape, 4))
            img[where] = matplotlib.colors.to_rgba(COLORS[colour])
            self.ax.imshow(img, extent=(0, w_m, h_m, 0), zorder=z, interpolation="nearest")

    def _draw_building(self) -> None:
        """Floor, the base cell, faint 3 m cell lines and walls, as vector shapes."""
        if self.track.plan is not None:
            self._draw_plan()
            return
        t, c = self.track, self.track.cell_m
        floor = PolyCollection(_cell_rects(t, wall=False), facecolors=COLORS["floor"],
                               edgecolors=COLORS["floor"], linewidths=0.3, zorder=1)
        base = [_rect(col * c, row * c, c, c) for row, line in enumerate(t.map)
                for col, ch in enumerate(line) if ch == "B"]
        w_m, h_m = t.size_m
        lines = [[(x, 0), (x, h_m)] for x in np.arange(0, w_m + 1e-9, c)]
        lines += [[(0, y), (w_m, y)] for y in np.arange(0, h_m + 1e-9, c)]
        walls = PolyCollection(_cell_rects(t, wall=True), facecolors=COLORS["wall"],
                               edgecolors=COLORS["wall"], linewidths=0.3, zorder=2)
        self.ax.add_collection(floor)
        self.ax.add_collection(PolyCollection(base, facecolors=COLORS["base_cell"],
                                              linewidths=0, zorder=1.1))
        self.ax.add_collection(LineCollection(lines, colors=[COLORS["grid"]], linewidths=0.5,
                                              zorder=1.2))
        self.ax.add_collection(walls)

    def points_per_m(self) -> float:
        """How many points one metre spans in the axes (after the equal-aspect layout)."""
        self.ax.apply_aspect()
        x0, x1 = self.ax.transData.transform([(0, 0), (1, 0)])[:, 0]
        return abs(x1 - x0) * 72 / self.ax.figure.dpi

    def _radii_pt(self, states: np.ndarray, ppm: float) -> np.ndarray:
        """Marker radii in points: exaggerated like the viewer's, with a floor for small axes."""
        c = self.track.cell_m * ppm
        table = np.array([max(0.08 * c, 1.2), max(0.12 * c, 1.8), max(0.2 * c, 2.6),
                          max(0.2 * c, 2.6), max(0.12 * c, 2.2)])
        return table[states]

    def show(self, t: float) -> None:
        """Move the scene to time t."""
        track = self.track
        k = track.frame_at(t)
        pos, states = track.positions(t), track.arrays.state[k].astype(np.int64)
        ppm = self.points_per_m()
        self._show_coverage(k)
        self._show_trails(t)
        ceiling = np.flatnonzero(np.isin(states, (BEACON, REDEPLOYING)))
        self._show_robots(self._ceiling, ceiling, pos, states, ppm)
        order = [np.flatnonzero(states == s) for s in (FAILED, WAITING, EXPLORER)]
        self._show_robots(self._others, np.concatenate(order), pos, states, ppm)
        failed = order[0]
        self._crosses.set_offsets(pos[failed, :2] if len(failed) else np.zeros((0, 2)))
        self._crosses.set_sizes(np.full(len(failed), (1.1 * self._radii_pt(
            np.array([FAILED]), ppm)[0]) ** 2))
        self._crosses.set_linewidths(np.full(len(failed), 1.2))
        self._show_arrows(k, ceiling, pos, ppm)
        self._show_labels(k, ceiling, pos, ppm)

    def _show_coverage(self, k: int) -> None:
        """The raster cells seen up to frame k."""
        if not self.style.coverage or k == self._covered:
            return
        seen = (self.track.seen_at >= 0) & (self.track.seen_at <= k)
        self._cover[..., 3] = np.where(seen, COLORS["coverage"][3], 0).reshape(
            self.track.rows, self.track.cols)
        self._cover_img.set_data(self._cover)
        self._covered = k

    def _show_trails(self, t: float) -> None:
        """Each explorer's recent path, fading with age."""
        seconds = self.style.trail_s
        segments, ages = self.track.trails(t, seconds)
        colours = np.tile(STATE_RGBA[EXPLORER], (len(ages), 1))
        if len(ages):
            colours[:, 3] = np.clip(0.85 * (1 - ages / seconds), 0.0, 1.0)
        self._trails.set_segments(segments)
        self._trails.set_colors(colours)

    def _show_robots(self, artist: Any, index: np.ndarray, pos: np.ndarray,
                     states: np.ndarray, ppm: float) -> None:
        """One scatter of robots: colour by state, the base beacon with a dark ring."""
        index = index.astype(np.int64)
        artist.set_offsets(pos[index, :2] if len(index) else np.zeros((0, 2)))
        artist.set_sizes((2 * self._radii_pt(states[index], ppm)) ** 2)
        artist.set_facecolors(STATE_RGBA[states[index]])
        base = (index == 0) & np.isin(states[index], (BEACON, REDEPLOYING))
        artist.set_edgecolors(EDGE_RGBA[base.astype(np.int64)])
        artist.set_linewidths(np.where(base, 1.8, 0.7))

    def _show_arrows(self, k: int, ceiling: np.ndarray, pos: np.ndarray, ppm: float) -> None:
        """Each beacon's desired direction as an arrow (one scatter of markers per direction)."""
        dirs = self.track.arrays.dir[k][ceiling]
        size = (2 * ARROW_END * self.track.cell_m * ppm) ** 2  # the marker spans 2 ARROW_END
        for d, artist in enumerate(self._arrows):
            at = ceiling[dirs == d] if self.style.arrows else ceiling[:0]
            artist.set_offsets(pos[at, :2] if len(at) else np.zeros((0, 2)))
            artist.set_sizes(np.full(len(at), size))

    def _show_labels(self, k: int, ceiling: np.ndarray, pos: np.ndarray, ppm: float) -> None:
        """Hop-counts beside the beacons (forwards or reverse), from a pool of text artists."""
        style, a = self.style, self.track.arrays
        values = {"fwd": a.fwd, "rev": a.rev}.get(style.hops)
        shown = [] if values is None or len(ceiling) > style.labels_max else [
            i for i in ceiling if values[k][i] > 0]
        size = float(np.clip(0.3 * self.track.cell_m * ppm, 4.5, 9.0))
        while len(self._labels) < len(shown):
            self._labels.append(self.ax.text(0, 0, "", fontsize=size, color=COLORS["label"],
                                             fontweight="bold", zorder=5, clip_on=True,
                                             bbox=LABEL_BOX))
        offset = 0.22 * self.track.cell_m
        for label, i in zip(self._labels, shown, strict=False):
            label.set_position((pos[i, 0] + offset, pos[i, 1] - offset))
            label.set_text(str(int(values[k][i])))
            label.set_fontsize(size)
            label.set_visible(True)
        for label in self._labels[len(shown):]:
            label.set_visible(False)


def legend_handles(style: SceneStyle) -> list[Any]:
    """The legend of a scene: robot states, arrows, trails, the seen floor."""
    def dot(colour: str, size: float, edge: str = "white") -> Line2D:
        """A legend dot of a robot state's colour."""
        return Line2D([], [], marker="o", ls="", markersize=size, markerfacecolor=colour,
                      markeredgecolor=edge)

    handles = [dot(COLORS["beacon"], 7), dot(COLORS["redeploying"], 7),
               dot(COLORS["explorer"], 5), dot(COLORS["waiting"], 4)]
    labels = ["beacon (ceiling)", "redeploying", "explorer", "waiting"]
    if style.trail_s > 0:
        handles.append(Line2D([], [], color=COLORS["explorer"], lw=1.4, alpha=0.6))
        labels.append(f"last {style.trail_s:g} s")
    if style.arrows:
        handles.append(Line2D([], [], color=COLORS["arrow"], marker=">", lw=1.2, markersize=4))
        labels.append("desired direction")
    if style.coverage:
        r, g, b, alpha = COLORS["coverage"]
        handles.append(Patch(facecolor=(r / 255, g / 255, b / 255, alpha / 255)))
        labels.append("floor seen")
    for handle, label in zip(handles, labels, strict=True):
        handle.set_label(label)
    return handles


def check_snapshot_path(path: str | os.PathLike[str], flag: str) -> Path:
    """A snapshot's path, its suffix one matplotlib writes as asked (SVG, PDF or PNG)."""
    out = Path(path)
    if out.suffix.lower() not in SNAPSHOT_SUFFIXES:
        raise UserError(f"{flag} {out}: expected a .svg, .pdf or .png file name")
    return out


def scene_row(track: Track, times: list[float], titles: list[str], style: SceneStyle | None = None,
              panel_in: float = 6.5) -> Figure:
    """A figure of the trial at several times side by side, a title over each, one legend."""
    style = style or SceneStyle()
    x0, y0, x1, y1 = track.view_box_m()
    height = float(np.clip(panel_in * (y1 - y0) / (x1 - x0), 2.0, 9.0)) + 0.9
    fig = Figure(figsize=(panel_in * len(times), height), dpi=150, layout="constrained")
    axes = fig.subplots(1, len(times), squeeze=False)[0]
    scenes = [Scene(ax, track, style) for ax in axes]
    for ax, title in zip(axes, titles, strict=True):
        ax.set_title(title, fontsize=9, loc="left")
    fig.legend(handles=legend_handles(style), loc="outside lower center",
               ncol=min(8, 4 * len(times)), fontsize=7, frameon=False)
    fig.draw_without_rendering()  # the layout first: marker sizes follow the axes' scale
    for scene, t in zip(scenes, times, strict=True):
        scene.show(t)
    return fig


def snapshot_figure(track: Track, t: float, style: SceneStyle | None = None) -> Figure:
    """A figure of the trial at time t: the scene, a caption line and a legend."""
    return scene_row(track, [t], [track.caption(t)], style)


def save_snapshot(track: Track, t: float, path: str | os.PathLike[str],
                  style: SceneStyle | None = None, flag: str = "--out") -> Path:
    """Write the trial at time t as SVG or PDF (vector) or PNG, and return the path."""
    out = check_snapshot_path(path, flag)
    fig = snapshot_figure(track, t, style)
    save_figure(fig, out, flag)
    return out


# Text stays text in vector files (editable, searchable): SVG <text>, PDF TrueType fonts.
VECTOR_TEXT = {"svg.fonttype": "none", "pdf.fonttype": 42}


def save_figure(fig: Figure, out: Path, flag: str) -> None:
    """Save a figure by its suffix, creating parent folders; UserError naming the flag."""
    with writing(out, flag), matplotlib.rc_context(VECTOR_TEXT):
        if out.parent != Path(""):
            out.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(out, bbox_inches="tight", pad_inches=0.05,
                    metadata={"Date": None} if out.suffix.lower() == ".svg" else None)
