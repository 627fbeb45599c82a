"""The departure census (issue 21): each switch of a departure from the paper's text,
flipped alone, and the `paper` profile, against the defaults on the same buildings.

A study opts in by naming its groups `ENVIRONMENT.VARIANT`, with one `ENVIRONMENT.default`
group per environment (experiments/departures.toml). Conditions of one environment and ILP
fly the same buildings whatever their variant (trial seeds leave model values and profiles
out), so a variant's trials pair with the default's by seed. Per environment and variant
the table gives coverage and complete share (with the paired difference from the default
and its 95 % interval), the change of flight time, collisions, coverage time and energy
from the shortest to the longest ILP (the paper's comparisons; 95 % bootstrap intervals),
and the livelock classes: explorers that flew until their battery was spent, trials of
more than 50 collisions, trials that reached the time cap.
"""

from __future__ import annotations

import csv
import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

BASELINE = "default"
CHANGES = ("flight_time_s", "collisions", "coverage_time_s", "energy_total_j")
COLLISIONS_LIVELOCK = 50  # a trial with more collisions than this counts as livelocked
BOOTSTRAP = 2000
Z95 = 1.959964


@dataclass
class Trial:
    """What the census reads of one stored trial."""

    env: str
    variant: str
    ilp_s: float
    seed: int
    coverage: float
    complete: bool
    flight_time_s: float
    collisions: float
    coverage_time_s: float
    energy_total_j: float
    spent: bool
    time_cap: bool


@dataclass
class Row:
    """One environment and variant of the census."""

    env: str
    variant: str
    trials: int
    coverage: float
    coverage_diff: float | None
    coverage_diff_ci: float | None
    complete: float
    complete_diff: float | None
    short_ilp_s: float
    long_ilp_s: float
    changes: dict[str, tuple[float, float, float]]  # metric -> (change %, low, high)
    spent: int
    over_50_collisions: int
    time_caps: int


def split_group(name: str) -> tuple[str, str] | None:
    """`corridor-high.give_way` as (environment, variant); None if not of that form."""
    env, dot, variant = name.rpartition(".")
    return (env, variant) if dot and env and variant else None


def census_trials(rows: list[dict[str, Any]]) -> list[Trial]:
    """The stored trials of a departure census (finished trials of `ENV.VARIANT` groups)."""
    out = []
    for r in rows:
        names = split_group(r["group_name"])
        m = r.get("metrics")
        if names is None or r["status"] != "ok" or not m:
            continue
        out.append(Trial(env=names[0], variant=names[1], ilp_s=float(r["ilp_s"]),
                         seed=int(r["seed"]), coverage=float(m["coverage"]),
                         complete=bool(m["complete"]),
                         flight_time_s=float(m["flight_time_s"]),
                         collisions=float(m["collisions"]),
                         coverage_time_s=float(m["coverage_time_s"]),
                         energy_total_j=float(m["energy_j"]["total"]),
                         spent=int(m.get("spent_landings", 0)) > 0,
                         time_cap=m["end_reason"] == "time_cap"))
    return out


def is_census(trials: list[Trial]) -> bool:
    """Whether the trials hold a departure census: some environment has a default group."""
    return any(t.variant == BASELINE for t in trials)


def _paired_diff(variant: list[Trial], baseline: list[Trial], key: str) -> tuple[float, float]:
    """Mean paired difference (variant - baseline, by ILP and seed) and its 95 % half-width."""
    base = {(t.ilp_s, t.seed): float(getattr(t, key)) for t in baseline}
    diffs = np.array([float(getattr(t, key)) - base[(t.ilp_s, t.seed)]
                      for t in variant if (t.ilp_s, t.seed) in base])
    if len(diffs) < 2:
        return math.nan, math.nan
    return float(diffs.mean()), float(Z95 * diffs.std(ddof=1) / math.sqrt(len(diffs)))


def _change(short: np.ndarray, long: np.ndarray, rng: np.random.Generator
            ) -> tuple[float, float, float]:
    """Relative change of the mean from `short` to `long` (%), with a 95 % bootstrap interval."""
    if not len(short) or not len(long) or short.mean() == 0:
        return math.nan, math.nan, math.nan
    point = 100 * (long.mean() / short.mean() - 1)
    a = rng.choice(short, (BOOTSTRAP, len(short))).mean(axis=1)
    b = rng.choice(long, (BOOTSTRAP, len(long))).mean(axis=1)
    ratios = 100 * (b / np.where(a == 0, np.nan, a) - 1)
    low, high = np.nanpercentile(ratios, [2.5, 97.5])
    return float(point), float(low), float(high)


def census_rows(trials: list[Trial], seed: int = 21) -> list[Row]:
    """One row per environment and variant, the default first in each environment."""
    rng = np.random.default_rng(seed)
    by: dict[tuple[str, str], list[Trial]] = {}
    for t in trials:
        by.setdefault((t.env, t.variant), []).append(t)
    rows = []
    envs = sorted(dict.fromkeys(t.env for t in trials), key=_env_order)
    for env in envs:
        found = [v for (e, v) in by if e == env]
        variants = sorted(found, key=lambda v: (v != BASELINE, found.index(v)))
        baseline = by.get((env, BASELINE), [])
        for variant in variants:
            rows.append(_row(env, variant, by[(env, variant)], baseline, rng))
    return rows


KIND_ORDER = {"corridor": 0, "open": 1, "mixed": 2}
LEVEL_ORDER = {"low": 0, "medium": 1, "high": 2}


def _env_order(env: str) -> tuple[int, int, str]:
    """Environments in the paper's order: corridors, open spaces, mixed; low to high."""
    kind, _, level = env.partition("-")
    return KIND_ORDER.get(kind, 3), LEVEL_ORDER.get(level, 3), env


def _row(env: str, variant: str, ts: list[Trial], baseline: list[Trial],
         rng: np.random.Generator) -> Row:
    """The census row of one environment and variant."""
    ilps = sorted({t.ilp_s for t in ts})
    short, long = ilps[0], ilps[-1]
    changes = {}
    for key in CHANGES:
        a = np.array([getattr(t, key) for t in ts if t.ilp_s == short], dtype=float)
        b = np.array([getattr(t, key) for t in ts if t.ilp_s == long], dtype=float)
        changes[key] = _change(a, b, rng)
    is_base = variant == BASELINE or not baseline
    cov_d, cov_ci = (None, None) if is_base else _paired_diff(ts, baseline, "coverage")
    comp_d = None if is_base else _paired_diff(ts, baseline, "complete")[0]
    return Row(env=env, variant=variant, trials=len(ts),
               coverage=float(np.mean([t.coverage for t in ts])),
               coverage_diff=cov_d, coverage_diff_ci=cov_ci,
               complete=float(np.mean([t.complete for t in ts])), complete_diff=comp_d,
               short_ilp_s=short, long_ilp_s=long, changes=changes,
               spent=sum(t.spent for t in ts),
               over_50_collisions=sum(t.collisions > COLLISIONS_LIVELOCK for t in ts),
               time_caps=sum(t.time_cap for t in ts))


def write_csv(rows: list[Row], out: Path) -> list[str]:
    """The census as departures.csv (one line per environment and variant)."""
    if not rows:
        return []
    path = out / "departures.csv"
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["environment", "variant", "trials", "coverage", "coverage_diff",
                    "coverage_diff_ci95", "complete", "complete_diff", "short_ilp_s",
                    "long_ilp_s",
                    *(f"{k}_change_pct{s}" for k in CHANGES for s in ("", "_low", "_high")),
                    "spent", "over_50_collisions", "time_caps"])
        for r in rows:
            w.writerow([r.env, r.variant, r.trials, r.coverage, r.coverage_diff,
                        r.coverage_diff_ci, r.complete, r.complete_diff, r.short_ilp_s,
                        r.long_ilp_s, *(v for k in CHANGES for v in r.changes[k]),
                        r.spent, r.over_50_collisions, r.time_caps])
    return [str(path)]


def _pct(change: tuple[float, float, float] | list[float]) -> str:
    """A change as `-23 % [-28, -18]`."""
    point, low, high = change
    if math.isnan(point):
        return "-"
    return f"{point:+.0f} % [{low:+.0f}, {high:+.0f}]"


def _diff(value: float | None, ci: float | None, scale: float = 1.0) -> str:
    """A paired difference as `-0.052 ± 0.011`."""
    if value is None or math.isnan(value):
        return "-"
    text = f"{value * scale:+.3f}"
    return text + (f" ± {ci * scale:.3f}" if ci is not None and not math.isnan(ci) else "")


def markdown(rows: list[dict[str, Any]]) -> list[str]:
    """The census (rows as `describe` gives them) as Markdown: a table per environment."""
    if not rows:
        return []
    lines = ["## Departures from the paper", "",
             "Each switch of a departure from the paper's text flipped alone, and the "
             "`paper` profile, against the defaults on the same buildings (docs/model.md, "
             "\"Departures from the paper\"). Coverage: mean, and the paired difference from "
             "the default ± its 95 % interval. Changes: from the shortest to the longest ILP, "
             "relative change of the mean [95 % bootstrap interval]. Livelocks: trials with a "
             "spent battery / more than 50 collisions / the time cap. Rows in "
             "`departures.csv`.", ""]
    for env in dict.fromkeys(r["env"] for r in rows):
        part = [r for r in rows if r["env"] == env]
        s, lg = part[0]["short_ilp_s"], part[0]["long_ilp_s"]
        lines += [f"### {env} (ILP {s:g} -> {lg:g} s)", "",
                  "| variant | trials | coverage | vs default | complete | vs default | "
                  "flight | collisions | coverage time | energy | livelocks |",
                  "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
        for r in part:
            c = r["changes"]
            lines.append(
                f"| {r['variant']} | {r['trials']} | {r['coverage']:.3f} | "
                f"{_diff(r['coverage_diff'], r['coverage_diff_ci'])} | {r['complete']:.2f} | "
                f"{_diff(r['complete_diff'], None)} | {_pct(c['flight_time_s'])} | "
                f"{_pct(c['collisions'])} | {_pct(c['coverage_time_s'])} | "
                f"{_pct(c['energy_total_j'])} | "
                f"{r['spent']} / {r['over_50_collisions']} / {r['time_caps']} |")
        lines.append("")
    return lines


def describe(rows: list[Row]) -> list[dict[str, Any]]:
    """The rows as plain data (the report's --json)."""
    return [asdict(r) for r in rows]
