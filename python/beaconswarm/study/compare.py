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

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402 - after choosing the backend
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from beaconswarm.study import figures  # noqa: E402
from beaconswarm.study import report as rep  # noqa: E402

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


def figure(c: Comparison, out: Path) -> str:
    """Five panels, one bar per group: the median, whiskers at the quartiles."""
    rows = c.summary
    labels = [str(g) for g in rows["group_name"]]
    x = np.arange(len(rows))
    fig, axes = plt.subplots(1, len(METRICS), figsize=(3.2 * len(METRICS), 4.2))
    for ax, (metric, title, scale) in zip(axes, METRICS, strict=True):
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
    path = out / f"{c.stem}.png"
    figures.save_png(figures.caption_below(fig, caption), path)
    return str(path)
