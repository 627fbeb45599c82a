"""The baselines from the user's side: a study of algorithms and launch policies on the
same buildings, and its comparison table and figure."""

from __future__ import annotations

import json

import pytest

STUDY = """name = "b"
base_seed = 3
trials = 3

[groups.paper]
kind = "corridor"
complexity = "low"
robots = 5
ilp_s = [4]
size = {corridor_cells = 10}

[groups.all-at-once]
kind = "corridor"
complexity = "low"
robots = 5
ilp_s = [4]
size = {corridor_cells = 10}
model = { launch = { policy = "all_at_once" } }

[groups.walk]
kind = "corridor"
complexity = "low"
robots = 5
ilp_s = [4]
size = {corridor_cells = 10}
algorithm = "random_walk"
"""


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    from conftest import run_cli

    d = tmp_path_factory.mktemp("baselines")
    (d / "b.toml").write_text(STUDY)
    db, out = d / "b.sqlite", d / "report"
    run_cli("study", "run", str(d / "b.toml"), "--db", str(db), "--quiet", check=True)
    proc = run_cli("study", "report", str(db), "--out", str(out), "--json", check=True)
    return out, json.loads(proc.stdout)


def test_the_report_compares_the_settings_on_the_same_buildings(report):
    out, data = report
    (comparison,) = data["comparisons"]
    assert comparison["family"] == "corridor"
    rows = {r["group_name"]: r for r in comparison["rows"]}
    assert set(rows) == {"paper", "all-at-once", "walk"}
    assert rows["walk"]["setting"] == "random_walk"
    assert rows["all-at-once"]["setting"] == "stirling2010 [launch.policy=all_at_once]"
    assert all(r["n"] == 3 for r in rows.values())
    text = (out / "summary.md").read_text()
    assert "## Algorithms and launch policies compared" in text
    assert (out / "fig_compare_corridor.png").stat().st_size > 10_000
    assert (out / "comparison.csv").read_text().count("\n") == 4


def test_launching_everyone_at_once_collides_no_less(report):
    _, data = report
    rows = {r["group_name"]: r for r in data["comparisons"][0]["rows"]}
    assert rows["all-at-once"]["collisions_mean"] >= rows["paper"]["collisions_mean"]


def test_run_takes_an_algorithm_by_name(cli):
    out = json.loads(cli("run", "open", "--seed", "2", "--algorithm", "potential_field",
                         "--set", "model.coverage.cameras=all", "--set",
                         "model.energy.endurance_s=60", "--json", check=True).stdout)
    assert out["algorithm"] == "potential_field" and out["beacons_final"] == 1
    proc = cli("run", "open", "--algorithm", "nope")
    assert proc.returncode == 2 and "stirling2010" in proc.stderr
