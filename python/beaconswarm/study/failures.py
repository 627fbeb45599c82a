"""Robot failures (issue 15): where a study sweeps a `faults.*` model parameter, per building
family a table of failure rate x repair on/off and its CSV rows (the tables stage; the figure
is in section_figures.py).

Every rate of a group flies the same buildings (the seeds leave model values out), so the
coverage lost to failures is a paired difference: trial by trial against the rate-0 trial
(the smallest rate where 0 is not swept) with the same repair setting and the same seed.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from beaconswarm.study import factors
from beaconswarm.study import model as study_model
from beaconswarm.study import tables as rep

REPAIR = "beacon.repair"
PREFIX = "faults."
# What tells a family's lines apart besides the rate and the repair setting (where they vary).
LINE = ["level", "robots", "ilp_s", "rest"]
# Per-trial measures summarised per row (mean, SE, median, quartiles).
MEASURES = ("coverage", "coverage_time_complete_s", "flight_time_s", "energy_total_j",
            "failures", "failed_share", "beacon_failures", "explorer_failures", "repairs",
            "repair_s_median", "disconnected_s", "detections", "false_detections")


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
    row: dict[str, Any] = {"n": len(cell), **rep.shares(cell)}
    for measure in MEASURES:
        row |= {f"{measure}_{k}": v for k, v in rep.column_stats(cell[measure]).items()}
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
