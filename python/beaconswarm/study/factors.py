"""Swept model parameters: per parameter and group, statistics per value x ILP, a figure, ANOVAs.

A parameter is swept in a group when the group's conditions give it more than one value
(`[groups.NAME.model]` with a list). The conditions of one group fly the same buildings for
every value (seeds leave model values out), so the values compare paired.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402 - after choosing the backend
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402

from beaconswarm.study import figures  # noqa: E402
from beaconswarm.study import model as study_model  # noqa: E402
from beaconswarm.study import report as rep  # noqa: E402
from beaconswarm.study.figures import Measure  # noqa: E402

ANOVA_METRICS = ("coverage", "coverage_time_s", "flight_time_s", "energy_total_j", "collisions")
PAIRED_METRICS = ("coverage", "coverage_time_s", "flight_time_s", "energy_total_j")
ENERGY = Measure("energy_total_j", "Mean total energy (kJ)")
PANELS = (  # (measure, scale): what each panel of a factor figure shows
    (figures.COVERAGE, 1.0), (None, 1.0), (figures.COMPLETE_TIME, 1.0),
    (figures.FLIGHT, 1.0), (ENERGY, 1000.0), (figures.COLLISIONS, 1.0))


@dataclass
class Factor:
    """One swept parameter of one group: its per value x ILP summary and its ANOVAs."""

    group: str
    family: str
    parameter: str  # key path without `model.`, e.g. radio.range_m
    unit: str
    pooled_over: list[str]  # the group's other swept parameters (pooled in this summary)
    summary: pd.DataFrame
    anova: list[dict[str, Any]] = field(default_factory=list)
    reference: Any = None  # the value the paired differences are taken against
    paired: pd.DataFrame = field(default_factory=pd.DataFrame)

    @property
    def axis_label(self) -> str:
        """The parameter with its unit, for an axis: 'flight.max_xy_n (N)'."""
        return f"{self.parameter} ({self.unit})" if self.unit else self.parameter

    @property
    def stem(self) -> str:
        """The figure's file stem: fig_factor_GROUP_PARAMETER."""
        return f"fig_factor_{self.group}_{self.parameter}"


def swept_factors(frame: pd.DataFrame) -> list[Factor]:
    """Every (group, parameter) whose conditions give the parameter more than one value."""
    if frame.empty:
        return []
    out = []
    for group in sorted(frame["group_name"].unique()):
        part = frame[frame["group_name"] == group]
        values = {c: study_model.parse_spec(c)[0] for c in part["condition"].unique()}
        keys = sorted({k for v in values.values() for k in v})
        swept = [k for k in keys
                 if len({json.dumps(v.get(k)) for v in values.values()}) > 1]
        out += [factor(part, values, key, [k for k in swept if k != key]) for key in swept]
    return out


def factor(part: pd.DataFrame, values: dict[str, dict[str, Any]], key: str,
           pooled: list[str]) -> Factor:
    """One parameter's summary per value x ILP over a group's trials, and its ANOVAs."""
    default = study_model.reference().get(key, {}).get("default")
    trials = part.assign(
        value=part["condition"].map(lambda c: values[c].get(key, default)),
        rest=part["condition"].map(lambda c: study_model.label(
            {k: v for k, v in values[c].items() if k != key})))
    summary = rep.summarise(trials, ["family", "group_name", "value", "ilp_s"])
    summary = summary.sort_values(["value", "ilp_s"], kind="stable", ignore_index=True)
    first = summary.iloc[0]
    out = Factor(group=str(first["group_name"]), family=str(first["family"]), parameter=key,
                 unit=study_model.unit(key), pooled_over=pooled, summary=summary)
    ok = trials[trials["status"] == "ok"]
    out.anova = factor_anovas(ok, key)
    given = list(dict.fromkeys(summary["value"]))
    out.reference = default if default in given else given[0]
    out.paired = paired_differences(ok, out.reference)
    return out


def paired_differences(ok: pd.DataFrame, reference: Any) -> pd.DataFrame:
    """Per value and ILP: value minus reference on the same buildings (matched by seed).

    Median and mean (with its standard error) of the per-building differences, and the
    Wilcoxon signed-rank test's p (None where every difference is zero).
    """
    keys = ["ilp_s", "rest", "seed"]
    base = ok[ok["value"] == reference].set_index(keys)
    rows = []
    for (value, ilp), part in ok[ok["value"] != reference].groupby(["value", "ilp_s"],
                                                                    sort=True):
        pairs = part.set_index(keys).join(base.add_suffix("_ref"), how="inner")
        row: dict[str, Any] = {"value": value, "ilp_s": ilp, "n_pairs": len(pairs)}
        for metric in PAIRED_METRICS:
            row.update(_difference(pairs[metric] - pairs[f"{metric}_ref"], metric))
        rows.append(row)
    return pd.DataFrame(rows)


def _difference(diff: pd.Series, metric: str) -> dict[str, Any]:
    """Median, mean, standard error and Wilcoxon p of paired differences."""
    from scipy.stats import wilcoxon

    diff = diff.dropna().round(9)  # equal metrics differ by 0, not by float noise
    n = len(diff)
    p = float(wilcoxon(diff).pvalue) if n and (diff != 0).any() else None
    return {f"{metric}_diff_median": float(diff.median()) if n else None,
            f"{metric}_diff_mean": float(diff.mean()) if n else None,
            f"{metric}_diff_se": float(diff.std(ddof=1) / np.sqrt(n)) if n > 1 else None,
            f"{metric}_diff_p": p}


def factor_anovas(ok: pd.DataFrame, key: str) -> list[dict[str, Any]]:
    """Two-way ANOVAs ILP x parameter value (one-way over the value with one ILP)."""
    values = ok["value"].map(json.dumps)
    one_ilp = ok["ilp_s"].nunique() < 2
    # anova() tests the 'ilp' column (and 'level', where it varies): with one ILP, the values
    # take the ILP's place and the design is one-way.
    data = ok.assign(ilp_s=values, level="") if one_ilp else ok.assign(level=values)
    names = ({"ilp": key} if one_ilp else {"level": key, "ilp x level": f"ilp x {key}"})
    out = []
    for metric in (m for m in ANOVA_METRICS if rep.recorded(data, m)):
        result, why = rep.anova(data, metric)
        if result is None:
            out.append({"metric": metric, "skipped": why})
            continue
        for term in result["terms"]:
            term["term"] = names.get(term["term"], term["term"])
        out.append({"metric": metric, **result})
    return out


def describe(f: Factor) -> dict[str, Any]:
    """A factor as plain data (the report's JSON)."""
    return {"group": f.group, "family": f.family, "parameter": f.parameter, "unit": f.unit,
            "pooled_over": f.pooled_over, "rows": rep.records(f.summary),
            "anova": rep.jsonable(f.anova), "reference": f.reference,
            "paired": rep.records(f.paired) if len(f.paired) else []}


def write_csv(factors: list[Factor], out: Path) -> list[str]:
    """factors.csv: every factor's summary per value x ILP (nothing without factors)."""
    if not factors:
        return []
    path = out / "factors.csv"
    frames = [f.summary.assign(parameter=f.parameter, unit=f.unit) for f in factors]
    table = pd.concat(frames, ignore_index=True)
    head = ["group_name", "family", "parameter", "unit", "value", "ilp_s"]
    table[head + [c for c in table if c not in head]].to_csv(path, index=False)
    return [str(path)]


def figure(f: Factor, out: Path) -> str:
    """The factor's figure: six measures against the parameter's value, one line per ILP."""
    fig, axes = plt.subplots(2, 3, figsize=(13, 7.2))
    ilps = sorted(f.summary["ilp_s"].unique())
    colours = plt.get_cmap("viridis")(np.linspace(0, 0.85, len(ilps)))
    x_of, ticks = _positions(f.summary["value"])
    for ax, (measure, scale) in zip(axes.flat, PANELS, strict=True):
        for ilp, colour, shift in zip(ilps, colours, _shifts(ticks, len(ilps)), strict=True):
            rows = f.summary[f.summary["ilp_s"] == ilp]
            x = np.array([x_of(v) for v in rows["value"]]) + shift
            if measure is None:
                _shares(ax, rows, x, colour, ilp)
            else:
                y, err = figures.error_bars(rows, measure)
                ax.errorbar(x, y / scale, yerr=err / scale, marker="o", capsize=3,
                            color=colour, label=f"ILP {ilp:g} s")
        _axes(ax, f, ticks, "Share of trials complete" if measure is None else measure.label)
    handles, labels = figures.unique_legend(axes.flat)
    fig.legend(handles, labels, fontsize="small", loc="center right")
    fig.suptitle(f"{f.group} ({f.family}): {f.parameter} swept")
    caption = caption_below(f)
    path = out / f"{f.stem}.png"
    figures.save_png(figures.caption_below(fig, caption, right=1 - figures.LEGEND_IN / 13), path)
    return str(path)


def _positions(values: pd.Series) -> tuple[Any, list[tuple[float, str]]]:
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


def _shares(ax: Axes, rows: pd.DataFrame, x: np.ndarray, colour: Any, ilp: float) -> None:
    """The share of complete trials with 95 % Wilson intervals."""
    n = rows["n_ok"].to_numpy(dtype=float)
    share = rows["complete_share"].to_numpy(dtype=float)
    lo, hi = figures.wilson(np.round(share * n), n)
    ax.errorbar(x, share, yerr=[share - lo, hi - share], marker="o", capsize=3, color=colour,
                label=f"ILP {ilp:g} s")
    ax.set_ylim(-0.03, 1.03)


def _axes(ax: Axes, f: Factor, ticks: list[tuple[float, str]], ylabel: str) -> None:
    """Ticks at the measured values, the parameter and its unit below, a grid."""
    ax.set_xticks([x for x, _ in ticks], [t for _, t in ticks])
    ax.set_xlabel(f.axis_label)
    ax.set_ylabel(ylabel, fontsize="small")
    ax.grid(alpha=0.3)


def caption_below(f: Factor) -> str:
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
