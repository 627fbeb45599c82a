"""Faults from the command line and from Python: failure rates through `--set`, the
measures in `run --json` and the printed table, a robot killed from a stepped Sim,
and bad fault values refused clearly."""

from __future__ import annotations

import json

import pytest

import beaconswarm as bs
from beaconswarm.sim import LIFE_STATES

RUN = ("run", "corridor", "--complexity", "high", "--seed", "3")


def test_a_failure_rate_makes_beacons_fail_and_run_reports_it(cli):
    out = cli(*RUN, "--set", "model.faults.beacon_per_h=20", "--json", check=True)
    f = json.loads(out.stdout)["faults"]
    assert f["beacon_failures"] > 0
    assert len(f["failed"]) == f["beacon_failures"] + f["explorer_failures"]
    assert all(x["role"] == "beacon" for x in f["failed"])
    assert f["detections"] >= 1 and f["false_detections"] == 0
    assert len(f["repair_times_s"]) == f["repairs"]
    table = cli(*RUN, "--set", "model.faults.beacon_per_h=20", check=True).stdout
    assert f"failures: {f['beacon_failures']} beacons and 0 explorers failed" in table
    clean = cli(*RUN, check=True).stdout
    assert "failures:" not in clean, "no failures row without faults"


@pytest.mark.parametrize("setting, message", [
    ("model.radio.packet_loss=1.5", "model.radio.packet_loss"),
    ("model.faults.beacon_per_h=-1", "model.faults.beacon_per_h"),
    ("model.faults.rate=1", "no parameter model.faults.rate"),
])
def test_bad_fault_values_are_refused_with_status_2(cli, setting, message):
    out = cli(*RUN, "--set", setting)
    assert out.returncode == 2
    assert message in out.stderr and "Traceback" not in out.stderr


def test_a_beacon_killed_from_python_falls_silent_and_is_counted():
    cfg = bs.TrialConfig.generated("corridor", 5, robots=10, ilp_s=5.0, time_cap_s=600.0,
                                   corridor_cells=30)
    sim = bs.Sim(cfg)
    beacon = LIFE_STATES.index("beacon")
    while True:
        sim.step(10)
        s = sim.state()
        victims = [i for i in range(1, sim.robots) if s.life[i] == beacon]
        if len(victims) >= 3:
            break
    victim = victims[1]
    sim.fail(victim)
    s = sim.state()
    assert LIFE_STATES[s.life[victim]] == "failed"
    assert s.pos[victim][2] < 0.3, "on the floor (a beacon hangs at 2.7 m)"
    with pytest.raises(ValueError, match="cannot fail"):
        sim.fail(0)
    sim.step(10**9)
    f = sim.result_dict()["faults"]
    assert f["beacon_failures"] == 1 and f["failed"][0]["id"] == victim
