"""beaconswarm: simulate swarms of flying robots that search buildings without GPS or maps.

The typed API (docs/core-api.md): `TrialConfig`, `TrialResult`, `run_trials`,
`results_frame`, `replay_arrays`, and `Sim` (a trial stepped from Python),
imported on first use. `beaconswarm.envs` (the `envs` extra) is a PettingZoo
environment (docs/envs.md).
"""

from typing import Any

__version__ = "0.1.0"

_API = ("TrialConfig", "TrialResult", "BeaconState", "Energy", "ReplayArrays", "run_trials",
        "results_frame", "replay_arrays")
__all__ = ["__version__", *_API, "Sim"]


def __getattr__(name: str) -> Any:
    """The typed API's names, loaded on first use (the command line does not need NumPy)."""
    if name in _API:
        from beaconswarm import api

        return getattr(api, name)
    if name == "Sim":
        from beaconswarm.sim import Sim

        return Sim
    raise AttributeError(f"module 'beaconswarm' has no attribute {name!r}")
