"""`VecSearchEnv` as a Stable-Baselines3 `VecEnv` (docs/envs.md, "Plugging into a trainer").

Every (environment, agent) slot of a `VecSearchEnv` becomes one of SB3's environments:
`n_envs x agents` of them, sharing one policy (parameter sharing, as for any
multi-agent environment in SB3). A slot whose robot is not flying as an explorer (not
launched yet, a beacon, landed) is *idle*: its action is ignored, its observation is
zeros and its reward 0. A slot's episode is its robot's flight as an agent: it is
done when the robot stops being one (`info["terminal_observation"]` holds its last
observation, as SB3 expects), or when its search reaches the time cap
(`info["TimeLimit.truncated"]`); the next search's robot in that slot starts the next.

    from stable_baselines3 import PPO
    from sb3_vec_env import SearchVecEnv
    model = PPO("MlpPolicy", SearchVecEnv(16)).learn(100_000)

beaconswarm does not depend on SB3: without it, the class below derives from a
stand-in with the same constructor, so that the adapter itself can be run and
tested (tests/test_vec_env.py). It follows SB3's documented `VecEnv` interface
(stable_baselines3.common.vec_env); it has not been run against SB3 itself here.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from beaconswarm.envs import VecSearchEnv

try:
    from stable_baselines3.common.vec_env import VecEnv
except ImportError:  # SB3 absent: a stand-in with its constructor, for running the adapter

    class VecEnv:  # type: ignore[no-redef]
        """What SB3's VecEnv constructor keeps."""

        def __init__(self, num_envs: int, observation_space: spaces.Space,
                     action_space: spaces.Space) -> None:
            self.num_envs = num_envs
            self.observation_space = observation_space
            self.action_space = action_space

        def step(self, actions: np.ndarray) -> tuple:
            """step_async, then step_wait, as SB3's VecEnv.step does."""
            self.step_async(actions)
            return self.step_wait()


class SearchVecEnv(VecEnv):
    """`VecSearchEnv(n_envs, ...)`'s slots as SB3 environments (keyword arguments go to it)."""

    def __init__(self, n_envs: int, **kwargs: Any) -> None:
        self.venv = VecSearchEnv(n_envs, **kwargs)
        e, a = self.venv.num_envs, self.venv.n_agents
        super().__init__(e * a, self.venv.single_observation_space,
                         self.venv.single_action_space)
        self._shape = (e, a)
        self._actions = np.zeros((e, a, 2))
        self._active = np.zeros((e, a), bool)
        self.last_info: dict[str, np.ndarray] = {}  # the last step's VecSearchEnv info

    def reset(self) -> np.ndarray:
        """Every search anew: the slots' observations (n_envs x agents, 24)."""
        obs, info = self.venv.reset()
        self._active = info["active"]
        return self._flat(obs * self._active[..., None])

    def step_async(self, actions: np.ndarray) -> None:
        """Keeps the slots' actions (n_envs x agents, 2) for step_wait."""
        self._actions = np.asarray(actions, float).reshape(*self._shape, 2)

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        """One control tick of every search: observations, rewards, dones, infos per slot."""
        before = self._active
        obs, reward, terminated, truncated, info = self.venv.step(self._actions)
        self.last_info = info
        self._active = info["active"]
        ended = before & (terminated | truncated | ~self._active)  # the slot's flight is over
        dones = self._flat(ended)
        # A slot rewarded this tick: flying before or after it (as VecSearchEnv rewards it).
        rewards = self._flat(np.where(before | self._active, reward, 0.0)).astype(np.float32)
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        last = np.where(info["done"][:, None, None], info["final_obs"], obs)
        for k in np.flatnonzero(dones):
            e, a = divmod(int(k), self._shape[1])
            infos[k]["terminal_observation"] = last[e, a].copy()
            infos[k]["TimeLimit.truncated"] = bool(truncated[e, a] and not terminated[e, a])
        return self._flat(obs * self._active[..., None]), rewards, dones, infos

    def _flat(self, x: np.ndarray) -> np.ndarray:
        """(n_envs, agents, ...) as (n_envs x agents, ...)."""
        return np.ascontiguousarray(x).reshape(self.num_envs, *x.shape[2:])

    def close(self) -> None:
        """Nothing to release: the searches live in this process."""

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        """The searches' attribute (one value, the same for every slot)."""
        return [getattr(self.venv, attr_name)] * len(self._indices(indices))

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        """Sets the attribute on the searches (all slots share them)."""
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name: str, *args: Any, indices: Any = None,
                   **kwargs: Any) -> list[Any]:
        """Calls the searches' method once per slot asked for."""
        return [getattr(self.venv, method_name)(*args, **kwargs)
                for _ in self._indices(indices)]

    def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> list[bool]:
        """No slot is a wrapped Gymnasium environment."""
        return [False] * len(self._indices(indices))

    def _indices(self, indices: Any) -> list[int]:
        """SB3's indices argument as a list."""
        if indices is None:
            return list(range(self.num_envs))
        return [indices] if isinstance(indices, int) else list(indices)
