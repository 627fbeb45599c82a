"""The study store and runner against the real core: what it refuses, what it survives."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from beaconswarm import _core, core
from beaconswarm.errors import UserError
from beaconswarm.study import runner
from beaconswarm.study.config import load_study, parse_study
from beaconswarm.study.dask_runner import checked_records
from beaconswarm.study.store import Store
from test_study_core import count
from test_study_unit import cli, stored

ROOT = Path(__file__).resolve().parents[1]
STUDY = """name = "store"
base_seed = 5
trials = 3
time_cap_s = 300
[groups.c]
kind = "corridor"
complexity = "low"
robots = 4
ilp_s = [3, 6]
size = {corridor_cells = 10}
"""


def write(tmp_path: Path, text: str, name: str = "s.toml") -> Path:
    """A study file."""
    path = tmp_path / name
    path.write_text(text)
    return path


def run(tmp_path: Path, text: str, db: str = "s.sqlite", *extra: str) -> int:
    """`study run` of `text` into `db`, quietly."""
    return cli("study", "run", str(write(tmp_path, text)), "--db", str(tmp_path / db),
               "--quiet", *extra)


def test_a_changed_study_is_refused_and_force_starts_over(tmp_path):
    assert run(tmp_path, STUDY) == 0
    before = stored(tmp_path / "s.sqlite")
    changed = STUDY.replace("robots = 4", "robots = 5")
    with pytest.raises(UserError, match="other conditions .* --force"):
        run(tmp_path, changed)
    assert stored(tmp_path / "s.sqlite") == before
    assert run(tmp_path, changed, "s.sqlite", "--force") == 0
    after = stored(tmp_path / "s.sqlite")
    assert len(after) == 6 and not set(after) & set(before)
    assert all("robots=5" in key for key, _ in after)


def test_more_trials_of_the_same_study_are_not_a_change(tmp_path):
    assert run(tmp_path, STUDY) == 0
    assert run(tmp_path, STUDY.replace("trials = 3", "trials = 4")) == 0
    assert len(stored(tmp_path / "s.sqlite")) == 8


def test_a_symlink_to_the_database_does_not_make_a_second_writer(tmp_path):
    db = tmp_path / "real.sqlite"
    link = tmp_path / "link.sqlite"
    link.symlink_to(db)
    with Store(db, writer=True), pytest.raises(UserError, match="another study run"):
        Store(link, writer=True)


def test_open_space_sizes_reach_the_generator(tmp_path):
    text = ('base_seed = 2\ntrials = 4\n[groups.o]\nkind = "open"\nrobots = 6\nilp_s = [4]\n'
            "size = {obstacles = 3}\n")
    assert run(tmp_path, text) == 0
    rows = stored(tmp_path / "s.sqlite")
    assert len(rows) == 4 and {status for status, _, _ in rows.values()} == {"ok"}
    for spec in runner.plan(parse_study(text, "o")):
        assert obstacles(runner.trial_config(spec)["map"]) == 3


def obstacles(map_text: str) -> int:
    """Wall cells inside the bounding box of a map's floor."""
    rows = map_text.splitlines()
    free = [(r, c) for r, row in enumerate(rows) for c, ch in enumerate(row) if ch in ".B"]
    r0, r1 = min(r for r, _ in free), max(r for r, _ in free)
    c0, c1 = min(c for _, c in free), max(c for _, c in free)
    return sum(rows[r][c] == "#" for r in range(r0, r1 + 1) for c in range(c0, c1 + 1))


@pytest.fixture
def panics_on_one_seed(monkeypatch):
    """The core panics (a BaseException) on the first trial; others run for real."""
    study = parse_study(STUDY, "p")
    victim = next(runner.plan(study)).seed
    real = core.run_trial

    def run_trial(config):
        if config["seed"] == victim:
            raise _core.PanicException("index out of bounds")
        return real(config)

    monkeypatch.setattr(core, "run_trial", run_trial)
    return study


def test_a_panicking_trial_is_recorded_and_the_study_goes_on(tmp_path, panics_on_one_seed):
    with Store(tmp_path / "p.sqlite", writer=True) as store:
        summary = runner.run_study(panics_on_one_seed, store, runner.local_executor(2),
                                   quiet=True)
        assert (summary.ran, summary.failed_now, store.counts()) == (6, 1, {"ok": 5, "failed": 1})
    failed = [v for v in stored(tmp_path / "p.sqlite").values() if v[0] == "failed"]
    assert failed[0][1] == "core panic: index out of bounds"


def test_a_panicking_trial_under_dask_is_recorded_not_hung(tmp_path, panics_on_one_seed):
    from dask.distributed import LocalCluster

    from beaconswarm.study.dask_runner import run_dask

    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                      dashboard_address=None) as cluster, \
            Store(tmp_path / "d.sqlite", writer=True) as store:
        summary = runner.run_study(panics_on_one_seed, store,
                                   run_dask(cluster.scheduler_address, 2), quiet=True)
        assert (summary.ran, summary.failed_now, summary.lost) == (6, 1, 0)


def test_worker_records_must_be_the_trials_asked_for():
    specs = list(runner.plan(parse_study(STUDY, "w")))
    records = [runner.record_of(s, "ok", None, {"coverage": 1.0}, "v", 0.1) for s in specs[:2]]
    assert [r.seed for r in checked_records(specs[:2], records)] == [s.seed for s in specs[:2]]
    for bad in (records[::-1], records[:1], "not a list", [records[0], specs[1]]):
        with pytest.raises(UserError):
            checked_records(specs[:2], bad)
    forged = records[0].__class__(**{**records[0].__dict__, "group_name": "<script>"})
    assert checked_records(specs[:1], [forged])[0].group_name == "c"


def rss_mb(pid: int) -> float:
    """A process's resident memory in MB (Linux)."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return 0.0


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="needs Linux /proc")
def test_a_million_trials_start_at_once_in_bounded_memory(tmp_path):
    path = write(tmp_path, STUDY)
    db = tmp_path / "m.sqlite"
    command = [sys.executable, "-m", "beaconswarm", "study", "run", str(path), "--db", str(db),
               "--trials", "1000000", "--workers", "2", "--quiet"]
    proc = subprocess.Popen(command, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 60
        while count(db) < 20 and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        assert proc.poll() is None, proc.stderr.read().decode()
        assert count(db) >= 20, "no trial was stored within a minute"
        assert rss_mb(proc.pid) < 400
    finally:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()


def test_the_progress_bar_prints_once_on_resume(tmp_path, capsys):
    path = write(tmp_path, STUDY)
    db = tmp_path / "r.sqlite"
    assert cli("study", "run", str(path), "--db", str(db), "--trials", "1") == 0
    capsys.readouterr()
    assert cli("study", "run", str(path), "--db", str(db), "--trials", "2") == 0
    err = capsys.readouterr().err
    assert err.count("4/4") == 1 and err.count("2/4") == 1, err
    assert cli("study", "run", str(path), "--db", str(db), "--trials", "2") == 0
    assert "4/4" not in capsys.readouterr().err


def test_a_study_file_loads_through_the_real_core(tmp_path):
    study = load_study(write(tmp_path, STUDY))
    assert [c.size for c in study.conditions] == [(("corridor_cells", 10),)] * 2


def test_retry_failed_on_another_studys_database_deletes_nothing(tmp_path, panics_on_one_seed):
    with Store(tmp_path / "s.sqlite", writer=True) as store:
        runner.run_study(panics_on_one_seed, store, runner.local_executor(2), quiet=True)
    before = stored(tmp_path / "s.sqlite")
    other = STUDY.replace("base_seed = 5", "base_seed = 6")
    with pytest.raises(UserError, match="base seed 5"):
        run(tmp_path, other, "s.sqlite", "--retry-failed")
    assert stored(tmp_path / "s.sqlite") == before
