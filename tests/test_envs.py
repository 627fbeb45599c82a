"""`beaconswarm.envs.SearchEnv`: PettingZoo's own API test, a random policy's whole
episode, and the agents' life (an explorer that attaches or lands terminates)."""

from __future__ import annotations

import subprocess
import sys
import warnings

import numpy as np
import pytest

pytest.importorskip("pettingzoo", reason="the envs extra is part of the test extra")
from pettingzoo.test import parallel_api_test  # noqa: E402

from beaconswarm.envs import OBS_FIELDS, SearchEnv, env_config  # noqa: E402
from beaconswarm.sim import LIFE_STATES  # noqa: E402
from conftest import ROOT  # noqa: E402


def test_pettingzoos_parallel_api_test_passes():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        parallel_api_test(SearchEnv(env_config(seed=2)), num_cycles=1000)
    assert not [str(w.message) for w in caught if "agent" in str(w.message).lower()]


def run_episode(env: SearchEnv, policy, seed: int) -> tuple[float, int, set[str]]:
    """Runs one episode; its return (summed over agents), steps and agents seen."""
    obs, _ = env.reset(seed=seed)
    total, steps, seen, done = 0.0, 0, set(env.agents), set()
    while env.agents:
        for a, o in obs.items():
            assert env.observation_space(a).contains(o), (a, o)
        obs, rew, term, trunc, _ = env.step({a: policy(env, a) for a in env.agents})
        assert not done & set(env.agents), "a finished agent came back"
        done |= {a for a in term if term[a] or trunc[a]}
        seen |= set(env.agents)
        total += sum(rew.values())
        steps += 1
    return total, steps, seen


def random_policy(env: SearchEnv, agent: str) -> np.ndarray:
    """A uniformly random translation vector."""
    return env.action_space(agent).sample()


def test_a_random_policy_runs_a_whole_episode():
    env = SearchEnv(env_config(seed=3))
    env.action_space("robot_1").seed(3)
    total, steps, seen = run_episode(env, random_policy, seed=3)
    assert steps > 10 and np.isfinite(total)
    assert seen == set(env.possible_agents), "every robot flew as an agent"
    assert env.sim.done, "an episode ends with its trial"
    assert env.sim.result().end_reason == env.sim.end_reason


def test_an_explorer_that_stops_attaches_and_terminates():
    env = SearchEnv(env_config(seed=4))
    obs, _ = env.reset(seed=4)
    agent = env.agents[0]
    i = int(agent.split("_")[1])
    for _ in range(400):
        beacon = obs[agent][OBS_FIELDS.index("beacon_x"):OBS_FIELDS.index("beacon_y") + 1]
        # Away from the guide until beyond half an interspace, then T = 0: attach.
        t = -beacon if np.linalg.norm(beacon) < 2.0 else np.zeros(2)
        others = {a: np.zeros(2) for a in env.agents if a != agent}
        obs, rew, term, trunc, _ = env.step({agent: t.astype(np.float32), **others})
        if term.get(agent):
            break
    assert term[agent] and agent not in env.agents
    assert LIFE_STATES[env.sim.state().life[i]] in ("attaching", "beacon")


def test_rewards_are_the_floor_seen_minus_weighted_energy():
    env = SearchEnv(env_config(seed=5), energy_weight=0.0)
    env.reset(seed=5)
    seen0 = env.sim.state().coverage * env.sim.state().floor_m2
    gained = 0.0
    while env.agents:
        _, rew, *_ = env.step({a: np.zeros(2, np.float32) for a in env.agents})
        gained += next(iter(rew.values()), 0.0)
    s = env.sim.state()
    assert gained == pytest.approx(s.coverage * s.floor_m2 - seen0, abs=1e-6)
    assert gained > 0


def test_the_example_prints_the_episodes_return():
    proc = subprocess.run([sys.executable, str(ROOT / "docs/examples/random_policy.py")],
                          capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    assert "return" in proc.stdout


DIRS = np.array([(0.0, -1.0), (1.0, 0.0), (0.0, 1.0), (-1.0, 0.0)])  # N E S W, y south
FIELD = {f: k for k, f in enumerate(OBS_FIELDS)}


def lattice_policy(obs: np.ndarray) -> np.ndarray:
    """The paper's L = N + D (no collision avoidance), from the observation alone."""
    if obs[FIELD["beacon_heard"]] == 0:
        return np.array([0.5, 0.0])
    n = obs[[FIELD["beacon_x"], FIELD["beacon_y"]]]
    d = DIRS[int(np.argmax(obs[FIELD["beacon_dir_n"]:FIELD["beacon_dir_w"] + 1]))]
    return n + 3.0 * d


def test_a_lattice_policy_from_observations_alone_builds_a_network():
    env = SearchEnv(env_config(seed=3))
    obs, _ = env.reset(seed=3)
    finished = {}
    while env.agents:
        obs, _, term, trunc, _ = env.step({a: lattice_policy(obs[a]) for a in env.agents})
        finished.update({a: LIFE_STATES[env.sim.state().life[int(a[6:])]]
                         for a in term if term[a]})
    s = env.sim.state()
    assert set(finished) == set(env.possible_agents)
    assert list(finished.values()).count("beacon") + list(finished.values()).count(
        "attaching") >= 4, finished
    assert s.coverage > 0.35  # a random policy's episode covers about a quarter
