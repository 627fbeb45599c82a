"""Robot-steps per second of the paper's default trials with a given build of the core.

    python scripts/speed-ab.py CORE.so [CORE.so ...] [--rounds 3]

Loads each `_core` shared object given (a build of another commit: `maturin build`,
or a copy of python/beaconswarm/_core.abi3.so made before a change) and times the
paper's default trials (seeds 1-30 of each kind, ILP 6 s) on one core, the builds
alternating round by round, so that a ratio compares runs made side by side on a
busy machine. Prints each round's robot-steps per second and the ratios to the first.
"""

from __future__ import annotations

import argparse
import importlib.machinery
import importlib.util
import json
import time
from types import ModuleType

KINDS = {"corridor": 20, "open": 18, "mixed": 20}  # the paper's swarms (open: medium)


def load(path: str) -> ModuleType:
    """The core extension module at `path`."""
    loader = importlib.machinery.ExtensionFileLoader("beaconswarm._core", path)
    spec = importlib.util.spec_from_file_location("beaconswarm._core", path, loader=loader)
    assert spec is not None
    module = importlib.util.module_from_spec(spec)
    loader.exec_module(module)
    return module


def rate(core: ModuleType) -> tuple[float, int]:
    """Robot-steps per wall second over the paper's default trials, and the steps."""
    steps, wall = 0, 0.0
    for kind, robots in KINDS.items():
        for seed in range(1, 31):
            text = core.generate_map(kind, seed, "medium", "medium", None)
            cfg = json.dumps({"map": text, "robots": robots, "ilp_s": 6.0, "seed": seed})
            start = time.perf_counter()
            result = json.loads(core.run_trial(cfg))
            wall += time.perf_counter() - start
            steps += result["robot_steps"]
    return steps / wall, steps


def main() -> None:
    """The command line above."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("cores", nargs="+", help="paths of _core shared objects")
    p.add_argument("--rounds", type=int, default=3)
    args = p.parse_args()
    modules = [load(path) for path in args.cores]
    for k in range(args.rounds):
        rates = [rate(m) for m in modules]
        cells = "  ".join(f"{r:,.0f} ({s:,} steps)" for r, s in rates)
        ratios = "  ".join(f"{r / rates[0][0]:.2f}" for r, _ in rates[1:])
        print(f"round {k + 1}: {cells}  ratios {ratios}")


if __name__ == "__main__":
    main()
