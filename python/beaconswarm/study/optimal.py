"""The optimal inter-launch period of one environment (the paper's method, Sect. 5)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from beaconswarm.errors import UserError

OBJECTIVES = {"time": "coverage_time_s", "energy": "energy_total_j", "collisions": "collisions"}
GRID_POINTS = 1001
METHODS = ("spline", "pchip")
RESAMPLES = 1000
BOOTSTRAP_SEED = 2010
CONFIDENCE = 0.95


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
    interval: Interval | None = None

    def to_json(self) -> dict[str, Any]:
        """The optimum and its inputs as JSON-safe data (curves left out)."""
        interval = None if self.interval is None else self.interval.to_json()
        return {"env": self.env, "weights": self.weights, "interp": self.method,
                "optimal_ilp_s": self.ilp_s, "interval": interval,
                "weighted_sum": self.score, "points": self.points, "note": self.note}


@dataclass(frozen=True)
class Interval:
    """A percentile bootstrap interval of the optimal ILP, trials resampled within each ILP."""

    low_s: float
    high_s: float
    confidence: float
    resamples: int
    seed: int

    def to_json(self) -> dict[str, Any]:
        """The interval and how it was made, as JSON-safe data."""
        return {"low_s": self.low_s, "high_s": self.high_s, "confidence": self.confidence,
                "resamples": self.resamples, "seed": self.seed,
                "method": "percentile bootstrap, trials resampled within each ILP"}

    def text(self) -> str:
        """'95 % bootstrap interval 7.1-9.0 s (1000 resamples of the trials, seed 2010)'."""
        return (f"{100 * self.confidence:g} % bootstrap interval {self.low_s:.2f}-"
                f"{self.high_s:.2f} s ({self.resamples} resamples of the trials, "
                f"seed {self.seed})")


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
        if not (math.isfinite(weights[name.strip()]) and weights[name.strip()] >= 0):
            raise UserError(f"--weights: {name.strip()}: weights are finite and non-negative")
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


def weighted_curves(ilps: np.ndarray, means: dict[str, np.ndarray], weights: dict[str, float],
                    method: str, grid: np.ndarray) -> tuple[dict, dict, np.ndarray]:
    """Each objective's interpolated and normalised curve on `grid`, and their weighted sum."""
    curves = {name: interpolant(method, ilps, means[name])(grid) for name in OBJECTIVES}
    normalised = {name: normalise(curve) for name, curve in curves.items()}
    return curves, normalised, sum(weights[n] * normalised[n] for n in OBJECTIVES)


def optimise(summary: pd.DataFrame, env: str, weights: dict[str, float],
             method: str = "spline") -> Optimum:
    """Cubic interpolation of each mean over the ILP, normalised, weighted, minimised."""
    rows = environment_means(summary, env)
    if not np.isfinite(rows[[f"{m}_mean" for m in OBJECTIVES.values()]].to_numpy()).all():
        raise UserError(f"--env {env}: some means are missing (no finished trials)")
    ilps = rows["ilp_s"].to_numpy(dtype=float)
    grid = np.linspace(ilps.min(), ilps.max(), GRID_POINTS)
    means = {name: rows[f"{metric}_mean"].to_numpy(dtype=float)
             for name, metric in OBJECTIVES.items()}
    curves, normalised, weighted = weighted_curves(ilps, means, weights, method, grid)
    best = int(np.argmin(weighted))
    points = {"ilp_s": ilps.tolist(), "n": rows["n_ok"].astype(int).tolist(),
              **{name: m.tolist() for name, m in means.items()}}
    return Optimum(env=env, weights=weights, method=method, ilp_s=float(grid[best]),
                   score=float(weighted[best]), points=points, grid=grid, curves=curves,
                   normalised=normalised, weighted=weighted, note=_note(len(ilps), best))


def trial_objectives(frame: pd.DataFrame, env: str) -> list[tuple[float, np.ndarray]]:
    """Per ILP of the group `env`: its finished trials' objectives (a trial per column)."""
    columns = list(OBJECTIVES.values())
    ok = frame[(frame["group_name"] == env) & (frame["status"] == "ok")].dropna(subset=columns)
    return [(float(ilp), part[columns].to_numpy(dtype=float).T)
            for ilp, part in ok.groupby("ilp_s", sort=True)]


def bootstrap(frame: pd.DataFrame, env: str, weights: dict[str, float], method: str = "spline",
              resamples: int = RESAMPLES, seed: int = BOOTSTRAP_SEED) -> Interval:
    """The optimum's percentile bootstrap interval: trials resampled within each ILP."""
    from scipy.stats import bootstrap as scipy_bootstrap

    samples = trial_objectives(frame, env)
    ilps = np.array([ilp for ilp, _ in samples])
    grid = np.linspace(ilps.min(), ilps.max(), GRID_POINTS)

    def optimum(*picks: np.ndarray) -> float:
        """The optimal ILP of one resample (`picks`: trial indices per ILP)."""
        means = np.array([values[:, pick.astype(int)].mean(axis=1)
                          for (_, values), pick in zip(samples, picks, strict=True)])
        named = {name: means[:, i] for i, name in enumerate(OBJECTIVES)}
        return float(grid[np.argmin(weighted_curves(ilps, named, weights, method, grid)[2])])

    indices = [np.arange(values.shape[1]) for _, values in samples]
    result = scipy_bootstrap(indices, optimum, n_resamples=resamples, vectorized=False,
                             method="percentile", confidence_level=CONFIDENCE,
                             rng=np.random.default_rng(seed))
    low, high = result.confidence_interval
    return Interval(low_s=float(low), high_s=float(high), confidence=CONFIDENCE,
                    resamples=resamples, seed=seed)


def optimal_ilp(frame: pd.DataFrame, env: str, weights: dict[str, float],
                method: str = "spline", resamples: int = RESAMPLES,
                seed: int = BOOTSTRAP_SEED) -> Optimum:
    """The optimum of a study's trials (`frame.trials_frame`) with its bootstrap interval.

    Only the group's own trials are summarised (a study of thousands of groups takes no
    longer); with fewer than two trials at some ILP there is no interval, and a note says so.
    """
    from beaconswarm.study.tables import condition_summary

    group = frame[frame["group_name"] == env]
    opt = optimise(condition_summary(group if len(group) else frame), env, weights, method)
    counts = opt.points["n"]
    if min(counts) < 2:
        why = (f"no bootstrap interval: {min(counts)} finished trial at ILP "
               f"{opt.points['ilp_s'][counts.index(min(counts))]:g} s (resampling needs two)")
        opt.note = "; ".join(filter(None, [opt.note, why]))
        return opt
    opt.interval = bootstrap(frame, env, weights, method, resamples, seed)
    return opt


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

    fig, ax = plt.subplots(figsize=(8, 4.2))
    for name in OBJECTIVES:
        line, = ax.plot(opt.grid, opt.normalised[name], label=f"{name} (w={opt.weights[name]:g})")
        ax.scatter(opt.points["ilp_s"], _on_curve_scale(opt, name), color=line.get_color())
    ax.plot(opt.grid, opt.weighted, color="black", linewidth=2, label="weighted sum")
    ax.axvline(opt.ilp_s, color="black", linestyle="--",
               label=f"optimum {opt.ilp_s:.2f} s")
    if opt.interval is not None:
        ax.axvspan(opt.interval.low_s, opt.interval.high_s, color="gray", alpha=0.2,
                   label=f"{100 * opt.interval.confidence:g} % bootstrap interval")
    ax.set_xticks(opt.points["ilp_s"], [f"{v:g}" for v in opt.points["ilp_s"]])
    ax.set_xlabel("Inter-launch period (s)")
    ax.set_ylabel("Normalised mean")
    ax.set_title(f"Optimal inter-launch period: {opt.env}")
    ax.legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.grid(alpha=0.3)
    counts = opt.points["n"]
    n = f"n = {min(counts)}" if min(counts) == max(counts) else f"n = {min(counts)}-{max(counts)}"
    fig.text(0.01, 0.01, f"Points: means of {n} trials per ILP, scaled like their curve "
             f"({opt.method} interpolation).", fontsize="small")
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
