"""A random policy in the search environment (docs/envs.md): one episode on a small
corridor building; prints the episode's return. Trains nothing.

    python docs/examples/random_policy.py [SEED]
"""

from __future__ import annotations

import sys

from beaconswarm.envs import SearchEnv, env_config


def main(seed: int) -> None:
    """Runs one episode of uniformly random translation vectors and prints its return."""
    env = SearchEnv(env_config(seed=seed))
    obs, _ = env.reset(seed=seed)
    for agent in env.possible_agents:
        env.action_space(agent).seed(seed + int(agent.split("_")[1]))
    episode_return, steps = 0.0, 0
    while env.agents:
        actions = {agent: env.action_space(agent).sample() for agent in env.agents}
        obs, rewards, terminated, truncated, infos = env.step(actions)
        episode_return += sum(rewards.values())
        steps += 1
    state = env.sim.state()
    print(f"episode over after {steps} steps ({state.t:.1f} s simulated): "
          f"coverage {state.coverage:.1%}, energy {state.energy_j.total / 1000:.1f} kJ")
    print(f"return (summed over agents): {episode_return:.2f}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 1)
