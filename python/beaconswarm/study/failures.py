"""Robot failures (issue 15): where a study sweeps a `faults.*` model parameter, per building
family a table of failure rate x repair on/off, its CSV rows and one figure.

Every rate of a group flies the same buildings (the seeds leave model values out), so the
coverage lost to failures is a paired difference: trial by trial against the rate-0 trial
(the smallest rate where 0 is not swept) with the same repair setting and the same seed.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402 - after choosing the backend
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402

from beaconswarm.study import factors, figures  # noqa: E402
from beaconswarm.study import model as study_model  # noqa: E402
from beaconswarm.study import report as rep  # noqa: E402

REPAIR = "beacon.repair"
PREFIX = "faults."
# What tells a family's lines apart besides the rate and the repair setting (where they vary).
LINE = ["level", "robots", "ilp_s", "rest"]
# Per-trial measures summarised per row (mean, SE, median, quartiles).
MEASURES = ("coverage", "coverage_time_complete_s", "flight_time_s", "energy_total_j",
            "failures", "failed_share", "beacon_failures", "explorer_failures", "repairs",
            "repair_s_median", "disconnected_s", "detections", "false_detections")
# (column, centre, panel label, scale): the figure's panels against the rate.
PANELS = (("coverage", "mean", "Mean coverage (share of the floor)", 1.0),
          ("complete_share", "share", "Share of trials complete", 1.0),
          ("coverage_time_complete_s", "median", "Median time to complete coverage (s)", 1.0),
          ("energy_total_j", "mean", "Mean total energy (kJ)", 1000.0),
          ("disconnected_s", "median", "Median time disconnected (s)", 1.0),
          ("failed_share", "mean", "Measured share of robots failed", 1.0))
REPAIR_STYLE = {True: ("tab:green", "repair on"), False: ("tab:red", "repair off")}


@dataclass
class Failures:
    """One building family's failure sweep: a row per line x repair setting x rate."""

    family: str
    parameter: str  # key path without `model.`, e.g. faults.beacon_per_h
    unit: str
    reference: Any  # the rate the coverage lost is measured against
    lines: list[str]  # the LINE columns that vary in this family (shown in the table)
    rows: pd.DataFrame
    only: bool = True  # the family's only swept faults parameter (the figure's stem says)

    @property
    def stem(self) -> str:
        """The figure's file stem: fig_failures_FAMILY (and the parameter, if several)."""
        return f"fig_failures_{self.family}" + ("" if self.only else f"_{self.parameter}")

    @property
    def axis_label(self) -> str:
        """The rate parameter with its unit."""
        return f"{self.parameter} ({self.unit})" if self.unit else self.parameter


def failure_sweeps(frame: pd.DataFrame) -> list[Failures]:
    """Every (family, faults parameter) whose conditions give the parameter several values."""
    if frame.empty:
        return []
    out = []
    for family in sorted(frame["family"].unique()):
        part = frame[frame["family"] == family]
        values = {c: study_model.parse_spec(c)[0] for c in part["condition"].unique()}
        keys = sorted({k for v in values.values() for k in v if k.startswith(PREFIX)})
        swept = [k for k in keys if len({json.dumps(v.get(k)) for v in values.values()}) > 1]
        out += [sweep(part, values, key, only=len(swept) == 1) for key in swept]
    return out


def _default(key: str) -> Any:
    """The core's default of a model parameter (None if the core does not know it)."""
    return study_model.reference().get(key, {}).get("default")


def sweep(part: pd.DataFrame, values: dict[str, dict[str, Any]], key: str,
          only: bool = True) -> Failures:
    """One family's rows for one swept faults parameter."""
    rate_default, repair_default = _default(key), _default(REPAIR)
    trials = part.assign(
        rate=part["condition"].map(lambda c: values[c].get(key, rate_default)),
        repair=part["condition"].map(lambda c: bool(values[c].get(REPAIR, repair_default))),
        rest=part["condition"].map(lambda c: study_model.label(
            {k: v for k, v in values[c].items() if k not in (key, REPAIR)})))
    ok = trials[trials["status"] == "ok"]
    rates = sorted(trials["rate"].unique())
    reference = 0.0 if 0.0 in rates else rates[0]
    rows = [row for _, line in ok.groupby(LINE + ["repair"], sort=True)
            for row in line_rows(line, reference)]
    table = pd.DataFrame(rows)
    if len(table):
        table = table.sort_values(LINE + ["repair", "rate"], ascending=[True] * len(LINE)
                                  + [False, True], ignore_index=True)
    varying = [c for c in LINE if c in table and table[c].nunique() > 1]
    return Failures(family=str(part["family"].iloc[0]), parameter=key,
                    unit=study_model.unit(key), reference=reference, lines=varying,
                    rows=table, only=only)


def line_rows(line: pd.DataFrame, reference: Any) -> list[dict[str, Any]]:
    """One line's (one repair setting's) rows per rate, with the coverage lost paired."""
    paired = factors.paired_differences(line.assign(value=line["rate"]), reference)
    lost = paired.set_index("value") if len(paired) else pd.DataFrame()
    first = line.iloc[0]
    out = []
    for rate, cell in line.groupby("rate", sort=True):
        row = {c: first[c] for c in LINE} | {"repair": bool(first["repair"]), "rate": rate}
        row |= describe_cell(cell)
        row |= _lost(lost, rate)
        out.append(row)
    return out


def describe_cell(cell: pd.DataFrame) -> dict[str, Any]:
    """n, shares and the statistics of every measure over one rate's finished trials."""
    row: dict[str, Any] = {"n": len(cell), **rep._shares(cell)}
    for measure in MEASURES:
        row |= {f"{measure}_{k}": v for k, v in rep._stats(cell[measure]).items()}
    known = cell["false_detections"].dropna()
    row["false_detections_sum"] = float(known.sum()) if len(known) else None
    return row


def _lost(paired: pd.DataFrame, rate: Any) -> dict[str, Any]:
    """The coverage lost at `rate`: reference minus rate, trial by trial (None at the reference)."""
    if rate not in paired.index:
        return {"coverage_lost_mean": None, "coverage_lost_se": None, "coverage_lost_p": None,
                "n_pairs": None}
    found = paired.loc[rate]
    mean = found["coverage_diff_mean"]
    return {"coverage_lost_mean": None if mean is None else 0.0 - mean,  # no -0
            "coverage_lost_se": found["coverage_diff_se"],
            "coverage_lost_p": found["coverage_diff_p"], "n_pairs": int(found["n_pairs"])}


def describe(f: Failures) -> dict[str, Any]:
    """A failure sweep as plain data (the report's JSON)."""
    return {"family": f.family, "parameter": f.parameter, "unit": f.unit,
            "reference": f.reference, "lines": f.lines, "rows": rep.records(f.rows)}


def write_csv(sweeps: list[Failures], out: Path) -> list[str]:
    """failures.csv: every sweep's rows (nothing without a failure sweep)."""
    if not sweeps:
        return []
    path = out / "failures.csv"
    table = pd.concat([f.rows.assign(family=f.family, parameter=f.parameter, unit=f.unit)
                       for f in sweeps], ignore_index=True)
    head = ["family", "parameter", "unit", *LINE, "repair", "rate"]
    table[head + [c for c in table if c not in head]].to_csv(path, index=False)
    return [str(path)]


def figure(f: Failures, out: Path) -> str:
    """Six panels against the configured rate, one line per repair setting (and line)."""
    fig, axes = plt.subplots(2, 3, figsize=(13, 7.4))
    rates = sorted(f.rows["rate"].unique())
    x_of = {r: float(i) for i, r in enumerate(rates)}
    groups = list(f.rows.groupby(LINE + ["repair"], sort=False))
    shifts = (np.arange(len(groups)) - (len(groups) - 1) / 2) * 0.06
    for ax, (column, centre, label, scale) in zip(axes.flat, PANELS, strict=True):
        for (keys, rows), shift, style in zip(groups, shifts, _styles(groups), strict=True):
            x = np.array([x_of[r] for r in rows["rate"]]) + shift
            y, err = _bars(rows, column, centre)
            ax.errorbar(x, y / scale, yerr=err / scale, marker="o", capsize=3,
                        label=_line_label(f, keys), **style)
        _axes(ax, f, rates, label, share=centre == "share")
    handles, labels = figures.unique_legend(axes.flat)
    fig.legend(handles, labels, fontsize="small", loc="center right")
    fig.suptitle(f"{f.family}: robot failures ({f.parameter}), with and without repair")
    path = out / f"{f.stem}.png"
    right = 1 - 1.6 / 13
    figures.save_png(figures.caption_below(fig, caption(f), right=right), path)
    return str(path)


def _styles(groups: list[tuple[Any, pd.DataFrame]]) -> list[dict[str, Any]]:
    """Colour by repair setting; line style by the family's other lines."""
    lines = list(dict.fromkeys(tuple(k[:-1]) for k, _ in groups))
    dashes = ["-", "--", ":", "-."]
    return [{"color": REPAIR_STYLE[bool(k[-1])][0],
             "linestyle": dashes[lines.index(tuple(k[:-1])) % len(dashes)]}
            for k, _ in groups]


def _line_label(f: Failures, keys: tuple[Any, ...]) -> str:
    """A line's legend entry: the repair setting, with what else tells it apart."""
    values = dict(zip(LINE + ["repair"], keys, strict=True))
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


def _axes(ax: Axes, f: Failures, rates: list[Any], label: str, share: bool) -> None:
    """Ticks at the configured rates (evenly spaced), the parameter below, a grid."""
    ax.set_xticks(range(len(rates)), [study_model.show(r) for r in rates])
    ax.set_xlabel(f.axis_label)
    ax.set_ylabel(label, fontsize="small")
    if share:
        ax.set_ylim(-0.03, 1.03)
    ax.grid(alpha=0.3)


def caption(f: Failures) -> str:
    """What the figure shows: n per point, the error bars, what is left out."""
    rows = f.rows
    some = rows.loc[rows["n_complete"] > 0, "n_complete"]
    complete_n = figures.n_text(some) if len(some) else "n = 0"
    return (f"{figures.n_text(rows['n'])} trials per point; every rate flies the same buildings "
            "(paired seeds); the rates are evenly spaced on the x axis.\nError bars: \u00b11 "
            "standard error of the mean (coverage, energy, measured share failed); 95 % Wilson "
            "interval (share complete);\ninterquartile range (medians). Time to complete "
            f"coverage: complete trials only ({complete_n} per point; none: no point).")
