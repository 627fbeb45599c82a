"""The study report: per-condition statistics, ANOVAs, relative changes, correlations, files."""

from __future__ import annotations

import importlib
import math
import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from beaconswarm.api import FAULT_COLUMNS, fault_row
from beaconswarm.study import model as study_model
from beaconswarm.study.store import Store

METRICS = {
    "coverage": "coverage (share of floor area)",
    "coverage_cells": "coverage (share of 3 m cells partly seen)",
    "coverage_time_s": "coverage time (s)",
    "coverage_time_complete_s": "coverage time of complete trials (s)",
    "flight_time_s": "total flight time (s)",
    "flight_time_per_robot_s": "flight time per robot (s)",
    "collisions": "collisions",
    "collisions_per_robot": "collisions per robot",
    "energy_flight_j": "flight energy (J)",
    "energy_beacon_j": "beacon energy (J)",
    "energy_ground_j": "ground energy (J)",
    "energy_total_j": "total energy (J)",
}
# Where the flight time goes (issue 16): the parts of `flight_parts_s`, summing to it.
FLIGHT_PARTS = ("take_off", "travel", "hold", "lost", "attach", "redeploy", "landing")
METRICS.update({f"flight_{p}_s": f"flight time: {p.replace('_', ' ')} (s)"
                for p in FLIGHT_PARTS})
STATS = ("mean", "se", "median", "q1", "q3")
ENERGY_PARTS = ("flight", "beacon", "ground", "total")
# Trial metrics read as they are stored; the cell measures exist in newer databases only.
STORED_METRICS = ("coverage", "coverage_cells", "coverage_time_s", "flight_time_s",
                  "collisions", "complete", "complete_cells", "end_reason", "sim_time_s")
CHANGE_METRICS = ("flight_time_s", "collisions", "coverage_time_s", "energy_total_j")
# The paper's relative changes (Sect. 4): from the first ILP to the second, per kind.
PAPER_CHANGES = {"corridor": [(6.0, 24.0)], "mixed": [(6.0, 24.0)],
                 "open": [(3.0, 12.0), (3.0, 6.0)]}
# Complexity and obstacle density in their natural order (not alphabetical).
LEVEL_ORDER = {"low": 0, "medium": 1, "high": 2}
CONDITION = ["condition", "group_name", "family", "kind", "level", "map_path", "robots",
             "ilp_s", "beacon_mode"]
LINE = ["group_name", "family", "kind", "level", "robots", "beacon_mode"]
# A condition's model values (a label) and algorithm: columns only where a study has them, so
# the reports of studies without them keep their columns.
EXTRAS = ("model", "algorithm")
# Robot failures, detection and repair per trial (issue 15; NaN in trials of older cores).
TRIAL_COLUMNS = CONDITION + ["trial_index", "seed", "status", "error", "end_reason",
                             *METRICS, *FAULT_COLUMNS, "complete", "complete_cells",
                             "sim_time_s", "wall_s", "code_version"]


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
    files: list[str] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)


def flatten(row: dict[str, Any]) -> dict[str, Any]:
    """A stored trial as one flat record (energy split into its parts, per-robot measures)."""
    metrics = row.get("metrics") or {}
    energy = metrics.get("energy_j") or {}
    flat = {k: v for k, v in row.items() if k != "metrics"}
    for key in STORED_METRICS:
        flat[key] = metrics.get(key)
    for part in ENERGY_PARTS:
        flat[f"energy_{part}_j"] = energy.get(part)
    parts = metrics.get("flight_parts_s") or {}  # older trials have none
    for part in FLIGHT_PARTS:
        flat[f"flight_{part}_s"] = parts.get(part)
    flat["collisions_per_robot"] = _per_robot(flat["collisions"], row["robots"])
    flat["flight_time_per_robot_s"] = _per_robot(flat["flight_time_s"], row["robots"])
    flat["coverage_time_complete_s"] = flat["coverage_time_s"] if flat["complete"] else None
    if row.get("metrics") is not None:  # a failed trial has no metrics, hence no faults
        flat.update(fault_row(metrics.get("faults"), row["robots"]))
    return flat


def _per_robot(value: float | None, robots: int) -> float | None:
    """A swarm total divided by the swarm size (None stays None)."""
    return None if value is None else value / robots


def trials_frame(store: Store) -> pd.DataFrame:
    """All stored trials, one row each, metrics as columns."""
    frame = pd.DataFrame([flatten(r) for r in store.rows()], columns=TRIAL_COLUMNS)
    for metric in (*METRICS, *FAULT_COLUMNS):
        frame[metric] = pd.to_numeric(frame[metric], errors="coerce").astype(float)
    for flag in ("complete", "complete_cells"):
        frame[flag] = frame[flag].astype("boolean")
    frame["level"] = frame["level"].fillna("")
    return with_extras(frame)


def with_extras(frame: pd.DataFrame) -> pd.DataFrame:
    """The frame with each trial's model label and algorithm, read from its condition key."""
    default = study_model.trial_defaults()["algorithm"]
    parsed = {key: study_model.parse_spec(key) for key in frame["condition"].unique()}
    frame["model"] = frame["condition"].map(lambda k: study_model.label(parsed[k][0]))
    frame["algorithm"] = frame["condition"].map(lambda k: parsed[k][1] or default)
    return frame


def extras(frame: pd.DataFrame) -> list[str]:
    """The extra condition columns this study needs: model and algorithm, where they vary."""
    if frame.empty:
        return []
    default = study_model.trial_defaults()["algorithm"]
    unset = {"model": "", "algorithm": default}
    return [c for c in EXTRAS if c in frame and bool((frame[c] != unset[c]).any())]


def line_columns(frame: pd.DataFrame) -> list[str]:
    """What tells lines of conditions apart: the group and its settings but the ILP."""
    return LINE + extras(frame)


def line_name(row: Any) -> str:
    """A line's name: its group, with its model values and algorithm where it has them."""
    notes = [str(row[c]) for c in EXTRAS if c in row and row[c] and not (
        c == "algorithm" and row[c] == study_model.trial_defaults()["algorithm"])]
    return str(row["group_name"]) + (f" [{'; '.join(notes)}]" if notes else "")


def recorded(frame: pd.DataFrame, metric: str) -> bool:
    """Whether any trial of the frame has a value of `metric` (old databases lack some)."""
    return metric in frame and bool(frame[metric].notna().any())


def _sem(values: pd.Series) -> float:
    """Standard error of the mean (NaN for fewer than two values)."""
    values = values.dropna()
    return float(values.std(ddof=1) / math.sqrt(len(values))) if len(values) > 1 else math.nan


def _share(flags: pd.Series) -> float:
    """The share of True among the known values (NaN when none is known)."""
    known = flags.dropna()
    return float(known.astype(float).mean()) if len(known) else math.nan


def _shares(ok: pd.DataFrame) -> dict[str, Any]:
    """Counts and shares of finished trials that covered everything or hit the time cap."""
    return {"n_complete": int(ok["complete"].fillna(False).astype(bool).sum()),
            "complete_share": _share(ok["complete"]),
            "complete_cells_share": _share(ok["complete_cells"]),
            "time_cap_share": float((ok["end_reason"] == "time_cap").mean())
            if len(ok) else math.nan}


def _stats(values: pd.Series) -> dict[str, float]:
    """Mean, standard error, median and quartiles of the known values."""
    values = values.dropna()
    if values.empty:
        return dict.fromkeys(STATS, math.nan)
    q1, median, q3 = (float(q) for q in values.quantile([0.25, 0.5, 0.75]))
    return {"mean": float(values.mean()), "se": _sem(values), "median": median, "q1": q1,
            "q3": q3}


def _describe(trials: pd.DataFrame) -> dict[str, Any]:
    """Counts, shares, and mean, SE, median and quartiles of every metric, of some trials."""
    ok = trials[trials["status"] == "ok"]
    row: dict[str, Any] = {"n_ok": len(ok),
                           "n_failed": int((trials["status"] == "failed").sum()), **_shares(ok)}
    for metric in METRICS:
        row.update({f"{metric}_{k}": v for k, v in _stats(ok[metric]).items()})
    return row


SUMMARY_COUNTS = ["n_ok", "n_failed", "n_complete", "complete_share", "complete_cells_share",
                  "time_cap_share"]


def summarise(frame: pd.DataFrame, by: list[str]) -> pd.DataFrame:
    """Per value of `by`: trials ok and failed, shares, statistics of every metric."""
    rows = [{**dict(zip(by, values, strict=True)), **_describe(trials)}
            for values, trials in frame.groupby(by, dropna=False, sort=True)]
    columns = by + SUMMARY_COUNTS + [f"{m}_{s}" for m in METRICS for s in STATS]
    return natural_order(pd.DataFrame(rows, columns=columns))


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
        table = anova_lm(model, typ=2)
    return {"design": design, "n": len(data), "terms": _anova_terms(table)}, None


def _anova_terms(table: pd.DataFrame) -> list[dict[str, Any]]:
    """The ANOVA table's effect rows as F, df, residual df and p."""
    names = {"C(ilp)": "ilp", "C(level)": "level", "C(ilp):C(level)": "ilp x level"}
    resid_df = float(table.loc["Residual", "df"])
    return [{"term": names.get(term, term), "F": _num(table.loc[term, "F"]),
             "df": float(table.loc[term, "df"]), "df_resid": resid_df,
             "p": _num(table.loc[term, "PR(>F)"])}
            for term in table.index if term != "Residual"]


def _num(value: Any) -> float | None:
    """A finite float, or None (JSON has no NaN)."""
    value = float(value)
    return value if math.isfinite(value) else None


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
    for line, rows in summary.groupby(line_columns(summary), sort=False):
        means = rows.set_index("ilp_s")
        group = line_name(rows.iloc[0])
        if len(means) < 2:
            report.skipped.append(f"relative changes for {group}: only one inter-launch period")
            continue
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
                                    "p": _num(p)})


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
            "ratio": _num(energy / base_energy) if base_energy else None})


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


def build_report(store: Store, out: Path) -> Report:
    """Compute the report and write its files (CSV, Parquet, figures, summary.md) to `out`."""
    from beaconswarm.study import compare, departures, factors, failures, figures, summary_md

    frame = trials_frame(store)
    summary = condition_summary(frame)
    report = Report(study=study_info(store, frame), conditions=records(summary),
                    groups=records(summarise(frame, line_columns(frame))))
    if frame.empty:
        report.skipped.append("everything: the database holds no trials")
    anovas(frame, report)
    relative_changes(summary, report)
    correlations(summary, report)
    beacon_mode_energy(summary, report)
    swept = factors.swept_factors(frame)
    report.factors = [factors.describe(f) for f in swept]
    compared = compare.comparisons(frame)
    report.comparisons = [compare.describe(c) for c in compared]
    swept_faults = failures.failure_sweeps(frame)
    report.failures = [failures.describe(f) for f in swept_faults]
    report.skipped += [f"failure figure for {f.family}: no finished trials"
                       for f in swept_faults if not len(f.rows)]
    census = departures.census_trials(store.rows())
    census_rows = departures.census_rows(census) if departures.is_census(census) else []
    report.departures = departures.describe(census_rows)
    out.mkdir(parents=True, exist_ok=True)
    report.files += write_tables(frame, summary, out, report.skipped)
    report.files += factors.write_csv(swept, out)
    report.files += figures.study_figures(frame, summary, out, report.skipped)
    report.files += [factors.figure(f, out) for f in swept]
    report.files += compare.write_csv(compared, out)
    report.files += [compare.figure(c, out) for c in compared]
    report.files += failures.write_csv(swept_faults, out)
    report.files += [failures.figure(f, out) for f in swept_faults if len(f.rows)]
    report.files += departures.write_csv(census_rows, out)
    report.files.append(summary_md.write(report, out / "summary.md"))
    return report


def installed(module: str) -> bool:
    """Whether an optional package (an extra) can be imported."""
    try:
        importlib.import_module(module)
    except ImportError:
        return False
    return True


PARQUET_MISSING = ("trials.parquet: not written, pyarrow is not installed "
                   "(pip install 'beaconswarm[parquet]')")


def write_tables(frame: pd.DataFrame, summary: pd.DataFrame, out: Path,
                 skipped: list[str]) -> list[str]:
    """All trials as CSV (and Parquet when pyarrow is installed), the conditions as CSV."""
    paths = [out / "trials.csv", out / "conditions.csv"]
    frame = frame.drop(columns=[c for c in EXTRAS if c not in extras(frame)])
    frame.to_csv(paths[0], index=False)
    summary.to_csv(paths[1], index=False)
    if not installed("pyarrow"):
        skipped.append(PARQUET_MISSING)
    else:
        paths.append(out / "trials.parquet")
        frame.astype({"complete": "float", "complete_cells": "float"}).to_parquet(
            paths[-1], index=False)
    return [str(p) for p in paths]
