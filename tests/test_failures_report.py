"""Robot failures in the typed API, the study store and the report, on real trials of the core."""

from __future__ import annotations

import io
import json
import math
import sqlite3
import statistics
from contextlib import closing, redirect_stdout
from pathlib import Path

import pandas as pd
import pytest

from beaconswarm.api import FAULT_COLUMNS, FailedRobot, Faults, TrialConfig, results_frame
from beaconswarm.study import frame as study_frame
from beaconswarm.study.config import load_study
from beaconswarm.study.store import Store
from test_study_unit import cli

REPO = Path(__file__).resolve().parents[1]
RATE = 60.0  # per hour: high enough that beacons fail within these short searches
TRIALS = 4
STUDY = f"""
name = "failures-tiny"
base_seed = 15
trials = {TRIALS}
time_cap_s = 400

[groups.corridor]
kind = "corridor"
complexity = "low"
size = {{corridor_cells = 12}}
robots = 8
ilp_s = [6]
model.faults.beacon_per_h = [0.0, {RATE}]
model.beacon.repair = [true, false]
"""
PLAIN = STUDY.replace("model.faults.beacon_per_h", "# model.faults.beacon_per_h").replace(
    "model.beacon.repair", "# model.beacon.repair")


def run_study(tmp_path: Path, text: str, name: str) -> Path:
    """Run a study file through the command line into `name`.sqlite; the database."""
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    db = tmp_path / f"{name}.sqlite"
    assert cli("study", "run", str(path), "--db", str(db), "--workers", "2", "--quiet") == 0
    return db


@pytest.fixture(scope="module")
def study_db(tmp_path_factory) -> Path:
    """The tiny failure study: 2 rates x repair on/off, four trials each."""
    return run_study(tmp_path_factory.mktemp("failures"), STUDY, "failures")


@pytest.fixture(scope="module")
def reported(study_db) -> tuple[Path, pd.DataFrame, str, dict]:
    """The study's report: its directory, failures.csv, summary.md and the --json output."""
    out = study_db.with_name("report")
    printed = io.StringIO()
    with redirect_stdout(printed):
        assert cli("study", "report", str(study_db), "--out", str(out), "--json") == 0
    return (out, pd.read_csv(out / "failures.csv"), (out / "summary.md").read_text(),
            json.loads(printed.getvalue()))


def store_trials(db: Path) -> list[dict]:
    """The stored trials, with the rate and repair setting read from their condition keys."""
    with Store(db) as store:
        rows = store.rows()
    for row in rows:
        row["rate"] = float(row["condition"].split("model.faults.beacon_per_h=")[1].split(";")[0])
        row["repair"] = "model.beacon.repair=true" in row["condition"]
    return rows


def test_the_report_has_a_failure_section_table_and_figure(reported):
    out, table, summary, _ = reported
    assert "## Robot failures" in summary
    assert "### corridor: `faults.beacon_per_h`" in summary
    section = summary.split("## Robot failures")[1].split("\n## ")[0]
    rows = [line for line in section.splitlines() if line.startswith(f"| {RATE:g} |")
            or line.startswith("| 0 |")]
    assert len(rows) == 4  # 2 rates x repair on/off
    assert {r.split(" | ")[1] for r in rows} == {"on", "off"}
    figure = out / "fig_failures_corridor.png"
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and figure.stat().st_size > 20_000
    assert len(table) == 4 and set(table["rate"]) == {0.0, RATE}


def test_the_json_report_has_the_failure_rows(reported):
    _, table, _, data = reported
    (sweep,) = data["failures"]
    assert (sweep["family"], sweep["parameter"], sweep["reference"]) == (
        "corridor", "faults.beacon_per_h", 0.0)
    rows = {(r["rate"], r["repair"]): r for r in sweep["rows"]}
    assert set(rows) == {(0.0, True), (0.0, False), (RATE, True), (RATE, False)}
    for _, row in table.iterrows():
        assert rows[(row["rate"], row["repair"])]["n"] == row["n"]
        assert rows[(row["rate"], row["repair"])]["coverage_mean"] == pytest.approx(
            row["coverage_mean"])


def test_the_table_agrees_with_the_store(study_db, reported):
    _, table, _, _ = reported
    trials = store_trials(study_db)
    for _, row in table.iterrows():
        cell = [t for t in trials if t["rate"] == row["rate"] and t["repair"] == row["repair"]
                and t["status"] == "ok"]
        assert row["n"] == len(cell) == TRIALS
        shares = [(t["metrics"]["faults"]["beacon_failures"]
                   + t["metrics"]["faults"]["explorer_failures"]) / t["robots"] for t in cell]
        assert row["failed_share_mean"] == pytest.approx(statistics.mean(shares))
        coverage = [t["metrics"]["coverage"] for t in cell]
        assert row["coverage_mean"] == pytest.approx(statistics.mean(coverage))
        repairs = [t["metrics"]["faults"]["repairs"] for t in cell]
        assert row["repairs_mean"] == pytest.approx(statistics.mean(repairs))
        false = sum(t["metrics"]["faults"]["false_detections"] for t in cell)
        assert row["false_detections_sum"] == false


def test_failures_happen_only_at_a_positive_rate(study_db, reported):
    _, table, _, _ = reported
    zero, high = table[table["rate"] == 0.0], table[table["rate"] == RATE]
    assert (zero["failures_mean"] == 0).all() and (zero["repairs_mean"] == 0).all()
    assert (high["failures_mean"] > 0).all()
    assert high.loc[high["repair"], "repairs_mean"].iloc[0] > 0
    for trial in store_trials(study_db):
        faults = trial["metrics"]["faults"]
        assert faults["repairs"] == len(faults["repair_times_s"]) <= faults["beacon_failures"]


def test_coverage_lost_is_paired_on_the_same_seeds(study_db, reported):
    _, table, _, _ = reported
    trials = [t for t in store_trials(study_db) if t["status"] == "ok"]
    for repair in (True, False):
        ref = {t["seed"]: t["metrics"]["coverage"] for t in trials
               if t["repair"] == repair and t["rate"] == 0.0}
        high = {t["seed"]: t["metrics"]["coverage"] for t in trials
                if t["repair"] == repair and t["rate"] == RATE}
        assert set(ref) == set(high) and len(ref) == TRIALS  # the same buildings
        lost = statistics.mean(ref[s] - high[s] for s in ref)
        row = table[(table["rate"] == RATE) & (table["repair"] == repair)].iloc[0]
        assert row["coverage_lost_mean"] == pytest.approx(lost, abs=1e-9)
        assert row["n_pairs"] == TRIALS
        assert math.isnan(table[(table["rate"] == 0.0)
                                & (table["repair"] == repair)].iloc[0]["coverage_lost_mean"])


def test_the_trial_frame_has_the_fault_columns(study_db):
    with Store(study_db) as store:
        frame = study_frame.trials_frame(store)
    assert set(FAULT_COLUMNS) <= set(frame)
    assert (frame["failures"] == frame["beacon_failures"] + frame["explorer_failures"]).all()
    assert (frame["failed_share"] == frame["failures"] / frame["robots"]).all()
    repaired = frame[frame["repairs"] > 0]
    assert repaired["repair_s_median"].notna().all()
    assert frame.loc[frame["repairs"] == 0, "repair_s_median"].isna().all()


def test_a_store_of_trials_without_faults_still_loads_and_reports(study_db, tmp_path):
    old = tmp_path / "old.sqlite"
    old.write_bytes(study_db.read_bytes())
    with closing(sqlite3.connect(old)) as db, db:
        for key, text in db.execute("SELECT id, metrics FROM trials").fetchall():
            metrics = json.loads(text)
            del metrics["faults"]
            db.execute("UPDATE trials SET metrics = ? WHERE id = ?", (json.dumps(metrics), key))
    with Store(old) as store:
        frame = study_frame.trials_frame(store)
    assert frame[list(FAULT_COLUMNS)].isna().all().all()
    out = tmp_path / "old-report"
    assert cli("study", "report", str(old), "--out", str(out)) == 0
    table = pd.read_csv(out / "failures.csv")
    assert table["failures_mean"].isna().all() and (table["n"] == TRIALS).all()


def test_a_study_without_faults_has_no_failure_section(tmp_path):
    db = run_study(tmp_path, PLAIN.replace(f"trials = {TRIALS}", "trials = 2"), "plain")
    out = tmp_path / "plain-report"
    assert cli("study", "report", str(db), "--out", str(out)) == 0
    assert "## Robot failures" not in (out / "summary.md").read_text()
    assert not (out / "failures.csv").exists()
    assert not list(out.glob("fig_failures_*"))


def test_the_typed_api_gives_the_faults(tmp_path):
    config = TrialConfig.generated("corridor", 3, complexity="low", corridor_cells=12,
                                   robots=8, time_cap_s=400.0).set(faults__beacon_per_h=RATE)
    result = config.run()
    faults = result.faults
    assert isinstance(faults, Faults) and faults.beacon_failures > 0
    assert all(isinstance(f, FailedRobot) for f in faults.failed)
    assert len(faults.failed) == faults.failures
    assert {f.role for f in faults.failed} <= {"beacon", "explorer"}
    assert len(faults.repair_times_s) == faults.repairs
    row = results_frame([result]).iloc[0]
    assert row["failures"] == faults.failures
    assert row["failed_share"] == pytest.approx(faults.failures / result.robots)
    assert row["disconnected_s"] == faults.disconnected_s
    calm = TrialConfig.generated("corridor", 3, complexity="low", corridor_cells=12,
                                 robots=8, time_cap_s=400.0).run()
    assert calm.faults is not None and calm.faults.failures == 0


def test_the_failures_experiment_loads():
    study = load_study(REPO / "experiments" / "failures.toml")
    assert len(study.conditions) == 3 * 7 * 2
    assert {c.trials for c in study.conditions} == {100}
    assert {c.ilp_s for c in study.conditions} == {6.0}
    assert {c.robots for c in study.conditions if c.kind == "open"} == {18}
    rates = {dict(c.model)["faults.beacon_per_h"] for c in study.conditions}
    assert rates == {0.0, 0.1, 0.5, 1.0, 2.0, 4.0, 8.0}
    assert {dict(c.model)["beacon.repair"] for c in study.conditions} == {True, False}

