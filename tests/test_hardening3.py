"""The third round of hardening (issue 40), items 1, 2 and 4, on real runs: a condition's
key is everything that decides its trials; a Python pair runs behind a wall; the learning
environments validate their actions and seeds by one rule."""

from __future__ import annotations

import dataclasses
import os
import signal
import sqlite3
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

import beaconswarm as bs
from beaconswarm import controllers, core
from beaconswarm.errors import UserError
from beaconswarm.study import runner
from beaconswarm.study.config import parse_study
from beaconswarm.study.store import Store
from pairs_for_tests import wrong
from test_errors import one_line_error

TESTS = Path(__file__).resolve().parent
TIMING = ("wall_s", "finished_at")
PAIRED = """name = "paired"
base_seed = 3
trials = 2
[groups.a]
kind = "corridor"
robots = 3
ilp_s = [3, 6]
time_cap_s = 60
size = {corridor_cells = 6}
"""
TWO_GROUPS = """name = "walls"
base_seed = 3
trials = 2
[groups.rust]
kind = "corridor"
robots = 4
ilp_s = [4]
time_cap_s = 100
size = {{corridor_cells = 8}}
[groups.python]
kind = "corridor"
robots = 4
ilp_s = [4]
time_cap_s = 100
size = {{corridor_cells = 8}}
algorithm = "{algorithm}"
"""
# A pair module of the user's (Counting's rule, landing after LAND_S seconds of flight).
PAIR_MODULE = """import numpy as np
from beaconswarm import controllers as c

LAND_S = {land_s}


class Pair(c.Controller):
    def explore(self, obs):
        n = len(obs)
        t = np.stack([np.ones(n), (obs.ir[:, 4] - obs.ir[:, 0]) * 0.5], axis=1)
        return c.ExplorerActions(t=t, act=np.where(obs.flown_s > LAND_S, c.LAND, c.FLY))

    def relay(self, obs):
        return c.BeaconActions(msg=c.Messages.beacons(0, 0, 1, 0))
"""


def python_path() -> list[str]:
    """The PYTHONPATH this process was given."""
    return [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]


def cli_in(where: Path, *args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    """`python -m beaconswarm ARGS` in `where` (pair modules there import), tests/ on the path."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(TESTS), *python_path()])}
    return subprocess.run([sys.executable, "-m", "beaconswarm", *args], cwd=where, env=env,
                          capture_output=True, text=True, timeout=timeout)


def study_run(where: Path, study: str, db: str, *extra: str) -> subprocess.CompletedProcess:
    """`study run STUDY --db DB --quiet EXTRA` in `where`."""
    return cli_in(where, "study", "run", study, "--db", db, "--quiet", *extra)


def rows(db: Path) -> list[dict]:
    """Every stored trial, every column but its timing, in key order."""
    con = sqlite3.connect(db)
    try:
        names = [r[1] for r in con.execute("PRAGMA table_info(trials)")
                 if r[1] not in (*TIMING, "id")]
        found = con.execute(f"SELECT {', '.join(names)} FROM trials ORDER BY condition, seed")
        return [dict(zip(names, values, strict=True)) for values in found]
    finally:
        con.close()


def of_group(stored: list[dict], group: str) -> list[dict]:
    """The stored trials of one group."""
    return [r for r in stored if r["group_name"] == group]


def no_second_copy(db: Path) -> None:
    """Each condition holds each trial index once."""
    con = sqlite3.connect(db)
    try:
        doubled = con.execute("SELECT condition, trial_index FROM trials GROUP BY condition, "
                              "trial_index HAVING COUNT(*) > 1").fetchall()
    finally:
        con.close()
    assert doubled == []


def equals_a_fresh_run(where: Path, study: str, db: str) -> None:
    """The store of `db` is what a fresh run of `study` stores."""
    fresh = study_run(where, study, "fresh.sqlite")
    assert fresh.returncode in (0, 1), fresh.stderr
    assert rows(where / db) == rows(where / "fresh.sqlite")
    no_second_copy(where / db)


# ---------------------------------------------------------------- 1. the key is the trial


def test_adding_pair_ilps_is_refused_naming_it_and_update_equals_a_fresh_run(tmp_path):
    (tmp_path / "s.toml").write_text(PAIRED)
    assert study_run(tmp_path, "s.toml", "s.sqlite").returncode == 0
    before = rows(tmp_path / "s.sqlite")
    (tmp_path / "s.toml").write_text(PAIRED.replace("trials = 2", "trials = 2\npair_ilps = true"))
    one_line_error(study_run(tmp_path, "s.toml", "s.sqlite"), "s.sqlite", "groups.a",
                   "pair_ilps", "--update")
    assert rows(tmp_path / "s.sqlite") == before  # a refusal changes nothing
    assert study_run(tmp_path, "s.toml", "s.sqlite", "--update").returncode == 0
    assert len(rows(tmp_path / "s.sqlite")) == 4
    equals_a_fresh_run(tmp_path, "s.toml", "s.sqlite")


def test_a_renamed_map_file_with_more_trials_stays_one_condition(tmp_path):
    (tmp_path / "a.txt").write_text(core.generate_map("corridor", 5, corridor_cells=6))
    text = PAIRED.replace('kind = "corridor"', 'map = "a.txt"').replace(
        "size = {corridor_cells = 6}\n", "")
    (tmp_path / "s.toml").write_text(text.replace("trials = 2", "trials = 1"))
    assert study_run(tmp_path, "s.toml", "s.sqlite").returncode == 0
    (tmp_path / "a.txt").rename(tmp_path / "b.txt")
    (tmp_path / "s.toml").write_text(text.replace('"a.txt"', '"b.txt"'))
    again = study_run(tmp_path, "s.toml", "s.sqlite")
    assert again.returncode == 0, again.stderr
    assert "2 already stored, 2 run now" in again.stdout  # the same condition, one more trial
    stored = rows(tmp_path / "s.sqlite")
    assert len(stored) == 4
    assert {(r["family"], r["map_path"]) for r in stored} == {("map-b", "b.txt")}
    equals_a_fresh_run(tmp_path, "s.toml", "s.sqlite")


def test_an_edited_pair_module_is_refused_and_update_reruns_its_group_only(tmp_path):
    (tmp_path / "mypair.py").write_text(PAIR_MODULE.format(land_s=8.0))
    (tmp_path / "s.toml").write_text(TWO_GROUPS.format(algorithm="python:mypair:Pair"))
    assert study_run(tmp_path, "s.toml", "s.sqlite").returncode == 0
    before = rows(tmp_path / "s.sqlite")
    (tmp_path / "mypair.py").write_text(PAIR_MODULE.format(land_s=5.0))
    one_line_error(study_run(tmp_path, "s.toml", "s.sqlite"), "groups.python",
                   "the Python pair's source changed", "--update")
    assert rows(tmp_path / "s.sqlite") == before
    updated = study_run(tmp_path, "s.toml", "s.sqlite", "--update")
    assert updated.returncode == 0, updated.stderr
    assert "2 already stored, 2 run now" in updated.stdout  # the Rust group's are kept
    after = rows(tmp_path / "s.sqlite")
    assert of_group(after, "rust") == of_group(before, "rust")
    assert [r["metrics"] for r in of_group(after, "python")] != [
        r["metrics"] for r in of_group(before, "python")]
    equals_a_fresh_run(tmp_path, "s.toml", "s.sqlite")


def test_trials_an_earlier_version_stored_with_pair_ilps_keep_counting(tmp_path):
    # A store written before the seeds' rule was in keys: its keys lack it, its digest is
    # of those keys, it keeps no key list. Its trials have the paired seeds, so they count.
    study = parse_study(PAIRED.replace("trials = 2", "trials = 2\npair_ilps = true"), "s.toml")
    db = tmp_path / "s.sqlite"
    with Store(db, writer=True) as store:
        runner.run_study(study, store, runner.local_executor(2), quiet=True)
    fresh = rows(db)
    with sqlite3.connect(db) as con:
        for cond in study.conditions:
            con.execute("UPDATE trials SET condition = ? WHERE condition = ?",
                        (runner.earlier_key(cond), cond.key))
        digest = runner._digest(study.base_seed, map(runner.earlier_key, study.conditions))
        con.execute("UPDATE meta SET value = ? WHERE key = 'conditions_digest'", (digest,))
        con.execute("DELETE FROM meta WHERE key = 'condition_keys'")
    assert rows(db) != fresh
    with Store(db, writer=True) as store:
        summary = runner.run_study(study, store, runner.local_executor(2), quiet=True)
    assert (summary.already, summary.ran) == (4, 0)
    assert rows(db) == fresh


def test_a_store_never_gains_a_second_copy_of_a_stored_set(tmp_path):
    study = parse_study(PAIRED, "s.toml")
    spec = next(runner.plan(study))
    record = runner.record_of(spec, "ok", None, {"coverage": 1.0}, "v", 0.0)
    with Store(tmp_path / "s.sqlite", writer=True) as store:
        assert store.add(record)
        assert not store.add(record)  # the same trial again: kept once
        with pytest.raises(UserError, match=f"already holds trial 0 of .* seed {spec.seed}"):
            store.add(dataclasses.replace(record, seed=spec.seed + 1))
        assert len(store.rows()) == 1


# ---------------------------------------------------------------- 2. a pair behind a wall


def test_a_pair_that_calls_sys_exit_fails_its_trials_and_the_other_group_is_stored(tmp_path):
    (tmp_path / "s.toml").write_text(TWO_GROUPS.format(
        algorithm="python:pairs_for_tests:Exits"))
    proc = study_run(tmp_path, "s.toml", "s.sqlite", "--workers", "2")
    assert proc.returncode == 1, proc.stderr
    assert "Traceback" not in proc.stderr and "interrupted" not in proc.stderr
    assert "mixes trials" not in proc.stderr  # a failed trial carries the core version too
    with Store(tmp_path / "s.sqlite") as store:
        stored = store.rows()
        assert len(store.code_versions()) == 1
    assert sorted((r["group_name"], r["status"]) for r in stored) == [
        ("python", "failed"), ("python", "failed"), ("rust", "ok"), ("rust", "ok")]
    for r in stored:
        if r["status"] == "failed":
            assert 'algorithm "python:pairs_for_tests:Exits" failed at tick 60' in r["error"]
            assert "SystemExit: 7" in r["error"] and "\n" not in r["error"]
    again = study_run(tmp_path, "s.toml", "s.sqlite")  # a resume meets no exit either
    assert again.returncode == 1 and "0 run now" in again.stdout, again.stderr


@pytest.mark.parametrize("how", ["exit", "interrupt", "generator-exit"])
def test_whatever_a_pair_raises_fails_its_trial_on_the_main_thread_and_on_workers(how):
    name = f"base-{how}"
    controllers.register_algorithm(name, wrong(how))
    config = bs.TrialConfig.generated("corridor", 1, corridor_cells=8, robots=4,
                                      time_cap_s=100.0, algorithm=name)
    raised = {"exit": "SystemExit: 7", "interrupt": "KeyboardInterrupt",
              "generator-exit": "GeneratorExit: closed"}[how]
    with pytest.raises(UserError, match=rf'algorithm "{name}" failed at tick \d+ .*{raised}'):
        config.run()  # the main thread: a KeyboardInterrupt nobody pressed is no Ctrl-C
    study = parse_study(TWO_GROUPS.format(algorithm=name), "s.toml")
    records = list(runner.run_local(runner.plan(study), 4, 2))
    failed = [r for r in records if r.status == "failed"]
    assert len(records) == 4 and {r.group_name for r in failed} == {"python"}
    assert all(f'algorithm "{name}" failed at tick 60' in r.error and raised in r.error
               for r in failed)


def test_a_module_that_exits_at_import_is_refused_or_fails_its_trials(tmp_path):
    (tmp_path / "exitmod.py").write_text("import sys\nsys.exit(3)\n")
    (tmp_path / "s.toml").write_text(TWO_GROUPS.format(algorithm="python:exitmod:Pair"))
    one_line_error(study_run(tmp_path, "s.toml", "s.sqlite"), "s.toml",
                   "groups.python.algorithm", "cannot import exitmod (SystemExit: 3)")
    one_line_error(cli_in(tmp_path, "run", "corridor", "--algorithm", "python:exitmod:Pair"),
                   "--algorithm", "cannot import exitmod (SystemExit: 3)")
    # On a worker that imports it only there, its trials fail.
    study = parse_study(TWO_GROUPS.format(algorithm="python:pairs_for_tests:Counting"),
                        "s.toml")
    cond = dataclasses.replace(study.conditions[1], algorithm="python:exitmod:Pair",
                               pair_source=None)
    sys.path.insert(0, str(tmp_path))
    try:
        record = runner.run_one(runner.TrialSpec(cond, 0, 1))
    finally:
        sys.path.remove(str(tmp_path))
    assert record.status == "failed" and "cannot import exitmod (SystemExit: 3)" in record.error


def interrupted(args: list[str], where: Path,
                ready: Callable[[], bool]) -> tuple[int, float, str]:
    """Start `python -m beaconswarm ARGS`, press Ctrl-C once `ready()`; its exit status, the
    seconds it took to exit after the Ctrl-C, and its stderr."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(TESTS), *python_path()])}
    proc = subprocess.Popen([sys.executable, "-m", "beaconswarm", *args], cwd=where, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        deadline = time.monotonic() + 120
        while not ready() and time.monotonic() < deadline:
            time.sleep(0.2)
        time.sleep(1.0)  # the pair is blocking now
        proc.send_signal(signal.SIGINT)
        start = time.monotonic()
        _, err = proc.communicate(timeout=30)
        return proc.returncode, time.monotonic() - start, err
    finally:
        proc.kill()
        proc.wait()


def test_ctrl_c_stops_a_study_within_a_second_while_its_pair_blocks(tmp_path):
    (tmp_path / "s.toml").write_text(TWO_GROUPS.format(
        algorithm="python:pairs_for_tests:Blocks"))
    db = tmp_path / "s.sqlite"

    def rust_done() -> bool:
        """Whether both trials of the Rust group are stored (the workers then block)."""
        try:
            return len(of_group(rows(db), "rust")) == 2
        except sqlite3.Error:
            return False

    code, took, err = interrupted(["study", "run", "s.toml", "--db", "s.sqlite", "--workers",
                                   "2", "--quiet"], tmp_path, rust_done)
    assert code == 130 and "run again to resume" in err, err
    assert took < 2.0  # a second, and some slack for a busy machine
    assert [r["group_name"] for r in rows(db)] == ["rust", "rust"]


def test_ctrl_c_stops_a_trial_whose_pair_blocks_on_the_main_thread(tmp_path):
    start = time.monotonic()
    code, took, err = interrupted(
        ["run", "corridor", "--corridor-cells", "8", "--robots", "4", "--algorithm",
         "python:pairs_for_tests:Blocks"], tmp_path, lambda: time.monotonic() > start + 3)
    assert code == 130 and "interrupted" in err, err
    assert took < 2.0


def test_on_dask_a_pair_that_exits_fails_its_trials_and_no_worker_dies(tmp_path):
    from dask.distributed import Client, LocalCluster

    from beaconswarm.study.dask_runner import run_dask

    study = parse_study(TWO_GROUPS.format(algorithm="python:pairs_for_tests:Exits"), "s.toml")
    with LocalCluster(n_workers=1, threads_per_worker=2, processes=True,
                      dashboard_address=None) as cluster, \
            Store(tmp_path / "s.sqlite", writer=True) as store:
        summary = runner.run_study(study, store, run_dask(cluster.scheduler_address),
                                   quiet=True)
        stored = store.rows()
        with Client(cluster.scheduler_address) as client:
            assert len(client.scheduler_info()["workers"]) == 1
    assert (summary.ran, summary.failed_now, summary.lost) == (4, 2, 0)
    failed = [r for r in stored if r["status"] == "failed"]
    assert {r["group_name"] for r in failed} == {"python"}
    assert all("python:pairs_for_tests:Exits" in r["error"] and "SystemExit" in r["error"]
               for r in failed)


# ---------------------------------------------------------------- 4. the environments


@pytest.fixture(scope="module")
def envs():
    """A SearchEnv, a VecSearchEnv of 2 and a LearnerEnv on a tiny building, reset."""
    from beaconswarm.envs import LearnerEnv, SearchEnv, VecSearchEnv, env_config

    cfg = env_config(corridor_cells=6, robots=3, time_cap_s=30.0)
    search, vec, learner = SearchEnv(cfg), VecSearchEnv(2, cfg), LearnerEnv(cfg)
    search.reset(seed=1)
    vec.reset()
    learner.reset(seed=1)
    return search, vec, learner


def step_with(envs, which: str, action) -> None:
    """Step one environment with one agent's `action` (the others' zero, in VecSearchEnv)."""
    search, vec, learner = envs
    if which == "search":
        if not search.agents:
            search.reset(seed=1)
        search.step({search.agents[0]: action})
    elif which == "vec":
        try:  # every agent's action this one
            array = np.broadcast_to(np.asarray(action),
                                    (vec.num_envs, vec.n_agents, *np.shape(action)))
        except ValueError:  # ragged: as given
            array = action
        vec.step(array)
    else:
        learner.step(action)


@pytest.mark.parametrize("which", ["search", "vec", "learner"])
@pytest.mark.parametrize(("action", "words"), [
    (np.array([np.nan, 0.0]), "finite"),
    (np.array([0.0, np.inf]), "finite"),
    (np.array([1.0, 0.0, 0.0]), "got shape"),
    ([1.0], "got shape"),
    (1.0, "got shape"),
    ("ab", "real numbers"),
    (np.array([True, False]), "real numbers"),
    ([[1.0], [2.0, 3.0]], "numbers"),
])
def test_every_environment_refuses_the_same_wrong_actions(envs, which, action, words):
    with pytest.raises(UserError, match=words):
        step_with(envs, which, action)


@pytest.mark.parametrize("which", ["search", "vec", "learner"])
def test_every_environment_takes_two_finite_numbers(envs, which):
    for action in ([0.5, 0.0], (1, 0), np.array([0.4, -0.2], np.float32)):
        step_with(envs, which, action)


@pytest.mark.parametrize("which", ["search", "vec", "learner"])
@pytest.mark.parametrize("seed", [1.7, 2.0, "5", True, -1, 2**64, None])
def test_every_environment_refuses_the_same_wrong_seeds(envs, which, seed):
    search, vec, learner = envs
    reset = {"search": search.reset, "vec": vec.reset, "learner": learner.reset}[which]
    if seed is None:  # no seed is no mistake: the next seed
        reset()
        return
    with pytest.raises(UserError, match="seed: expected an integer from 0 to 2"):
        reset(seed=seed)
    reset(seed=np.int64(4))  # a NumPy integer is an integer


def test_search_env_refuses_actions_that_are_no_dict_of_agents(envs):
    search, vec, _ = envs
    for actions, words in (([1, 2], "a dict of agent name"), ({1: [0, 0]}, "no agent 1"),
                           ({"robot_99": [0, 0]}, "no agent 'robot_99'")):
        with pytest.raises(UserError, match=words):
            search.step(actions)
    with pytest.raises(UserError, match=r"seeds\[1\]: expected an integer"):
        vec.reset(seeds=[1, 2.5])


@pytest.mark.parametrize("env", ["SearchEnv", "VecSearchEnv", "LearnerEnv"])
def test_an_environment_over_a_dict_says_it_needs_a_trial_config(env):
    import beaconswarm.envs as envs_module

    make = getattr(envs_module, env)
    args = (1,) if env == "VecSearchEnv" else ()
    with pytest.raises(UserError, match="config: expected a beaconswarm.TrialConfig.* a dict"):
        make(*args, config={"robots": 3})

