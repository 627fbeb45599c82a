"""Fewer physics substeps against the default five: speed and paired statistics.

    python scripts/substeps-equivalence.py [--per 1000] [--substeps 2 3] [--base 27000000]

Runs the paper's default trials (ILP 6 s; corridor and mixed with 20 robots, open with 18;
seeds BASE..BASE+PER per kind) with `sim.physics_substeps` = 5 (the default) and with each
value given, the same seeds for each: paired. Prints, per kind and value, the wall time
ratio and for coverage, time to complete, energy and collisions the mean paired difference
over its standard error, with the medians and the 99th percentiles of both. Issue 27 asks
that a change of the bits be shown equivalent in this form before it is adopted; this
script measures, it changes nothing.
"""

from __future__ import annotations

import argparse
import statistics
import time
from typing import Any

from beaconswarm import core

KINDS = {"corridor": 20, "open": 18, "mixed": 20}
METRICS = {
    "coverage": lambda r: r["coverage"],
    "time_s": lambda r: r["sim_time_s"],
    "energy_kj": lambda r: r["energy_j"]["total"] / 1e3,
    "collisions": lambda r: float(r["collisions"]),
}


def configs(kind: str, per: int, base: int, substeps: int) -> list[dict[str, Any]]:
    """The paper's default trials of one kind at `substeps` physics steps a tick."""
    return [{"map": core.generate_map(kind, seed), "robots": KINDS[kind], "ilp_s": 6.0,
             "seed": seed, "model": {"sim": {"physics_substeps": substeps}}}
            for seed in range(base, base + per)]


def timed(cfgs: list[dict[str, Any]]) -> tuple[list[dict[str, Any]], float]:
    """The results of `cfgs` on every core, and the wall seconds they took."""
    start = time.perf_counter()
    results = core.run_trials(cfgs)
    return results, time.perf_counter() - start


def q99(xs: list[float]) -> float:
    """The 99th percentile of `xs`."""
    return statistics.quantiles(xs, n=100)[98]


def compare(ref: list[dict[str, Any]], other: list[dict[str, Any]]) -> str:
    """One line per metric: paired mean difference / SE, medians and 99th percentiles."""
    lines = []
    for name, get in METRICS.items():
        a, b = [get(r) for r in ref], [get(r) for r in other]
        d = [y - x for x, y in zip(a, b, strict=True)]
        se = statistics.stdev(d) / len(d) ** 0.5 if len(d) > 1 else float("nan")
        z = statistics.mean(d) / se if se > 0 else 0.0
        lines.append(f"    {name:<10} mean {statistics.mean(a):9.3f} -> {statistics.mean(b):9.3f}"
                     f"  diff/SE {z:+5.2f}  median {statistics.median(a):8.3f} -> "
                     f"{statistics.median(b):8.3f}  p99 {q99(a):8.2f} -> {q99(b):8.2f}")
    return "\n".join(lines)


def main() -> None:
    """The command line above."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--per", type=int, default=1000)
    p.add_argument("--substeps", type=int, nargs="+", default=[2, 3])
    p.add_argument("--base", type=int, default=27_000_000)
    args = p.parse_args()
    for kind in KINDS:
        ref, ref_s = timed(configs(kind, args.per, args.base, 5))
        for n in args.substeps:
            other, other_s = timed(configs(kind, args.per, args.base, n))
            print(f"{kind}, {n} substeps against 5: wall time {other_s / ref_s:.2f}x "
                  f"({other_s:.1f} s against {ref_s:.1f} s)\n{compare(ref, other)}", flush=True)


if __name__ == "__main__":
    main()
