"""`LearnerEnv`: one explorer learns, the others fly the paper's rule (docs/envs.md).

A Gymnasium `Env` over one trial of `config` whose robot 1, the first to take off,
flies by the action the agent gives (the algorithm `stirling2010_learner`); every
other explorer and every beacon is the paper's. An episode is the whole trial: a
step is one control tick in which the learner flies as an explorer; while it does
not (before it takes off, while it is a beacon, after it landed) the trial runs on
inside the step, and the step's reward counts those ticks too. The observation is
`SearchEnv`'s 24 numbers, the reward the team's (floor newly seen less
`energy_weight` times the energy spent). It passes `gymnasium.utils.env_checker
.check_env` (tests/test_vec_env.py).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import gymnasium
import numpy as np

from beaconswarm import checks
from beaconswarm.api import TrialConfig
from beaconswarm.envs.search import ACTION_LIMIT_M, ENERGY_WEIGHT
from beaconswarm.envs.vec import END_REASONS, VecSearchEnv


class LearnerEnv(gymnasium.Env):
    """Robot 1 of one search as a single agent; one step is one control tick (0.1 s)."""

    metadata = {"render_modes": []}

    def __init__(self, config: TrialConfig | None = None, energy_weight: float = ENERGY_WEIGHT,
                 action_limit_m: float = ACTION_LIMIT_M) -> None:
        """The environment over `config` (default `env_config()`)."""
        self._vec = VecSearchEnv(1, config, energy_weight=energy_weight,
                                 action_limit_m=action_limit_m, learner=True)
        self.config = self._vec.config
        self.observation_space = self._vec.single_observation_space
        self.action_space = self._vec.single_action_space
        self._seed: int | None = None

    def reset(self, *, seed: int | None = None,
              options: Mapping[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """A new trial seeded `seed`, else the last one plus one (the first: the config's)."""
        if seed is not None:
            seed = checks.seed(seed, "seed")
        super().reset(seed=seed)
        if seed is not None:
            self._seed = seed
        else:
            self._seed = self.config.seed if self._seed is None else self._seed + 1
        obs = self._vec.reset_env(0, self._seed)
        return obs[0].copy(), {"seed": self._seed}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Hands robot 1 its translation vector T (m) and runs until it flies again."""
        if self._seed is None:
            raise RuntimeError("call reset() first")
        t = checks.actions(action, (2,), "action").reshape(1, 1, 2)
        obs, reward, _, _, info = self._vec.step(t)
        out: dict[str, Any] = {}
        done = bool(info["done"][0])
        if done:
            obs = info["final_obs"]
            reason = END_REASONS[int(info["end_reason"][0])]
            out = {"end_reason": reason, "coverage": float(info["coverage"][0]),
                   "episode_return": float(info["episode_return"][0])}
        capped = done and out.get("end_reason") == "time_cap"
        return obs[0, 0].copy(), float(reward[0, 0]), done and not capped, capped, out
