"""Figures of the launching-by-need section (study/adaptive.py): per environment, energy
against time to complete with the fixed ILPs' curve and every adaptive point, and the
collisions beside it."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from beaconswarm.study.adaptive import BASELINE, POLICIES, Analysis, Environment, Point

if TYPE_CHECKING:  # matplotlib loads only when a figure is drawn
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

MARKERS = {"density": "o", "demand": "s", "gated": "^"}
COLOURS = {"quiet": "tab:green", "6 s": "tab:blue", "12 s": "tab:orange", "24 s": "tab:red"}


def _curve(ax: Axes, pts: list[Point], y: str, style: dict) -> None:
    """A fixed launch's points joined in ILP order, each labelled with its ILP."""
    pts = sorted(pts, key=lambda p: p.ilp_s)
    xs, ys = [p.time_s for p in pts], [getattr(p, y) for p in pts]
    ax.plot(xs, ys, **style)
    for p, yy in zip(pts, ys, strict=True):
        ax.annotate(f"{p.ilp_s:g}", (p.time_s, yy), fontsize=6, xytext=(2, 2),
                    textcoords="offset points", color=style.get("color", "black"))


def _points(ax: Axes, pts: list[Point], y: str) -> None:
    """The adaptive points: marker by policy, colour by detach cue, k written beside."""
    for p in pts:
        colour = COLOURS.get(p.detach, "tab:purple")
        ax.plot(p.time_s, getattr(p, y), MARKERS[p.policy], color=colour, markersize=5,
                alpha=0.85)
        ax.annotate(str(p.k), (p.time_s, getattr(p, y)), fontsize=6, xytext=(3, -7),
                    textcoords="offset points", color=colour)


def _panel(ax: Axes, env: Environment, y: str, ylabel: str) -> None:
    """One plane: the two fixed curves and the adaptive points."""
    fixed = [p for p in env.points if p.policy == BASELINE]
    quiet = [p for p in env.points if p.policy == "fixed-quiet"]
    _curve(ax, fixed, y, {"color": "black", "marker": "D", "markersize": 4,
                          "label": "fixed ILP (label: s)"})
    if quiet:
        _curve(ax, quiet, y, {"color": "grey", "linestyle": "--", "marker": "d",
                              "markersize": 3, "label": "fixed ILP, quiet detach"})
    _points(ax, [p for p in env.points if p.policy in POLICIES], y)
    ax.set_xlabel("time to complete (s)")
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)


def _legend(fig: Figure, ax: Axes) -> None:
    """Policies by marker, detach cues by colour, the fixed curves."""
    from matplotlib.lines import Line2D

    handles, _ = ax.get_legend_handles_labels()
    handles += [Line2D([], [], marker=m, color="black", linestyle="", label=name)
                for name, m in MARKERS.items()]
    handles += [Line2D([], [], marker="o", color=c, linestyle="",
                       label="quiet detach" if d == "quiet" else f"detach wait {d}")
                for d, c in COLOURS.items()]
    fig.legend(handles=handles, loc="lower center", ncol=5, fontsize="small",
               frameon=False)


def environment_figure(env: Environment, out: Path) -> str:
    """fig_adaptive_ENV.png: energy and collisions against time, fixed curve and points."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (left, right) = plt.subplots(1, 2, figsize=(12, 5.2))
    _panel(left, env, "energy_kj", "energy (kJ)")
    _panel(right, env, "collisions", "collisions")
    fig.suptitle(f"{env.env}: launch policies against the fixed ILPs (means of the same "
                 f"{env.n} buildings at every point; the number: k; paired 95 % intervals "
                 "of the gaps in summary.md)", fontsize="medium")
    _legend(fig, left)
    fig.tight_layout(rect=(0, 0.1, 1, 0.95))
    path = out / f"fig_adaptive_{env.env}.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return str(path)


def figures(analysis: Analysis | None, out: Path) -> list[str]:
    """Every environment's figure (none without the comparison)."""
    if analysis is None:
        return []
    return [environment_figure(e, out) for e in analysis.environments]
