"""Algorithms compared: where one building family's groups run different settings
(algorithm, launch policy or other model values), one table and one figure per
family put them side by side.

A study's groups with the same kind, level, robots and ILP fly the same buildings
(seeds leave the group, the algorithm and the model values out), so the settings
compare on the same buildings.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from beaconswarm.study import tables as rep

# (metric, panel title, scale): what the comparison shows, medians with quartiles.
METRICS = (("coverage", "coverage (share of the floor)", 1.0),
           ("coverage_time_complete_s", "time to complete coverage (s)", 1.0),
           ("flight_time_s", "total flight time (s, log)", 1.0),
           ("collisions", "collisions", 1.0),
           ("energy_total_j", "total energy (kJ, log)", 1000.0))
BY = ["group_name", "algorithm", "model", "robots", "ilp_s"]


@dataclass
class Comparison:
    """One building family's settings side by side."""

    family: str
    summary: pd.DataFrame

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
        out.append(Comparison(family, rep.summarise(part, BY)))
    return out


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
    return {"family": c.family, "rows": rows}


def write_csv(found: list[Comparison], out: Path) -> list[str]:
    """All comparisons' rows in comparison.csv (none: no file)."""
    if not found:
        return []
    path = out / "comparison.csv"
    pd.DataFrame([{"family": d["family"], **row} for d in map(describe, found)
                  for row in d["rows"]]).to_csv(path, index=False)
    return [str(path)]
