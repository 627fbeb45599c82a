"""Algorithms compared: where one building family's groups run different settings
(algorithm, launch policy or other model values), one table and one figure per
family put them side by side.

A study's groups with the same kind, level, robots and ILP fly the same buildings
(seeds leave the group, the algorithm and the model values out), so the settings
compare on the same buildings.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from beaconswarm.study import model as study_model
from beaconswarm.study import tables as rep
from beaconswarm.study.factors import PAIRED_METRICS, _difference

# (metric, panel title, scale): what the comparison shows, medians with quartiles.
METRICS = (("coverage", "coverage (share of the floor)", 1.0),
           ("coverage_time_complete_s", "time to complete coverage (s)", 1.0),
           ("flight_time_s", "total flight time (s, log)", 1.0),
           ("collisions", "collisions", 1.0),
           ("energy_total_j", "total energy (kJ, log)", 1000.0))
BY = ["group_name", "algorithm", "model", "robots", "ilp_s"]


@dataclass
class Comparison:
    """One building family's settings side by side, and each against the reference."""

    family: str
    summary: pd.DataFrame
    reference: str = ""  # the setting the paired differences are taken against
    paired: pd.DataFrame = field(default_factory=pd.DataFrame)

    @property
    def stem(self) -> str:
        """The figure's file stem."""
        return f"fig_compare_{self.family}"


def setting(row: Any) -> str:
    """A setting's name: the algorithm, with its model values where it has them."""
    return str(row["algorithm"]) + (f" [{row['model']}]" if row["model"] else "")


def comparisons(frame: pd.DataFrame) -> list[Comparison]:
    """Every family whose groups (two or more) run more than one setting.

    One group's own sweep of model values is the swept parameters' section (factors.py) and,
    for failure rates, the failures' (failures.py), not a comparison of groups.
    """
    out = []
    for family in sorted(frame["family"].unique()) if not frame.empty else []:
        part = frame[frame["family"] == family]
        if (part["group_name"].nunique() < 2
                or len(part[["algorithm", "model"]].drop_duplicates()) < 2):
            continue
        reference, paired = paired_differences(part)
        out.append(Comparison(family, rep.summarise(part, BY), reference, paired))
    return out


PAIR_KEYS = ["level", "robots", "ilp_s", "seed"]  # what makes two groups' trials one building


def paired_differences(part: pd.DataFrame) -> tuple[str, pd.DataFrame]:
    """Every other group against the reference group, building by building: the family's
    group running the core's default algorithm without model values, else its first.

    Per group, ILP and metric: the mean of the per-building differences (group minus
    reference) with its standard error, median and Wilcoxon p, and whether the mean lies
    within two standard errors of zero."""
    ok = part[part["status"] == "ok"].assign(setting=lambda f: f.apply(setting, axis=1))
    groups = list(dict.fromkeys(ok["group_name"]))
    if not groups:
        return "", pd.DataFrame()
    default = study_model.trial_defaults()["algorithm"]
    plain = ok[(ok["algorithm"] == default) & (ok["model"] == "")]
    ref_group = plain["group_name"].iloc[0] if len(plain) else groups[0]
    base = ok[ok["group_name"] == ref_group].set_index(PAIR_KEYS)
    rows = []
    for group in (g for g in groups if g != ref_group):
        mine = ok[ok["group_name"] == group]
        pairs = mine.set_index(PAIR_KEYS).join(base.add_suffix("_ref"), how="inner")
        if pairs.empty:
            continue
        row: dict[str, Any] = {"group_name": group, "setting": mine["setting"].iloc[0],
                               "reference_group": ref_group, "n_pairs": len(pairs)}
        for metric in PAIRED_METRICS:
            diff = _difference(pairs[metric] - pairs[f"{metric}_ref"], metric)
            mean, se = diff[f"{metric}_diff_mean"], diff[f"{metric}_diff_se"]
            diff[f"{metric}_within_2se"] = (None if mean is None or se is None
                                            else bool(abs(mean) <= 2.0 * se))
            row.update(diff)
        rows.append(row)
    return str(base["setting"].iloc[0]), pd.DataFrame(rows)


def describe(c: Comparison) -> dict[str, Any]:
    """The comparison as the report's JSON: one row per group and ILP."""
    rows = []
    for _, r in c.summary.iterrows():
        row = {k: rep.jsonable(r[k]) for k in BY}
        row["setting"] = setting(r)
        row["n"] = int(r["n_ok"])
        row["complete_share"] = rep.jsonable(r["complete_share"])
        for metric, _, _ in METRICS:
            for stat in rep.STATS:
                row[f"{metric}_{stat}"] = rep.jsonable(r[f"{metric}_{stat}"])
        rows.append(row)
    paired = rep.records(c.paired) if len(c.paired) else []
    return {"family": c.family, "rows": rows, "reference": c.reference, "paired": paired}


def write_csv(found: list[Comparison], out: Path) -> list[str]:
    """All comparisons' rows in comparison.csv (none: no file)."""
    if not found:
        return []
    path = out / "comparison.csv"
    pd.DataFrame([{"family": d["family"], **row} for d in map(describe, found)
                  for row in d["rows"]]).to_csv(path, index=False)
    return [str(path)]
