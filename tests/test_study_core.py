"""Study layer against the real Rust core: run, report, optimum, Dask, SIGKILL and resume."""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from contextlib import closing
from pathlib import Path

import pytest

from beaconswarm import core
from beaconswarm.study import runner
from beaconswarm.study.config import load_study
from test_study_unit import cli, stored

REPO = Path(__file__).resolve().parents[1]
TRIALS = 10
KILL_TRIALS = 150  # enough for the killed run to last a second or more
TINY = f"""
name = "tiny-core"
base_seed = 3
trials = {TRIALS}
time_cap_s = 600

[groups.corridor-tiny]
kind = "corridor"
complexity = "low"
size = {{corridor_cells = 12}}
robots = 10
ilp_s = [2, 6]
"""


@pytest.fixture(scope="module")
def study_file(tmp_path_factory) -> Path:
    """The tiny study: two conditions, ten trials each."""
    path = tmp_path_factory.mktemp("study") / "tiny.toml"
    path.write_text(TINY)
    return path


@pytest.fixture(scope="module")
def local_db(study_file) -> Path:
    """The tiny study, run without interruption on two local threads."""
    db = study_file.with_name("local.sqlite")
    assert cli("study", "run", str(study_file), "--db", str(db), "--workers", "2",
               "--quiet") == 0
    return db


def count(db: Path) -> int:
    """Trials stored so far (read while another process writes)."""
    if not db.exists():
        return 0
    with closing(sqlite3.connect(db, timeout=30)) as conn:
        try:
            return conn.execute("SELECT COUNT(*) FROM trials").fetchone()[0]
        except sqlite3.OperationalError:
            return 0


def kill_when_stored(command: list[str], env: dict[str, str], db: Path, at_least: int) -> int:
    """Start the study, SIGKILL it once `at_least` trials are stored; trials stored then."""
    proc = subprocess.Popen(command, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 60
    while count(db) < at_least and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.002)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL, "the study finished before it could be killed"
    return count(db)


def test_small_study_runs_reports_and_finds_an_optimum(study_file, local_db, tmp_path,
                                                       capsys):
    rows = stored(local_db)
    assert len(rows) == 2 * TRIALS and {v[0] for v in rows.values()} == {"ok"}
    spec = next(runner.plan(load_study(study_file)))
    fresh = core.run_trial(runner.trial_config(spec))
    assert json.loads(rows[spec.key][2]) == fresh
    capsys.readouterr()
    out = tmp_path / "report"
    assert cli("study", "report", str(local_db), "--out", str(out), "--json") == 0
    rep = json.loads(capsys.readouterr().out)
    assert [c["n_ok"] for c in rep["conditions"]] == [TRIALS, TRIALS]
    means = [c["coverage_time_s_mean"] for c in rep["conditions"]]
    assert all(m > 0 for m in means)
    assert any(a["metric"] == "coverage_time_s" and a["design"] == "one-way"
               for a in rep["anova"])
    assert (out / "summary.md").exists() and (out / "fig_corridor_energy.png").exists()
    assert cli("study", "optimal-ilp", str(local_db), "--env", "corridor-tiny", "--json",
               "--out", str(tmp_path / "opt.png")) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["points"]["time"] == means
    # two ILPs: the interpolants are straight lines, so each normalised objective is 0 at
    # the ILP with the smaller mean and 1 at the other, and the optimum is an end point
    points = result["points"]
    score = [sum(points[k][i] > min(points[k]) for k in ("time", "energy", "collisions"))
             for i in (0, 1)]
    assert result["optimal_ilp_s"] == (2 if score[0] <= score[1] else 6)


def test_dask_local_cluster_stores_what_the_local_path_stores(study_file, local_db, tmp_path):
    from dask.distributed import LocalCluster

    db = tmp_path / "dask.sqlite"
    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                      dashboard_address=None) as cluster:
        assert cli("study", "run", str(study_file), "--db", str(db), "--quiet",
                   "--scheduler", cluster.scheduler_address, "--batch-size", "3") == 0
    assert stored(db) == stored(local_db)


def test_sigkill_then_resume_equals_an_uninterrupted_run(study_file, tmp_path):
    trials = ["--trials", str(KILL_TRIALS)]
    reference = tmp_path / "reference.sqlite"
    assert cli("study", "run", str(study_file), "--db", str(reference), "--quiet", *trials) == 0
    db = tmp_path / "killed.sqlite"
    command = [sys.executable, "-m", "beaconswarm", "study", "run", str(study_file),
               "--db", str(db), "--workers", "1", "--quiet", *trials]
    env = {**os.environ, "PYTHONPATH": str(REPO / "python")}
    for at_least in (3, 40):  # kill it twice, at different points
        partial = kill_when_stored(command, env, db, at_least)
        assert at_least <= partial < 2 * KILL_TRIALS
    done = subprocess.run(command, env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert f"{partial} already stored" in done.stdout
    with closing(sqlite3.connect(db)) as conn:
        total, distinct = conn.execute(
            "SELECT COUNT(*), COUNT(DISTINCT condition || '/' || seed) FROM trials").fetchone()
    assert total == distinct == 2 * KILL_TRIALS
    assert stored(db) == stored(reference)


def test_a_bad_study_file_exits_2_with_one_line(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(TINY.replace("robots = 10", "robots = 0"))
    done = subprocess.run([sys.executable, "-m", "beaconswarm", "study", "run", str(bad),
                           "--db", str(tmp_path / "x.sqlite")], capture_output=True, text=True,
                          env={**os.environ, "PYTHONPATH": str(REPO / "python")})
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1
    assert f"{bad}: groups.corridor-tiny.robots: expected a positive integer" in done.stderr
