"""The report's tables: per-condition and per-group statistics, ANOVAs, relative changes,
correlations and the beacon-mode energy ratio, computed from the trial frame (frame.py).

The second stage of the report (data -> tables -> figures -> Markdown). Nothing here draws
or writes; `compute` gathers every table into a `Report` (plain data, the --json output).
"""

from __future__ import annotations

import math
import re
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from beaconswarm.study.frame import (
    CONDITION,
    EXTRAS,
    METRICS,
    extras,
    finite,
    line_columns,
    line_name,
    recorded,
)
from beaconswarm.study.store import Store

STATS = ("mean", "se", "median", "q1", "q3")

CHANGE_METRICS = ("flight_time_s", "collisions", "coverage_time_s", "energy_total_j")
# The paper's relative changes (Sect. 4): from the first ILP to the second, per kind.
PAPER_CHANGES = {"corridor": [(6.0, 24.0)], "mixed": [(6.0, 24.0)],
                 "open": [(3.0, 12.0), (3.0, 6.0)]}

# Complexity and obstacle density in their natural order (not alphabetical).
LEVEL_ORDER = {"low": 0, "medium": 1, "high": 2}

@dataclass
class Report:
    """Everything the report computes, as plain data (the --json output)."""

    study: dict[str, Any]
    conditions: list[dict[str, Any]]
    groups: list[dict[str, Any]] = field(default_factory=list)
    anova: list[dict[str, Any]] = field(default_factory=list)
    relative_changes: list[dict[str, Any]] = field(default_factory=list)
    correlations: list[dict[str, Any]] = field(default_factory=list)
    beacon_mode_energy: list[dict[str, Any]] = field(default_factory=list)
    factors: list[dict[str, Any]] = field(default_factory=list)
    comparisons: list[dict[str, Any]] = field(default_factory=list)
    failures: list[dict[str, Any]] = field(default_factory=list)
    departures: list[dict[str, Any]] = field(default_factory=list)
    adaptive: dict[str, Any] = field(default_factory=dict)
    claims: list[dict[str, Any]] = field(default_factory=list)
    files: list[str] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)



def _share(flags: pd.Series) -> float:
    """The share of True among the known values (NaN when none is known)."""
    known = flags.dropna()
    return float(known.astype(float).mean()) if len(known) else math.nan


def shares(ok: pd.DataFrame) -> dict[str, Any]:
    """Counts and shares of finished trials that covered everything or hit the time cap."""
    return {"n_complete": int(ok["complete"].fillna(False).astype(bool).sum()),
            "complete_share": _share(ok["complete"]),
            "complete_cells_share": _share(ok["complete_cells"]),
            "time_cap_share": float((ok["end_reason"] == "time_cap").mean())
            if len(ok) else math.nan}


def stats_of(values: np.ndarray) -> dict[str, float]:
    """Mean, standard error, median and quartiles of the known (non-NaN) values."""
    values = values[~np.isnan(values)]
    n = len(values)
    if not n:
        return dict.fromkeys(STATS, math.nan)
    q1, median, q3 = quartiles(np.sort(values))
    se = float(np.std(values, ddof=1) / math.sqrt(n)) if n > 1 else math.nan
    return {"mean": float(np.mean(values)), "se": se, "median": median, "q1": q1, "q3": q3}


QUARTILES = (0.25, 0.5, 0.75)


def quartiles(ordered: np.ndarray) -> list[float]:
    """The quartiles of sorted values, as NumPy's percentile (method "linear") computes
    them, to the bit, without its per-call cost (a report takes thousands of them)."""
    n, last = len(ordered), len(ordered) - 1
    out = []
    for q in QUARTILES:
        virtual = n * q + (1 + q * (1 - 1 - 1)) - 1  # numpy's virtual index, alpha = beta = 1
        below = min(max(math.floor(virtual), 0), last)
        above = min(below + 1, last)
        a, b = float(ordered[below]), float(ordered[above])
        gamma = virtual - below if virtual < last else 0.0
        diff = b - a
        out.append(b - diff * (1 - gamma) if gamma >= 0.5 else a + diff * gamma)
    return out


def column_stats(values: pd.Series) -> dict[str, float]:
    """`stats_of` a column (its NaN left out)."""
    return stats_of(values.to_numpy(dtype=float))


SUMMARY_COUNTS = ["n_ok", "n_failed", "n_complete", "complete_share", "complete_cells_share",
                  "time_cap_share"]


def summarise(frame: pd.DataFrame, by: list[str]) -> pd.DataFrame:
    """Per value of `by`: trials ok and failed, shares, statistics of every metric.

    One pass over the groups with NumPy (a study of thousands of groups takes seconds)."""
    columns = by + SUMMARY_COUNTS + [f"{m}_{s}" for m in METRICS for s in STATS]
    if frame.empty:
        return pd.DataFrame([], columns=columns)
    grouped = frame.groupby(by, dropna=False, sort=True)
    codes = grouped.ngroup().to_numpy()
    order = np.argsort(codes, kind="stable")
    bounds = np.flatnonzero(np.diff(codes[order])) + 1
    ok = (frame["status"] == "ok").to_numpy()
    failed = (frame["status"] == "failed").to_numpy()
    complete = _flags(frame["complete"])
    cells = _flags(frame["complete_cells"])
    capped = (frame["end_reason"] == "time_cap").to_numpy()
    values = {m: frame[m].to_numpy(dtype=float) for m in METRICS}
    keys = frame[by]
    rows = []
    for rows_of in np.split(order, bounds):
        good = rows_of[ok[rows_of]]
        row: dict[str, Any] = dict(zip(by, keys.iloc[rows_of[0]], strict=True))
        row |= {"n_ok": len(good), "n_failed": int(failed[rows_of].sum()),
                "n_complete": int(np.nansum(complete[good] == 1.0)),
                "complete_share": _share_of(complete[good]),
                "complete_cells_share": _share_of(cells[good]),
                "time_cap_share": float(capped[good].mean()) if len(good) else math.nan}
        for metric, column in values.items():
            row.update({f"{metric}_{k}": v for k, v in stats_of(column[good]).items()})
        rows.append(row)
    return natural_order(pd.DataFrame(rows, columns=columns))


def _flags(column: pd.Series) -> np.ndarray:
    """A true/false column as 1.0 / 0.0, NaN where unknown."""
    return column.astype("Float64").to_numpy(dtype=float, na_value=np.nan)


def _share_of(flags: np.ndarray) -> float:
    """The share of 1.0 among the known (non-NaN) values; NaN when none is known."""
    known = flags[~np.isnan(flags)]
    return float(known.mean()) if len(known) else math.nan


def natural_order(summary: pd.DataFrame) -> pd.DataFrame:
    """Rows by family, beacon mode, level (low, medium, high), group and ILP."""
    keys = [k for k in ("family", "beacon_mode", "level", "group_name", *EXTRAS, "ilp_s")
            if k in summary]
    rank = {"level": lambda s: s.map(lambda v: LEVEL_ORDER.get(v, len(LEVEL_ORDER))),
            "model": _label_rank}
    return summary.sort_values(keys, key=lambda s: rank.get(s.name, lambda x: x)(s),
                               ignore_index=True)


NUMBER = re.compile(r"(-?\d+(?:\.\d*)?(?:e[-+]?\d+)?)")


def _label_rank(labels: pd.Series) -> pd.Series:
    """Model labels ranked with their numbers compared as numbers (4 before 10)."""
    def key(text: str) -> list[tuple[int, Any]]:
        return [(1, float(p)) if NUMBER.fullmatch(p) else (0, p) for p in NUMBER.split(text)]

    order = {label: i for i, label in enumerate(sorted(set(labels), key=key))}
    return labels.map(order)



def condition_summary(frame: pd.DataFrame) -> pd.DataFrame:
    """Per condition: trials ok and failed, shares complete, statistics of every metric."""
    return summarise(frame, CONDITION + extras(frame))


def designs(frame: pd.DataFrame) -> list[tuple[str, str, pd.DataFrame]]:
    """The ILP designs to test: ok trials per environment family and beacon mode.

    Where conditions differ in model values or algorithm, each setting is its own design
    (named after it), so that no ILP effect pools different models.
    """
    ok = frame[frame["status"] == "ok"]
    more = extras(frame)
    out = []
    for keys, part in ok.groupby(["family", "beacon_mode", *more], sort=True):
        family, mode = str(keys[0]), str(keys[1])
        setting = {c: part[c].iloc[0] for c in more}
        name = line_name({"group_name": family, **setting})
        out.append((name, mode, part))
    return out


def design_label(family: str, mode: str) -> str:
    """A family's name, with the beacon mode unless it is the default (ceiling)."""
    return family if mode == "ceiling" else f"{family} ({mode})"


def anova(part: pd.DataFrame, metric: str) -> tuple[dict[str, Any] | None, str | None]:
    """ILP x level two-way ANOVA, or one-way over ILP with one level; (result, why skipped)."""
    import statsmodels.formula.api as smf
    from statsmodels.stats.anova import anova_lm

    data = pd.DataFrame({"y": part[metric], "ilp": part["ilp_s"], "level": part["level"]})
    data = data.dropna()
    n_ilp, n_level = data["ilp"].nunique(), data["level"].nunique()
    if n_ilp < 2:
        return None, "fewer than two inter-launch periods"
    if data["y"].nunique() < 2:
        return None, "the metric is constant"
    if n_level > 1:
        crossed = data.groupby(["ilp", "level"]).ngroups == n_ilp * n_level
        formula = "y ~ C(ilp) * C(level)" if crossed else "y ~ C(ilp) + C(level)"
        design = "two-way" if crossed else "two-way, no interaction (cells missing)"
    else:
        formula, design = "y ~ C(ilp)", "one-way"
    model = smf.ols(formula, data=data).fit()
    if model.df_resid < 1:
        return None, "no residual degrees of freedom (too few trials per condition)"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            table = anova_lm(model, typ=2)
        except (ValueError, np.linalg.LinAlgError) as e:  # e.g. values near the float limit
            return None, f"the ANOVA cannot be computed ({type(e).__name__}: {e})"
    return {"design": design, "n": len(data), "terms": _anova_terms(table)}, None


def _anova_terms(table: pd.DataFrame) -> list[dict[str, Any]]:
    """The ANOVA table's effect rows as F, df, residual df and p."""
    names = {"C(ilp)": "ilp", "C(level)": "level", "C(ilp):C(level)": "ilp x level"}
    resid_df = float(table.loc["Residual", "df"])
    return [{"term": names.get(term, term), "F": finite(table.loc[term, "F"]),
             "df": float(table.loc[term, "df"]), "df_resid": resid_df,
             "p": finite(table.loc[term, "PR(>F)"])}
            for term in table.index if term != "Residual"]


def anovas(frame: pd.DataFrame, report: Report) -> None:
    """Every design's ANOVA for every metric; note the ones that cannot be computed."""
    for family, mode, part in designs(frame):
        label = design_label(family, mode)
        if part["ilp_s"].nunique() < 2:
            report.skipped.append(f"ANOVAs for {label}: fewer than two inter-launch periods")
            continue
        for metric in (m for m in METRICS if recorded(part, m)):
            result, why = anova(part, metric)
            if result is None:
                report.skipped.append(f"ANOVA of {metric} for {label}: {why}")
            else:
                report.anova.append({"family": family, "beacon_mode": mode, "metric": metric,
                                     **result})


def _change_pairs(kind: str, ilps: list[float]) -> list[tuple[float, float]]:
    """The paper's ILP pairs for this kind, or the smallest to the largest ILP."""
    return PAPER_CHANGES.get(kind, [(min(ilps), max(ilps))])


def relative_changes(summary: pd.DataFrame, report: Report) -> None:
    """Relative change of the means from one ILP to another, per line of conditions."""
    columns = line_columns(summary)
    sizes = summary.groupby(columns, sort=False, dropna=False)["ilp_s"].transform("size")
    for _, row in summary[sizes < 2].drop_duplicates(columns).iterrows():
        report.skipped.append(f"relative changes for {line_name(row)}: only one "
                              "inter-launch period")
    for line, rows in summary[sizes >= 2].groupby(columns, sort=False):
        means = rows.set_index("ilp_s")
        group = line_name(rows.iloc[0])
        for a, b in _change_pairs(line[2], list(means.index)):
            if a not in means.index or b not in means.index:
                report.skipped.append(f"relative change {a:g} -> {b:g} s for {group}: "
                                      "a condition is missing")
                continue
            changes = {m: _ratio_change(means.at[a, f"{m}_mean"], means.at[b, f"{m}_mean"])
                       for m in CHANGE_METRICS}
            report.relative_changes.append({"group": group, "from_ilp_s": a, "to_ilp_s": b,
                                            **changes})


def _ratio_change(before: float, after: float) -> float | None:
    """(after - before) / before, or None when undefined."""
    if not (math.isfinite(before) and math.isfinite(after)) or before == 0:
        return None
    return (after - before) / before


def correlations(summary: pd.DataFrame, report: Report) -> None:
    """Pearson's r of mean flight time against mean total energy across conditions."""
    from scipy.stats import pearsonr

    scopes = [(design_label(f, m), part) for (f, m), part in
              summary.groupby(["family", "beacon_mode"], sort=True)]
    scopes.append(("all conditions", summary))
    for scope, part in scopes:
        xy = part[["flight_time_s_mean", "energy_total_j_mean"]].dropna()
        if len(xy) < 3 or xy.nunique().min() < 2:
            report.skipped.append(f"Pearson's r for {scope}: fewer than three conditions "
                                  "with distinct means")
            continue
        r, p = pearsonr(xy["flight_time_s_mean"], xy["energy_total_j_mean"])
        report.correlations.append({"scope": scope, "n_conditions": len(xy), "r": float(r),
                                    "p": finite(p)})


def _match_key(row: pd.Series) -> tuple[Any, ...]:
    """What a beacon-mode comparison holds equal: environment, swarm, ILP, model (None-safe)."""
    keys = ("family", "kind", "level", "map_path", "robots", "ilp_s", *EXTRAS)
    return tuple("" if k not in row or pd.isna(row[k]) else row[k] for k in keys)


def beacon_mode_energy(summary: pd.DataFrame, report: Report) -> None:
    """Energy of hovering (or landing) beacons over ceiling beacons, in matched conditions."""
    ceiling = {_match_key(row): row for _, row in
               summary[summary["beacon_mode"] == "ceiling"].iterrows()}
    others = summary[summary["beacon_mode"] != "ceiling"]
    if others.empty:
        report.skipped.append("beacon-mode energy ratio: no hover or land conditions")
    for _, row in others.iterrows():
        base = ceiling.get(_match_key(row))
        if base is None:
            report.skipped.append(f"beacon-mode energy ratio for {line_name(row)} "
                                  f"{row['ilp_s']:g} s: no matching ceiling condition")
            continue
        energy, base_energy = row["energy_total_j_mean"], base["energy_total_j_mean"]
        report.beacon_mode_energy.append({
            "group": line_name(row), "ceiling_group": line_name(base),
            "ilp_s": row["ilp_s"], "beacon_mode": row["beacon_mode"],
            "energy_total_j": energy, "ceiling_energy_total_j": base_energy,
            "ratio": finite(energy / base_energy) if base_energy else None})



def study_info(store: Store, frame: pd.DataFrame) -> dict[str, Any]:
    """The study's name, seed, trial counts and code versions."""
    counts = frame["status"].value_counts()
    return {"name": store.get_meta("study_name"), "base_seed": store.get_meta("base_seed"),
            "study_file": store.get_meta("study_file"), "db": str(store.path),
            "trials_ok": int(counts.get("ok", 0)), "trials_failed": int(counts.get("failed", 0)),
            "code_versions": sorted(frame["code_version"].dropna().unique().tolist())}


def jsonable(value: Any) -> Any:
    """Plain JSON data: NaN and infinities become None, numpy scalars Python numbers."""
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def records(summary: pd.DataFrame) -> list[dict[str, Any]]:
    """The summary's rows as JSON-safe dicts."""
    clean = summary.astype(object).where(summary.notna(), None)
    out = clean.to_dict(orient="records")
    for row in out:
        for key, value in row.items():
            if isinstance(value, (np.floating, np.integer)):
                row[key] = value.item()
    return out



