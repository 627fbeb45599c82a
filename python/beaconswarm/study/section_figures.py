"""The figures of the report's extra sections: swept parameters, robot failures and
settings compared (the figures stage: drawn from the tables of factors.py, failures.py and
compare.py with the helpers of figures.py)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402 - after choosing the backend
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402

from beaconswarm.study import compare, failures, figures  # noqa: E402
from beaconswarm.study import model as study_model  # noqa: E402
from beaconswarm.study.compare import Comparison  # noqa: E402
from beaconswarm.study.factors import Factor  # noqa: E402
from beaconswarm.study.failures import Failures  # noqa: E402
from beaconswarm.study.figures import Measure  # noqa: E402

ENERGY = Measure("energy_total_j", "Mean total energy (kJ)")
FACTOR_PANELS = (  # (measure, scale): what each panel of a factor figure shows
    (figures.COVERAGE, 1.0), (None, 1.0), (figures.COMPLETE_TIME, 1.0),
    (figures.FLIGHT, 1.0), (ENERGY, 1000.0), (figures.COLLISIONS, 1.0))
# (column, centre, panel label, scale): the figure's panels against the rate.
FAILURE_PANELS = (("coverage", "mean", "Mean coverage (share of the floor)", 1.0),
          ("complete_share", "share", "Share of trials complete", 1.0),
          ("coverage_time_complete_s", "median", "Median time to complete coverage (s)", 1.0),
          ("energy_total_j", "mean", "Mean total energy (kJ)", 1000.0),
          ("disconnected_s", "median", "Median time disconnected (s)", 1.0),
          ("failed_share", "mean", "Measured share of robots failed", 1.0))
REPAIR_STYLE = {True: ("tab:green", "repair on"), False: ("tab:red", "repair off")}


def factor_figure(f: Factor, out: Path, skipped: list[str]) -> list[str]:
    """The factor's figure: six measures against the parameter's value, one line per ILP."""
    ilp_count = f.summary["ilp_s"].nunique()
    if ilp_count > figures.MAX_LINES:
        skipped.append(figures.too_many(f"figure {f.stem}", ilp_count, "lines (ILPs)",
                                        figures.MAX_LINES, "factors.csv"))
        return []
    fig, axes = plt.subplots(2, 3, figsize=(13, 7.2))
    ilps = sorted(f.summary["ilp_s"].unique())
    colours = plt.get_cmap("viridis")(np.linspace(0, 0.85, len(ilps)))
    x_of, ticks = _value_positions(f.summary["value"])
    for ax, (measure, scale) in zip(axes.flat, FACTOR_PANELS, strict=True):
        for ilp, colour, shift in zip(ilps, colours, _shifts(ticks, len(ilps)), strict=True):
            rows = f.summary[f.summary["ilp_s"] == ilp]
            x = np.array([x_of(v) for v in rows["value"]]) + shift
            if measure is None:
                _factor_shares(ax, rows, x, colour, ilp)
            else:
                y, err = figures.error_bars(rows, measure)
                ax.errorbar(x, y / scale, yerr=err / scale, marker="o", capsize=3,
                            color=colour, label=f"ILP {ilp:g} s")
        _factor_axes(ax, f, ticks, "Share of trials complete" if measure is None else measure.label)
    handles, labels = figures.unique_legend(axes.flat)
    fig.legend(handles, labels, fontsize="small", loc="center right")
    fig.suptitle(f"{f.group} ({f.family}): {f.parameter} swept")
    caption = factor_caption(f)
    path = figures.figure_path(out, f.stem)
    figures.save_png(figures.caption_below(fig, caption, right=1 - figures.LEGEND_IN / 13), path)
    return [str(path)]


def _value_positions(values: pd.Series) -> tuple[Any, list[tuple[float, str]]]:
    """x of each value (numbers at their value; other values in order) and the ticks."""
    distinct = list(dict.fromkeys(values))
    numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in distinct)
    if numeric:
        return float, [(float(v), f"{v:g}") for v in distinct]
    index = {json.dumps(v): i for i, v in enumerate(distinct)}
    ticks = [(float(i), study_model.show(v)) for i, v in enumerate(distinct)]
    return (lambda v: float(index[json.dumps(v)])), ticks


def _shifts(ticks: list[tuple[float, str]], count: int) -> np.ndarray:
    """Small horizontal shifts so that the ILPs' error bars do not overlap."""
    xs = [x for x, _ in ticks]
    span = (max(xs) - min(xs)) or 1.0
    return (np.arange(count) - (count - 1) / 2) * 2 * figures.DODGE * span


def _factor_shares(ax: Axes, rows: pd.DataFrame, x: np.ndarray, colour: Any, ilp: float) -> None:
    """The share of complete trials with 95 % Wilson intervals."""
    n = rows["n_ok"].to_numpy(dtype=float)
    share = rows["complete_share"].to_numpy(dtype=float)
    lo, hi = figures.wilson(np.round(share * n), n)
    ax.errorbar(x, share, yerr=[share - lo, hi - share], marker="o", capsize=3, color=colour,
                label=f"ILP {ilp:g} s")
    ax.set_ylim(-0.03, 1.03)


def _factor_axes(ax: Axes, f: Factor, ticks: list[tuple[float, str]], ylabel: str) -> None:
    """Ticks at the measured values, the parameter and its unit below, a grid."""
    ax.set_xticks([x for x, _ in ticks], [t for _, t in ticks])
    ax.set_xlabel(f.axis_label)
    ax.set_ylabel(ylabel, fontsize="small")
    ax.grid(alpha=0.3)


def factor_caption(f: Factor) -> str:
    """What the figure shows: n per point, the error bars, what is pooled."""
    s = f.summary
    some = s.loc[s["n_complete"] > 0, "n_complete"]
    complete_n = figures.n_text(some) if len(some) else "n = 0"
    text = (f"{figures.n_text(s['n_ok'])} trials per point; the same buildings for every "
            f"value (paired seeds). Error bars: \u00b11 standard error of the mean (coverage, "
            "time, flight, energy);\n95 % Wilson interval (share complete); interquartile range "
            f"(collisions, median). Time to complete coverage: complete trials only "
            f"({complete_n} per point; no point where none was complete).")
    if f.pooled_over:
        text += f"\nPooled over the group's other swept parameter(s): {', '.join(f.pooled_over)}."
    return text


def failure_figure(f: Failures, out: Path, skipped: list[str]) -> list[str]:
    """Six panels against the configured rate, one line per repair setting (and line)."""
    groups = list(f.rows.groupby(failures.LINE + ["repair"], sort=False))
    if len(groups) > figures.MAX_LINES:
        skipped.append(figures.too_many(f"figure {f.stem}", len(groups), "lines",
                                        figures.MAX_LINES, "failures.csv"))
        return []
    fig, axes = plt.subplots(2, 3, figsize=(13, 7.4))
    rates = sorted(f.rows["rate"].unique())
    x_of = {r: float(i) for i, r in enumerate(rates)}
    shifts = (np.arange(len(groups)) - (len(groups) - 1) / 2) * 0.06
    for ax, (column, centre, label, scale) in zip(axes.flat, FAILURE_PANELS, strict=True):
        for (keys, rows), shift, style in zip(groups, shifts, _styles(groups), strict=True):
            x = np.array([x_of[r] for r in rows["rate"]]) + shift
            y, err = _bars(rows, column, centre)
            ax.errorbar(x, y / scale, yerr=err / scale, marker="o", capsize=3,
                        label=_line_label(f, keys), **style)
        _failure_axes(ax, f, rates, label, share=centre == "share")
    handles, labels = figures.unique_legend(axes.flat)
    fig.legend(handles, labels, fontsize="small", loc="center right")
    fig.suptitle(f"{f.family}: robot failures ({f.parameter}), with and without repair")
    path = figures.figure_path(out, f.stem)
    right = 1 - 1.6 / 13
    figures.save_png(figures.caption_below(fig, failure_caption(f), right=right), path)
    return [str(path)]


def _styles(groups: list[tuple[Any, pd.DataFrame]]) -> list[dict[str, Any]]:
    """Colour by repair setting; line style by the family's other lines."""
    lines = list(dict.fromkeys(tuple(k[:-1]) for k, _ in groups))
    dashes = ["-", "--", ":", "-."]
    return [{"color": REPAIR_STYLE[bool(k[-1])][0],
             "linestyle": dashes[lines.index(tuple(k[:-1])) % len(dashes)]}
            for k, _ in groups]


def _line_label(f: Failures, keys: tuple[Any, ...]) -> str:
    """A line's legend entry: the repair setting, with what else tells it apart."""
    values = dict(zip(failures.LINE + ["repair"], keys, strict=True))
    names = {"level": "{}", "robots": "{} robots", "ilp_s": "ILP {:g} s", "rest": "{}"}
    extra = [names[c].format(values[c]) for c in f.lines]
    return REPAIR_STYLE[bool(values["repair"])][1] + (f" ({', '.join(extra)})" if extra else "")


def _bars(rows: pd.DataFrame, column: str, centre: str) -> tuple[np.ndarray, np.ndarray]:
    """Centre values and error bars: mean ± SE, median with quartiles, share with Wilson."""
    if centre == "share":
        n = rows["n"].to_numpy(dtype=float)
        share = rows[column].to_numpy(dtype=float)
        lo, hi = figures.wilson(np.round(share * n), n)
        return share, np.vstack([share - lo, hi - share])
    measure = figures.Measure(column, "", centre)
    return figures.error_bars(rows, measure)


def _failure_axes(ax: Axes, f: Failures, rates: list[Any], label: str, share: bool) -> None:
    """Ticks at the configured rates (evenly spaced), the parameter below, a grid."""
    ax.set_xticks(range(len(rates)), [study_model.show(r) for r in rates])
    ax.set_xlabel(f.axis_label)
    ax.set_ylabel(label, fontsize="small")
    if share:
        ax.set_ylim(-0.03, 1.03)
    ax.grid(alpha=0.3)


def failure_caption(f: Failures) -> str:
    """What the figure shows: n per point, the error bars, what is left out."""
    rows = f.rows
    some = rows.loc[rows["n_complete"] > 0, "n_complete"]
    complete_n = figures.n_text(some) if len(some) else "n = 0"
    return (f"{figures.n_text(rows['n'])} trials per point; every rate flies the same buildings "
            "(paired seeds); the rates are evenly spaced on the x axis.\nError bars: \u00b11 "
            "standard error of the mean (coverage, energy, measured share failed); 95 % Wilson "
            "interval (share complete);\ninterquartile range (medians). Time to complete "
            f"coverage: complete trials only ({complete_n} per point; none: no point).")


def compare_figure(c: Comparison, out: Path, skipped: list[str]) -> list[str]:
    """Five panels, one bar per group: the median, whiskers at the quartiles."""
    rows = c.summary
    if len(rows) > figures.MAX_BARS:
        skipped.append(figures.too_many(f"figure {c.stem}", len(rows), "bars (groups x ILPs)",
                                        figures.MAX_BARS, "comparison.csv"))
        return []
    labels = [str(g) for g in rows["group_name"]]
    x = np.arange(len(rows))
    fig, axes = plt.subplots(1, len(compare.METRICS), figsize=(3.2 * len(compare.METRICS), 4.2))
    for ax, (metric, title, scale) in zip(axes, compare.METRICS, strict=True):
        med = rows[f"{metric}_median"].to_numpy(float) / scale
        low = med - rows[f"{metric}_q1"].to_numpy(float) / scale
        high = rows[f"{metric}_q3"].to_numpy(float) / scale - med
        ax.bar(x, np.nan_to_num(med), color="tab:blue", alpha=0.75)
        ax.errorbar(x, med, yerr=[low, high], fmt="none", ecolor="black", capsize=3)
        ax.set_title(title, fontsize="medium")
        if "log" in title:  # a baseline that flies all the time would flatten the others
            ax.set_yscale("log")
        ax.set_xticks(x, labels, rotation=45, ha="right", fontsize="small")
    fig.suptitle(f"{c.family}: algorithms and launch policies compared")
    n = ", ".join(f"{r['group_name']} {int(r['n_ok'])}" for _, r in rows.iterrows())
    caption = ("Bars: medians; whiskers: 25th and 75th percentiles. Time to complete: over "
               "complete trials only (none: no bar). Settings of each group: summary.md.\n"
               f"Trials per group: {n}. The groups fly the same buildings.")
    path = figures.figure_path(out, c.stem)
    figures.save_png(figures.caption_below(fig, caption), path)
    return [str(path)]
