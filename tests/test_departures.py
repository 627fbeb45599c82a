"""The paper's rules and our departures (issue 21): the `paper` profile from every entry
point, `inf` as a value, the end of a search that cannot go on, the time parts, and the
departure census's report, on real trials."""

from __future__ import annotations

import json
import math

import pytest

import beaconswarm as bs
from beaconswarm import core
from beaconswarm.errors import UserError
from beaconswarm.study import departures
from beaconswarm.study.config import parse_study
from beaconswarm.study.store import Store


def long_corridor(cells: int = 40) -> str:
    """A straight corridor longer than a small swarm covers, the base at its west end."""
    wall = "#" * (cells + 2)
    return f"{wall}\n#B{'.' * (cells - 1)}#\n{wall}\n"


def test_params_lists_the_paper_profile(cli):
    proc = cli("params", "--profile", "paper", check=True)
    assert proc.stdout.startswith("profile paper:")
    assert "model.explorer.give_way" in proc.stdout and "model.beacon.strict_dfs" in proc.stdout
    data = json.loads(cli("params", "--profile", "paper", "--json", check=True).stdout)
    assert data["name"] == "paper"
    assert {v["key"] for v in data["values"]} >= {"model.explorer.attach_rule",
                                                   "model.beacon.redeploy_direction"}


def test_run_takes_a_profile_and_inf(cli):
    out = cli("run", "corridor", "--complexity", "high", "--seed", "5", "--profile", "paper",
              "--json", check=True)
    r = json.loads(out.stdout)
    assert 0 < r["coverage"] <= 1
    out = cli("run", "corridor", "--seed", "5", "--set", "model.beacon.frontier_patience_ilps=inf",
              "--json", check=True)
    assert json.loads(out.stdout)["end_reason"] in ("complete", "finished", "exhausted")


def test_a_bad_profile_or_a_refused_inf_is_one_line(cli):
    proc = cli("run", "corridor", "--profile", "papers")
    assert proc.returncode == 2 and "--profile" in proc.stderr and "paper" in proc.stderr
    proc = cli("run", "corridor", "--set", "model.radio.range_m=inf")
    assert proc.returncode == 2
    assert "model.radio.range_m" in proc.stderr and "Traceback" not in proc.stderr


def test_the_typed_api_takes_a_profile_and_an_infinite_patience():
    cfg = bs.TrialConfig(map=long_corridor(), robots=8, seed=3)
    r = cfg.set(beacon__frontier_patience_ilps=math.inf).run()
    assert r.end_reason == "exhausted"
    paper = cfg.with_profile("paper").run()
    assert paper.end_reason in ("exhausted", "finished", "complete")
    assert cfg.with_profile("paper").to_dict()["profile"] == "paper"
    assert "profile" not in cfg.to_dict()


def test_with_patience_a_chain_out_of_robots_gives_up_and_finishes():
    cfg = bs.TrialConfig(map=long_corridor(), robots=8, seed=3)
    r = cfg.set(beacon__frontier_patience_ilps=10).run()
    assert r.end_reason == "finished"
    assert r.frontiers_given_up > 0
    assert r.time_parts_s is not None and r.time_parts_s["patience"] > 30


def test_time_parts_add_up_to_the_trial_and_the_beacon_energy():
    r = bs.TrialConfig.generated("mixed", 4).run()
    assert r.time_parts_s is not None and r.beacon_parts_s is not None
    assert sum(r.time_parts_s.values()) == pytest.approx(r.sim_time_s, abs=1e-6)
    assert 5.0 * sum(r.beacon_parts_s.values()) == pytest.approx(r.energy_j.beacon, rel=1e-9)
    row = r.row()
    assert row["time_launching_s"] == r.time_parts_s["launching"]


STUDY = """
name = "tiny-departures"
base_seed = 5
trials = 4

[groups."corridor.default"]
kind = "corridor"
size = {corridor_cells = 16}
robots = 6
ilp_s = [4, 12]

[groups."corridor.give_way"]
kind = "corridor"
size = {corridor_cells = 16}
robots = 6
ilp_s = [4, 12]
model.explorer.give_way = false

[groups."corridor.paper"]
kind = "corridor"
size = {corridor_cells = 16}
robots = 6
ilp_s = [4, 12]
profile = "paper"
"""


def test_the_departure_census_pairs_variants_with_the_default(cli, tmp_path):
    path, db = tmp_path / "tiny.toml", tmp_path / "d.sqlite"
    path.write_text(STUDY, encoding="utf-8")
    cli("study", "run", str(path), "--db", str(db), "--quiet", check=True)
    with Store(db) as store:
        trials = departures.census_trials(store.rows())
    assert departures.is_census(trials)
    rows = departures.census_rows(trials)
    assert [r.variant for r in rows] == ["default", "give_way", "paper"]
    base, give_way, paper = rows
    assert base.coverage_diff is None and give_way.coverage_diff is not None
    assert base.trials == give_way.trials == 8
    # The same buildings: a variant that changes nothing pairs to a zero difference.
    same = [departures.Trial(**{**t.__dict__, "variant": "copy"})
            for t in trials if t.variant == "default"]
    copy = departures.census_rows(trials + same)[-1]
    assert copy.variant == "copy" and copy.coverage_diff == 0.0
    text = "\n".join(departures.markdown(departures.describe(rows)))
    assert "### corridor (ILP 4 -> 12 s)" in text and "| paper |" in text
    assert departures.write_csv(rows, tmp_path)[0].endswith("departures.csv")


def test_a_study_group_with_an_unknown_profile_is_refused():
    bad = STUDY.replace('profile = "paper"', 'profile = "papers"')
    with pytest.raises(UserError, match=r'groups\.corridor\.paper\.profile'):
        parse_study(bad, "tiny.toml")


def test_profiles_list_their_values_with_the_papers_words():
    names = {p["name"]: p for p in core.profiles()}
    assert names["default"]["values"] == []
    assert all(v["paper"] for v in names["paper"]["values"])
