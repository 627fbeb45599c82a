"""The crowd hold (`launch.crowd_k`) on the adaptive study's corridor-high buildings.

    python scripts/crowd-hold.py

Runs the 100 buildings of experiments/adaptive.toml's corridor-high groups (a 6 s
detach wait) with density and gated at k = 3 and 4, the settings whose launches
come 3 s apart, and with density k = 1, each without the hold and with crowd_k =
4, 6, 8. Prints, per setting, the trials with more than 50 collisions and the means
(docs/model.md, "Launching by need"; its table was made before the hold's echo, which
crowd_k now also turns on).
"""

from __future__ import annotations

import dataclasses
import statistics

from beaconswarm import core
from beaconswarm.study.config import load_study
from beaconswarm.study.runner import plan, trial_config

SETTINGS = [("density", 3), ("density", 4), ("gated", 3), ("gated", 4), ("density", 1)]
CROWD_K = (0, 4, 6, 8)


def main() -> None:
    """Print one line per setting and crowd_k."""
    study = load_study("experiments/adaptive.toml")
    base = next(c for c in study.conditions
                if c.group == "corridor-high.fixed" and c.ilp_s == 6.0)
    configs = [trial_config(s) for s in plan(dataclasses.replace(study, conditions=[base]))]
    for policy, k in SETTINGS:
        for crowd in CROWD_K:
            launch = {"policy": policy, f"{policy}_k": k, "crowd_k": crowd}
            results = core.run_trials([{**c, "model": {"launch": launch}} for c in configs])
            collisions = sorted(r["collisions"] for r in results)
            print(f"{policy} k={k} crowd_k={crowd}: "
                  f"> 50 collisions {sum(c > 50 for c in collisions)}, "
                  f"most {collisions[-1]}, median {statistics.median(collisions)}, "
                  f"time caps {sum(r['end_reason'] == 'time_cap' for r in results)}, "
                  f"coverage {statistics.mean(r['coverage'] for r in results):.3f}, "
                  f"energy {statistics.mean(r['energy_j']['total'] for r in results) / 1e3:.1f} kJ",
                  flush=True)


if __name__ == "__main__":
    main()
