"""`beaconswarm audit`: why a trial did not complete.

For each trial the core runs the trial, the same controllers in an ideal world
(beacons on cell centres, no noise or drift: the rules' cell-level ideal) and
the map's reach bound, and classifies the trial from its own final network
(docs/audit.md). Python only plans the trials and prints the summary.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from collections import Counter
from collections.abc import Iterator, Sequence
from typing import Any

from beaconswarm.errors import UserError

#: The paper's conditions (Sect. 3.5): kind, level, inter-launch periods, swarm size.
PAPER_CONDITIONS: tuple[tuple[str, str, tuple[float, ...], int], ...] = (
    *((("corridor", lvl, (6, 8, 10, 12, 18, 24), 20)) for lvl in ("low", "medium", "high")),
    ("open", "low", (3, 4, 5, 6, 12), 15),
    ("open", "medium", (3, 4, 5, 6, 12), 18),
    ("open", "high", (3, 4, 5, 6, 12), 20),
    ("mixed", "medium", (6, 8, 10, 12, 18, 24), 20),
)

#: The classes in the order the summary prints them.
CLASSES = (
    "at_ideal",
    "robots_exhausted",
    "stuck_explorers",
    "phantom_frontier",
    "duplicate_beacons",
    "off_lattice",
    "diagonal_links",
    "premature_finish",
    "time_cap",
    "below_ideal",
)

#: A trial is at the ideal within this share of coverage (the core's IDEAL_SLACK).
SLACK = 0.02


def audit_trial(config: dict[str, Any]) -> dict[str, Any]:
    """Audits one trial (a config as for run_trial): trial, ideal, reach bound, classes."""
    return audit_trials([config])[0]


def audit_trials(configs: list[dict[str, Any]], threads: int = 0) -> list[dict[str, Any]]:
    """Audits many trials in parallel in the core; audits in input order."""
    from beaconswarm import core

    return core.audit_trials(configs, threads)


def compact(audit: dict[str, Any], **labels: Any) -> dict[str, Any]:
    """One audit as a flat record: labels, coverages, classes and the trial's key figures."""
    t = audit["trial"]
    return {
        **labels,
        "seed": t["seed"],
        "ilp_s": t["ilp_s"],
        "robots": t["robots"],
        "coverage": t["coverage"],
        "ideal_coverage": audit["ideal"]["coverage"],
        "reach_bound": audit["reach_bound"],
        "gap": audit["gap"],
        "classes": audit["classes"],
        "end_reason": t["end_reason"],
        "spent_landings": t["spent_landings"],
        "collisions": t["collisions"],
        "flight_time_s": t["flight_time_s"],
    }


def summarise(records: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Means, the share within the slack of the ideal, and how often each class occurs."""
    counts = Counter(c for r in records for c in r["classes"])
    return {
        "trials": len(records),
        "coverage_mean": statistics.fmean(r["coverage"] for r in records),
        "ideal_mean": statistics.fmean(r["ideal_coverage"] for r in records),
        "reach_bound_mean": statistics.fmean(r["reach_bound"] for r in records),
        "within_slack_share": sum(r["gap"] >= -SLACK for r in records) / len(records),
        "max_collisions": max(r["collisions"] for r in records),
        "classes": {c: counts.get(c, 0) for c in CLASSES},
    }


def _batches(items: list[Any], size: int) -> Iterator[list[Any]]:
    for i in range(0, len(items), size):
        yield items[i : i + size]


def _run_with_progress(plan: list[tuple[dict[str, Any], dict[str, Any]]]) -> list[dict[str, Any]]:
    """Audits every (labels, config) of the plan, showing progress on stderr."""
    from tqdm import tqdm

    records: list[dict[str, Any]] = []
    with tqdm(total=len(plan), unit="trial", disable=len(plan) < 50, file=sys.stderr) as bar:
        for batch in _batches(plan, 64):
            audits = audit_trials([cfg for _, cfg in batch])
            records += [compact(a, **labels) for (labels, _), a in zip(batch, audits, strict=True)]
            bar.update(len(batch))
    return records


def _trial_config(args: argparse.Namespace, text: str, robots: int, ilp: float | None,
                  seed: int) -> dict:
    """A trial config from the audit's flags, built as the typed API builds it."""
    from beaconswarm.flags import config, default_ilp

    ilp_s = ilp if ilp is not None else (args.ilp_s or default_ilp())
    return config(args, text, robots, robots=robots, ilp_s=ilp_s, seed=seed).to_dict()


def _paper_plan(args: argparse.Namespace) -> list[tuple[dict[str, Any], dict[str, Any]]]:
    """Every paper condition x `--samples` seeds from `--seed` (building seed = trial seed)."""
    from beaconswarm import core

    plan = []
    for kind, level, ilps, robots in PAPER_CONDITIONS:
        for k in range(args.samples):
            seed = args.seed + k
            text = core.generate_map(
                kind, seed, complexity=level, obstacles=level, generator=args.generator
            )
            for ilp in ilps:
                labels = {"kind": kind, "level": level}
                plan.append((labels, _trial_config(args, text, robots, float(ilp), seed)))
    return plan


def _robots(args: argparse.Namespace, kind: str) -> int:
    """`--robots`, or the paper's swarm size for the building."""
    from beaconswarm.flags import paper_robots

    return paper_robots(args, kind)


def _samples_plan(args: argparse.Namespace) -> list[tuple[dict[str, Any], dict[str, Any]]]:
    """`--samples` seeds of the building the flags describe."""
    from beaconswarm.flags import generate, level_args

    args.kind = args.kind or "mixed"
    complexity, obstacles = level_args(args)
    level = obstacles if args.kind == "open" else complexity
    robots = _robots(args, args.kind)
    plan = []
    for k in range(args.samples):
        seed = args.seed + k
        cfg = _trial_config(args, generate(args, seed), robots, None, seed)
        plan.append(({"kind": args.kind, "level": level}, cfg))
    return plan


def _one_plan(args: argparse.Namespace) -> list[tuple[dict[str, Any], dict[str, Any]]]:
    """The one trial of `--map` or of the building the flags describe."""
    from beaconswarm.flags import default_ilp, level_args, run_config

    cfg, kind = run_config(args, ilp_s=args.ilp_s or default_ilp())
    if not isinstance(cfg.map, str):
        raise UserError(f"--map {args.map}: audit works on maps of 3 m cells only (its ideal "
                        "and classes are stated in cells), not on a floor plan")
    complexity, obstacles = level_args(args)
    level = "" if kind == "map" else (obstacles if kind == "open" else complexity)
    return [({"kind": kind, "level": level}, cfg.to_dict())]


def _check(args: argparse.Namespace) -> None:
    if args.paper and args.samples is None:
        raise UserError("--paper needs --samples N (trials per condition)")
    if args.map is not None and (args.samples is not None or args.paper):
        raise UserError("--map audits one trial; --samples and --paper generate buildings")


def _groups(records: list[dict[str, Any]], paper: bool) -> dict[str, list[dict[str, Any]]]:
    """Records grouped by building kind and level (and ILP for the paper's conditions)."""
    groups: dict[str, list[dict[str, Any]]] = {}
    for r in records:
        groups.setdefault(f"{r['kind']} {r['level']}".strip(), []).append(r)
    if paper:
        groups["all"] = records
        groups["corridor (all)"] = [r for r in records if r["kind"] == "corridor"]
    return groups


TABLE_KEY = ("coverage, ideal, reach: mean coverage of the trials, of the rules' ideal world "
             "and the map's reach bound; near ideal: share of trials within 2 points of "
             "their ideal; most collisions: the most in one trial (docs/audit.md)")


def format_table(groups: dict[str, list[dict[str, Any]]]) -> str:
    """The summary table for people: one line per group, class counts where non-zero."""
    lines = [
        f"{'condition':<16}{'n':>6}{'coverage':>10}{'ideal':>8}{'reach':>8}{'near ideal':>11}"
        f"{'most collisions':>16}  classes"
    ]
    for name, recs in groups.items():
        s = summarise(recs)
        cls = ", ".join(f"{c} {n}" for c, n in s["classes"].items() if n)
        lines.append(
            f"{name:<16}{s['trials']:>6}{s['coverage_mean']:>10.4f}{s['ideal_mean']:>8.4f}"
            f"{s['reach_bound_mean']:>8.4f}{s['within_slack_share']:>11.1%}"
            f"{s['max_collisions']:>16}  {cls}"
        )
    return "\n".join(lines + [TABLE_KEY])


def format_one(r: dict[str, Any]) -> str:
    """One trial's audit in words."""
    return "\n".join(
        [
            f"coverage {r['coverage']:.4f}; the rules' ideal {r['ideal_coverage']:.4f}; "
            f"reach bound {r['reach_bound']:.4f}",
            f"ended: {r['end_reason']} after the trial's flight time {r['flight_time_s']:.0f} s, "
            f"{r['collisions']} collisions, {r['spent_landings']} spent batteries",
            f"classes: {', '.join(r['classes'])}",
        ]
    )


def cmd_audit(args: argparse.Namespace) -> int:
    """Audits one trial or many and prints why each ended where it did."""
    _check(args)
    if args.paper:
        plan = _paper_plan(args)
    elif args.samples is not None:
        plan = _samples_plan(args)
    else:
        plan = _one_plan(args)
    records = _run_with_progress(plan)
    groups = _groups(records, args.paper)
    if args.json:
        summary = {name: summarise(recs) for name, recs in groups.items()}
        print(json.dumps({"summary": summary, "trials": records}))
    elif len(records) == 1:
        print(format_one(records[0]))
    else:
        print(format_table(groups))
    return 0


def add_audit_parser(sub: Any) -> None:
    """The `audit` command's flags: those of `run`, plus --samples and --paper."""
    from beaconswarm.flags import add_trial_args, positive_int

    p = sub.add_parser("audit", help="why a trial did not complete: the rules' ideal and classes")
    add_trial_args(p, "audit")
    p.add_argument("--samples", type=positive_int, help="audit this many seeds from --seed")
    p.add_argument(
        "--paper", action="store_true", help="every condition of the paper's study (with --samples)"
    )
    p.add_argument("--json", action="store_true", help="print the audits as JSON")
    p.set_defaults(func=cmd_audit)
