"""The sequence figure of one stored trial (`study report --trial`), on real small studies."""

from __future__ import annotations

import json
import shutil
import sqlite3
from pathlib import Path

import pytest

from beaconswarm.errors import UserError
from beaconswarm.study.sequence import default_times, find_trial, rerun, write_sequence
from beaconswarm.study.store import Store

ROOT = Path(__file__).resolve().parents[1]
SCREENSHOT = ROOT / "docs" / "images" / "sequence.png"
PAIRED = """
name = "paired"
base_seed = 5
trials = 2
[groups.ceiling]
kind = "corridor"
size = { corridor_cells = 10 }
robots = 4
ilp_s = [6]
[groups.hover]
kind = "corridor"
size = { corridor_cells = 10 }
robots = 4
ilp_s = [6]
beacon_mode = "hover"
"""
MIXED = """
name = "one mixed trial"
base_seed = 1
trials = 1
[groups.mixed]
kind = "mixed"
ilp_s = [6]
"""


def make_study(tmp_path: Path, text: str, cli) -> Path:
    """A study run into tmp_path/study.sqlite."""
    (tmp_path / "study.toml").write_text(text)
    db = tmp_path / "study.sqlite"
    cli("study", "run", str(tmp_path / "study.toml"), "--db", str(db), "--quiet", check=True)
    return db


def seeds(db: Path) -> list[tuple[str, int]]:
    """(group, seed) of the stored trials."""
    return sqlite3.connect(db).execute("SELECT group_name, seed FROM trials").fetchall()


@pytest.fixture(scope="module")
def paired_db(tmp_path_factory) -> Path:
    from conftest import run_cli

    return make_study(tmp_path_factory.mktemp("paired"), PAIRED, run_cli)


def test_the_rerun_is_the_stored_trial(paired_db):
    with Store(paired_db) as store:
        for group, seed in seeds(paired_db):
            row = find_trial(store, f"{seed}@{group}")
            result, note = rerun(store, row)
            assert note is None
            stored = row["metrics"]
            for key in ("coverage", "sim_time_s", "collisions", "energy_j", "end_reason"):
                assert result[key] == stored[key], key
            assert result["replay"]["frames"][-1]["t"] == pytest.approx(stored["sim_time_s"])


def test_paired_trials_share_a_seed_and_are_told_apart_by_group(paired_db):
    (group, seed), *_ = seeds(paired_db)
    with Store(paired_db) as store:
        with pytest.raises(UserError, match="2 trials have that seed .groups ceiling, hover."):
            find_trial(store, str(seed))
        assert find_trial(store, f"{seed}@hover")["beacon_mode"] == "hover"
        row = find_trial(store, f"{seed}@{group}")
        assert find_trial(store, f"{seed}@{row['condition']}") == row
        with pytest.raises(UserError, match="holds no trial of that seed"):
            find_trial(store, "12345")


def test_report_with_trial_writes_the_sequence(paired_db, tmp_path, cli):
    _, seed = seeds(paired_db)[0]
    out = tmp_path / "rep"
    done = cli("study", "report", str(paired_db), "--out", str(out), "--trial", f"{seed}@hover",
               "--times", "20,30,10,25", "--json")
    assert done.returncode == 0, done.stderr
    files = json.loads(done.stdout)["files"]
    png, pdf = out / f"sequence-{seed}.png", out / f"sequence-{seed}.pdf"
    assert {str(png), str(pdf)} <= set(files) and (out / "summary.md").is_file()
    assert png.read_bytes()[:4] == b"\x89PNG" and pdf.read_bytes()[:4] == b"%PDF"
    text = pdf.read_bytes()
    assert b"/FontFile2" in text  # the titles are text


def test_default_times_end_at_the_end():
    assert default_times(100.0) == [20.0, 40.0, 60.0, 80.0, 100.0]


@pytest.mark.parametrize(("args", "message"), [
    (("--trial", "x"), "--trial x: expected SEED or SEED@GROUP"),
    (("--trial", "1"), "holds no trial of that seed"),
    (("--times", "1,2"), "--times applies with --trial"),
    (("--trial", "{seed}@hover", "--times", "5,1e6"), "--times 1e+06: after the trial's end"),
    (("--trial", "{seed}@hover", "--times", "5"), "expected 2 to 8 times"),
])
def test_bad_trial_flags_are_one_line_and_status_2(paired_db, tmp_path, cli, args, message):
    seed = seeds(paired_db)[0][1]
    done = cli("study", "report", str(paired_db), "--out", str(tmp_path / "r"),
               *(a.format(seed=seed) for a in args))
    assert done.returncode == 2 and message in done.stderr, done.stderr
    assert done.stderr.count("\n") == 1


def test_a_store_without_its_study_file_says_so(paired_db, tmp_path):
    copy = tmp_path / "old.sqlite"
    shutil.copy(paired_db, copy)
    with sqlite3.connect(copy) as db:
        db.execute("DELETE FROM meta WHERE key = 'study_toml'")
    _, seed = seeds(copy)[0]
    with Store(copy) as store, pytest.raises(UserError, match="keeps no study file"):
        write_sequence(store, f"{seed}@hover", tmp_path)


def test_sequence_figure_for_people(tmp_path, cli):
    db = make_study(tmp_path, MIXED, cli)
    _, seed = seeds(db)[0]
    with Store(db) as store:
        sequence = write_sequence(store, str(seed), tmp_path)
    assert len(sequence.times) == 5 and sequence.note is None
    SCREENSHOT.parent.mkdir(parents=True, exist_ok=True)
    shutil.copy(tmp_path / f"sequence-{seed}.png", SCREENSHOT)
    assert SCREENSHOT.stat().st_size > 50_000
