"""The study report's honest measures, on stores whose answers are known by hand."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from beaconswarm.cli import main
from beaconswarm.study import frame as study_frame
from beaconswarm.study import optimal, report, tables
from beaconswarm.study.store import Store, TrialRecord

LEVELS = ("high", "low", "medium")  # stored out of their natural order on purpose


def record(group: str, level: str, ilp: float, index: int, metrics: dict,
           robots: int = 20, kind: str = "corridor") -> TrialRecord:
    """One finished trial of a group."""
    return TrialRecord(condition=f"{group}|{ilp}", seed=index, trial_index=index,
                       group_name=group, family=kind, kind=kind, level=level, map_path=None,
                       robots=robots, ilp_s=ilp, beacon_mode="ceiling", status="ok",
                       error=None, metrics=metrics, code_version="test", wall_s=0.0)


def metrics(time: float, complete: bool, collisions: float = 0, flight: float = 100.0,
            energy: float = 2000.0, **extra: float) -> dict:
    """Trial metrics; `extra` adds fields such as the per-cell coverage."""
    return {"coverage": 1.0 if complete else 0.6, "complete": complete,
            "coverage_time_s": time, "end_reason": "complete" if complete else "finished",
            "flight_time_s": flight, "collisions": collisions,
            "energy_j": {"flight": 0.7 * energy, "beacon": 0.2 * energy,
                         "ground": 0.1 * energy, "total": energy}, **extra}


def frame_of(path, records: list[TrialRecord]) -> pd.DataFrame:
    """Store the records and read them back as the report's trial frame."""
    with Store(path, writer=True) as store:
        store.set_meta("study_name", "known")
        store.add_many(records)
        return study_frame.trials_frame(store)


def test_coverage_time_of_complete_trials_leaves_out_the_incomplete(tmp_path):
    # 3 of 10 trials complete at 100, 110, 120 s; the others stop at 900 s, incomplete.
    times = [100, 110, 120] + [900] * 7
    frame = frame_of(tmp_path / "s.sqlite", [
        record("corridor-low", "low", 6, i, metrics(t, complete=i < 3))
        for i, t in enumerate(times)])
    row = tables.condition_summary(frame).iloc[0]
    assert (row.n_ok, row.n_complete, row.complete_share) == (10, 3, pytest.approx(0.3))
    assert row.coverage_time_complete_s_mean == pytest.approx(110)
    assert row.coverage_time_complete_s_se == pytest.approx(np.std([100, 110, 120], ddof=1)
                                                            / np.sqrt(3))
    assert row.coverage_time_s_mean == pytest.approx(np.mean(times))


def test_collisions_get_medians_and_quartiles_that_one_outlier_cannot_move(tmp_path):
    collisions = [0, 0, 1, 1, 2, 0, 1, 9421]
    frame = frame_of(tmp_path / "s.sqlite", [
        record("corridor-high", "high", 24, i, metrics(50, True, collisions=c))
        for i, c in enumerate(collisions)])
    row = tables.condition_summary(frame).iloc[0]
    q1, median, q3 = np.percentile(collisions, [25, 50, 75])
    assert (row.collisions_q1, row.collisions_median, row.collisions_q3) == (q1, median, q3)
    assert row.collisions_median == 1 and row.collisions_mean > 1000
    assert row.collisions_per_robot_median == pytest.approx(median / 20)


def test_flight_time_per_robot_divides_by_each_groups_swarm_size(tmp_path):
    frame = frame_of(tmp_path / "s.sqlite", [
        record("open-low", "low", 3, 0, metrics(50, True, flight=300), robots=15, kind="open"),
        record("open-high", "high", 3, 0, metrics(50, True, flight=300), robots=20,
               kind="open")])
    rows = tables.condition_summary(frame).set_index("group_name")
    assert rows.at["open-low", "flight_time_per_robot_s_mean"] == pytest.approx(20)
    assert rows.at["open-high", "flight_time_per_robot_s_mean"] == pytest.approx(15)


def test_summary_md_in_natural_order_with_kilojoules_and_collision_quartiles(tmp_path):
    db = tmp_path / "s.sqlite"
    frame = frame_of(db, [record(f"corridor-{level}", level, ilp, i, metrics(
        50, True, collisions=i, energy=150_000.0))
        for level in LEVELS for ilp in (12, 6) for i in range(5)])
    summary = tables.condition_summary(frame)
    assert list(dict.fromkeys(summary.group_name)) == [
        "corridor-low", "corridor-medium", "corridor-high"]
    assert list(summary.ilp_s[:2]) == [6, 12]
    with Store(db) as store:
        report.build_report(store, tmp_path / "out")
    md = (tmp_path / "out" / "summary.md").read_text()
    assert md.index("| corridor-low | 6 |") < md.index("| corridor-medium | 6 |") < md.index(
        "| corridor-high | 6 |")
    assert "E total (kJ)" in md and "| 150 ± 0 |" in md
    assert "| 2 [1, 3] |" in md  # collisions 0-4: median 2, quartiles 1 and 3


def test_both_coverage_measures_are_carried_when_the_trials_have_them(tmp_path):
    db = tmp_path / "cells.sqlite"
    frame = frame_of(db, [
        record("open-low", "low", ilp, i, metrics(50, False, coverage_cells=0.95 + 0.01 * i,
                                                  complete_cells=i == 4), kind="open")
        for ilp in (3, 6) for i in range(5)])
    row = tables.condition_summary(frame).iloc[0]
    assert row.coverage_cells_mean == pytest.approx(0.97)
    assert row.complete_cells_share == pytest.approx(0.2) and row.complete_share == 0
    with Store(db) as store:
        rep = report.build_report(store, tmp_path / "out")
    assert "coverage_cells" in {a["metric"] for a in rep.anova}
    md = (tmp_path / "out" / "summary.md").read_text()
    assert "coverage (cells)" in md and "complete (cells)" in md
    assert "not recorded" not in md


def test_old_databases_without_the_cell_measures_still_report_and_say_so(tmp_path):
    db = tmp_path / "old.sqlite"
    frame = frame_of(db, [record("open-low", "low", ilp, i, metrics(50, i % 2 == 0),
                                 kind="open") for ilp in (3, 6) for i in range(4)])
    assert frame.coverage_cells.isna().all() and frame.complete_cells.isna().all()
    with Store(db) as store:
        rep = report.build_report(store, tmp_path / "out")
    assert "coverage_cells" not in {a["metric"] for a in rep.anova}
    assert rep.conditions[0]["complete_cells_share"] is None
    md = (tmp_path / "out" / "summary.md").read_text()
    assert "coverage (cells)" not in md and "not recorded by this database" in md


def test_without_pyarrow_the_report_skips_parquet_and_names_the_extra(tmp_path):
    db = tmp_path / "s.sqlite"
    frame_of(db, [record("corridor-low", "low", 6, i, metrics(50, True)) for i in range(3)])
    out = tmp_path / "out"
    # A Python in which `import pyarrow` fails from the start, as without the extra.
    code = ("import sys; sys.modules['pyarrow'] = None; from beaconswarm.cli import main; "
            f"sys.exit(main(['study', 'report', {str(db)!r}, '--out', {str(out)!r}]))")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert not (out / "trials.parquet").exists() and (out / "trials.csv").exists()
    assert "pip install pyarrow" in (out / "summary.md").read_text()


# ---------------------------------------------------------------- optimal ILP, bootstrap


def energy_bowl(tmp_path, n: int, noise: float):
    """A group whose energy is (ILP - 10)^2 plus noise; time and collisions constant."""
    rng = np.random.default_rng(1)
    records = [record("env", "low", ilp, i, metrics(
        100.0, True, energy=(ilp - 10) ** 2 + 100 + float(rng.normal(0, noise))))
        for ilp in (6, 8, 10, 12, 18, 24) for i in range(n)]
    return frame_of(tmp_path / f"bowl-{n}-{noise}.sqlite", records)


def test_bootstrap_interval_holds_the_optimum_and_is_deterministic(tmp_path):
    frame = energy_bowl(tmp_path, n=12, noise=3.0)
    weights = optimal.parse_weights("energy=1")
    opt = optimal.optimal_ilp(frame, "env", weights, resamples=300)
    again = optimal.optimal_ilp(frame, "env", weights, resamples=300)
    assert opt.ilp_s == pytest.approx(10, abs=0.5)
    assert opt.interval.low_s <= opt.ilp_s <= opt.interval.high_s
    assert opt.interval == again.interval
    other = optimal.optimal_ilp(frame, "env", weights, resamples=300, seed=1).interval
    assert other.low_s != opt.interval.low_s or other.high_s != opt.interval.high_s


def test_bootstrap_interval_widens_with_noise_and_collapses_without_it(tmp_path):
    weights = optimal.parse_weights("energy=1")
    exact = optimal.optimal_ilp(energy_bowl(tmp_path, 4, 0.0), "env", weights, resamples=100)
    assert exact.interval.low_s == exact.interval.high_s == exact.ilp_s
    quiet = optimal.optimal_ilp(energy_bowl(tmp_path, 8, 1.0), "env", weights, resamples=300)
    loud = optimal.optimal_ilp(energy_bowl(tmp_path, 8, 20.0), "env", weights, resamples=300)
    width = [o.interval.high_s - o.interval.low_s for o in (quiet, loud)]
    assert 0 < width[0] < width[1]


def test_optimal_ilp_command_gives_the_interval(tmp_path, capsys):
    frame_db = tmp_path / "bowl.sqlite"
    rng = np.random.default_rng(2)
    frame_of(frame_db, [record("env", "low", ilp, i, metrics(
        100.0, True, energy=(ilp - 10) ** 2 + 100 + float(rng.normal(0, 3))))
        for ilp in (6, 8, 10, 12, 18, 24) for i in range(6)])
    png = tmp_path / "opt.png"
    assert main(["study", "optimal-ilp", str(frame_db), "--env", "env", "--weights",
                 "energy=1", "--json", "--out", str(png)]) == 0
    result = json.loads(capsys.readouterr().out)
    interval = result["interval"]
    assert interval["low_s"] <= result["optimal_ilp_s"] <= interval["high_s"]
    assert (interval["confidence"], interval["resamples"]) == (0.95, optimal.RESAMPLES)
    assert result["points"]["n"] == [6] * 6
    assert png.read_bytes()[:4] == b"\x89PNG"
    text = optimal.Interval(7.1, 9.0, 0.95, 1000, 2010).text()
    assert text == "95 % bootstrap interval 7.10-9.00 s (1000 resamples of the trials, seed 2010)"


def test_user_text_is_escaped_in_the_markdown_summary():
    from beaconswarm.study.summary_md import cell, md

    assert md("a*b_[c](d)|e<f>") == "a\\*b\\_\\[c\\]\\(d\\)\\|e\\<f\\>"
    assert cell({"group_name": "x|y"}, "group_name", "plain") == "x\\|y", (
        "a pipe in a group name does not split the table")
