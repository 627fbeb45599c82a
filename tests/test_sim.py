"""`beaconswarm.Sim`: a trial stepped from Python equals its run, bit for bit; its
state and observations; explorers steered from Python (stirling2010_external)."""

from __future__ import annotations

import numpy as np
import pytest

import beaconswarm as bs
from beaconswarm import core
from beaconswarm.errors import UserError
from beaconswarm.sim import LIFE_STATES


def small(kind: str, seed: int, **fields) -> bs.TrialConfig:
    """A small generated building of `kind`: a trial of a second or less."""
    size = {"corridor": {"corridor_cells": 24}, "open": {"open_width": 5, "open_height": 5},
            "mixed": {"corridor_cells": 16, "rooms": 1, "room_side": 3}}[kind]
    return bs.TrialConfig.generated(kind, seed, robots=6, ilp_s=5.0, time_cap_s=400.0,
                                    **size, **fields)


@pytest.mark.parametrize("kind", ["corridor", "open", "mixed"])
@pytest.mark.parametrize("seed", [1, 2])
def test_stepping_to_the_end_equals_run_trial(kind, seed):
    cfg = small(kind, seed, replay_hz=1.0 if seed == 2 else 0.0)
    sim = bs.Sim(cfg)
    ticks = 0
    while not sim.done:
        ticks += sim.step(7)
        sim.state()
        for i in range(sim.robots):
            sim.observations(i)
    assert sim.result_dict() == core.run_trial(cfg.to_dict())  # the whole result
    assert sim.result() == cfg.run()
    assert ticks == sim.result().ticks and sim.time == sim.result().sim_time_s


def test_a_dict_config_steps_too_and_steps_stop_at_the_end():
    cfg = small("corridor", 3).to_dict()
    sim = bs.Sim(cfg)
    assert sim.step(0) == 0 and sim.time == 0.0 and not sim.done and sim.end_reason is None
    ran = sim.step(10**9)
    assert sim.done and sim.step(5) == 0
    assert sim.end_reason == sim.result().end_reason
    assert ran == sim.result().ticks


def test_state_holds_every_robot():
    sim = bs.Sim(small("open", 4))
    sim.step(100)
    s = sim.state()
    r = sim.robots
    assert r == 7 and s.pos.shape == (r, 3) and s.vel.shape == (r, 3)
    assert s.life.shape == (r,) and LIFE_STATES[s.life[0]] == "beacon" and s.fwd[0] == 1
    assert s.target.shape == (r, 2) and s.flown_s.shape == (r,)
    assert s.t == pytest.approx(10.0) and s.ticks == 100
    assert s.energy_j.flight > 0 and 0 < s.coverage <= 1 and s.floor_m2 > 0
    flying = [LIFE_STATES[x] for x in s.life].count("flying")
    assert flying >= 1


def first_explorer(sim: bs.Sim) -> int:
    """Steps until some robot's explorer controller has run; returns the robot."""
    for _ in range(300):
        sim.step()
        for i in range(1, sim.robots):
            o = sim.observations(i)
            if o is not None and o.role == "explorer":
                return i
    raise AssertionError("no explorer flew")


def test_observations_are_what_the_controller_received():
    sim = bs.Sim(small("mixed", 5))
    i = first_explorer(sim)
    o, s = sim.observations(i), sim.state()
    assert o.source == i and o.tick == s.ticks - 1 and o.dt == pytest.approx(0.1)
    assert o.ir.shape == (8,) and np.all((o.ir > 0) & (o.ir <= 3.5))
    assert o.flown_s == pytest.approx(s.flown_s[i])
    k = len(o.heard_source)
    assert o.heard_rel.shape == (k, 2) and o.heard_dz.shape == (k,) and o.heard_msg.shape == (k,)
    assert i not in o.heard_source
    base = list(o.heard_source).index(0)
    assert o.heard_msg["beacon"][base] and o.heard_msg["fwd"][base] == 1
    truth = s.pos[0, :2] - s.pos[i, :2]
    assert np.linalg.norm(o.heard_rel[base] - truth) < 1.0  # a noisy sensor's view
    assert sim.observations(0).role == "beacon"
    waiting = [j for j in range(sim.robots) if LIFE_STATES[s.life[j]] == "waiting"]
    assert waiting and sim.observations(waiting[0]) is None


def test_bad_input_is_refused_clearly():
    with pytest.raises(UserError, match="robots"):
        bs.Sim({"map": small("corridor", 1).map, "robots": 0})
    with pytest.raises(UserError, match="algorithm: expected one of .*stirling2010"):
        bs.Sim(small("corridor", 1, algorithm="nope"))
    sim = bs.Sim(small("corridor", 1))
    with pytest.raises(ValueError, match="not over"):
        sim.result()
    with pytest.raises(ValueError, match="robot 99"):
        sim.observations(99)
    with pytest.raises(ValueError, match="takes no actions"):
        sim.set_actions({1: (1.0, 0.0)})
    with pytest.raises(ValueError, match="ticks"):
        sim.step(-1)


def corridor_east() -> str:
    """A straight corridor of 20 cells east of the base."""
    wall = "#" * 22
    return f"{wall}\n#B{'.' * 19}#\n{wall}\n"


def test_python_steers_an_external_explorer_and_it_attaches_when_it_stops():
    sim = bs.Sim(bs.TrialConfig(map=corridor_east(), robots=3, seed=8,
                                algorithm="stirling2010_external"))
    i = first_explorer(sim)
    x0 = sim.state().pos[i, 0]
    sim.set_actions({i: (1.0, 0.0)})
    while sim.state().pos[i, 0] < x0 + 2.5 and sim.time < 60:
        sim.step()
    s = sim.state()
    assert LIFE_STATES[s.life[i]] == "flying" and s.target[i, 0] == 1.0
    sim.set_actions({i: np.zeros(2)})
    sim.step(2)
    assert LIFE_STATES[sim.state().life[i]] in ("attaching", "beacon")
    with pytest.raises(ValueError, match="finite"):
        sim.set_actions({i: (np.nan, 0.0)})


def test_bench_reports_the_cost_of_a_python_controlled_step():
    from beaconswarm import bench

    c = bench.bench_python_control(bench.QUICK)
    assert c["robots"] == 20 and c["ticks"] == bench.QUICK.control_ticks
    assert c["rust_us_per_tick"] > 0 and c["python_us_per_tick"] > 0
    assert c["python_vs_rust"] == pytest.approx(c["python_us_per_tick"] / c["rust_us_per_tick"])
    assert c["env_us_per_step"] > 0  # the envs extra is part of the test extra
    assert "Python-controlled" in bench._control_line(c)
