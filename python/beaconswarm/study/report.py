"""The study report, a one-way pipeline: the trials (frame.py) -> the tables (tables.py,
factors.py, failures.py, compare.py) and the claims ledger (claims.py) -> the figures
(figures.py, section_figures.py) -> summary.md (summary_md.py). This module only runs the
stages in order and writes files.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

import pandas as pd

from beaconswarm.study import (
    adaptive,
    adaptive_figures,
    claims,
    compare,
    departures,
    factors,
    failures,
    figures,
    section_figures,
    summary_md,
)
from beaconswarm.study.frame import EXTRAS, extras, line_columns, trials_frame
from beaconswarm.study.store import Store
from beaconswarm.study.tables import (
    Report,
    anovas,
    beacon_mode_energy,
    condition_summary,
    correlations,
    records,
    relative_changes,
    study_info,
    summarise,
)

T = TypeVar("T")
PARQUET_MISSING = ("trials.parquet: not written, pyarrow is not installed "
                   "(pip install pyarrow; in a checkout: pip install -e '.[parquet]')")


@dataclass
class Tables:
    """Everything the tables stage computed: the Report (plain data) and the frames and
    sections the figures and CSV files are made from."""

    frame: pd.DataFrame
    summary: pd.DataFrame
    report: Report
    factors: list[Any]
    comparisons: list[Any]
    failures: list[Any]
    departures: list[Any]
    adaptive: adaptive.Analysis | None = None
    claims: claims.Ledger | None = None


def compute(store: Store, frame: pd.DataFrame) -> Tables:
    """Every table of the report, from the trial frame."""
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
    rows = store.rows()
    census = departures.census_trials(rows)
    census_rows = departures.census_rows(census) if departures.is_census(census) else []
    report.departures = departures.describe(census_rows)
    by_need = adaptive.analyse(adaptive.adaptive_trials(rows))
    report.adaptive = adaptive.describe(by_need)
    ledger = claims.ledger(claims.with_spent(frame, rows), f"the study database `{store.path}`")
    report.claims = claims.describe(ledger)
    return Tables(frame, summary, report, swept, compared, swept_faults, census_rows, by_need,
                  ledger)


def build_report(store: Store, out: Path) -> Report:
    """Compute the report and write its files (CSV, Parquet, figures, summary.md) to `out`."""
    tables = compute(store, trials_frame(store))
    report = tables.report
    out.mkdir(parents=True, exist_ok=True)
    report.files += write_tables(tables, out, report.skipped)
    report.files += draw_figures(tables, out, report.skipped)
    report.files.append(summary_md.write(report, out / "summary.md"))
    return report


def write_tables(tables: Tables, out: Path, skipped: list[str]) -> list[str]:
    """Every table as CSV (the trials also as Parquet when pyarrow is installed)."""
    paths = trial_tables(tables.frame, tables.summary, out, skipped)
    paths += factors.write_csv(tables.factors, out)
    paths += compare.write_csv(tables.comparisons, out)
    paths += failures.write_csv(tables.failures, out)
    paths += departures.write_csv(tables.departures, out)
    paths += adaptive.write_csv(tables.adaptive, out)
    if tables.claims is not None:
        paths += claims.write(tables.claims, out)
    return paths


def draw_figures(tables: Tables, out: Path, skipped: list[str]) -> list[str]:
    """Every figure: the families', then the swept parameters', comparisons', failures'."""
    paths = figures.study_figures(tables.frame, tables.summary, out, skipped)
    for f in capped(tables.factors, "figures of swept parameters", "factors.csv", skipped):
        paths += section_figures.factor_figure(f, out, skipped)
    for c in tables.comparisons:
        paths += section_figures.compare_figure(c, out, skipped)
    drawn = [f for f in tables.failures if len(f.rows)]  # the tables noted the others
    for f in capped(drawn, "figures of robot failures", "failures.csv", skipped):
        paths += section_figures.failure_figure(f, out, skipped)
    paths += adaptive_figures.figures(tables.adaptive, out)
    return paths


def capped(sections: list[T], what: str, csv: str, skipped: list[str]) -> list[T]:
    """The first MAX_SECTION_FIGURES sections; the rest noted under "Skipped"."""
    most = figures.MAX_SECTION_FIGURES
    if len(sections) > most:
        skipped.append(f"{what}: {len(sections) - most:,} more left out (only the first "
                       f"{most} are drawn); {csv} has their numbers")
    return sections[:most]


def installed(module: str) -> bool:
    """Whether an optional package (an extra) can be imported."""
    try:
        importlib.import_module(module)
    except ImportError:
        return False
    return True


def trial_tables(frame: pd.DataFrame, summary: pd.DataFrame, out: Path,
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
