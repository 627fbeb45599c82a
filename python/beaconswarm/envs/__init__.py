"""Learning environments over the core (docs/envs.md); needs the `envs` extra.

`SearchEnv` is a PettingZoo `ParallelEnv`: the explorers are the agents, the
beacons stay the paper's (the algorithm `stirling2010_external`). `VecSearchEnv`
steps N such searches in one call on all cores, with arrays `[n_envs, agents, ...]`;
`LearnerEnv` is a Gymnasium `Env` whose one agent is robot 1 among the paper's
explorers.
"""

from __future__ import annotations

try:
    import gymnasium  # noqa: F401
    import pettingzoo  # noqa: F401
except ImportError as e:  # pragma: no cover - depends on the installation
    raise ImportError(
        "beaconswarm.envs needs PettingZoo and Gymnasium: pip install pettingzoo gymnasium "
        "(in a checkout: pip install -e '.[envs]')"
    ) from e

from beaconswarm.envs.learner import LearnerEnv
from beaconswarm.envs.search import OBS_FIELDS, SearchEnv, env_config
from beaconswarm.envs.vec import VecSearchEnv

__all__ = ["OBS_FIELDS", "LearnerEnv", "SearchEnv", "VecSearchEnv", "env_config"]
