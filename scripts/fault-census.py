"""A quick census of faulty trials: the paper's swarm on N generated buildings of each
kind (medium difficulty), with model values set, and the faults' measures summed.

    python scripts/fault-census.py 100 radio.packet_loss=0.3
    python scripts/fault-census.py 40 faults.beacon_per_h=1.25 beacon.repair=false

Prints per kind: coverage (mean, median, min), complete share, median coverage time,
mean energy, time caps, spent batteries, and the faults' totals. The studies
(experiments/failures.toml) are the measured record; this is for looking quickly.
"""

from __future__ import annotations

import argparse
import statistics as st
from dataclasses import replace
from typing import Any

from beaconswarm import core
from beaconswarm.api import TrialConfig
from beaconswarm.params import default_robots, parse_sets

KINDS = ("corridor", "mixed", "open")


def configs(n: int, sets: list[str], first_seed: int) -> list[tuple[str, dict[str, Any]]]:
    """The (kind, core config) of every trial."""
    model = parse_sets([s if s.startswith("model.") else f"model.{s}" for s in sets])
    out = []
    for kind in KINDS:
        for seed in range(first_seed, first_seed + n):
            cfg = TrialConfig.generated(kind, seed=seed, robots=default_robots(kind))
            out.append((kind, replace(cfg, model=model).to_dict()))
    return out


def summary(results: list[dict[str, Any]]) -> str:
    """One line of a kind's measures."""
    cov = [r["coverage"] for r in results]
    faults = [r["faults"] for r in results]
    total = {k: sum(f[k] for f in faults) for k in
             ("beacon_failures", "explorer_failures", "detections", "false_detections",
              "repairs")}
    return (f"n {len(results)} coverage mean {st.mean(cov):.3f} median {st.median(cov):.3f}"
            f" min {min(cov):.3f} complete {st.mean(r['complete'] for r in results):.2f}"
            f" time median {st.median(r['coverage_time_s'] for r in results):.0f} s"
            f" energy mean {st.mean(r['energy_j']['total'] for r in results) / 1e3:.0f} kJ"
            f" time caps {sum(r['end_reason'] == 'time_cap' for r in results)}"
            f" spent {sum(r['spent_landings'] for r in results)}"
            f" | {total} disconnected median "
            f"{st.median(f['disconnected_s'] for f in faults):.0f} s")


def main() -> None:
    """Run the census and print it."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("n", type=int, help="buildings per kind")
    ap.add_argument("sets", nargs="*", help="model values, KEY=VALUE (as --set)")
    ap.add_argument("--first-seed", type=int, default=5000)
    args = ap.parse_args()
    jobs = configs(args.n, args.sets, args.first_seed)
    results = core.run_trials([c for _, c in jobs], 0)
    for kind in KINDS:
        print(kind, summary([r for (k, _), r in zip(jobs, results, strict=True) if k == kind]))


if __name__ == "__main__":
    main()
