"""Checks that a change of the core leaves trial results bit-identical.

    python scripts/bit-identity.py dump STUDY.toml N configs.json   # first N trials per condition
    PYTHONPATH=OLD python scripts/bit-identity.py run configs.json old.json   # with the old core
    python scripts/bit-identity.py run configs.json new.json                  # with this one
    python scripts/bit-identity.py cmp old.json new.json [--ignore KEY ...]

`cmp` compares every result field but `core_version` (the source hash) and the keys
given to --ignore (fields the new core adds); it exits 1 if any trial differs.
"""

from __future__ import annotations

import argparse
import json
import sys
import time


def dump(study_path: str, n: int, out: str) -> None:
    """Write the core configs of the study's first `n` trials per condition."""
    from beaconswarm.study.config import load_study
    from beaconswarm.study.runner import plan, trial_config

    configs = [trial_config(s) for s in plan(load_study(study_path, trials_override=n))]
    with open(out, "w") as f:
        json.dump(configs, f)
    print(f"{len(configs)} configs in {out}")


def run(configs_path: str, out: str) -> None:
    """Run the configs with the core on the path; write the results."""
    from beaconswarm import core

    with open(configs_path) as f:
        configs = json.load(f)
    start = time.time()
    results = core.run_trials(configs, threads=0)
    with open(out, "w") as f:
        json.dump(results, f)
    print(f"{len(results)} trials in {time.time() - start:.1f} s")


def compare(a_path: str, b_path: str, ignore: list[str]) -> int:
    """Count the trials whose results differ; 0 if none do."""
    with open(a_path) as f:
        a = json.load(f)
    with open(b_path) as f:
        b = json.load(f)
    if len(a) != len(b):
        print(f"{len(a)} results against {len(b)}")
        return 1
    skip = {"core_version", *ignore}
    differ = 0
    for i, (x, y) in enumerate(zip(a, b, strict=True)):
        x, y = ({k: v for k, v in r.items() if k not in skip} for r in (x, y))
        if x != y:
            differ += 1
            if differ <= 5:
                print(f"trial {i} differs in", sorted(k for k in x.keys() | y.keys()
                                                       if x.get(k) != y.get(k)))
    print(f"{len(a) - differ}/{len(a)} identical")
    return 1 if differ else 0


def main() -> int:
    """The command line above."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    d = sub.add_parser("dump")
    d.add_argument("study")
    d.add_argument("n", type=int)
    d.add_argument("out")
    r = sub.add_parser("run")
    r.add_argument("configs")
    r.add_argument("out")
    c = sub.add_parser("cmp")
    c.add_argument("a")
    c.add_argument("b")
    c.add_argument("--ignore", nargs="*", default=[])
    args = p.parse_args()
    if args.cmd == "dump":
        dump(args.study, args.n, args.out)
    elif args.cmd == "run":
        run(args.configs, args.out)
    else:
        return compare(args.a, args.b, args.ignore)
    return 0


if __name__ == "__main__":
    sys.exit(main())
