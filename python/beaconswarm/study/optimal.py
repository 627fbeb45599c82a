"""The optimal inter-launch period of one environment (the paper's method, Sect. 5)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from beaconswarm.errors import UserError

OBJECTIVES = {"time": "coverage_time_s", "energy": "energy_total_j", "collisions": "collisions"}
GRID_POINTS = 1001
METHODS = ("spline", "pchip")


@dataclass
class Optimum:
    """The optimal ILP of an environment and the curves it came from."""

    env: str
    weights: dict[str, float]
    method: str
    ilp_s: float
    score: float
    points: dict[str, list[float]]
    grid: np.ndarray
    curves: dict[str, np.ndarray]
    normalised: dict[str, np.ndarray]
    weighted: np.ndarray
    note: str | None

    def to_json(self) -> dict[str, Any]:
        """The optimum and its inputs as JSON-safe data (curves left out)."""
        return {"env": self.env, "weights": self.weights, "interp": self.method,
                "optimal_ilp_s": self.ilp_s,
                "weighted_sum": self.score, "points": self.points, "note": self.note}


def parse_weights(text: str) -> dict[str, float]:
    """Parse 'time=1,energy=1,collisions=1'; unnamed objectives weigh 0."""
    weights = dict.fromkeys(OBJECTIVES, 0.0)
    for item in filter(None, (p.strip() for p in text.split(","))):
        name, sep, value = item.partition("=")
        if not sep or name.strip() not in OBJECTIVES:
            raise UserError(f"--weights: expected NAME=NUMBER with NAME one of "
                            f"{', '.join(OBJECTIVES)}, got {item!r}")
        try:
            weights[name.strip()] = float(value)
        except ValueError as exc:
            raise UserError(f"--weights: {name.strip()}: not a number: {value!r}") from exc
        if not weights[name.strip()] >= 0:
            raise UserError(f"--weights: {name.strip()}: weights are non-negative")
    if sum(weights.values()) <= 0:
        raise UserError("--weights: at least one weight must be positive")
    return weights


def environment_means(summary: pd.DataFrame, env: str) -> pd.DataFrame:
    """The per-ILP means of the group named `env` (UserError if it is unknown or too small)."""
    rows = summary[(summary["group_name"] == env) & (summary["n_ok"] > 0)]
    if rows.empty:
        known = ", ".join(sorted(summary["group_name"].unique())) or "none"
        raise UserError(f"--env {env}: no finished trials of that group (groups: {known})")
    if rows["condition"].nunique() != rows["ilp_s"].nunique():
        raise UserError(f"--env {env}: the group's conditions differ in more than the ILP")
    if len(rows) < 2:
        raise UserError(f"--env {env}: needs at least two inter-launch periods, "
                        f"has {len(rows)}")
    return rows.sort_values("ilp_s")


def normalise(values: np.ndarray) -> np.ndarray:
    """Scale to [0, 1] (a constant curve becomes 0)."""
    span = float(values.max() - values.min())
    return np.zeros_like(values) if span == 0 else (values - values.min()) / span


def _note(n_ilps: int, best: int) -> str | None:
    """Caveats of an optimum: too few ILPs for a cubic, or a minimum at the range's edge."""
    notes = []
    if n_ilps < 4:
        notes.append(f"only {n_ilps} ILPs: the cubic interpolant reduces to a lower-degree "
                     "polynomial")
    if best in (0, GRID_POINTS - 1):
        notes.append("the minimum is at the edge of the measured ILPs: the best ILP may lie "
                     "beyond them")
    return "; ".join(notes) or None


def interpolant(method: str, x: np.ndarray, y: np.ndarray) -> Any:
    """A cubic through the means: a not-a-knot spline (the paper's), or shape-preserving PCHIP."""
    from scipy.interpolate import CubicSpline, PchipInterpolator

    if method not in METHODS:
        raise UserError(f"--interp: expected one of {', '.join(METHODS)}, got {method!r}")
    return CubicSpline(x, y) if method == "spline" else PchipInterpolator(x, y)


def optimise(summary: pd.DataFrame, env: str, weights: dict[str, float],
             method: str = "spline") -> Optimum:
    """Cubic interpolation of each mean over the ILP, normalised, weighted, minimised."""
    rows = environment_means(summary, env)
    if not np.isfinite(rows[[f"{m}_mean" for m in OBJECTIVES.values()]].to_numpy()).all():
        raise UserError(f"--env {env}: some means are missing (no finished trials)")
    ilps = rows["ilp_s"].to_numpy(dtype=float)
    grid = np.linspace(ilps.min(), ilps.max(), GRID_POINTS)
    points, curves, normalised = {"ilp_s": ilps.tolist()}, {}, {}
    for name, metric in OBJECTIVES.items():
        means = rows[f"{metric}_mean"].to_numpy(dtype=float)
        points[name] = means.tolist()
        curves[name] = interpolant(method, ilps, means)(grid)
        normalised[name] = normalise(curves[name])
    weighted = sum(weights[n] * normalised[n] for n in OBJECTIVES)
    best = int(np.argmin(weighted))
    note = _note(len(ilps), best)
    return Optimum(env=env, weights=weights, method=method, ilp_s=float(grid[best]),
                   score=float(weighted[best]), points=points, grid=grid, curves=curves,
                   normalised=normalised, weighted=weighted, note=note)


def _on_curve_scale(opt: Optimum, name: str) -> np.ndarray:
    """The measured means scaled like their normalised curve (for plotting them on it)."""
    curve, means = opt.curves[name], np.asarray(opt.points[name])
    span = float(curve.max() - curve.min())
    return np.zeros_like(means) if span == 0 else (means - curve.min()) / span


def plot(opt: Optimum, path: Path) -> Path:
    """Save the normalised curves, their weighted sum and the optimum as a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    for name in OBJECTIVES:
        line, = ax.plot(opt.grid, opt.normalised[name], label=f"{name} (w={opt.weights[name]:g})")
        ax.scatter(opt.points["ilp_s"], _on_curve_scale(opt, name), color=line.get_color())
    ax.plot(opt.grid, opt.weighted, color="black", linewidth=2, label="weighted sum")
    ax.axvline(opt.ilp_s, color="black", linestyle="--",
               label=f"optimum {opt.ilp_s:.2f} s")
    ax.set_xlabel("Inter-launch period (s)")
    ax.set_ylabel("Normalised mean")
    ax.set_title(f"Optimal inter-launch period: {opt.env}")
    ax.legend(fontsize="small")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
