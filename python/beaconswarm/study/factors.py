"""Swept model parameters: per parameter and group, statistics per value x ILP, a figure, ANOVAs.

The tables stage of the report (its figure: section_figures.py). A parameter is swept in a
group when the group's conditions give it more than one value
(`[groups.NAME.model]` with a list). The conditions of one group fly the same buildings for
every value (seeds leave model values out), so the values compare paired.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from beaconswarm.study import model as study_model
from beaconswarm.study import tables as rep
from beaconswarm.study.frame import recorded

ANOVA_METRICS = ("coverage", "coverage_time_s", "flight_time_s", "energy_total_j", "collisions")
PAIRED_METRICS = ("coverage", "coverage_time_s", "flight_time_s", "energy_total_j")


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
    for _, part in frame.groupby("group_name", sort=True):
        if part["condition"].nunique() < 2:
            continue  # one condition: nothing swept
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
    for metric in (m for m in ANOVA_METRICS if recorded(data, m)):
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
