"""The study report: per-condition statistics, ANOVAs, relative changes, correlations, files."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from beaconswarm.study.store import Store

METRICS = {
    "coverage": "coverage (share of floor)",
    "coverage_time_s": "coverage time (s)",
    "flight_time_s": "total flight time (s)",
    "collisions": "collisions",
    "collisions_per_robot": "collisions per robot",
    "energy_flight_j": "flight energy (J)",
    "energy_beacon_j": "beacon energy (J)",
    "energy_ground_j": "ground energy (J)",
    "energy_total_j": "total energy (J)",
}
ENERGY_PARTS = ("flight", "beacon", "ground", "total")
CHANGE_METRICS = ("flight_time_s", "collisions", "coverage_time_s", "energy_total_j")
# The paper's relative changes (Sect. 4): from the first ILP to the second, per kind.
PAPER_CHANGES = {"corridor": [(6.0, 24.0)], "mixed": [(6.0, 24.0)],
                 "open": [(3.0, 12.0), (3.0, 6.0)]}
CONDITION = ["condition", "group_name", "family", "kind", "level", "map_path", "robots",
             "ilp_s", "beacon_mode"]
LINE = ["group_name", "family", "kind", "level", "robots", "beacon_mode"]
TRIAL_COLUMNS = CONDITION + ["trial_index", "seed", "status", "error", "end_reason",
                             *METRICS, "complete", "sim_time_s", "wall_s", "code_version"]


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
    files: list[str] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)


def flatten(row: dict[str, Any]) -> dict[str, Any]:
    """A stored trial as one flat record (the energy object split into its parts)."""
    metrics = row.get("metrics") or {}
    energy = metrics.get("energy_j") or {}
    flat = {k: v for k, v in row.items() if k != "metrics"}
    for key in ("coverage", "coverage_time_s", "flight_time_s", "collisions", "complete",
                "end_reason", "sim_time_s"):
        flat[key] = metrics.get(key)
    for part in ENERGY_PARTS:
        flat[f"energy_{part}_j"] = energy.get(part)
    collisions = metrics.get("collisions")
    flat["collisions_per_robot"] = None if collisions is None else collisions / row["robots"]
    return flat


def trials_frame(store: Store) -> pd.DataFrame:
    """All stored trials, one row each, metrics as columns."""
    frame = pd.DataFrame([flatten(r) for r in store.rows()], columns=TRIAL_COLUMNS)
    for metric in METRICS:
        frame[metric] = pd.to_numeric(frame[metric], errors="coerce").astype(float)
    frame["complete"] = frame["complete"].astype("boolean")
    frame["level"] = frame["level"].fillna("")
    return frame


def _sem(values: pd.Series) -> float:
    """Standard error of the mean (NaN for fewer than two values)."""
    values = values.dropna()
    return float(values.std(ddof=1) / math.sqrt(len(values))) if len(values) > 1 else math.nan


def _shares(ok: pd.DataFrame) -> dict[str, float]:
    """Shares of finished trials with complete coverage and that hit the time cap."""
    if ok.empty:
        return {"complete_share": math.nan, "time_cap_share": math.nan}
    return {"complete_share": float(ok["complete"].astype(float).mean()),
            "time_cap_share": float((ok["end_reason"] == "time_cap").mean())}


def _describe(trials: pd.DataFrame) -> dict[str, Any]:
    """Counts, shares, and mean and SE of every metric, of some trials."""
    ok = trials[trials["status"] == "ok"]
    row: dict[str, Any] = {"n_ok": len(ok),
                           "n_failed": int((trials["status"] == "failed").sum()), **_shares(ok)}
    for metric in METRICS:
        row[f"{metric}_mean"] = float(ok[metric].mean()) if len(ok) else math.nan
        row[f"{metric}_se"] = _sem(ok[metric])
    return row


def summarise(frame: pd.DataFrame, by: list[str]) -> pd.DataFrame:
    """Per value of `by`: trials ok and failed, shares, mean and SE of every metric."""
    rows = [{**dict(zip(by, values, strict=True)), **_describe(trials)}
            for values, trials in frame.groupby(by, dropna=False, sort=True)]
    columns = by + ["n_ok", "n_failed", "complete_share", "time_cap_share"] + [
        f"{m}_{s}" for m in METRICS for s in ("mean", "se")]
    return pd.DataFrame(rows, columns=columns)


def condition_summary(frame: pd.DataFrame) -> pd.DataFrame:
    """Per condition: trials ok and failed, share complete, mean and SE of every metric."""
    return summarise(frame, CONDITION).sort_values(
        ["family", "beacon_mode", "group_name", "ilp_s"], ignore_index=True)


def designs(frame: pd.DataFrame) -> list[tuple[str, str, pd.DataFrame]]:
    """The ILP designs to test: ok trials per environment family and beacon mode."""
    ok = frame[frame["status"] == "ok"]
    return [(fam, mode, part) for (fam, mode), part in
            ok.groupby(["family", "beacon_mode"], sort=True)]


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
        for metric in METRICS:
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
    for line, rows in summary.groupby(LINE, sort=True):
        means = rows.set_index("ilp_s")
        group = line[0]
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
    """What a beacon-mode comparison holds equal: environment, swarm, ILP (None-safe)."""
    keys = ("family", "kind", "level", "map_path", "robots", "ilp_s")
    return tuple("" if pd.isna(row[k]) else row[k] for k in keys)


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
            report.skipped.append(f"beacon-mode energy ratio for {row['group_name']} "
                                  f"{row['ilp_s']:g} s: no matching ceiling condition")
            continue
        energy, base_energy = row["energy_total_j_mean"], base["energy_total_j_mean"]
        report.beacon_mode_energy.append({
            "group": row["group_name"], "ceiling_group": base["group_name"],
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
    from beaconswarm.study import figures, summary_md

    frame = trials_frame(store)
    summary = condition_summary(frame)
    report = Report(study=study_info(store, frame), conditions=records(summary),
                    groups=records(summarise(frame, LINE)))
    if frame.empty:
        report.skipped.append("everything: the database holds no trials")
    anovas(frame, report)
    relative_changes(summary, report)
    correlations(summary, report)
    beacon_mode_energy(summary, report)
    out.mkdir(parents=True, exist_ok=True)
    report.files += write_tables(frame, summary, out)
    report.files += figures.study_figures(summary, out, report.skipped)
    report.files.append(summary_md.write(report, out / "summary.md"))
    return report


def write_tables(frame: pd.DataFrame, summary: pd.DataFrame, out: Path) -> list[str]:
    """All trials as CSV and Parquet, and the per-condition summary as CSV."""
    paths = [out / "trials.csv", out / "trials.parquet", out / "conditions.csv"]
    frame.to_csv(paths[0], index=False)
    frame.astype({"complete": "float"}).to_parquet(paths[1], index=False)
    summary.to_csv(paths[2], index=False)
    return [str(p) for p in paths]
