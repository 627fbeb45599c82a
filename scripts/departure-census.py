"""Livelock census and ILP effects on fresh seeds: the paper's 39 conditions (hover left out).

    python scripts/departure-census.py [--per N] [--base SEED] [--profile NAME]
                                       [--set model.SECTION.NAME=VALUE ...] [--json]

Runs every condition of the paper's study (corridors of low, medium and high branching and
mixed buildings at ILP 6-24 s, open spaces at 3-12 s, the paper's swarms) on `--per`
buildings drawn from seeds `--base`, `--base + 1`, ... (the same buildings at every ILP),
and prints the livelock classes (an explorer that flew until its battery was spent, more
than 50 collisions, the time cap), mean coverage per kind, and the change of flight time,
collisions, coverage time and energy from the shortest to the longest ILP of each kind
(the paper's comparisons), with the time parts that explain them. Issue 21's census.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from typing import Any

from beaconswarm import core
from beaconswarm.params import check_model, parse_sets

CORRIDOR_ILPS = (6, 8, 10, 12, 18, 24)
OPEN_ILPS = (3, 4, 5, 6, 12)
ENVIRONMENTS = (  # kind, level, robots, ILPs (paper 3.5 and 4)
    ("corridor", "low", 20, CORRIDOR_ILPS), ("corridor", "medium", 20, CORRIDOR_ILPS),
    ("corridor", "high", 20, CORRIDOR_ILPS), ("open", "low", 15, OPEN_ILPS),
    ("open", "medium", 18, OPEN_ILPS), ("open", "high", 20, OPEN_ILPS),
    ("mixed", "medium", 20, CORRIDOR_ILPS),
)
METRICS = ("flight_time_s", "collisions", "coverage_time_s")


def configs(per: int, base: int, model: dict[str, Any], profile: str | None
            ) -> list[tuple[str, float, dict[str, Any]]]:
    """(environment, ILP, trial config) for every condition and building."""
    out = []
    for kind, level, robots, ilps in ENVIRONMENTS:
        for seed in range(base, base + per):
            levels = {"obstacles": level} if kind == "open" else {"complexity": level}
            text = core.generate_map(kind, seed, **levels)
            for ilp in ilps:
                cfg: dict[str, Any] = {"map": text, "robots": robots, "ilp_s": float(ilp),
                                       "seed": seed}
                if model:
                    cfg["model"] = model
                if profile:
                    cfg["profile"] = profile
                out.append((f"{kind}-{level}", float(ilp), cfg))
    return out


def livelocked(r: dict[str, Any]) -> list[str]:
    """The livelock classes of one result."""
    return [name for name, hit in (("spent", r["spent_landings"] > 0),
                                   ("collisions", r["collisions"] > 50),
                                   ("time_cap", r["end_reason"] == "time_cap")) if hit]


def mean(rs: list[dict[str, Any]], key: str) -> float:
    """The mean of a metric (`energy`: the total energy; `beacon_s`: the beacons' seconds)."""
    if key == "energy":
        return statistics.fmean(r["energy_j"]["total"] for r in rs)
    if key == "beacon_s":
        return statistics.fmean(sum(r["beacon_parts_s"].values()) for r in rs)
    return statistics.fmean(float(r[key]) for r in rs)


def summary(runs: list[tuple[str, float, dict[str, Any]]], results: list[dict[str, Any]]
            ) -> dict[str, Any]:
    """Livelocks, coverage and the shortest-to-longest ILP changes per environment."""
    by: dict[str, dict[float, list[dict[str, Any]]]] = {}
    for (env, ilp, _), r in zip(runs, results, strict=True):
        by.setdefault(env, {}).setdefault(ilp, []).append(r)
    envs = {}
    for env, per_ilp in by.items():
        short, long = min(per_ilp), max(per_ilp)
        a, b = per_ilp[short], per_ilp[long]
        change = {k: 100 * (mean(b, k) / mean(a, k) - 1) if mean(a, k) else None
                  for k in (*METRICS, "energy")}
        beacon_x = mean(b, "beacon_s") / mean(a, "beacon_s") if mean(a, "beacon_s") else None
        everyone = [r for rs in per_ilp.values() for r in rs]
        envs[env] = {
            "ilps": [short, long], "coverage": mean(everyone, "coverage"),
            "complete": statistics.fmean(r["complete"] for r in everyone),
            "change_pct": change, "beacon_seconds_ratio": beacon_x,
            "time_parts_s": {ilp: {k: statistics.fmean(r["time_parts_s"][k] for r in rs)
                                   for k in rs[0]["time_parts_s"]}
                             for ilp, rs in ((short, a), (long, b))},
        }
    counts = {c: sum(c in livelocked(r) for r in results)
              for c in ("spent", "collisions", "time_cap")}
    examples = [f"{env} ILP {ilp:g} seed {cfg['seed']}: {'+'.join(livelocked(r))}"
                for (env, ilp, cfg), r in zip(runs, results, strict=True) if livelocked(r)]
    return {"trials": len(results), "livelocked": len(examples), "classes": counts,
            "examples": examples[:10], "environments": envs}


def print_summary(s: dict[str, Any]) -> None:
    """The census for people."""
    print(f"{s['trials']} trials in {s['wall_s']} s (profile {s['profile']}, model "
          f"{s['model']}): {s['livelocked']} livelocked {s['classes']}")
    for e in s["examples"]:
        print("  e.g.", e)
    print(f"{'environment':16} {'cov':>6} {'compl':>6}  long vs short ILP: {'flight':>7} "
          f"{'coll':>7} {'time':>7} {'energy':>7} beacon-s")
    for env, e in s["environments"].items():
        c = e["change_pct"]
        cells = " ".join(f"{c[k]:+6.1f}%" if c[k] is not None else "      -"
                         for k in (*METRICS, "energy"))
        print(f"{env:16} {e['coverage']:6.3f} {e['complete']:6.2f}  {'':18} {cells} "
              f"x{e['beacon_seconds_ratio']:.2f}")


def main() -> int:
    """The command line above."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--per", type=int, default=60, help="buildings per environment (60)")
    p.add_argument("--base", type=int, default=91_000_000, help="first seed (91000000)")
    p.add_argument("--profile", help="a profile (`beaconswarm params --profile NAME`)")
    p.add_argument("--set", action="append", dest="set", metavar="KEY=VALUE")
    p.add_argument("--json", action="store_true")
    args = p.parse_args()
    model = parse_sets(args.set)
    check_model(model)
    runs = configs(args.per, args.base, model, args.profile)
    start = time.time()
    results = core.run_trials([cfg for _, _, cfg in runs])
    s = summary(runs, results) | {"wall_s": round(time.time() - start, 1),
                                   "profile": args.profile, "model": model}
    if args.json:
        json.dump(s, sys.stdout, indent=1)
        print()
    else:
        print_summary(s)
    return 0


if __name__ == "__main__":
    sys.exit(main())
