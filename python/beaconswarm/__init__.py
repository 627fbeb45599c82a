"""beaconswarm: simulate swarms of flying robots that search buildings without GPS or maps.

The typed API (docs/core-api.md): `TrialConfig`, `TrialResult`, `run_trials`,
`results_frame`, `replay_arrays`, imported on first use.
"""

from typing import Any

__version__ = "0.1.0"

_API = ("TrialConfig", "TrialResult", "BeaconState", "Energy", "ReplayArrays", "run_trials",
        "results_frame", "replay_arrays")
__all__ = ["__version__", *_API]


def __getattr__(name: str) -> Any:
    """The typed API's names, loaded on first use (the command line does not need NumPy)."""
    if name in _API:
        from beaconswarm import api

        return getattr(api, name)
    raise AttributeError(f"module 'beaconswarm' has no attribute {name!r}")
