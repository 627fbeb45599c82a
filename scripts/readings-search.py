"""The search of the paper's readings (issue 36; docs/results/readings/README.md).

    python scripts/readings-search.py screen [--trials 10] [--workers 1]
    python scripts/readings-search.py sequential [--trials 20] [--steps 3] [--workers 1]
    python scripts/readings-search.py confirm NAME [--trials 100] [--workers 2]
    python scripts/readings-search.py effects        # main effects of stage 1 on each claim
    python scripts/readings-search.py page           # docs/results/readings/results.md

Every reading runs the paper's 40 conditions plus hover at each kind's shortest ILP as
one study (out/readings/STAGE/NAME.sqlite, resumable), scored by the claims ledger
(python/beaconswarm/study/claims.py) and the livelock classes. Each scored reading is a
line of docs/results/readings/runs.csv.
"""

from __future__ import annotations

import argparse
import csv
import itertools
import json
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "out" / "readings"
DOCS = ROOT / "docs" / "results" / "readings"
RUNS = DOCS / "runs.csv"
SEEDS = {"screen": 3601, "sequential": 3602, "confirm": 3603}


@dataclass(frozen=True)
class Factor:
    """A switch of the search: its key below `model`, the paper's value and the other."""

    key: str
    literal: object
    other: object


FACTORS = (
    Factor("beacon.strict_dfs", False, True),
    Factor("beacon.detach_wait_from", "eligible", "phase"),
    Factor("beacon.redeploy_direction", "home", "reverse"),
    Factor("beacon.open_space_phase", "reverse", "room"),
    Factor("beacon.searched_rule", "points_back", "phase"),
    Factor("beacon.frontier_patience_ilps", "inf", 10),
    Factor("beacon.corridor_test", "opposing_walls", "free_quadrant"),
    Factor("beacon.occupied_label", False, True),
    Factor("beacon.skip_pointing_back", False, True),
    Factor("beacon.detach_needs_frontier", False, True),
    Factor("explorer.attach_rule", "total", "separate"),
    Factor("explorer.give_way_after_s", "inf", 10),
    Factor("explorer.give_way", False, True),
    Factor("explorer.guide_switch_margin_m", 0, 0.5),
    Factor("explorer.guide_commit", False, True),
    Factor("explorer.climb_station", True, False),
    Factor("explorer.search_over", "return_to_base", "land_here"),
    Factor("explorer.avoid_robots", "rays", "range_bearing"),
    Factor("explorer.lost_land_s", "inf", 10),
    Factor("explorer.filter_alpha", 1.0, 0.3),
    Factor("body.noise_kind", "position", "force"),
    Factor("sim.finish_settle_s", 0, 2),
)
KEYS = [f.key for f in FACTORS]
# The default's values, as the core gives them (a reading of every switch).
DEFAULT = {
    "beacon.strict_dfs": True, "beacon.detach_wait_from": "eligible",
    "beacon.redeploy_direction": "reverse", "beacon.open_space_phase": "room",
    "beacon.searched_rule": "phase", "beacon.frontier_patience_ilps": "inf",
    "beacon.corridor_test": "free_quadrant", "beacon.occupied_label": True,
    "beacon.skip_pointing_back": True, "beacon.detach_needs_frontier": True,
    "explorer.attach_rule": "separate", "explorer.give_way_after_s": 10,
    "explorer.give_way": False, "explorer.guide_switch_margin_m": 0.5,
    "explorer.guide_commit": False, "explorer.climb_station": True,
    "explorer.search_over": "return_to_base", "explorer.avoid_robots": "range_bearing",
    "explorer.lost_land_s": 10, "explorer.filter_alpha": 0.3,
    "body.noise_kind": "position", "sim.finish_settle_s": 2,
}
LITERAL = {f.key: f.literal for f in FACTORS}

# The paper's conditions (experiments/paper.toml) and hover at each kind's shortest ILP.
ENVS = [("corridor-low", "corridor", "complexity", "low", 20, [6, 8, 10, 12, 18, 24]),
        ("corridor-medium", "corridor", "complexity", "medium", 20, [6, 8, 10, 12, 18, 24]),
        ("corridor-high", "corridor", "complexity", "high", 20, [6, 8, 10, 12, 18, 24]),
        ("open-low", "open", "obstacles", "low", 15, [3, 4, 5, 6, 12]),
        ("open-medium", "open", "obstacles", "medium", 18, [3, 4, 5, 6, 12]),
        ("open-high", "open", "obstacles", "high", 20, [3, 4, 5, 6, 12]),
        ("mixed", "mixed", "complexity", "medium", 20, [6, 8, 10, 12, 18, 24])]


def design() -> list[dict[str, object]]:
    """The 64 readings of the screening: a 2^(22-16) fractional factorial, six base
    factors and sixteen three-factor products of them (every word of the defining
    relation has length >= 4: resolution IV)."""
    base = list(itertools.product((-1, 1), repeat=6))
    triples = list(itertools.combinations(range(6), 3))[:16]
    runs = []
    for row in base:
        signs = list(row) + [row[a] * row[b] * row[c] for a, b, c in triples]
        pairs = zip(FACTORS, signs, strict=True)
        runs.append({f.key: (f.other if s > 0 else f.literal) for f, s in pairs})
    return runs


def departures(reading: dict[str, object]) -> int:
    """How many switches of a reading are not at the paper's literal value."""
    return sum(1 for k in KEYS if reading[k] != LITERAL[k])


def toml_value(v: object) -> str:
    """A value as TOML writes it."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return "inf" if v == "inf" else json.dumps(v)
    return repr(v)


def study_text(name: str, reading: dict[str, object], trials: int, seed: int) -> str:
    """The study file of one reading: every condition, the reading's switches."""
    model = ", ".join(f'"{k}" = {toml_value(v)}' for k, v in reading.items())
    lines = [f'name = "readings-{name}"', f"base_seed = {seed}", f"trials = {trials}", ""]
    for group, kind, dim, level, robots, ilps in ENVS:
        for mode, ilp_s in (("ceiling", ilps), ("hover", ilps[:1])):
            suffix = "" if mode == "ceiling" else "-hover"
            lines += [f"[groups.{group}{suffix}]", f'kind = "{kind}"', f'{dim} = "{level}"',
                      f"robots = {robots}", f"ilp_s = {ilp_s}", f'beacon_mode = "{mode}"',
                      f"model = {{ {model} }}", ""]
    return "\n".join(lines)


def run_study(stage: str, name: str, reading: dict[str, object], trials: int,
              workers: int) -> Path:
    """Runs (or resumes) one reading's study; returns its database."""
    folder = OUT / stage
    folder.mkdir(parents=True, exist_ok=True)
    study = folder / f"{name}.toml"
    study.write_text(study_text(name, reading, trials, SEEDS[stage]))
    db = folder / f"{name}.sqlite"
    exe = Path(sys.executable).parent / "beaconswarm"
    subprocess.run([str(exe), "study", "run", str(study), "--db", str(db),
                    "--workers", str(workers), "--quiet"], check=True,
                   stdout=subprocess.DEVNULL)
    return db


def score(db: Path) -> dict[str, object]:
    """The ledger of one reading's study: claims held, measured, livelocks, each verdict."""
    from beaconswarm.study import claims
    from beaconswarm.study.frame import trials_frame
    from beaconswarm.study.store import Store

    store = Store(db)
    frame = claims.with_spent(trials_frame(store), store.rows())
    book = claims.ledger(frame, str(db))
    held, measured, _ = book.counts()
    spent = frame["spent_landings"].fillna(0) > 0
    over = frame["collisions"] > claims.COLLISIONS_LIVELOCK
    capped = frame["end_reason"] == "time_cap"
    return {"held": held, "measured": measured, "spent": int(spent.sum()),
            "over50": int(over.sum()), "time_cap": int(capped.sum()),
            "livelocks": int((spent | over | capped).sum()), "trials": len(frame),
            "verdicts": {c.id: c.verdict for c in book.claims}}


def record(stage: str, name: str, reading: dict[str, object], result: dict[str, object],
           wall_s: float) -> None:
    """Appends one scored reading to runs.csv (a line per stage and name)."""
    DOCS.mkdir(parents=True, exist_ok=True)
    fields = ["stage", "name", "departures", "held", "measured", "livelocks", "spent",
              "over50", "time_cap", "trials", "wall_s", *KEYS, "verdicts"]
    old = []
    if RUNS.exists():
        with open(RUNS, newline="") as f:
            old = [r for r in csv.DictReader(f) if (r["stage"], r["name"]) != (stage, name)]
    row = {"stage": stage, "name": name, "departures": departures(reading),
           "wall_s": round(wall_s, 1), **{k: result[k] for k in
                                          ("held", "measured", "livelocks", "spent", "over50",
                                           "time_cap", "trials")},
           **{k: json.dumps(reading[k]) for k in KEYS},
           "verdicts": json.dumps(result["verdicts"], sort_keys=True)}
    with open(RUNS, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        w.writerows(old + [row])


def evaluate(stage: str, name: str, reading: dict[str, object], trials: int,
             workers: int) -> dict[str, object]:
    """Runs, scores and records one reading."""
    start = time.perf_counter()
    db = run_study(stage, name, reading, trials, workers)
    result = score(db)
    wall = time.perf_counter() - start
    record(stage, name, reading, result, wall)
    print(f"{stage} {name}: {result['held']}/{result['measured']} claims, "
          f"{result['livelocks']} livelocked trials, {departures(reading)} departures "
          f"({wall:.0f} s)", flush=True)
    return result


def rank(result: dict[str, object], reading: dict[str, object]) -> tuple[int, int, int]:
    """Better first: more claims held, then fewer livelocks, then fewer departures."""
    return (-int(result["held"]), int(result["livelocks"]), departures(reading))


def screen(args: argparse.Namespace) -> None:
    """Stage 1: the literal reading, the default, and the 64 readings of the design."""
    readings = [("literal", LITERAL), ("default", DEFAULT)]
    readings += [(f"d{i:02d}", r) for i, r in enumerate(design())]
    for name, reading in readings:
        evaluate("screen", name, reading, args.trials, args.workers)


def stored(stage: str) -> list[tuple[str, dict[str, object], dict[str, object]]]:
    """The scored readings of a stage from runs.csv: (name, reading, result)."""
    with open(RUNS, newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["stage"] == stage]
    out = []
    for r in rows:
        reading = {k: json.loads(r[k]) for k in KEYS}
        result = {k: int(r[k]) for k in ("held", "measured", "livelocks")}
        out.append((r["name"], reading, result))
    return out


def flipped(reading: dict[str, object], factor: Factor) -> dict[str, object]:
    """The reading with one switch at its other value."""
    now = reading[factor.key]
    return {**reading, factor.key: factor.literal if now == factor.other else factor.other}


def sequential(args: argparse.Namespace) -> None:
    """Stage 2: greedy one-switch steps from the best reading of stage 1."""
    best_name, current, _ = min(stored("screen"), key=lambda t: rank(t[2], t[1]))
    result = evaluate("sequential", "s0", current, args.trials, args.workers)
    print(f"start: {best_name}", flush=True)
    for step in range(1, args.steps + 1):
        neighbours = [(f"s{step}-{f.key}", flipped(current, f)) for f in FACTORS]
        if current["explorer.attach_rule"] != "total_away":
            neighbours.append((f"s{step}-attach_total_away",
                               {**current, "explorer.attach_rule": "total_away"}))
        scored = [(n, r, evaluate("sequential", n, r, args.trials, args.workers))
                  for n, r in neighbours]
        name, reading, res = min(scored, key=lambda t: rank(t[2], t[1]))
        if rank(res, reading) >= rank(result, current):
            print(f"step {step}: no neighbour is better; stop", flush=True)
            return
        print(f"step {step}: {name}", flush=True)
        current, result = reading, res


def confirm(args: argparse.Namespace) -> None:
    """Stage 4: one stored reading on fresh seeds."""
    readings = {n: r for stage in ("screen", "sequential") for n, r, _ in stored(stage)}
    readings |= {"literal": LITERAL, "default": DEFAULT}
    evaluate("confirm", args.name, readings[args.name], args.trials, args.workers)


def all_runs() -> list[dict[str, object]]:
    """Every scored reading of runs.csv, values decoded."""
    with open(RUNS, newline="") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        r["reading"] = {k: json.loads(r[k]) for k in KEYS}
        r["verdicts"] = json.loads(r["verdicts"])
        for k in ("departures", "held", "measured", "livelocks", "spent", "over50",
                  "time_cap", "trials"):
            r[k] = int(r[k])
    return rows


def claim_family(claim_id: str) -> str:
    """The ledger row's family: D (directions), C1..C8, L (livelocks)."""
    return claim_id.split("-")[0]


def effects_table() -> list[str]:
    """Stage 1's main effects: for each switch, the mean difference (other value minus
    the paper's) over the 64 readings of the design in claims held, livelocked trials
    and, per claim family, rows held."""
    runs = [r for r in all_runs() if r["stage"] == "screen" and r["name"].startswith("d")]
    families = sorted({claim_family(c) for r in runs for c in r["verdicts"]},
                      key=lambda f: (f[0] != "D", f[0] == "L", f))

    def held(r: dict[str, object], family: str) -> int:
        return sum(1 for c, v in r["verdicts"].items()
                   if claim_family(c) == family and v == "holds")

    def diff(hi: list[dict[str, object]], lo: list[dict[str, object]], get: object) -> str:
        a = sum(get(r) for r in hi) / max(len(hi), 1)
        b = sum(get(r) for r in lo) / max(len(lo), 1)
        return f"{a - b:+.2f}"

    head = ["switch", "the other value", "claims held", "livelocked trials", *families]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for f in FACTORS:
        hi = [r for r in runs if r["reading"][f.key] == f.other]
        lo = [r for r in runs if r["reading"][f.key] != f.other]

        cells = [f"`{f.key}`", f"`{json.dumps(f.other)}`", diff(hi, lo, lambda r: r["held"]),
                 diff(hi, lo, lambda r: r["livelocks"])]
        cells += [diff(hi, lo, lambda r, fam=fam: held(r, fam)) for fam in families]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def runs_table(stage: str) -> list[str]:
    """A stage's readings, best first: claims held, livelocks, departures, the failing
    claims, and the switches at their other value."""
    runs = sorted((r for r in all_runs() if r["stage"] == stage),
                  key=lambda r: (-r["held"], r["livelocks"], r["departures"]))
    lines = ["| reading | claims held | livelocked trials (spent / >50 / cap) | departures | "
             "fails | switches at the other value |", "|---|---|---|---|---|---|"]
    for r in runs:
        fails = ", ".join(sorted(c for c, v in r["verdicts"].items() if v == "fails"))
        other = ", ".join(k.split(".")[1] + ("=" + json.dumps(r["reading"][k])
                                             if k == "explorer.attach_rule" else "")
                          for k in KEYS if r["reading"][k] != LITERAL[k])
        lines.append(f"| {r['name']} | {r['held']}/{r['measured']} | {r['livelocks']} "
                     f"({r['spent']} / {r['over50']} / {r['time_cap']}) | {r['departures']} "
                     f"| {fails or '-'} | {other or '(the literal reading)'} |")
    return lines


def pareto(stage: str) -> list[dict[str, object]]:
    """A stage's readings that no other beats on all of claims held (more), livelocked
    trials (fewer) and departures (fewer)."""
    runs = [r for r in all_runs() if r["stage"] == stage]

    def key(r: dict[str, object]) -> tuple[int, int, int]:
        return (-int(r["held"]), int(r["livelocks"]), int(r["departures"]))

    def beaten(r: dict[str, object]) -> bool:
        return any(all(a <= b for a, b in zip(key(o), key(r), strict=True)) and key(o) != key(r)
                   for o in runs)

    return sorted((r for r in runs if not beaten(r)), key=key)


def pareto_table(stage: str) -> list[str]:
    """The Pareto set of a stage as a table."""
    lines = ["| reading | claims held | livelocked trials | departures |", "|---|---|---|---|"]
    lines += [f"| {r['name']} | {r['held']}/{r['measured']} | {r['livelocks']} | "
              f"{r['departures']} |" for r in pareto(stage)]
    return lines


def mechanism_rows(db: Path) -> list[str]:
    """Where a reading's time and flight go, per condition (ceiling beacons): the end's
    parts (launching, redeploy waits, searching), redeployments, the end reasons, the
    flight's parts and the beacon-to-flight seconds: what the failing claims rest on."""
    import statistics as st
    from collections import Counter, defaultdict

    from beaconswarm.study.store import Store

    by = defaultdict(list)
    for r in Store(db).rows():
        if r["status"] == "ok" and r["beacon_mode"] == "ceiling":
            by[(r["group_name"], r["ilp_s"])].append(r["metrics"])
    lines = ["| condition | ILP (s) | end (s): launching + redeploy waits + searching | "
             "redeployments | exhausted / complete | flight (s): hold + redeploy + travel + "
             "other | beacon s / flight s |", "|---|---|---|---|---|---|---|"]
    for (group, ilp), ms in sorted(by.items()):
        def mean(get: object, ms: list = ms) -> float:
            return st.mean(get(m) for m in ms)
        t = {p: mean(lambda m, p=p: m["time_parts_s"][p]) for p in ms[0]["time_parts_s"]}
        f = {p: mean(lambda m, p=p: m["flight_parts_s"][p]) for p in ms[0]["flight_parts_s"]}
        flight = mean(lambda m: m["flight_time_s"])
        other = flight - f["hold"] - f["redeploy"] - f["travel"]
        ends = Counter(m["end_reason"] for m in ms)
        beacon = mean(lambda m: sum(m["beacon_parts_s"].values()))
        lines.append(f"| {group} | {ilp:g} | {mean(lambda m: m['sim_time_s']):.0f}: "
                     f"{t['launching']:.0f} + {t['redeploy_wait']:.0f} + "
                     f"{t['searching']:.0f} | {mean(lambda m: m['redeployments']):.1f} | "
                     f"{ends['exhausted']} / {ends['complete']} of {len(ms)} | {flight:.0f}: "
                     f"{f['hold']:.0f} + {f['redeploy']:.0f} + {f['travel']:.0f} + "
                     f"{other:.0f} | {beacon / flight:.2f} |")
    return lines


def mechanisms(args: argparse.Namespace) -> None:
    """Prints the mechanism table of one reading's study."""
    print("\n".join(mechanism_rows(Path(args.db))))


def alone_table() -> list[str]:
    """Stage 2's first step: every switch flipped alone from the default (s0), on the same
    buildings: the claims it gains and loses, and its livelocked trials. The census row
    that keeps (or not) each departure of the default."""
    runs = {r["name"]: r for r in all_runs() if r["stage"] == "sequential"}
    base = runs.get("s0")
    if base is None:
        return []
    lines = ["| flipped alone | claims held (default: "
             f"{base['held']}) | livelocked trials (spent / >50 / cap) | claims gained | "
             "claims lost |", "|---|---|---|---|---|"]
    for name, r in runs.items():
        if not name.startswith("s1-"):
            continue
        gained = sorted(c for c, v in r["verdicts"].items()
                        if v == "holds" and base["verdicts"].get(c) != "holds")
        lost = sorted(c for c, v in r["verdicts"].items()
                      if v != "holds" and base["verdicts"].get(c) == "holds")
        lines.append(f"| `{name[3:]}` | {r['held']} | {r['livelocks']} ({r['spent']} / "
                     f"{r['over50']} / {r['time_cap']}) | {', '.join(gained) or '-'} | "
                     f"{', '.join(lost) or '-'} |")
    return lines


def selection_lines() -> list[str]:
    """The rule's outcome: the most literal stage-2 reading that holds every claim with no
    livelock, or that none does (and where the mechanisms are)."""
    runs = [r for r in all_runs() if r["stage"] == "sequential"]
    if not runs:
        return []
    whole = [r for r in runs if r["held"] == r["measured"] and r["livelocks"] == 0]
    if whole:
        best = min(whole, key=lambda r: r["departures"])
        return ["## Selection", "", f"**{best['name']}** holds every claim with no livelock "
                f"and has the fewest departures ({best['departures']}).", ""]
    top = max(r["held"] for r in runs)
    return ["## Selection", "",
            f"No reading of stage 2 holds every claim with no livelocked trial (the most held: "
            f"{top} of {runs[0]['measured']}). By the rule, the default stays; the Pareto set "
            "is above, and each claim that no reading holds has its mechanism in "
            "[mechanisms.md](mechanisms.md).", ""]


def effects(_: argparse.Namespace) -> None:
    """Prints stage 1's main effects."""
    print("\n".join(effects_table()))


def page(_: argparse.Namespace) -> None:
    """Writes docs/results/readings/results.md from runs.csv."""
    stages = {r["stage"] for r in all_runs()}
    lines = ["# The readings search: results", "",
             "Made by `python scripts/readings-search.py page` from [runs.csv](runs.csv); "
             "the rule and the design are [README.md](README.md). A reading's claims are the "
             "ledger's rows (`python/beaconswarm/study/claims.py`); livelocked trials have a "
             "spent battery, over 50 collisions or the time cap.", ""]
    if "screen" in stages:
        lines += ["## Stage 1: screening (10 trials per condition, base seed 3601)", "",
                  "Main effects over the 64 readings of the design: the mean difference, "
                  "readings with the switch at its other value minus readings with the "
                  "paper's, in ledger rows held (in all, and per family of claims) and "
                  "livelocked trials (of 460).", "", *effects_table(), "",
                  "Every reading, best first:", "", *runs_table("screen"), ""]
    for stage, title in (("sequential", "Stage 2: sequential (20 trials per condition, "
                                        "base seed 3602)"),
                         ("confirm", "Stage 4: confirmation (100 trials per condition, "
                                     "base seed 3603)")):
        if stage in stages:
            lines += [f"## {title}", "", *runs_table(stage), ""]
            if stage == "sequential":
                lines += ["Each switch flipped alone from the default (step 1; the default's "
                          "own row is s0), on the same buildings: the census of every "
                          "departure on the ledger.", "", *alone_table(), ""]
                lines += ["The Pareto set of stage 2 (claims held, livelocked trials, "
                          "departures):", "", *pareto_table(stage), ""]
    lines += selection_lines()
    (DOCS / "results.md").write_text("\n".join(lines), encoding="utf-8")
    print(f"{DOCS / 'results.md'} written")


def main() -> None:
    """The command line."""
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    for cmd, trials in (("screen", 10), ("sequential", 20), ("confirm", 100)):
        p = sub.add_parser(cmd)
        p.add_argument("--trials", type=int, default=trials)
        p.add_argument("--workers", type=int, default=1)
        if cmd == "sequential":
            p.add_argument("--steps", type=int, default=3)
        if cmd == "confirm":
            p.add_argument("name")
    sub.add_parser("effects")
    sub.add_parser("mechanisms").add_argument("db")
    sub.add_parser("page")
    args = ap.parse_args()
    commands = {"screen": screen, "sequential": sequential, "confirm": confirm,
                "effects": effects, "page": page, "mechanisms": mechanisms}
    commands[args.cmd](args)


if __name__ == "__main__":
    main()
