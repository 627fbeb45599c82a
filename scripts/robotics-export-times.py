#!/usr/bin/env python3
"""How long a big trial takes to export to MCAP and Rerun, against the time its replay takes
to write (HTML and JSON), and the files' sizes (docs/viewer.md, "Robotics tools: size and
time"). One trial, run once; each file written once (the times are single runs).

    .venv/bin/python scripts/robotics-export-times.py --robots 2000 --side 45 --out /tmp/big
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from beaconswarm import core
from beaconswarm.pictures.replay_file import write_replay
from beaconswarm.robotics import export


def timed(label: str, work: object) -> float:
    """Run `work()` once; its wall time (s), printed."""
    start = time.perf_counter()
    work()  # type: ignore[operator]
    took = time.perf_counter() - start
    print(f"{label}: {took:.2f} s", flush=True)
    return took


def main() -> None:
    """Run the trial, write its replay and its robotics files, print times and sizes."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robots", type=int, default=2000)
    p.add_argument("--side", type=int, default=45, help="open space side in 3 m cells")
    p.add_argument("--ilp", type=float, default=1.0)
    p.add_argument("--hz", type=float, default=1.0, help="replay frames per second")
    p.add_argument("--cap", type=float, default=1500.0, help="time cap (s)")
    p.add_argument("--out", type=Path, default=Path("/tmp/robotics-times"))
    args = p.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    text = core.generate_map("open", 1, "low", "low", open_width=args.side,
                             open_height=args.side)
    config = {"map": text, "robots": args.robots, "ilp_s": args.ilp, "seed": 1,
              "time_cap_s": args.cap, "replay_hz": args.hz}
    result: dict = {}
    times = {"trial": timed("trial", lambda: result.update(core.run_trial(config)))}
    replay = result["replay"]
    summary = {k: v for k, v in result.items() if k != "replay"}
    print(f"{len(replay['frames'])} frames of {replay['robots']} robots, "
          f"{result['sim_time_s']:.0f} s, coverage {result['coverage']:.3f}")
    files = {"html": args.out / "r.html", "json": args.out / "r.json",
             "mcap": args.out / "t.mcap", "rrd": args.out / "t.rrd"}
    for kind in ("html", "json"):
        times[kind] = timed(f"replay {kind}", lambda k=kind: write_replay(result, files[k], "-"))
    for kind in ("mcap", "rrd"):
        times[kind] = timed(f"export {kind}",
                            lambda k=kind: export(replay, files[k], summary, "-"))
    sizes = {k: f.stat().st_size for k, f in files.items()}
    print(json.dumps({"times_s": times, "bytes": sizes,
                      "mcap_over_html": times["mcap"] / times["html"],
                      "rrd_over_html": times["rrd"] / times["html"]}, indent=2))


if __name__ == "__main__":
    main()
