"""`VecSearchEnv`: N searches stepped in one Rust call on all cores (docs/envs.md).

Each environment is one trial of `config` whose explorers are agents (robots 1..R,
the beacons the paper's, as in `SearchEnv`); observations, rewards and flags come
as arrays `[n_envs, agents, ...]`, an agent's slot active while its robot is a
flying explorer. An environment whose episode ends starts the next at once
(auto-reset), its seed the last plus `n_envs`; `info["final_obs"]` keeps the
ended episode's last observations. `LearnerEnv` (learner.py) is one environment
with one agent, a Gymnasium `Env`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np
from gymnasium import spaces

from beaconswarm import _core, checks, core
from beaconswarm.api import TrialConfig
from beaconswarm.envs.search import ACTION_LIMIT_M, ENERGY_WEIGHT, OBS_FIELDS, env_config
from beaconswarm.errors import UserError

END_REASONS = ("complete", "finished", "exhausted", "time_cap")  # info["end_reason"] codes


@dataclass(frozen=True)
class Step:
    """One step of every environment (E environments, A agents, F = 24 numbers)."""

    obs: np.ndarray  # (E, A, F) float32
    reward: np.ndarray  # (E, A) float32: the team's, to agents active before or after
    terminated: np.ndarray  # (E, A) bool: its robot stopped flying as an explorer, or the
    #                         episode ended otherwise than at the time cap
    truncated: np.ndarray  # (E, A) bool: the episode reached its time cap
    info: dict[str, np.ndarray]  # active, done, final_obs, episode_*, end_reason, seed


def _arrays(raw: tuple[bytes, ...], e: int, a: int) -> Step:
    """A step from the core's bytes."""
    f = len(OBS_FIELDS)
    obs, reward, term, trunc, active, done, final, ret, steps, reason, cov, seed = raw
    u8 = lambda b: np.frombuffer(b, np.uint8).astype(bool)  # noqa: E731
    info = {"active": u8(active).reshape(e, a), "done": u8(done),
            "final_obs": np.frombuffer(final, "<f4").reshape(e, a, f),
            "episode_return": np.frombuffer(ret, "<f8"),
            "episode_steps": np.frombuffer(steps, "<u8"),
            "end_reason": np.frombuffer(reason, np.uint8),
            "coverage": np.frombuffer(cov, "<f8"), "seed": np.frombuffer(seed, "<u8")}
    return Step(obs=np.frombuffer(obs, "<f4").reshape(e, a, f),
                reward=np.frombuffer(reward, "<f4").reshape(e, a),
                terminated=u8(term).reshape(e, a), truncated=u8(trunc).reshape(e, a), info=info)


class VecSearchEnv:
    """`n_envs` searches of `config` (default `env_config()`), stepped together.

    `learner=True`: robot 1 is the only agent, the other explorers fly the paper's rule
    (algorithm `stirling2010_learner`); otherwise every explorer is an agent
    (`stirling2010_external`). Seeds: environment e's first episode is `seed + e`
    (`seed` defaults to the config's).
    """

    def __init__(self, n_envs: int, config: TrialConfig | None = None, seed: int | None = None,
                 energy_weight: float = ENERGY_WEIGHT, action_limit_m: float = ACTION_LIMIT_M,
                 learner: bool = False) -> None:
        """The environments, each at the start of its first episode (call `reset`)."""
        self.config = checks.trial_config(config) if config is not None else env_config()
        self.num_envs = checks.whole(n_envs, "n_envs")
        self.energy_weight = checks.number(energy_weight, "energy_weight", low_ok=True)
        self.action_limit_m = checks.number(action_limit_m, "action_limit_m")
        self.seed = checks.seed(self.config.seed if seed is None else seed, "seed")
        base = dataclasses.replace(self.config, algorithm="stirling2010_external")
        self._core = core._call(_core.VecEnv, core._trial_json(base.to_dict()), self.num_envs,
                                self.seed, bool(learner), self.energy_weight,
                                self.action_limit_m)
        self.n_agents = int(self._core.agents)
        low, high = self._core.bounds
        self.single_observation_space = spaces.Box(np.array(low, np.float32),
                                                   np.array(high, np.float32))
        limit = self.action_limit_m
        self.single_action_space = spaces.Box(-limit, limit, (2,), np.float32)
        self.agent_steps = 0  # actions taken by active agents so far (what `bench` counts)
        self._active = np.zeros((self.num_envs, self.n_agents), bool)

    def reset(self, seed: int | None = None, seeds: Any = None
              ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """Every environment anew, environment e seeded `seed + e`, or `seeds[e]` (the
        same seed in every environment compares policies on the same noise); observations
        (E, A, F) and `info["active"]` (E, A)."""
        if seeds is not None:
            given = self._seeds(seeds)
            raw = None
            for e, s in enumerate(given):
                raw = core._call(self._core.reset, e, s)
            step = _arrays(raw, self.num_envs, self.n_agents)
        else:
            if seed is not None:
                self.seed = checks.seed(seed, "seed")
            step = _arrays(core._call(self._core.reset, None, self.seed), self.num_envs,
                           self.n_agents)
        self._active = step.info["active"]
        return step.obs, step.info

    def _seeds(self, seeds: Any) -> list[int]:
        """One checked seed per environment (a list or an array of integers)."""
        if isinstance(seeds, (str, bytes)) or np.ndim(seeds) != 1:
            raise checks.FieldError("seeds", f"expected a list of {self.num_envs} seeds, got "
                                    f"{checks.short(seeds)}")
        given = [checks.seed(s, f"seeds[{e}]") for e, s in enumerate(seeds)]
        if len(given) != self.num_envs:
            raise UserError(f"seeds: {len(given)} for {self.num_envs} environments")
        return given

    def reset_env(self, e: int, seed: int) -> np.ndarray:
        """Environment `e` anew with `seed`; its observations (A, F)."""
        e = checks.whole(e, "e", low=0)
        if e >= self.num_envs:
            raise checks.FieldError("e", f"expected an environment from 0 to "
                                    f"{self.num_envs - 1}, got {e}")
        step = _arrays(core._call(self._core.reset, e, checks.seed(seed, "seed")),
                       self.num_envs, self.n_agents)
        self._active = step.info["active"]
        return step.obs[e]

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                 np.ndarray, dict[str, np.ndarray]]:
        """Hands every active agent its action (E, A, 2: T_x, T_y in m, clipped to the action
        limit) and steps every environment one control tick, in parallel."""
        actions = checks.actions(actions, (self.num_envs, self.n_agents, 2), "actions")
        step = _arrays(core._call(self._core.step, np.ascontiguousarray(actions).tobytes()),
                       self.num_envs, self.n_agents)
        self.agent_steps += int(self._active.sum())
        self._active = step.info["active"]
        return step.obs, step.reward, step.terminated, step.truncated, step.info

    def random_actions(self, rng: np.random.Generator) -> np.ndarray:
        """Uniformly random actions for every agent of every environment."""
        limit = self.action_limit_m
        return rng.uniform(-limit, limit, (self.num_envs, self.n_agents, 2))
