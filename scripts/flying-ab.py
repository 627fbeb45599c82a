"""All-flying robot-seconds per second with given builds of the core, side by side.

    python scripts/flying-ab.py CORE.so [CORE.so ...] [--rounds 2]

Times the bench's all-flying workload (robots airborne in the 60 m room for 600 s,
`beaconswarm bench`) at 20 and 200 robots with each build given (a `_core` shared
object: see scripts/speed-ab.py), best of three runs each, the builds alternating, and
the last build again with the fair sensors (24 robot-seeing rays). Prints each round's
figures and the ratios to the first build.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import time
from pathlib import Path
from types import ModuleType
from typing import Any

from beaconswarm import bench


def speed_ab() -> ModuleType:
    """scripts/speed-ab.py, for its loader of builds."""
    path = Path(__file__).with_name("speed-ab.py")
    spec = importlib.util.spec_from_file_location("speed_ab", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def rate(core: ModuleType, room: str, robots: int, sensing: dict[str, Any] | None) -> float:
    """Robot-seconds per wall second, best of three runs."""
    sim_s = 600.0
    config = json.dumps(bench.flying_config(room, robots, sim_s, 1, sensing))
    best = float("inf")
    for _ in range(3):
        start = time.perf_counter()
        core.run_trial(config)
        best = min(best, time.perf_counter() - start)
    return robots * sim_s / best


def main() -> None:
    """The command line above."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("cores", nargs="+")
    p.add_argument("--rounds", type=int, default=2)
    args = p.parse_args()
    load = speed_ab().load
    cores = [load(path) for path in args.cores]
    room = bench.open_room_map(20)
    for n in range(args.rounds):
        for robots in (20, 200):
            plain = [rate(core, room, robots, None) for core in cores]
            fair = rate(cores[-1], room, robots, bench.FAIR_SENSING)
            ratios = "  ".join(f"{x / plain[0]:.2f}" for x in plain[1:])
            print(f"round {n + 1}, {robots} robots: plain "
                  + "  ".join(f"{x:,.0f}" for x in plain)
                  + f"  ratios {ratios}; fair (last build) {fair:,.0f} = "
                  f"{fair / plain[0]:.2f}x the first's plain", flush=True)


if __name__ == "__main__":
    main()
