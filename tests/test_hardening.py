"""The second round of hardening (issue 28), class by class, on real runs: data loss, hangs,
tracebacks, silent wrong answers, unclear errors and memory. Each case ends in the right
result or one line naming the key, file or argument (exit 2; UserError in Python)."""

from __future__ import annotations

import json
import os
import re
import shutil
import sqlite3
import subprocess
import sys
import textwrap
import threading
from pathlib import Path

import numpy as np
import pytest

import beaconswarm as bs
from beaconswarm import core
from beaconswarm.errors import UserError
from beaconswarm.study.store import Store
from conftest import ROOT, run_cli
from test_errors import one_line_error

STUDY = """name = "hard"
base_seed = 3
trials = 2
[groups.a]
kind = "corridor"
robots = 3
ilp_s = [4, 6]
size = {corridor_cells = 6}
time_cap_s = 300
"""


@pytest.fixture(scope="module")
def finished(tmp_path_factory) -> Path:
    """A finished study database."""
    d = tmp_path_factory.mktemp("finished")
    (d / "s.toml").write_text(STUDY)
    run_cli("study", "run", str(d / "s.toml"), "--db", str(d / "s.sqlite"), "--quiet",
            check=True)
    return d / "s.sqlite"


def small_config(seed: int = 1, **fields) -> bs.TrialConfig:
    """A trial of a second or less."""
    return bs.TrialConfig.generated("corridor", seed, corridor_cells=8, robots=4, ilp_s=4.0,
                                    time_cap_s=300.0, **fields)


# --- Data loss -------------------------------------------------------------------------


@pytest.mark.parametrize("link", ["hard", "symbolic"])
def test_a_second_writer_is_refused_however_the_file_is_reached(tmp_path, link):
    db, other = tmp_path / "a.sqlite", tmp_path / "sub" / "b.sqlite"
    other.parent.mkdir()
    Store(db, writer=True).close()
    (os.link if link == "hard" else os.symlink)(db, other)
    with Store(db, writer=True):
        with pytest.raises(UserError, match="another study run is writing"):
            Store(other, writer=True)
    with Store(other, writer=True):  # released: the next run may write
        pass


def test_a_study_run_through_a_hard_link_is_refused_while_one_runs(tmp_path):
    study = tmp_path / "s.toml"
    study.write_text(STUDY.replace("trials = 2", "trials = 3000"))
    db, link = tmp_path / "a.sqlite", tmp_path / "b.sqlite"
    Store(db, writer=True).close()
    os.link(db, link)
    first = subprocess.Popen([sys.executable, "-m", "beaconswarm", "study", "run", str(study),
                              "--db", str(db), "--quiet"], cwd=ROOT, stderr=subprocess.PIPE)
    try:
        for _ in range(600):  # until the first run holds the database (it has stored a trial)
            with sqlite3.connect(db) as check:
                if check.execute("SELECT COUNT(*) FROM trials").fetchone()[0]:
                    break
            first.poll()
            assert first.returncode is None
            threading.Event().wait(0.05)
        second = run_cli("study", "run", str(study), "--db", str(link), "--quiet")
        one_line_error(second, "b.sqlite", "another study run is writing")
    finally:
        first.wait(timeout=300)
    assert first.returncode == 0
    assert run_cli("study", "report", str(db), "--out", str(tmp_path / "r")).returncode == 0


def test_run_trials_names_a_bad_config_before_running_any():
    good = [small_config(seed=s) for s in range(3)]
    bad = small_config().to_dict() | {"robots": 0}
    with pytest.raises(UserError, match=r"configs\[3\]: .*robots"):
        core.run_trials([c.to_dict() for c in good] + [bad])
    with pytest.raises(UserError, match=r"configs\[1\]: expected a TrialConfig"):
        bs.run_trials([good[0], bad])


def test_the_core_keeps_every_good_result_of_a_batch_with_a_bad_config():
    configs = [json.dumps(small_config(seed=s).to_dict()) for s in range(4)]
    configs[2] = json.dumps(small_config().to_dict() | {"robots": 0})
    outcomes = core._core.run_trials(configs, 0)
    assert [ok for ok, _ in outcomes] == [True, True, False, True]
    assert "robots" in outcomes[2][1]
    assert json.loads(outcomes[3][1]) == core.run_trial(small_config(seed=3).to_dict())


def test_run_trials_keeps_every_good_result_when_one_fails_while_running(monkeypatch):
    # A trial the check lets through but the run refuses: the check is bypassed here.
    monkeypatch.setattr(core._core, "check_trial", lambda text: None)
    configs = [small_config(seed=s) for s in range(4)]
    broken = dict(configs[2].to_dict(), robots=0)
    with pytest.raises(UserError) as caught:
        core.run_trials([c.to_dict() for c in configs[:2]] + [broken, configs[3].to_dict()])
    exc = caught.value
    assert isinstance(exc, core.TrialsError) and set(exc.errors) == {2}
    assert str(exc).startswith("configs[2]: ") and "the other 3 results" in str(exc)
    assert exc.results[3] == core.run_trial(configs[3].to_dict()) and exc.results[2] is None


# --- Hangs -----------------------------------------------------------------------------


def test_result_does_not_deadlock_with_another_thread_on_the_sim():
    code = textwrap.dedent("""
        import threading
        import beaconswarm as bs
        cfg = bs.TrialConfig.generated("open", 1, robots=60, replay_hz=10.0,
                                       time_cap_s=900.0, stop_at_complete=False)
        sim = bs.Sim(cfg)
        sim.step(10**9)
        stop = threading.Event()
        def poke():
            while not stop.is_set():
                sim.done, sim.time, sim.state()
        t = threading.Thread(target=poke)
        t.start()
        result = sim.result_dict()   # finishing (the replay's JSON) releases the GIL
        stop.set()
        t.join()
        print(len(result["replay"]["frames"]))
    """)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    assert int(proc.stdout) > 1000


def test_a_study_of_thousands_of_groups_reports_in_seconds(tmp_path):
    groups = "".join(f'[groups.g{i}]\nkind = "corridor"\nrobots = 2\nilp_s = [{4 + i % 2}]\n'
                     'size = {corridor_cells = 4}\ntime_cap_s = 100\n' for i in range(1500))
    study = tmp_path / "many.toml"
    study.write_text('name = "many"\nbase_seed = 1\ntrials = 1\n' + groups)
    db = tmp_path / "many.sqlite"
    run_cli("study", "run", str(study), "--db", str(db), "--quiet", check=True)
    proc = run_cli("study", "report", str(db), "--out", str(tmp_path / "r"), timeout=240)
    assert proc.returncode == 0, proc.stderr
    summary = (tmp_path / "r" / "summary.md").read_text()
    assert "1,500 lines (groups and settings), more than the 24" in summary
    proc = run_cli("study", "optimal-ilp", str(db), "--env", "g1", timeout=120)
    assert proc.returncode == 2 and "needs at least two inter-launch periods" in proc.stderr


# --- Tracebacks ------------------------------------------------------------------------


@pytest.mark.parametrize("args", [["params"], ["env", "generate", "corridor"],
                                  ["run", "corridor", "--robots", "3", "--json"]])
def test_a_closed_stdout_is_one_line(args):
    proc = subprocess.run([sys.executable, "-m", "beaconswarm", *args], cwd=ROOT,
                          stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                          timeout=120, pass_fds=(), close_fds=True,
                          preexec_fn=lambda: os.close(1))
    one_line_error(proc, "standard output is closed")


def test_a_study_runs_and_stores_every_trial_with_stderr_closed(tmp_path):
    (tmp_path / "s.toml").write_text(STUDY)
    db = tmp_path / "s.sqlite"
    proc = subprocess.run([sys.executable, "-m", "beaconswarm", "study", "run",
                           str(tmp_path / "s.toml"), "--db", str(db)], cwd=ROOT,
                          stdout=subprocess.PIPE, text=True, timeout=120,
                          preexec_fn=lambda: os.close(2))
    assert proc.returncode == 0 and "holds 4 finished" in proc.stdout
    with Store(db) as store:
        assert store.counts() == {"ok": 4}


def test_deeply_nested_toml_and_json_are_one_line(tmp_path):
    deep = tmp_path / "deep.toml"
    deep.write_text("base_seed = 1\nx = " + "[" * 5000 + "]" * 5000 + "\n")
    one_line_error(run_cli("study", "run", str(deep), "--db", str(tmp_path / "d.sqlite")),
                   "deep.toml", "nested")
    one_line_error(run_cli("run", "--set", "model.radio.range_m=" + "[" * 5000 + "]" * 5000),
                   "--set")


def test_optimal_ilp_on_one_trial_per_point_gives_the_optimum_without_an_interval(
        tmp_path):
    (tmp_path / "s.toml").write_text(STUDY.replace("ilp_s = [4, 6]", "ilp_s = [4, 6, 8]")
                                     .replace("trials = 2", "trials = 1"))
    db = tmp_path / "s.sqlite"
    run_cli("study", "run", str(tmp_path / "s.toml"), "--db", str(db), "--quiet", check=True)
    proc = run_cli("study", "optimal-ilp", str(db), "--env", "a", "--json")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["interval"] is None and "no bootstrap interval" in out["note"]
    assert (tmp_path / "s-optimal-ilp-a.png").exists()


@pytest.mark.parametrize(("sql", "words"), [
    ("UPDATE trials SET metrics = json_set(metrics, '$.energy_j', 5)", "metrics.energy_j"),
    ("UPDATE trials SET metrics = json_set(metrics, '$.coverage', 'lots')",
     "metrics.coverage"),
    ("UPDATE trials SET metrics = json_set(metrics, '$.faults.repair_times_s', 'x')",
     "metrics.faults"),
    ("UPDATE trials SET robots = 'many'", "robots"),
    ("UPDATE trials SET condition = 'a|model.radio.range_m={'", "condition"),
])
def test_wrongly_typed_rows_of_a_study_database_are_one_line(finished, tmp_path, sql, words):
    db = tmp_path / "bad.sqlite"
    shutil.copy(finished, db)
    with sqlite3.connect(db) as conn:
        conn.execute(sql)
    for args in (["study", "report", str(db), "--out", str(tmp_path / "r")],
                 ["study", "optimal-ilp", str(db), "--env", "a"]):
        one_line_error(run_cli(*args), "bad.sqlite", "damaged", words)


# --- Silent wrong answers --------------------------------------------------------------


def test_a_finished_trial_takes_no_failure_and_no_action():
    sim = bs.Sim(small_config(algorithm="stirling2010_external"))
    sim.step(10**30)  # a huge count runs the trial out, as a big one does
    assert sim.done
    before = sim.result_dict()
    with pytest.raises(UserError, match="the trial is over"):
        sim.fail(1)
    with pytest.raises(UserError, match="the trial is over"):
        sim.set_actions({1: (1.0, 0.0)})
    assert sim.result_dict() == before == core.run_trial(small_config(
        algorithm="stirling2010_external").to_dict())


def test_set_actions_is_all_or_nothing():
    sim = bs.Sim(small_config(algorithm="stirling2010_external"))
    sim.step(200)
    with pytest.raises(UserError, match="robot 3's action .* finite"):
        sim.set_actions({1: (1.0, 0.0), 2: (1.0, 0.0), 3: (np.inf, 0.0)})
    other = bs.Sim(small_config(algorithm="stirling2010_external"))  # nothing handed over
    other.step(200)
    sim.step(50)
    other.step(50)
    assert np.array_equal(sim.state().pos, other.state().pos)
    with pytest.raises(UserError, match="robot 2's action"):
        sim.set_actions({1: (1.0, 0.0), 2: "east"})


def test_generated_refuses_a_size_that_does_not_apply_as_the_command_line_does():
    with pytest.raises(UserError, match="rooms: does not apply to corridor"):
        bs.TrialConfig.generated("corridor", 1, rooms=3)
    with pytest.raises(UserError, match="complexity: does not apply to open"):
        bs.TrialConfig.generated("open", 1, complexity="high")
    one_line_error(run_cli("run", "corridor", "--rooms", "3"), "--rooms", "does not apply")


def test_a_key_given_twice_in_set_is_refused():
    one_line_error(run_cli("run", "--set", "model.radio.range_m=5",
                           "--set", "model.radio.range_m=4"),
                   "--set", "model.radio.range_m", "twice")


@pytest.mark.parametrize("weight", [float("nan"), float("inf"), -1.0])
def test_search_env_refuses_a_weight_that_would_spoil_the_rewards(weight):
    from beaconswarm.envs import SearchEnv

    with pytest.raises(UserError, match="energy_weight"):
        SearchEnv(energy_weight=weight)


# --- Unclear errors --------------------------------------------------------------------


@pytest.mark.parametrize(("model", "words"), [
    ({"radio": 5}, "model.radio: expected a table"),
    ({"radio": {"range_m": b"5"}}, "model.radio.range_m: expected a number"),
    ({"radio": {"range_m": float("nan")}}, "model.radio.range_m: not a number"),
    # An infinity is a value some parameters allow (patience); the core refuses it here.
    ({"radio": {"range_m": float("inf")}}, "model.radio.range_m.*must be > 0"),
])
def test_bad_model_values_name_their_key(model, words):
    with pytest.raises(UserError, match=words):
        small_config(model=model).check()
    with pytest.raises(UserError, match=words.split(":")[0]):
        core.run_trial(small_config().to_dict() | {"model": model})


def test_numpy_scalars_are_taken_as_numbers():
    cfg = bs.TrialConfig.generated("corridor", 2, corridor_cells=8, robots=np.int64(4),
                                   ilp_s=np.float64(4.0), time_cap_s=300.0).set(
        radio__range_m=np.float32(4.5), flight__max_xy_n=np.float64(4.0))
    assert cfg.robots == 4 and type(cfg.robots) is int
    assert cfg.run() == small_config(seed=2).set(radio__range_m=4.5, flight__max_xy_n=4.0).run()


def test_a_huge_step_count_runs_the_trial_out():
    sim = bs.Sim(small_config())
    assert sim.step(2**70) == sim.result().ticks
    with pytest.raises(UserError, match="n: expected a whole number"):
        sim.step(-1)


@pytest.fixture
def tmpfs(tmp_path):
    """A small tmpfs mounted at tmp_path/mnt (this suite runs as root, as CI does)."""
    mnt = tmp_path / "mnt"
    mnt.mkdir()
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=256k", "tmpfs", str(mnt)],
                          capture_output=True, text=True)
    if done.returncode:
        pytest.skip(f"cannot mount a tmpfs here (not root?): {done.stderr.strip()}")
    yield mnt
    subprocess.run(["umount", "-l", str(mnt)], check=False)


def test_a_finished_database_on_read_only_media_reports(finished, tmpfs, tmp_path):
    shutil.copy(finished, tmpfs / "s.sqlite")
    subprocess.run(["mount", "-o", "remount,ro", str(tmpfs)], check=True)
    proc = run_cli("study", "report", str(tmpfs / "s.sqlite"), "--out", str(tmp_path / "r"))
    assert proc.returncode == 0, proc.stderr
    assert "4 trials" in proc.stdout
    one_line_error(run_cli("study", "run", str(ROOT / "experiments" / "small.toml"),
                           "--db", str(tmpfs / "s.sqlite")), "s.sqlite", "not writable")


def test_a_full_disk_is_called_a_full_disk(tmpfs, tmp_path):
    study = tmp_path / "s.toml"
    study.write_text(STUDY.replace("trials = 2", "trials = 500"))
    proc = run_cli("study", "run", str(study), "--db", str(tmpfs / "s.sqlite"), "--quiet")
    one_line_error(proc, "s.sqlite", "disk is full")


def test_dask_logs_no_lost_connection_once_a_study_has_connected():
    """The killed-scheduler test below depends on timing; this is its cause, every time:
    Dask's client logs a lost connection at INFO with a traceback, and the first import
    of distributed (in a study's process: when it connects) sets its loggers to INFO."""
    pytest.importorskip("dask.distributed")
    from dask.distributed import LocalCluster

    probe = textwrap.dedent("""
        import logging, sys
        from beaconswarm.study.dask_runner import run_dask
        assert "distributed" not in sys.modules
        execute = run_dask(sys.argv[1])
        print(logging.getLogger("distributed.batched").getEffectiveLevel())
        list(execute([], 0))
    """)
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tcp",
                      dashboard_address=None) as cluster:
        proc = subprocess.run([sys.executable, "-c", probe, cluster.scheduler_address],
                              capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert int(proc.stdout.split()[-1]) >= 40  # logging.ERROR: no INFO tracebacks


def test_a_killed_dask_scheduler_is_one_line_and_the_stored_trials_stay(tmp_path):
    import socket
    import time

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    bin_dir = Path(sys.executable).parent
    scheduler = subprocess.Popen([str(bin_dir / "dask"), "scheduler", "--port", str(port),
                                  "--no-dashboard"], stdout=subprocess.DEVNULL,
                                 stderr=subprocess.DEVNULL)
    worker = subprocess.Popen([str(bin_dir / "dask"), "worker", address, "--nthreads", "1",
                               "--no-dashboard"], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    study = tmp_path / "s.toml"
    study.write_text(STUDY.replace("trials = 2", "trials = 3000"))
    db = tmp_path / "s.sqlite"
    try:
        run = subprocess.Popen([sys.executable, "-m", "beaconswarm", "study", "run", str(study),
                                "--db", str(db), "--quiet", "--scheduler", address,
                                "--batch-size", "20"], cwd=ROOT, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
        for _ in range(1200):  # until some trials are stored
            time.sleep(0.05)
            if db.exists():
                with sqlite3.connect(db) as check:
                    tables = check.execute("SELECT name FROM sqlite_master").fetchall()
                    if ("trials",) in tables and check.execute(
                            "SELECT COUNT(*) FROM trials").fetchone()[0] > 20:
                        break
        scheduler.kill()
        out, err = run.communicate(timeout=120)
    finally:
        for p in (scheduler, worker):
            p.kill()
            p.wait()
    assert run.returncode == 1, err
    assert "Traceback" not in err and "lost the Dask scheduler" in err, err
    with Store(db) as store:
        kept = store.counts()["ok"]
    assert 20 < kept < 6000
    assert run_cli("study", "report", str(db), "--out", str(tmp_path / "r")).returncode == 0


# --- The command line's smaller facts (points 3, 4 and 9) ----------------------------


def test_run_refuses_the_external_algorithm_and_help_says_why():
    one_line_error(run_cli("run", "--algorithm", "stirling2010_external"),
                   "--algorithm", "steered from Python")
    text = " ".join(run_cli("run", "--help", check=True).stdout.split())
    assert "stirling2010_external is for Python's beaconswarm.Sim only" in text
    assert "where beacons wait" in text  # --beacon-mode has its help


def test_a_potential_field_run_measures_what_its_study_measures(tmp_path):
    run = json.loads(run_cli("run", "open", "--seed", "2", "--algorithm", "potential_field",
                             "--set", "model.energy.endurance_s=60", "--json",
                             check=True).stdout)
    assert run["coverage"] > 0.5  # every robot's camera counts, as baselines.toml sets it
    study = tmp_path / "pf.toml"
    study.write_text('base_seed = 1\ntrials = 1\n[groups.pf]\nkind = "open"\nrobots = 18\n'
                     'ilp_s = [6]\nalgorithm = "potential_field"\n'
                     'model = {energy = {endurance_s = 60}}\n')
    from beaconswarm.study import runner
    from beaconswarm.study.config import load_study

    (spec,) = runner.plan(load_study(study))
    assert runner.trial_config(spec)["model"]["coverage"] == {"cameras": "all"}
    beacons = json.loads(run_cli("run", "open", "--seed", "2", "--algorithm",
                                 "potential_field", "--set", "model.coverage.cameras=beacons",
                                 "--set", "model.energy.endurance_s=60", "--json",
                                 check=True).stdout)
    assert beacons["coverage"] < run["coverage"]  # a value of its own is kept


def test_run_json_prints_floats_without_sum_noise():
    text = run_cli("run", "mixed", "--seed", "3", "--json", check=True).stdout
    assert not re.search(r"\d\.\d{13,}", text), text[:300]


def test_env_generate_says_what_it_wrote(tmp_path):
    out = run_cli("env", "generate", "corridor", "--seed", "3", "-o", str(tmp_path / "m.txt"),
                  "--png", str(tmp_path / "m.png"), check=True).stdout
    assert f"map: {tmp_path / 'm.txt'} (corridor, seed 3," in out and "picture:" in out


def test_the_audit_table_has_plain_headers_and_a_key():
    out = run_cli("audit", "corridor", "--samples", "2", "--robots", "4",
                  "--corridor-cells", "8", check=True).stdout
    assert "near ideal" in out and "most collisions" in out and "<=2pt" not in out
    assert "within 2 points of their ideal" in out


def test_one_median_of_repair_time_on_the_command_line_and_in_python():
    from beaconswarm.api import Faults
    from beaconswarm.report_text import faults_text

    faults = {"beacon_failures": 4, "explorer_failures": 0, "detections": 4,
              "false_detections": 0, "repairs": 4, "repair_times_s": [1.0, 2.0, 3.9, 9.0],
              "disconnected_s": 0.0, "failed": []}
    assert Faults.from_dict(faults).repair_s_median == 2.95
    assert "median 3.0 s after the failure" in faults_text({"faults": faults})  # 2.95, shown
