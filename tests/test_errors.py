"""Every bad input a careful user tried (issue 13) ends in one line and exit status 2.

Each case runs the real command line in a subprocess, as a user would; valid inputs run.
"""

from __future__ import annotations

import os
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import ROOT, run_cli

STUDY = """base_seed = 1
trials = 2
[groups.a]
kind = "corridor"
complexity = "low"
robots = 4
ilp_s = [4]
size = {corridor_cells = 8}
"""
MAP = "#####\n#B..#\n#####\n"


def one_line_error(proc: subprocess.CompletedProcess, *words: str) -> None:
    """The process failed as the user's fault: status 2, one stderr line, no traceback."""
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    for word in words:
        assert word in lines[0], (word, lines[0])


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> dict[str, Path]:
    """A map, a study and its database, and damaged copies of the database."""
    d = tmp_path_factory.mktemp("inputs")
    (d / "m.txt").write_text(MAP)
    (d / "bom.txt").write_bytes(b"\xef\xbb\xbf" + MAP.encode())
    (d / "s.toml").write_text(STUDY)
    (d / "latin1.toml").write_bytes(STUDY.replace('"a"', '"\xe9"').encode("latin-1")
                                    + b"# caf\xe9\n")
    assert run_cli("study", "run", str(d / "s.toml"), "--db", str(d / "s.sqlite"),
                   "--quiet").returncode == 0
    good = (d / "s.sqlite").read_bytes()
    for name, sql in (("badjson", "UPDATE trials SET metrics = '{oops'"),
                      ("dropped", "ALTER TABLE trials DROP COLUMN wall_s")):
        (d / f"{name}.sqlite").write_bytes(good)
        with sqlite3.connect(d / f"{name}.sqlite") as db:
            db.execute(sql)
    damaged = bytearray(good)
    damaged[4096:8192] = b"\x00" * 4096
    (d / "malformed.sqlite").write_bytes(bytes(damaged))
    with sqlite3.connect(d / "other-app.sqlite") as db:
        db.execute("CREATE TABLE contacts (name TEXT)")
    os.mkfifo(d / "fifo.txt")
    big = "#" * 8000 + "\n"
    (d / "big.txt").write_text("#B" + "." * 7998 + "\n" + big * 7999)
    names = ("m.txt", "bom.txt", "s.toml", "latin1.toml", "fifo.txt", "big.txt",
             "badjson.sqlite", "dropped.sqlite", "malformed.sqlite", "other-app.sqlite")
    return {n.split(".")[0]: d / n for n in names} | {"dir": d, "db": d / "s.sqlite"}


CASES = [
    # Rust panics that reached the user, and sizes without limits.
    (["run", "--map", "{m}", "--robots", "18446744073709551615"], ["--robots", "limit"]),
    (["env", "generate", "corridor", "--grid", "1"], ["--grid"]),
    (["env", "generate", "corridor", "--grid", "2"], ["--grid"]),
    (["env", "generate", "corridor", "--grid", "0"], ["--grid"]),
    (["run", "--robots", "10000000000"], ["--robots", "BEACONSWARM_MAX_ROBOTS"]),
    (["env", "generate", "corridor", "--cells", "100000000000"], ["--corridor-cells", "limit"]),
    (["env", "generate", "corridor", "--grid", "100000000"], ["--grid", "BEACONSWARM_MAX_GRID"]),
    (["env", "generate", "mixed", "--room-side", "100000"], ["--room-side", "limit"]),
    (["env", "generate", "open", "--width", "100000", "--height", "100000"], ["--open-width"]),
    (["env", "generate", "open", "--width", "100001", "--height", "4"],
     ["--open-width x --open-height", "BEACONSWARM_MAX_OPEN_CELLS"]),
    (["env", "stats", "corridor", "--samples", "100000000"], ["--samples", "limit"]),
    (["env", "stats", "corridor", "--cells", "100000", "--samples", "100000"],
     ["samples x floor cells", "BEACONSWARM_MAX_STATS_CELLS"]),
    (["run", "--map", "{big}"], ["big.txt", "8000 x 8000", "BEACONSWARM_MAX_MAP_CELLS"]),
    (["run", "--map", "/dev/zero"], ["/dev/zero", "not a regular file"]),
    (["run", "--map", "{fifo}"], ["fifo.txt", "not a regular file"]),
    # Tracebacks: output paths, seeds, replay rate, study files, schedulers, databases.
    (["run", "--map", "{m}", "--replay", "{dir}"], ["--replay", "directory"]),
    (["run", "--map", "{m}", "--replay", "/proc/x/replay.html"], ["/proc/x/replay.html"]),
    (["env", "generate", "corridor", "-o", "{dir}"], ["-o", "directory"]),
    (["env", "generate", "corridor", "-o", "/proc/nope/map.txt"], ["/proc/nope/map.txt"]),
    (["env", "generate", "corridor", "--png", "{dir}"], ["--png", "directory"]),
    (["demo", "--out", "{m}"], ["--out", "not a directory"]),
    (["demo", "--out", "/proc/nope"], ["--out", "/proc/nope"]),
    (["study", "report", "{db}", "--out", "{m}"], ["--out", "not a directory"]),
    (["study", "optimal-ilp", "{db}", "--env", "a", "--out", "{dir}"], ["--out", "directory"]),
    (["study", "run", "{s}", "--db", "{dir}"], ["--db", "directory"]),
    (["run", "--seed", "-1"], ["--seed"]),
    (["run", "--seed", "18446744073709551616"], ["--seed"]),
    (["demo", "--seed", "-5"], ["--seed"]),
    (["run", "--replay-hz", "0", "--replay", "{dir}/r.html"], ["--replay-hz"]),
    (["study", "run", "{latin1}", "--db", "{dir}/l.sqlite"], ["latin1.toml", "UTF-8"]),
    (["study", "run", "{s}", "--db", "{dir}/b.sqlite", "--scheduler", "bogus"], ["--scheduler"]),
    (["study", "report", "{malformed}"], ["malformed.sqlite", "damaged"]),
    (["study", "report", "{badjson}"], ["badjson.sqlite", "metrics"]),
    (["study", "report", "{dropped}"], ["dropped.sqlite", "wall_s"]),
    # Values that should be refused.
    (["run", "--ilp", "nan"], ["--ilp"]),
    (["run", "--ilp", "inf"], ["--ilp"]),
    (["run", "--time-cap", "nan"], ["--time-cap"]),
    (["run", "--time-cap", "inf"], ["--time-cap"]),
    (["run", "--replay-hz", "nan", "--replay", "{dir}/r.html"], ["--replay-hz"]),
    (["run", "--replay-hz", "4"], ["--replay-hz", "without --replay"]),
    (["run", "--map", "{m}", "corridor", "--cells", "5"], ["does not apply"]),
    (["run", "--map", "{m}", "--complexity", "high"], ["--complexity", "does not apply"]),
    (["run", "open", "--complexity", "high"], ["--complexity", "open"]),
    (["run", "corridor", "--obstacle-count", "3"], ["--obstacle-count", "corridor"]),
    (["env", "generate", "mixed", "--width", "9"], ["--open-width", "mixed"]),
    (["run", "--map", ""], ["--map", "empty"]),
    (["study", "run", "{s}", "--db", "{other-app}"], ["other-app.sqlite", "not a study"]),
    (["study", "run", "{s}", "--db", "{dir}/w.sqlite", "--workers", "100000"], ["--workers"]),
    (["study", "run", "{s}", "--db", "{dir}/w.sqlite", "--batch-size", "3"], ["--batch-size"]),
]


@pytest.mark.parametrize(("argv", "words"), CASES, ids=[" ".join(a) for a, _ in CASES])
def test_bad_input_is_one_line_and_exit_2(files, argv, words):
    args = [a.format(**files) for a in argv]
    one_line_error(run_cli(*args, timeout=60), *words)


STUDY_CASES = [
    ("ilp_s = [4]", "ilp_s = [inf]", "groups.a.ilp_s[0]"),
    ("ilp_s = [4]", "ilp_s = [nan]", "groups.a.ilp_s[0]"),
    ("[groups.a]", '[groups."abc\\n"]', "groups."),
    ("size = {corridor_cells = 8}", "size = {grid = 1}", "groups.a.size.grid"),
    ("size = {corridor_cells = 8}", "size = {obstacle_count = 3}", "groups.a.size.obstacle_count"),
    ("robots = 4", "robots = 10000000000", "BEACONSWARM_MAX_ROBOTS"),
    ("size = {corridor_cells = 8}", "size = {corridor_cells = 100000000}", "corridor_cells"),
    ("trials = 2", "trials = 2\ntime_cap_s = inf", "time_cap_s"),
    ('complexity = "low"', 'obstacles = "low"', "groups.a.obstacles"),
    ("base_seed = 1", 'name = "two\\nlines"\nbase_seed = 1', "name"),
]


@pytest.mark.parametrize(("old", "new", "key"), STUDY_CASES, ids=[c[1] for c in STUDY_CASES])
def test_bad_study_values_are_one_line_and_exit_2(tmp_path, old, new, key):
    assert old in STUDY
    path = tmp_path / "bad.toml"
    path.write_text(STUDY.replace(old, new))
    proc = run_cli("study", "run", str(path), "--db", str(tmp_path / "x.sqlite"), "--quiet")
    one_line_error(proc, "bad.toml", key)
    assert not (tmp_path / "x.sqlite").exists()


def test_a_bom_is_accepted_in_maps_and_study_files(files, tmp_path):
    proc = run_cli("run", "--map", str(files["bom"]), "--robots", "3", "--json")
    assert proc.returncode == 0, proc.stderr
    study = tmp_path / "bom.toml"
    study.write_bytes(b"\xef\xbb\xbf" + STUDY.encode())
    proc = run_cli("study", "run", str(study), "--db", str(tmp_path / "b.sqlite"), "--quiet")
    assert proc.returncode == 0, proc.stderr


def test_another_applications_database_is_left_untouched(files):
    before = files["other-app"].read_bytes()
    run_cli("study", "run", str(files["s"]), "--db", str(files["other-app"]))
    assert files["other-app"].read_bytes() == before


def test_limits_can_be_raised_by_the_variable_the_message_names(files):
    env = {**os.environ, "BEACONSWARM_MAX_ROBOTS": "20000"}
    args = [sys.executable, "-m", "beaconswarm", "run", "--map", str(files["m"]),
            "--robots", "15000", "--time-cap", "1", "--json"]
    proc = subprocess.run(args, capture_output=True, text=True, env=env, cwd=ROOT, timeout=120)
    assert proc.returncode == 0, proc.stderr
    env["BEACONSWARM_MAX_ROBOTS"] = "lots"
    one_line_error(subprocess.run(args, capture_output=True, text=True, env=env, cwd=ROOT),
                   "BEACONSWARM_MAX_ROBOTS")


def test_a_reader_that_goes_away_is_no_traceback():
    proc = subprocess.Popen([sys.executable, "-m", "beaconswarm", "env", "generate", "corridor",
                             "--cells", "4000"], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    proc.stdout.close()  # the reader is gone before the map is written: EPIPE
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 0 and b"Traceback" not in err and not err.strip(), err


def test_run_says_why_the_trial_ended_and_how_far_it_got(files):
    proc = run_cli("run", "--map", str(files["m"]), "--robots", "3", check=True)
    assert "complete at" in proc.stdout and "every part of the floor was seen" in proc.stdout
    proc = run_cli("run", "mixed", "--robots", "2", check=True)
    assert "swarm spent at" in proc.stdout and "left unseen" in proc.stdout
    proc = run_cli("run", "mixed", "--time-cap", "5", check=True)
    assert "time cap at 5.0 s" in proc.stdout and "left unseen" in proc.stdout


def test_seed_help_says_it_seeds_the_trial_too():
    proc = run_cli("run", "--help", check=True)
    assert "seed of the building and of the trial" in " ".join(proc.stdout.split())


def test_non_finite_weights_are_refused(tmp_path):
    proc = run_cli("study", "optimal-ilp", str(tmp_path / "none.sqlite"), "--env", "x",
                   "--weights", "time=inf")
    assert proc.returncode == 2 and "--weights: time" in proc.stderr
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
