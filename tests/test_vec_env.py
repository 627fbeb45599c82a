"""`VecSearchEnv` (N searches stepped together) and `LearnerEnv` (Gymnasium, one learner
among the paper's explorers): the same observations as `SearchEnv`, auto-reset and
seeds, results independent of how many environments run together, Gymnasium's own
environment checker."""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest

pytest.importorskip("gymnasium", reason="the envs extra is part of the test extra")
from gymnasium.utils.env_checker import check_env  # noqa: E402

from beaconswarm.envs import LearnerEnv, SearchEnv, VecSearchEnv, env_config  # noqa: E402
from beaconswarm.errors import UserError  # noqa: E402

SHORT = env_config(seed=3, time_cap_s=60.0)


@pytest.mark.parametrize("seed", [3, 59])  # 59: a beacon detaches, flies on as no agent
def test_observations_and_agents_are_search_envs(seed):
    search, vec = SearchEnv(SHORT), VecSearchEnv(1, SHORT)
    obs, _ = search.reset(seed=seed)
    vec_obs, info = vec.reset(seed=seed)
    rng = np.random.default_rng(5)
    steps = 0
    while search.agents:
        live = {int(a[6:]) - 1 for a in search.agents}
        assert live == set(np.flatnonzero(info["active"][0])), steps
        for agent, o in obs.items():
            assert np.array_equal(o, vec_obs[0, int(agent[6:]) - 1]), (steps, agent)
        actions = rng.uniform(-3, 3, (1, vec.n_agents, 2)).astype(np.float32)
        obs, *_ = search.step({a: actions[0, int(a[6:]) - 1] for a in search.agents})
        vec_obs, _, _, _, info = vec.step(actions)
        steps += 1
    assert steps > 300 and info["done"][0], "both episodes end with their trial"


def test_environments_are_independent_and_reproducible():
    three, again, alone = (VecSearchEnv(n, SHORT, seed=10) for n in (3, 3, 1))
    for env in (three, again, alone):
        env.reset()
    rng = np.random.default_rng(1)
    while True:
        actions = three.random_actions(rng)
        a, b, c = three.step(actions), again.step(actions), alone.step(actions[:1])
        for x, y in zip(a[:4], b[:4], strict=True):
            assert np.array_equal(x, y)
        # Environment 0 of three is environment 0 alone: the same seed and actions...
        done = a[4]["done"][0]
        assert c[4]["done"][0] == done
        obs = "final_obs" if done else 0
        assert np.array_equal(a[4]["final_obs"][0] if done else a[0][0],
                              c[4]["final_obs"][0] if done else c[0][0]), obs
        if done:
            break
    # ...until its next episode: seeded 10 + 3 among three, 10 + 1 alone.
    assert (a[4]["seed"][0], c[4]["seed"][0]) == (13, 11)
    assert three.agent_steps == again.agent_steps > 700


def test_episodes_end_reset_and_account_their_return():
    env = VecSearchEnv(2, SHORT, seed=20)
    obs, info = env.reset()
    assert list(info["seed"]) == [20, 21]
    rng = np.random.default_rng(2)
    returns, ended = np.zeros(2), {}
    while len(ended) < 2:
        before = info["active"]
        obs, reward, term, trunc, info = env.step(env.random_actions(rng))
        rewarded = before | info["active"] | term | trunc
        for e in set(range(2)) - set(ended):
            returns[e] += reward[e][rewarded[e]][0]
            if info["done"][e]:
                ended[e] = (info["episode_return"][e], info["seed"][e], info["final_obs"][e],
                            obs[e].copy(), (term | trunc)[e] | ~before[e])
    for e, (ret, seed, final, first, flagged) in ended.items():
        assert returns[e] == pytest.approx(ret, rel=1e-4, abs=1e-2)
        assert seed == 20 + e + 2, "the next episode's seed: the last plus n_envs"
        assert not np.array_equal(final, first), "the ended episode's last, the next's first"
        assert flagged.all(), "every agent active at the end terminated or was truncated"


def test_a_learner_env_has_one_agent_and_passes_gymnasiums_checker():
    env = LearnerEnv(SHORT)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # its advice on action scales and render modes
        check_env(env, skip_render_check=True)
    obs, info = env.reset(seed=7)
    assert env.observation_space.contains(obs) and info["seed"] == 7
    steps, total = 0, 0.0
    terminated = truncated = False
    while not (terminated or truncated):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        total += reward
        steps += 1
    assert info["episode_return"] == pytest.approx(total, rel=1e-4, abs=1e-2)
    assert truncated == (info["end_reason"] == "time_cap")
    assert VecSearchEnv(1, SHORT, learner=True).n_agents == 1


def test_bad_settings_are_refused_naming_them():
    with pytest.raises(UserError, match="n_envs"):
        VecSearchEnv(0)
    with pytest.raises(UserError, match="energy_weight"):
        VecSearchEnv(1, energy_weight=float("nan"))
    env = VecSearchEnv(2, SHORT)
    env.reset()
    with pytest.raises(ValueError, match=r"expected \(2, 6, 2\)"):
        env.step(np.zeros((2, 5, 2)))
    robots = dataclasses.replace(SHORT, robots=2)
    assert VecSearchEnv(1, robots).n_agents == 2


def sb3_adapter():
    """docs/examples/sb3_vec_env.py as a module (it lives in docs/, not in the package)."""
    import importlib.util
    import sys

    from conftest import ROOT

    path = ROOT / "docs" / "examples" / "sb3_vec_env.py"
    spec = importlib.util.spec_from_file_location("sb3_vec_env", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules["sb3_vec_env"] = module
    spec.loader.exec_module(module)
    return module


def test_the_sb3_adapter_ends_each_flight_once_with_its_last_observation():
    env = sb3_adapter().SearchVecEnv(2, config=SHORT, seed=30)
    agents = env.venv.n_agents
    assert env.num_envs == 2 * agents
    obs = env.reset()
    assert obs.shape == (env.num_envs, 24) and obs.dtype == np.float32
    rng = np.random.default_rng(4)
    flew, ended = np.zeros(env.num_envs, bool), np.zeros(env.num_envs, int)
    over, capped = np.zeros(2, bool), 0
    while not over.all():
        obs, rewards, dones, infos = env.step(rng.uniform(-3, 3, (env.num_envs, 2)))
        assert rewards.shape == dones.shape == (env.num_envs,) and rewards.dtype == np.float32
        active = env.last_info["active"].reshape(-1)
        assert not obs[~active].any(), "an idle slot's observation is zeros"
        for k in np.flatnonzero(~np.repeat(over, agents)):
            flew[k] |= active[k] or dones[k]
            if dones[k]:
                ended[k] += 1
                last = infos[k]["terminal_observation"]
                assert last.shape == (24,) and last.any() and not np.array_equal(last, obs[k])
                capped += infos[k]["TimeLimit.truncated"]
            else:
                assert not infos[k] and (rewards[k] == 0.0 or active[k])
        over |= env.last_info["done"]
    # Every robot that flew as an agent ended its flight once (an agent is never revived),
    # those still flying at the time cap truncated.
    assert (ended == flew).all() and flew.sum() >= 4, (ended, flew)
    assert 0 < capped < flew.sum()
