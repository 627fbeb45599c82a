"""Learning an explorer policy with NumPy only (docs/envs.md, "Learning with NumPy"):
an evolution strategy (Salimans et al. 2017: antithetic Gaussian perturbations,
centred-rank fitness) over a linear policy shared by every explorer,

    T = W x + b,   x = the agent's 24 observation numbers scaled to [-1, 1],

that is 50 numbers. Each iteration flies every perturbed policy through one episode
of its own environment of a `VecSearchEnv` (all of them stepped together, on the
same seed: the policies meet the same noise) and moves the policy towards the
better ones. It prints each iteration's mean return beside a random policy's on
the same seeds, and at the end both policies' coverage on a seed neither met.

What it learns is what the reward pays for. Under this example's reward (floor
newly seen, less 0.002 m^2 per J of the swarm's energy) its return rises well above
the random policy's by ending the search early: its explorers stop (attach) or land
soon, so the swarm spends little energy and sees less floor than random flight does
(docs/envs.md, "Learning with NumPy", has a run). The paper's explorer, L = N + D,
is linear in these numbers, so a linear policy could fly out to a free place and
stop there; finding it takes a reward (or a search) that values the floor more.

    python docs/examples/learn_es.py [ITERATIONS]
"""

from __future__ import annotations

import sys
from dataclasses import dataclass

import numpy as np

from beaconswarm.envs import VecSearchEnv, env_config


@dataclass(frozen=True)
class Setup:
    """What the search runs on and how hard it looks."""

    iterations: int = 30
    population: int = 16  # perturbed policies per iteration (pairs of +- noise)
    sigma: float = 0.5  # the perturbations' scale
    step: float = 0.3  # the policy's step along the estimated gradient
    corridor_cells: int = 20
    robots: int = 6
    time_cap_s: float = 300.0
    energy_weight: float = 0.002  # m^2 per J: coverage weighs more than the env's default
    seed: int = 1


def scaled(obs: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """Observations scaled to [-1, 1] by their bounds, with a constant 1 appended."""
    x = 2.0 * (obs - low) / (high - low) - 1.0
    return np.concatenate([x, np.ones(obs.shape[:-1] + (1,))], axis=-1)


def returns(env: VecSearchEnv, policies: np.ndarray | None, seed: int,
            rng: np.random.Generator) -> np.ndarray:
    """Each environment's return over one episode, environment e flown by `policies[e]`
    (2 x 25), every one seeded `seed`; None: uniformly random actions."""
    space = env.single_observation_space
    obs, _ = env.reset(seeds=np.full(env.num_envs, seed))
    out = np.full(env.num_envs, np.nan)
    while np.isnan(out).any():
        if policies is None:
            actions = env.random_actions(rng)
        else:
            actions = np.einsum("eaf,ekf->eak", scaled(obs, space.low, space.high), policies)
        obs, _, _, _, info = env.step(actions)
        first = info["done"] & np.isnan(out)
        out[first] = info["episode_return"][first]
    return out


def episode(env: VecSearchEnv, policy: np.ndarray | None, seed: int,
            rng: np.random.Generator) -> tuple[float, float, int]:
    """Environment 0's first episode on `seed`, flown by `policy` (None: random actions):
    its return, coverage and steps (ticks with no agent in the air run inside a step)."""
    space = env.single_observation_space
    obs, _ = env.reset(seeds=np.full(env.num_envs, seed))
    while True:
        if policy is None:
            actions = env.random_actions(rng)
        else:
            actions = np.einsum("eaf,kf->eak", scaled(obs, space.low, space.high), policy)
        obs, _, _, _, info = env.step(actions)
        if info["done"][0]:
            return (float(info["episode_return"][0]), float(info["coverage"][0]),
                    int(info["episode_steps"][0]))


def centred_ranks(values: np.ndarray) -> np.ndarray:
    """Fitness shaping: ranks mapped to [-0.5, 0.5] (robust to the returns' scale)."""
    ranks = np.empty(len(values))
    ranks[np.argsort(values)] = np.arange(len(values))
    return ranks / (len(values) - 1) - 0.5


def learn(s: Setup, report: bool = True) -> tuple[list[float], list[float]]:
    """Runs the evolution strategy; per iteration the current policy's return and a random
    policy's, on that iteration's seed."""
    config = env_config(seed=s.seed, corridor_cells=s.corridor_cells, robots=s.robots,
                        time_cap_s=s.time_cap_s)
    env = VecSearchEnv(s.population, config, energy_weight=s.energy_weight)
    rng = np.random.default_rng(s.seed)
    theta = np.zeros((2, 25))
    learned, random_ = [], []
    for it in range(s.iterations):
        seed = s.seed + it
        now = returns(env, np.broadcast_to(theta, (s.population, 2, 25)), seed, rng)[0]
        baseline = returns(env, None, seed, rng).mean()
        half = rng.standard_normal((s.population // 2, 2, 25))
        noise = np.concatenate([half, -half])
        got = returns(env, theta + s.sigma * noise, seed, rng)
        step = s.step / (s.population * s.sigma)
        theta = theta + step * np.einsum("p,pij->ij", centred_ranks(got), noise)
        learned.append(float(now))
        random_.append(float(baseline))
        if report:
            print(f"iteration {it:>3}: policy's return {now:8.1f}, random policy's "
                  f"{baseline:8.1f} (perturbed: mean {got.mean():8.1f}, best {got.max():8.1f})")
    if report:
        seed = s.seed + s.iterations
        for name, policy in (("the learned policy", theta), ("a random policy", None)):
            ret, coverage, steps = episode(env, policy, seed, rng)
            print(f"on seed {seed}, {name}: return {ret:.1f}, coverage {coverage:.1%}, "
                  f"the episode over after {steps} steps")
    return learned, random_


if __name__ == "__main__":
    learn(Setup(iterations=int(sys.argv[1]) if len(sys.argv) > 1 else Setup.iterations))
