"""The `bench` command: runs its fixed workloads and reports the figures performance.md names."""

from __future__ import annotations

import json

import pytest

from beaconswarm import bench, core
from conftest import run_cli


@pytest.fixture(scope="module")
def quick_json():
    """`beaconswarm bench --quick --json`, run once for the module."""
    proc = run_cli("bench", "--quick", "--json", check=True)
    return json.loads(proc.stdout)


def test_bench_json_has_the_required_fields(quick_json):
    for key in ("robot_seconds_per_s_per_core", "robot_steps_per_s_per_core", "trials_per_s",
                "scaling", "all_flying", "peak_rss_mb"):
        assert key in quick_json, key
    assert set(quick_json["trials_per_s"]) == {"corridor", "open", "mixed"}
    assert quick_json["quick"] is True


def test_bench_figures_are_positive(quick_json):
    assert quick_json["robot_seconds_per_s_per_core"] > 0
    assert quick_json["robot_steps_per_s_per_core"] > 0
    assert quick_json["peak_rss_mb"] > 0
    assert all(v > 0 for v in quick_json["trials_per_s"].values())
    assert [s["robots"] for s in quick_json["scaling"]] == [20, 200]
    assert all(s["ns_per_robot_step"] > 0 for s in quick_json["scaling"])
    assert [a["robots"] for a in quick_json["all_flying"]] == [20, 200]
    assert all(a["robot_seconds_per_s"] > 0 for a in quick_json["all_flying"])


def test_a_robot_second_is_ten_robot_steps(quick_json):
    ratio = quick_json["robot_steps_per_s_per_core"] / quick_json["robot_seconds_per_s_per_core"]
    assert ratio == pytest.approx(10.0)


def test_bench_prints_a_readable_report(cli):
    proc = cli("bench", "--quick", check=True)
    assert "robot-steps/s" in proc.stdout
    assert "ns" in proc.stdout and "peak RSS" in proc.stdout


def test_all_flying_keeps_every_robot_airborne_until_the_cap():
    config = bench.flying_config(bench.open_room_map(20), 30, 5.0, seed=2)
    r = core.run_trial(config)
    assert r["end_reason"] == "time_cap"
    assert r["beacons_final"] == 1 and r["landed"] == 0
    assert r["robot_steps"] == r["ticks"] * 31


def test_the_fair_workload_sees_robots_with_a_ring_of_24_rays(quick_json):
    for row in quick_json["all_flying"]:
        assert row["fair_robot_seconds_per_s"] > 0
        assert row["fair_over_plain"] == pytest.approx(
            row["fair_robot_seconds_per_s"] / row["robot_seconds_per_s"])
    big = quick_json["fair_big_swarm"]
    assert big["robots"] == 200 and big["fair_ns_per_robot_step"] > 0
    # The fair rays are what the model simulates: a robot-seeing ring changes a search.
    config = bench.flying_config(bench.open_room_map(20), 30, 30.0, 2, bench.FAIR_SENSING)
    assert config["model"]["sensing"] == {"sees_robots": True, "rays_per_sensor": 3}
    text = core.generate_map("mixed", 3)
    searches = [core.run_trial({"map": text, "robots": 20, "ilp_s": 6.0, "seed": 3, "model": {
        "sensing": {"sees_robots": True, "rays_per_sensor": per}}}) for per in (1, 3)]
    assert searches[0]["coverage"] != searches[1]["coverage"]


def test_the_all_flying_room_is_60_m_square():
    lines = bench.open_room_map(20).splitlines()
    assert len(lines) == 22 and all(len(line) == 22 for line in lines)
    assert sum(line.count(".") + line.count("B") for line in lines) == 400
    assert core.parse_map(bench.open_room_map(20))


def test_swarm_buildings_grow_with_the_swarm():
    small, big = bench.swarm_map(20), bench.swarm_map(200)
    assert big.count(".") > 5 * small.count(".")


def test_bench_times_the_python_pair_and_the_batched_environment(quick_json):
    pair = quick_json["python_pair"]
    assert pair["ticks"] == bench.QUICK.control_ticks
    assert all(pair[f"{k}_us_per_tick"] > 0 for k in ("rust", "batched", "python"))
    vec = quick_json["vec_env"]
    assert (vec["n_envs"], vec["agents"], vec["steps"]) == (64, 6, bench.QUICK.vec_steps)
    assert vec["agent_steps_per_s"] > 0 and vec["search_env_agent_steps_per_s"] > 0
    assert vec["slot_steps_per_s"] >= vec["agent_steps_per_s"]
