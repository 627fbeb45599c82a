"""Figures like the paper's Figs. 6-10: means against the ILP, standard-error bars."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402 - after choosing the backend
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402

LINE_METRICS = {
    "coverage_time_s": "Mean coverage time (s)",
    "flight_time_s": "Mean total flight time (s)",
    "collisions": "Mean collisions",
    "coverage": "Mean coverage (share of floor)",
}
ENERGY_STACK = (("flight", "tab:red"), ("beacon", "tab:blue"), ("ground", "tab:gray"))


def study_figures(summary: pd.DataFrame, out: Path, skipped: list[str]) -> list[str]:
    """Every family's figures; families without data are noted in `skipped`."""
    ok = summary[summary["n_ok"] > 0]
    if ok.empty:
        skipped.append("figures: no finished trials")
        return []
    paths = []
    for family, part in ok.groupby("family", sort=True):
        for metric, label in LINE_METRICS.items():
            paths.append(line_figure(part, metric, label, out / f"fig_{family}_{metric}.png"))
        paths.append(energy_figure(part, out / f"fig_{family}_energy.png"))
    return [str(p) for p in paths]


def _lines(part: pd.DataFrame) -> list[tuple[str, pd.DataFrame]]:
    """One line per group (environment level or map), sorted by ILP."""
    return [(str(g), rows.sort_values("ilp_s")) for g, rows in part.groupby("group_name")]


def line_figure(part: pd.DataFrame, metric: str, label: str, path: Path) -> Path:
    """One family's mean `metric` against the ILP, one line per group, SE bars."""
    fig, ax = plt.subplots(figsize=(6, 4))
    for group, rows in _lines(part):
        ax.errorbar(rows["ilp_s"], rows[f"{metric}_mean"], yerr=rows[f"{metric}_se"],
                    marker="o", capsize=3, label=group)
    _finish(ax, part, label)
    return _save(fig, path)


def energy_figure(part: pd.DataFrame, path: Path) -> Path:
    """One family's mean energy per ILP as stacked flight/beacon/ground bars, SE on the total."""
    lines = _lines(part)
    fig, axes = plt.subplots(1, len(lines), figsize=(4 * len(lines), 4), squeeze=False,
                             sharey=True)
    for ax, (group, rows) in zip(axes[0], lines, strict=True):
        _stacked_energy(ax, rows)
        ax.set_title(group)
        ax.set_xlabel("Inter-launch period (s)")
    axes[0][0].set_ylabel("Mean total energy (J)")
    axes[0][-1].legend(fontsize="small")
    fig.suptitle(f"{part['family'].iloc[0]}: swarm energy")
    return _save(fig, path)


def _stacked_energy(ax: Axes, rows: pd.DataFrame) -> None:
    """Stacked bars of the energy parts at each ILP (bars at equal spacing, ILP labels)."""
    x = np.arange(len(rows))
    bottom = np.zeros(len(rows))
    for part, color in ENERGY_STACK:
        values = rows[f"energy_{part}_j_mean"].fillna(0).to_numpy()
        ax.bar(x, values, bottom=bottom, color=color, label=part, width=0.7)
        bottom += values
    ax.errorbar(x, rows["energy_total_j_mean"], yerr=rows["energy_total_j_se"], fmt="none",
                ecolor="black", capsize=3)
    ax.set_xticks(x, [f"{v:g}" for v in rows["ilp_s"]])


def _finish(ax: Axes, part: pd.DataFrame, label: str) -> None:
    """Axis labels, title and legend."""
    ax.set_xlabel("Inter-launch period (s)")
    ax.set_ylabel(label)
    ax.set_title(str(part["family"].iloc[0]))
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")


def _save(fig: plt.Figure, path: Path) -> Path:
    """Write a PNG and free the figure."""
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
