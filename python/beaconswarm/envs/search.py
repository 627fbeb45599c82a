"""`SearchEnv`: the paper's search as a PettingZoo `ParallelEnv` (docs/envs.md).

The agents are the explorers: robot i is agent `robot_i` from its first control
step as a flying explorer until it attaches or lands (then it terminates, for
good). Its beacons are the paper's (`stirling2010_external`). Each step hands
every live agent's translation vector T (m) to the core and runs one control
tick (0.1 s). Observations are the agent's own sensors: its 8 infrared
readings, its battery gauge, the nearest beacon it hears (relative position,
height difference, message) and the nearest explorer it hears. The reward,
shared by every live agent, is the floor newly seen (m^2) minus
`energy_weight` times the swarm's energy spent (J) in the step.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from beaconswarm import checks
from beaconswarm.api import TrialConfig
from beaconswarm.params import by_key
from beaconswarm.sim import EXTERNAL, FLYING, Sim, SimState

# The observation vector, in order (docs/envs.md): name and what bounds it.
OBS_FIELDS = (
    *(f"ir_{d}" for d in ("n", "ne", "e", "se", "s", "sw", "w", "nw")),  # m, [0, ir range]
    "battery",  # share of the endurance flown, [0, 1]
    "beacon_heard",  # 1 if some beacon is heard, else 0 (and the beacon fields 0)
    "beacon_x", "beacon_y",  # m, the nearest beacon's relative position
    "beacon_dz",  # m, its height above the agent
    "beacon_redeploying",  # 0 or 1
    "beacon_dir_n", "beacon_dir_e", "beacon_dir_s", "beacon_dir_w",  # its desired direction
    "beacon_fwd", "beacon_rev", "beacon_room_rev",  # hop-counts over their maxima, [0, 1]
    "explorer_heard",  # 1 if some other explorer is heard
    "explorer_x", "explorer_y",  # m, the nearest one's relative position
)
ENERGY_WEIGHT = 0.01  # m^2 of floor per J (docs/envs.md: why)
ACTION_LIMIT_M = 3.0  # |T_x|, |T_y| at most one beacon interspace (m)


def _model(config: TrialConfig, key: str) -> float:
    """A model parameter's value in `config` (`section.name`), its default if not set."""
    section, name = key.split(".")
    given = config.model.get(section, {})
    return float(given[name]) if name in given else float(by_key()[f"model.{key}"].default)


def env_config(**fields: Any) -> TrialConfig:
    """A small corridor building for the environment: seconds per episode."""
    defaults: dict[str, Any] = {"corridor_cells": 20, "robots": 6, "time_cap_s": 300.0}
    return TrialConfig.generated("corridor", fields.pop("seed", 1), **{**defaults, **fields})


def _nearest(heard: list[Any], beacon: bool) -> Any | None:
    """The nearest heard robot that is (or is not) a beacon."""
    best, best_r = None, np.inf
    for h in heard:
        if h[4][0] == beacon:
            r = h[1] * h[1] + h[2] * h[2]
            if r < best_r:
                best, best_r = h, r
    return best


class SearchEnv(ParallelEnv):
    """The explorers of one trial as agents; one step is one control tick (0.1 s)."""

    metadata = {"name": "beaconswarm_search_v0", "render_modes": []}

    def __init__(self, config: TrialConfig | None = None, energy_weight: float = ENERGY_WEIGHT,
                 action_limit_m: float = ACTION_LIMIT_M) -> None:
        """An environment over `config` (its algorithm becomes stirling2010_external)."""
        base = checks.trial_config(config) if config is not None else env_config()
        self.config = dataclasses.replace(base, algorithm=EXTERNAL)
        self.energy_weight = checks.number(energy_weight, "energy_weight", low_ok=True)
        action_limit_m = checks.number(action_limit_m, "action_limit_m")
        self.possible_agents = [f"robot_{i}" for i in range(1, self.config.robots + 1)]
        self.agents: list[str] = []
        self._ir = _model(self.config, "sensing.ir_range_m")
        self._radio = _model(self.config, "radio.range_m")
        self._height = _model(self.config, "building.ceiling_m")
        self._endurance = _model(self.config, "energy.endurance_s")
        self._obs_space = self._observation_box()
        self._act_space = spaces.Box(-action_limit_m, action_limit_m, (2,), np.float32)
        self._seed = self.config.seed
        self._sim: Sim | None = None
        self._seen: set[str] = set()
        self._gain = 0.0
        self._raw: dict[str, dict[str, Any]] = {}  # this tick's observations, by agent

    def _observation_box(self) -> spaces.Box:
        """The observation's bounds, field by field (OBS_FIELDS)."""
        r, h = self._radio * 1.5, self._height
        low = [0.0] * 8 + [0.0, 0.0, -r, -r, -h] + [0.0] * 8 + [0.0, -r, -r]
        high = [self._ir] * 8 + [1.0, 1.0, r, r, h] + [1.0] * 8 + [1.0, r, r]
        return spaces.Box(np.array(low, np.float32), np.array(high, np.float32))

    def observation_space(self, agent: str) -> spaces.Box:
        """Every agent's observation: OBS_FIELDS as float32 (one object for all agents)."""
        return self._obs_space

    def action_space(self, agent: str) -> spaces.Box:
        """Every agent's action: its translation vector (T_x, T_y) in metres."""
        return self._act_space

    @property
    def sim(self) -> Sim:
        """The episode's trial (after `reset`)."""
        if self._sim is None:
            raise RuntimeError("call reset() first")
        return self._sim

    def reset(self, seed: int | None = None,
              options: Mapping[str, Any] | None = None) -> tuple[dict, dict]:
        """A new episode: the trial's seed is `seed`, else the last one plus one."""
        if seed is not None:
            self._seed = checks.seed(seed, "seed")
        elif self._sim is not None:
            self._seed += 1
        self._sim = Sim(dataclasses.replace(self.config, seed=self._seed))
        self.agents, self._seen = [], set()
        self._raw.clear()
        self._advance()
        self._gain = self._progress(self._sim.state())
        obs = {a: self._observe(a) for a in self.agents}
        return obs, {a: {} for a in self.agents}

    def step(self, actions: Mapping[str, Any]) -> tuple[dict, dict, dict, dict, dict]:
        """Hands the live agents' actions to their explorers and runs one control tick."""
        sim = self.sim
        given = self._actions(actions)
        if given:
            sim.set_actions(given)
        before = list(self.agents)
        sim.step(1)
        self._raw.clear()
        state = sim.state()
        live = self._live(state.life)
        gain = self._progress(state)
        reward, self._gain = gain - self._gain, gain
        obs = {a: self._observe(a) for a in before}
        over = sim.done
        truncate = over and sim.end_reason == "time_cap"
        term = {a: (over or a not in live) and not truncate for a in before}
        trunc = dict.fromkeys(before, truncate)
        self.agents = [] if over else [a for a in before if a in live]
        if not sim.done:
            for a in self._advance():
                obs[a], term[a], trunc[a] = self._observe(a), False, False
        rewards = dict.fromkeys(obs, reward)
        return obs, rewards, term, trunc, {a: {} for a in obs}

    def _actions(self, actions: Any) -> dict[int, tuple[float, float]]:
        """The live agents' actions by robot, clipped to the action limit (checks.actions:
        two finite numbers each); an agent that is not live is ignored, a name that is no
        agent's refused."""
        if not isinstance(actions, Mapping):
            raise checks.FieldError("actions", "expected a dict of agent name: action, got a "
                                    f"{type(actions).__name__}")
        limit = float(self._act_space.high[0])
        known, live = set(self.possible_agents), set(self.agents)
        given = {}
        for agent, action in actions.items():
            if agent not in known:
                raise checks.FieldError("actions", f"no agent {agent!r} (agents are robot_1 "
                                        f"to robot_{len(known)})")
            t = checks.actions(action, (2,), f"actions[{agent!r}]")
            if agent in live:
                tx, ty = np.clip(t, -limit, limit).tolist()
                given[int(agent[6:])] = (tx, ty)
        return given

    def _advance(self) -> list[str]:
        """Adds (and returns) the explorers whose controllers ran for the first time;
        while no agent is live, runs the trial on until one is or the trial ends."""
        sim, added = self.sim, []
        while True:
            fresh = sorted(self._live(sim.state().life) - self._seen,
                           key=self.possible_agents.index)
            self._seen.update(fresh)
            self.agents += fresh
            added += fresh
            if self.agents or sim.done:
                return added
            sim.step(1)  # what these ticks gain goes to the next step's reward
            self._raw.clear()

    def _live(self, life: np.ndarray) -> set[str]:
        """Agents whose robots are flying explorers whose controllers ran at the last tick;
        a finished agent is not revived (a beacon that detaches flies on as no agent).
        Keeps their observations (the core's dicts) for `_observe`."""
        out, agents = set(), set(self.agents)
        for i in np.flatnonzero(life == FLYING).tolist():
            name = f"robot_{i}"
            if name in self._seen and name not in agents:
                continue
            d = self.sim.observation_dict(i)
            if d is not None:
                self._raw[name] = d
                out.add(name)
        return out

    def _progress(self, state: SimState) -> float:
        """Floor seen (m^2) minus the weighted energy spent (J), so far."""
        return state.coverage * state.floor_m2 - self.energy_weight * state.energy_j.total

    def _observe(self, agent: str) -> np.ndarray:
        """Agent's observation vector (its last one if it has just finished)."""
        d = self._raw.pop(agent, None) or self.sim.observation_dict(int(agent[6:]))
        v = np.zeros(len(OBS_FIELDS), np.float32)
        if d is None or d["role"] != "explorer":
            v[:8] = self._ir
            return v
        v[:8] = d["dist"]
        v[8] = min(d["flown_s"] / self._endurance, 1.0)
        b = _nearest(d["heard"], beacon=True)
        if b is not None:
            _, x, y, dz, m = b
            v[9:13] = (1.0, x, y, dz)
            v[13] = float(m[1])
            v[14 + (m[2] & 3)] = 1.0
            v[18:21] = (m[3] / 127.0, m[4] / 127.0, m[5] / 63.0)
        e = _nearest(d["heard"], beacon=False)
        if e is not None:
            v[21:24] = (1.0, e[1], e[2])
        return np.clip(v, self._obs_space.low, self._obs_space.high)
