"""Launching by need (issue 25) from the user's side: `run --set model.launch.policy=...`
says when each robot took off and why, the viewer lists the take-offs and rings each
robot as it rises, the cue policies give the same bits on any number of threads, and
the adaptive study's report places every point against the fixed ILPs' front."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from beaconswarm import core
from beaconswarm.study import adaptive, optimal
from beaconswarm.study.config import parse_study
from beaconswarm.viewer import write_replay_html
from beaconswarm.viewer.compact import compact_replay, expand_replay
from test_viewer import Page, browser, make_fixture_result  # noqa: F401 (a fixture)

POLICIES = ("density", "demand", "gated")


def trial(policy: str, seed: int = 7, **model: object) -> dict:
    """A mixed-building trial of `policy`, with a replay."""
    text = core.generate_map("mixed", seed)
    launch = {"policy": policy, **model}
    return core.run_trial({"map": text, "robots": 12, "seed": seed, "replay_hz": 2.0,
                           "model": {"launch": launch}})


def test_run_says_when_and_why_each_robot_took_off(cli):
    proc = cli("run", "mixed", "--seed", "7", "--robots", "10", "--set",
               "model.launch.policy=gated", "--json", check=True)
    launches = json.loads(proc.stdout)["launches"]
    assert [x["robot"] for x in launches] == sorted(x["robot"] for x in launches)
    assert {x["policy"] for x in launches} == {"gated"}
    assert all(x["k"] == 1 and x["heard"] == 0 for x in launches), "gated k=1: none heard"
    assert launches[0]["request_from"] == "base"
    assert {x["request_from"] for x in launches} <= {"N", "E", "S", "W", "base"}
    text = cli("run", "mixed", "--seed", "7", "--robots", "10", "--set",
               "model.launch.policy=density", check=True).stdout
    assert "launches: 10 take-offs by density (k = 1)" in text


@pytest.mark.parametrize("crowd_k", [0, 4])  # 4: the adaptive study's crowd hold
@pytest.mark.parametrize("policy", POLICIES)
def test_cue_policies_give_the_same_bits_on_any_number_of_threads(policy, crowd_k):
    configs = [{"map": core.generate_map(kind, seed), "robots": 10, "seed": seed,
                "model": {"launch": {"policy": policy, f"{policy}_k": 2, "crowd_k": crowd_k},
                          "beacon": {"detach_cue": "quiet"}}}
               for kind in ("corridor", "open", "mixed") for seed in (1, 2)]
    one = core.run_trials(configs, threads=1)
    two = core.run_trials(configs, threads=2)
    assert [json.dumps(r, sort_keys=True) for r in one] == \
        [json.dumps(r, sort_keys=True) for r in two]


def test_the_compact_replay_keeps_the_take_offs():
    result = trial("demand")
    back = expand_replay(compact_replay(result["replay"]))
    assert back["launches"] == result["replay"]["launches"] == result["launches"]
    old = make_fixture_result(duration_s=2.0)["replay"]
    assert "launches" not in expand_replay(compact_replay(old)), "old replays stay as they were"


def test_the_viewer_lists_every_take_off_and_why(browser, tmp_path):  # noqa: F811
    result = trial("density")
    page = Page(browser, write_replay_html(result, tmp_path / "density.html"))
    try:
        assert page.errors == []
        assert page.page.is_visible("#launch-card")
        items = page.page.locator("#launches li")
        assert items.count() == len(result["launches"]) == 12
        assert "the base heard 0 explorers, fewer than k = 1" in items.nth(1).inner_text()
        third = result["launches"][2]
        state = page.seek(third["t_s"] + 0.5)
        assert state["launches"]["past"] == 3 and state["launches"]["total"] == 12
        assert "latest" in items.nth(2).get_attribute("class")
        robot = next(r for r in state["robots"] if r["i"] == third["robot"])
        ring = page.pixel(robot["px"] + robot["r"] + 4.0, robot["py"])  # 0.5 s in: r + 4
        assert ring[0] > 200 and ring[2] < 90, f"an orange ring round the rising robot: {ring}"
    finally:
        page.context.close()
    old = Page(browser, write_replay_html(make_fixture_result(), tmp_path / "old.html"))
    try:
        assert old.errors == [] and not old.page.is_visible("#launch-card")
        assert old.state()["launches"] == {"total": 0, "past": 0, "reasons": []}
    finally:
        old.context.close()


def test_the_viewer_names_the_request_of_demand(browser, tmp_path):  # noqa: F811
    result = trial("demand")
    page = Page(browser, write_replay_html(result, tmp_path / "demand.html"))
    try:
        reasons = page.state()["launches"]["reasons"]
        assert reasons[0].startswith("the base itself asked for a beacon")
        links = {"N": "north", "E": "east", "S": "south", "W": "west"}
        for launch, reason in zip(result["launches"][1:], reasons[1:], strict=True):
            if launch["request_from"] != "base":
                assert f"through its {links[launch['request_from']]} link" in reason
    finally:
        page.context.close()


# ---------------------------------------------------------------- the study's report

TINY = """
name = "tiny-adaptive"
base_seed = 3
trials = 5
pair_ilps = true
"""
GROUPS = {"fixed": ("ilp_s = [4, 8, 12]", ""),
          "gated": ("ilp_s = [8]", 'model.launch.policy = "gated"\nmodel.launch.gated_k = [1, 2]'),
          "density-quiet": ("ilp_s = [6]", 'model.launch.policy = "density"\n'
                            'model.beacon.detach_cue = "quiet"')}
WHERE = {"corridor": 'kind = "corridor"\nrobots = 8\nsize = {corridor_cells = 14}',
         "open": 'kind = "open"\nrobots = 8\nsize = {open_width = 3, open_height = 3, '
                 'obstacle_count = 1}'}


def tiny_study() -> str:
    """Two small environments: fixed ILPs, gated at k = 1, 2, density with the quiet cue."""
    parts = [TINY]
    for env, where in WHERE.items():
        for variant, (ilps, model) in GROUPS.items():
            parts.append(f'\n[groups."{env}.{variant}"]\n{where}\n{ilps}\n{model}\n')
    return "".join(parts)


def test_pairing_the_ilps_flies_every_point_on_the_same_buildings():
    study = parse_study(tiny_study())
    by_env = {}
    for c in study.conditions:
        by_env.setdefault(c.group.split(".")[0], set()).add(c.seed_spec())
    assert all(len(specs) == 1 for specs in by_env.values())
    unpaired = parse_study(tiny_study().replace("pair_ilps = true", ""))
    assert len({c.seed_spec() for c in unpaired.conditions}) > 2


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    """The tiny study run and reported."""
    from beaconswarm.cli import main

    tmp = tmp_path_factory.mktemp("adaptive")
    (tmp / "tiny.toml").write_text(tiny_study())
    db, out = tmp / "tiny.sqlite", tmp / "report"
    assert main(["study", "run", str(tmp / "tiny.toml"), "--db", str(db), "--quiet"]) == 0
    assert main(["study", "report", str(db), "--out", str(out)]) == 0
    return db, out


def test_the_report_places_every_point_against_the_front(report):
    db, out = report
    text = (out / "summary.md").read_text()
    assert "## Launching by need (adaptive launch policies)" in text
    assert "### One setting used everywhere" in text
    for env in WHERE:
        assert (out / f"fig_adaptive_{env}.png").stat().st_size > 10_000
        assert f"### {env}: best fixed ILP" in text
    rows = (out / "adaptive_points.csv").read_text().splitlines()
    assert len(rows) == 1 + 2 * (3 + 2 + 1)
    assert "Livelocks in the adaptive runs (30 trials)" in text


def test_the_best_fixed_ilp_is_optimal_ilps(report):
    from beaconswarm.study.frame import trials_frame
    from beaconswarm.study.store import Store
    from beaconswarm.study.tables import condition_summary

    db, _ = report
    with Store(db) as store:
        summary = condition_summary(trials_frame(store))
        analysis = adaptive.analyse(adaptive.adaptive_trials(store.rows()))
    weights = optimal.parse_weights(adaptive.WEIGHTS)
    for env in analysis.environments:
        opt = optimal.optimise(summary, f"{env.env}.fixed", weights)
        assert env.best_ilp_s == pytest.approx(opt.ilp_s)
        assert env.best_score == pytest.approx(opt.score)
        fixed = [p for p in env.points if p.policy == adaptive.BASELINE]
        assert min(p.regret[0] for p in fixed) >= -1e-9, "no fixed ILP beats the optimum"


def test_gaps_to_the_front_and_the_verdicts():
    ilps = np.array([6.0, 12.0, 24.0])
    curve = adaptive.front(ilps, np.array([100.0, 200.0, 400.0]),
                           np.array([50.0, 40.0, 45.0]))
    de, dt = adaptive.gaps(curve, np.array([200.0, 150.0, 90.0]), np.array([35.0, 45.0, 45.0]))
    assert de[0] == pytest.approx(-5.0), "less energy than the front at its time"
    assert math.isnan(dt[0]), "less energy than any fixed ILP: no time to compare with"
    assert de[1] == pytest.approx(0.0, abs=0.1), "on the front between 6 and 12 s"
    assert math.isnan(de[2]), "faster than every ILP: no energy at its time"
    assert dt[2] == pytest.approx(-60.0, abs=0.5), "60 s faster than the front at 45 kJ"
    de, dt = adaptive.gaps(curve, np.array([80.0]), np.array([70.0]))
    assert math.isnan(de[0]) and math.isnan(dt[0]), "outside the front's span: no gap"
    de, dt = adaptive.gaps(curve, curve[0][[0, 160]], curve[1][[0, 160]])  # ILP 6 and 12 s
    assert np.all(de == 0) and np.all(dt == 0), "a fixed ILP's own point lies on the front"
    p = adaptive.Point(env="e", setting="s", policy="gated", k=1, detach="quiet", ilp_s=6,
                       n=10, time_s=1, energy_kj=1, collisions=0, coverage=1, complete=1,
                       launched=1, hold_s=0, redeploy_s=0, spent=0, over_50_collisions=0,
                       time_caps=0)
    span = (100.0, 400.0, 40.0, 50.0)
    p.energy_gap_kj, p.time_gap_s = (-5.0, -8.0, -2.0), None
    assert adaptive.verdict(p, span) == "beyond"
    p.energy_gap_kj, p.time_gap_s = (3.0, 1.0, 5.0), (20.0, 5.0, 30.0)
    assert adaptive.verdict(p, span) == "behind"
    p.energy_gap_kj = (1.0, -1.0, 3.0)
    assert adaptive.verdict(p, span) == "on"
    p.energy_gap_kj = p.time_gap_s = None
    p.time_s, p.energy_kj = 80.0, 70.0
    assert adaptive.verdict(p, span) == "faster, costlier"
    p.energy_kj = 30.0
    assert adaptive.verdict(p, span) == "beyond", "faster and cheaper than every fixed ILP"
    assert adaptive.classify((-0.2, -0.4, -0.1)) == "better"
    assert adaptive.classify((0.1, -0.1, 0.3)) == "matches"
    assert adaptive.classify((0.5, 0.2, 0.9)) == "worse"


JAM_SEED = 2662982735856821220  # corridor-high: a jam beside a junction (docs/model.md)


def test_the_crowd_hold_keeps_the_base_from_launching_into_a_jam_it_cannot_hear():
    text = core.generate_map("corridor", JAM_SEED, complexity="high")

    def run(**launch: object) -> dict:
        return core.run_trial({"map": text, "robots": 20, "seed": JAM_SEED, "ilp_s": 6.0,
                               "model": {"launch": {"policy": "density", "density_k": 4,
                                                    **launch}}})

    jammed, held = run(), run(crowd_k=4)
    assert jammed["collisions"] > 50  # the jam the hold is for, 12 m from the base
    # One building's coverage moves either way with any change (0.70 -> 0.56 here); the
    # hold's effect on coverage is the study's figure over 100 (docs/results/adaptive).
    assert held["collisions"] < 10 and held["end_reason"] != "time_cap", held
    gaps = [np.diff([x["t_s"] for x in r["launches"]]).mean() for r in (jammed, held)]
    assert gaps[1] > gaps[0], gaps  # the hold spaces the take-offs



# corridor-high: redeployed robots crowd the last frontiers (demand k = 4, quiet detach cue)
REDEPLOY_JAM_SEED = 7317727216335702758


def test_the_crowd_hold_echoed_outwards_keeps_beacons_from_detaching_into_a_crowd():
    text = core.generate_map("corridor", REDEPLOY_JAM_SEED, complexity="high")

    def run(crowd_k: int) -> dict:
        launch = {"policy": "demand", "demand_k": 4, "crowd_k": crowd_k}
        return core.run_trial({"map": text, "robots": 20, "seed": REDEPLOY_JAM_SEED,
                               "ilp_s": 6.0, "model": {"launch": launch,
                                                       "beacon": {"detach_cue": "quiet"}}})

    jammed, held = run(0), run(4)
    # Every robot has launched long before the jam (11 explorers in one cell at 250-267 s):
    # only the detaches feed it, so only the echo can hold it off.
    assert jammed["collisions"] > 50, jammed["collisions"]
    assert held["collisions"] < 15 and held["coverage"] >= jammed["coverage"] - 0.02, held
    assert held["redeployments"] < jammed["redeployments"]
