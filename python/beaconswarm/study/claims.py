"""The claims ledger (issue 36): each claim of the paper, the statistic that measures it on a
study's trials, its value with a 95 % interval or a p-value, the rule that decides it and
the verdict (`holds`, `fails`, or `not measured` where the study lacks the conditions).

A stage of the report beside the tables (report.py writes `claims.md` and `claims.csv`);
`ledger_from_csv` reads a report's `trials.csv` instead of a database. Environments are
recognised by the frame's kind and level columns, never by group names. The ANOVAs, the
relative changes and Pearson's r are the tables stage's (tables.py); the intervals are
bootstrap intervals over trials, paired by seed where two conditions fly the same buildings.
Every threshold below was fixed before any result was looked at.
"""

from __future__ import annotations

import csv
import math
import zlib
from collections.abc import Callable, Iterable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from beaconswarm.study import departures, tables
from beaconswarm.study import model as study_model
from beaconswarm.study.frame import FLAG_METRICS, METRICS, with_extras
from beaconswarm.study.summary_md import fmt

# ---------------------------------------------------------------- the rules' thresholds
ALPHA = 0.05  # C2: complexity significant below it; C3: the ILP not significant at or above
R_MIN = 0.95  # C4: Pearson's r of mean flight time against mean energy, corridors
HOVER_RATIO_MIN = 3.0  # C6: "several times": more than two (the issue: our 2.6 is below the paper)
HOVER_SPREAD_MAX = 1.25  # C6: largest / smallest ratio across kinds and complexities
MIXED_RISE_MAX = 1.00  # C7: upper 95 % bound of the rise of coverage time, mixed 6 -> 24 s
BUDGET_MIN = 2.5  # C8: beacon seconds / flight seconds, mixed buildings at 6 s
COLLISIONS_LIVELOCK = departures.COLLISIONS_LIVELOCK  # L: a trial over this many collisions
BOOTSTRAP = departures.BOOTSTRAP  # resamples per interval
LEDGER_SEED = 36  # the bootstrap's seed (each claim draws from its own stream)
LEVEL = 0.95

HOLDS, FAILS, UNMEASURED = "holds", "fails", "not measured"
CHANGE_METRICS = tables.CHANGE_METRICS  # flight time, collisions, coverage time, energy
# The paper's direction of each metric from the shortest to the longest ILP (-1: falls).
DIRECTIONS = {"flight_time_s": -1, "collisions": -1, "coverage_time_s": 1,
              "energy_total_j": -1}
WORDS = {"flight_time_s": "flight time", "collisions": "collisions",
         "coverage_time_s": "coverage time", "energy_total_j": "total energy",
         "coverage": "coverage area"}


@dataclass(frozen=True)
class Env:
    """One of the paper's environments: a kind, a level and the paper's swarm size."""

    kind: str
    level: str
    robots: int

    @property
    def name(self) -> str:
        """`corridor-high`, `open-low`; the mixed buildings (medium branching) are `mixed`."""
        return "mixed" if self.kind == "mixed" else f"{self.kind}-{self.level}"


ENVIRONMENTS = (Env("corridor", "low", 20), Env("corridor", "medium", 20),
                Env("corridor", "high", 20), Env("open", "low", 15), Env("open", "medium", 18),
                Env("open", "high", 20), Env("mixed", "medium", 20))

QUOTES = {
    "D": "\"increasing the time between consecutive robot launches significantly lowers "
         "energy consumption by reducing total swarm flight time, while also decreasing "
         "collision probability. As a trade-off, however, the search time increases with "
         "increased inter-launch periods\" (Abstract)",
    "C1": "\"These effects are stronger in more complex environments\" (Abstract); \"the "
          "effects are more pronounced in more complex environments since the swarm will "
          "redeploy to new environment subareas more frequently\" (Sect. 5)",
    "C2": "lower corridor complexity significantly increases coverage time and total energy, "
          "and lowers collisions and coverage area (Sect. 4, corridors: 6x3 two-way ANOVAs; "
          "the numbers are withheld from the project's copy, the claim is issue 36's)",
    "C3": "the ILP has no significant effect on mean coverage area (Sect. 4, per environment "
          "type; withheld from the project's copy, the claim is issue 36's)",
    "C4": "\"The correlation (Pearson's r) between mean total swarm flight time and mean "
          "swarm energy across the 18 conditions was reported\" (Sect. 4; the value is "
          "withheld, issue 36 reads it as r >= 0.95)",
    "C5": "\"the asymptotic reduction of energetic flight quickly levels off, while the "
          "increase in coverage time increases the energy robots use as beacons\"; \"There "
          "exists an optimal inter-launch period that minimises swarm energy cost\" (Sect. 5; "
          "open spaces: the drop from 3 to 6 s, issue 36)",
    "C6": "hovering beacons cost several times the energy of ceiling beacons (\"[the factor "
          "is withheld]\"); \"Different environment types and complexities exhibit similar "
          "efficiency gains\" (Sect. 4)",
    "C7": "mixed buildings' coverage time grows much less from 6 to 24 s than the committed "
          "default's +144 % (issue 36, from the paper's Fig. 10)",
    "C8": "the energy budget: in mixed buildings at 6 s the beacons' seconds are about 3.2 "
          "times the flight seconds (issue 36, implied by the paper's Fig. 10; the default "
          "gave 1.7)",
    "L": "no livelocks: the paper reports no explorer flying until its battery is spent, no "
         "collision storms and no search stopped by a time cap (issue 21's classes)",
}
SECTIONS = {"D": "The ILP's directions", "C1": "Stronger in more complex environments",
            "C2": "Corridor complexity", "C3": "The ILP and coverage area",
            "C4": "Flight time predicts energy", "C5": "Open spaces: the shape of the curves",
            "C6": "Hovering beacons", "C7": "Mixed buildings' coverage time",
            "C8": "The energy budget", "L": "Livelocks"}


@dataclass
class Claim:
    """One row of the ledger."""

    id: str
    section: str
    claim: str  # the claim in words, for this row
    scope: str  # the trials it is measured on
    statistic: str
    rule: str
    verdict: str = UNMEASURED
    value: float | None = None
    low: float | None = None
    high: float | None = None
    p: float | None = None
    shown: str = "-"  # the value as the Markdown shows it
    interval: str = "-"  # the 95 % interval (or p) as the Markdown shows it
    excludes_zero: bool | None = None
    note: str = ""


@dataclass
class Ledger:
    """The claims of one study, with what trials they were measured on."""

    claims: list[Claim]
    source: str
    notes: list[str] = field(default_factory=list)

    def counts(self) -> tuple[int, int, int]:
        """(claims that hold, claims measured, claims not measured)."""
        held = sum(c.verdict == HOLDS for c in self.claims)
        unmeasured = sum(c.verdict == UNMEASURED for c in self.claims)
        return held, len(self.claims) - unmeasured, unmeasured


# ---------------------------------------------------------------- which trials


def baseline(frame: pd.DataFrame, notes: list[str] | None = None) -> pd.DataFrame:
    """The finished trials of generated buildings under one model setting: the default
    (no model values, the default algorithm) where the study has it, else its only one."""
    if frame.empty:
        return frame
    ok = frame[(frame["status"] == "ok") & (frame["map_path"].isna() | (frame["map_path"] == ""))]
    if "model" not in ok or "algorithm" not in ok or ok.empty:
        return ok
    default = study_model.trial_defaults()["algorithm"]
    settings = list(dict.fromkeys(zip(ok["model"], ok["algorithm"], strict=True)))
    chosen = ("", default) if ("", default) in settings else (
        settings[0] if len(settings) == 1 else None)
    if chosen is None:
        if notes is not None:
            notes.append("the study has several model settings and none is the default: "
                         "nothing is measured")
        return ok.iloc[:0]
    if notes is not None and (len(settings) > 1 or chosen != ("", default)):
        label = ", ".join(x for x in (chosen[0], chosen[1]) if x) or "the default"
        notes.append(f"measured on the trials of one model setting: {label}")
    return ok[(ok["model"] == chosen[0]) & (ok["algorithm"] == chosen[1])]


def _one_or(values: Iterable[Any], wanted: Any) -> Any:
    """`wanted` if it is among the values, else their only value, else None."""
    found = list(dict.fromkeys(values))
    return wanted if wanted in found else (found[0] if len(found) == 1 else None)


def environment(base: pd.DataFrame, env: Env, mode: str = "ceiling") -> pd.DataFrame:
    """An environment's trials: its kind and level (for mixed buildings the medium level, or
    the only one), beacon mode, and the paper's swarm size (or the only one)."""
    if base.empty:
        return base
    part = base[(base["kind"] == env.kind) & (base["beacon_mode"] == mode)]
    level = _one_or(part["level"], env.level) if env.kind == "mixed" else env.level
    part = part[part["level"] == level]
    robots = _one_or(part["robots"], env.robots)
    return part[part["robots"] == robots]


def environments(base: pd.DataFrame) -> dict[str, pd.DataFrame]:
    """Every paper environment's ceiling trials (empty where the study has none)."""
    return {env.name: environment(base, env) for env in ENVIRONMENTS}


def of_kind(envs: dict[str, pd.DataFrame], kind: str) -> pd.DataFrame:
    """The trials of every environment of one kind, together."""
    parts = [envs[e.name] for e in ENVIRONMENTS if e.kind == kind and len(envs[e.name])]
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame()


def scope(part: pd.DataFrame, name: str) -> str:
    """An environment's trials in words: name, swarm size, ILPs, trials."""
    if part.empty:
        return f"{name}: no trials"
    ilps = ", ".join(f"{i:g}" for i in sorted(part["ilp_s"].unique()))
    return (f"{name} (level {part['level'].iloc[0]}), {int(part['robots'].iloc[0])} robots, "
            f"ILP {ilps} s, {len(part):,} trials")


def at_ilp(part: pd.DataFrame, ilp: float) -> pd.DataFrame:
    """The trials of one ILP."""
    return part[part["ilp_s"] == ilp]


# ---------------------------------------------------------------- the bootstrap

Statistic = Callable[[list[np.ndarray]], np.ndarray]


def samples(parts: Sequence[pd.DataFrame], columns: str | list[str]
            ) -> tuple[list[np.ndarray], bool]:
    """The parts' values (NaN rows dropped), aligned by seed when every part flies the same
    buildings (the same seeds, each once): then paired."""
    seeds = [p["seed"].tolist() for p in parts]
    paired = len(parts) > 1 and all(len(set(s)) == len(s) and set(s) == set(seeds[0])
                                    for s in seeds)
    if paired:
        order = sorted(seeds[0])
        arrays = [p.set_index("seed").loc[order, columns].to_numpy(dtype=float) for p in parts]
        keep = np.logical_and.reduce([complete_rows(a) for a in arrays])
        return [a[keep] for a in arrays], True
    arrays = [p[columns].to_numpy(dtype=float) for p in parts]
    return [a[complete_rows(a)] for a in arrays], False


def complete_rows(values: np.ndarray) -> np.ndarray:
    """Which rows (trials) have no NaN."""
    missing = np.isnan(values)
    return ~(missing.any(axis=1) if values.ndim == 2 else missing)


def point(values: list[np.ndarray], statistic: Statistic) -> float:
    """The statistic of the samples themselves."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return float(statistic([v[None, ...] for v in values])[0])


def bootstrap(values: list[np.ndarray], statistic: Statistic, paired: bool, key: str
              ) -> tuple[float, float]:
    """The 95 % percentile interval of the statistic over resampled trials (NaN if none)."""
    if any(len(v) < 2 for v in values):
        return math.nan, math.nan
    rng = np.random.default_rng([LEDGER_SEED, zlib.crc32(key.encode())])
    if paired:
        idx = rng.integers(0, len(values[0]), (BOOTSTRAP, len(values[0])))
        draws = [v[idx] for v in values]
    else:
        draws = [v[rng.integers(0, len(v), (BOOTSTRAP, len(v)))] for v in values]
    with np.errstate(divide="ignore", invalid="ignore"):
        stats = statistic(draws)
    stats = stats[np.isfinite(stats)]
    if not len(stats):
        return math.nan, math.nan
    low, high = np.percentile(stats, [100 * (1 - LEVEL) / 2, 100 * (1 + LEVEL) / 2])
    return float(low), float(high)


def relative_change(xs: list[np.ndarray]) -> np.ndarray:
    """(mean of the second - mean of the first) / mean of the first."""
    return xs[1].mean(-1) / xs[0].mean(-1) - 1


def mean_ratio(xs: list[np.ndarray]) -> np.ndarray:
    """Mean of the first over mean of the second."""
    return xs[0].mean(-1) / xs[1].mean(-1)


def mean_difference(xs: list[np.ndarray]) -> np.ndarray:
    """Mean of the first minus mean of the second."""
    return xs[0].mean(-1) - xs[1].mean(-1)


def drops_difference(xs: list[np.ndarray]) -> np.ndarray:
    """(mean 1 - mean 2) - (mean 2 - mean 3): the first drop less the second."""
    a, b, c = (x.mean(-1) for x in xs)
    return (a - b) - (b - c)


def sum_ratio(xs: list[np.ndarray]) -> np.ndarray:
    """Sum of the first column over sum of the second (trials of one sample)."""
    return xs[0][..., 0].sum(-1) / xs[0][..., 1].sum(-1)


def known(value: float | None) -> bool:
    """Whether a value is a finite number."""
    return value is not None and math.isfinite(value)


def pct(value: float | None) -> str:
    """A relative change as `-23.4 %`."""
    return f"{100 * value:+.1f} %" if known(value) else "-"


def pct_interval(low: float, high: float) -> str:
    """An interval of relative changes as `[-28.1, -18.0] %`."""
    return f"[{100 * low:+.1f}, {100 * high:+.1f}] %" if known(low) else "-"


def num_interval(low: float, high: float) -> str:
    """An interval of plain numbers."""
    return f"[{fmt(low)}, {fmt(high)}]" if known(low) else "-"


def optional(value: float) -> float | None:
    """A finite float, or None."""
    return value if known(value) else None


def verdict(ok: bool) -> str:
    """`holds` or `fails`."""
    return HOLDS if ok else FAILS


# ---------------------------------------------------------------- D: the directions


@dataclass
class Change:
    """The relative change of a metric's mean from the shortest to the longest ILP."""

    short: float
    long: float
    value: float | None
    low: float
    high: float
    paired: bool
    n: tuple[int, int]


def change(part: pd.DataFrame, metric: str, key: str, short: float | None = None,
           long: float | None = None) -> Change | None:
    """The change from `short` to `long` (default: the shortest and longest ILP), with its
    bootstrap interval; None without both ILPs."""
    ilps = sorted(part["ilp_s"].unique()) if len(part) else []
    short = ilps[0] if short is None and len(ilps) > 1 else short
    long = ilps[-1] if long is None and len(ilps) > 1 else long
    if short is None or long is None or short not in ilps or long not in ilps:
        return None
    values, paired = samples([at_ilp(part, short), at_ilp(part, long)], metric)
    value = tables._ratio_change(float(values[0].mean()), float(values[1].mean())) \
        if all(len(v) for v in values) else None
    low, high = bootstrap(values, relative_change, paired, key)
    return Change(short, long, value, low, high, paired, (len(values[0]), len(values[1])))


def change_scope(name: str, part: pd.DataFrame, c: Change) -> str:
    """Where a change was measured, in words."""
    how = "paired by seed" if c.paired else "independent buildings"
    return (f"{name}, {int(part['robots'].iloc[0])} robots, ILP {c.short:g} -> {c.long:g} s, "
            f"{c.n[0]} + {c.n[1]} trials ({how})")


def direction_claims(envs: dict[str, pd.DataFrame]
                     ) -> tuple[list[Claim], dict[tuple[str, str], Change]]:
    """D-ENV-METRIC: each metric's change shortest -> longest ILP has the paper's sign."""
    rows, changes = [], {}
    for env in ENVIRONMENTS:
        part = envs[env.name]
        for metric in CHANGE_METRICS:
            sign = DIRECTIONS[metric]
            cid = f"D-{env.name}-{metric}"
            verb = ("rise" if sign > 0 else "fall") + ("" if metric == "collisions" else "s")
            row = Claim(cid, "D", f"{env.name}: {WORDS[metric]} {verb} from the shortest to "
                        "the longest ILP", scope(part, env.name),
                        f"relative change of the mean {WORDS[metric]}, shortest -> longest ILP",
                        f"holds when the change is {'> 0' if sign > 0 else '< 0'} (the "
                        "interval need not exclude 0)")
            c = change(part, metric, cid)
            if c is None or c.value is None:
                row.note = "needs two ILPs" if c is None else "the shortest ILP's mean is 0"
            else:
                changes[(env.name, metric)] = c
                row.scope = change_scope(env.name, part, c)
                row.value, row.low, row.high = c.value, optional(c.low), optional(c.high)
                row.shown, row.interval = pct(c.value), pct_interval(c.low, c.high)
                row.verdict = verdict(sign * c.value > 0)
                if known(c.low):
                    row.excludes_zero = bool(c.low > 0 or c.high < 0)
            rows.append(row)
    return rows, changes


# ---------------------------------------------------------------- C1: stronger where complex


def saving(changes: dict[tuple[str, str], Change], name: str, metric: str) -> float | None:
    """The relative saving (minus the change) of an environment, None if unmeasured."""
    c = changes.get((name, metric))
    return None if c is None or c.value is None else -c.value


def open_saving(changes: dict[tuple[str, str], Change], metric: str) -> tuple[float | None, int]:
    """The mean saving of the open-space densities measured, and how many they are."""
    found = [s for e in ENVIRONMENTS if e.kind == "open"
             if (s := saving(changes, e.name, metric)) is not None]
    return (float(np.mean(found)) if found else None), len(found)


def ordering_claim(cid: str, claim: str, statistic: str, named: list[tuple[str, float | None]]
                   ) -> Claim:
    """A claim that the named savings are in strictly decreasing order."""
    row = Claim(cid, "C1", claim, ", ".join(n for n, _ in named), statistic,
                "holds when the point estimates are in this order (strictly); intervals: "
                "the D rows")
    missing = [n for n, v in named if v is None]
    if missing:
        row.note = "not measured: " + ", ".join(missing)
        return row
    values = [float(v or 0.0) for _, v in named]
    row.shown = " > ".join(f"{n} {100 * v:.1f} %" for (n, _), v in zip(named, values,
                                                                       strict=True))
    row.verdict = verdict(all(a > b for a, b in zip(values, values[1:], strict=False)))
    return row


def ranges_note(changes: dict[tuple[str, str], Change], metric: str) -> str:
    """Each environment's ILP range, where they differ (a saving is over its own range)."""
    spans = {name: f"{c.short:g} -> {c.long:g} s" for (name, m), c in changes.items()
             if m == metric}
    if len(set(spans.values())) < 2:
        return ""
    return "each over its own ILP range: " + ", ".join(f"{n} {s}" for n, s in spans.items())


def complexity_claims(changes: dict[tuple[str, str], Change]) -> list[Claim]:
    """C1: the savings of flight time and energy are larger in more complex environments."""
    rows = []
    for metric, short in (("flight_time_s", "flight"), ("energy_total_j", "energy")):
        what = f"relative saving of {WORDS[metric]}, shortest -> longest ILP"
        mean_open, n_open = open_saving(changes, metric)
        open_name = f"open (mean of {n_open} densities)" if n_open else "open"
        kinds = ordering_claim(
            f"C1-{short}-kinds", f"the {WORDS[metric]} saved is largest in high-complexity "
            "corridors, then mixed buildings, then open spaces", what,
            [("corridor-high", saving(changes, "corridor-high", metric)),
             ("mixed", saving(changes, "mixed", metric)), (open_name, mean_open)])
        compared = ("corridor-high", "mixed", "open-low", "open-medium", "open-high")
        kinds.note = kinds.note or ranges_note(
            {k: c for k, c in changes.items() if k[0] in compared}, metric)
        rows.append(kinds)
        rows.append(ordering_claim(
            f"C1-{short}-corridors", f"in corridors the {WORDS[metric]} saved grows with "
            "complexity", what,
            [(f"corridor-{lv}", saving(changes, f"corridor-{lv}", metric))
             for lv in ("high", "medium", "low")]))
    return rows


# ---------------------------------------------------------------- C2, C3: the ANOVAs


def anova_term(part: pd.DataFrame, metric: str, term: str
               ) -> tuple[dict[str, Any] | None, str | None, str]:
    """The tables stage's ANOVA of a metric, its row for `term`, why not, and the design."""
    if part.empty:
        return None, "no trials", "-"
    result, why = tables.anova(part, metric)
    if result is None:
        return None, why, "-"
    found = [t for t in result["terms"] if t["term"] == term]
    return (found[0] if found else None), (None if found else f"no {term} term"), \
        result["design"]


# C2: the metric, and the sign of low minus high the claim states.
C2_METRICS = (("coverage_time_s", 1), ("energy_total_j", 1), ("collisions", -1),
              ("coverage", -1))


def corridor_complexity_claims(envs: dict[str, pd.DataFrame]) -> list[Claim]:
    """C2: complexity's ANOVA main effect, and the low - high difference's sign."""
    corridors = of_kind(envs, "corridor")
    low, high = envs["corridor-low"], envs["corridor-high"]
    rows = []
    for metric, sign in C2_METRICS:
        cid = f"C2-{metric}"
        row = Claim(cid, "C2", f"lower corridor complexity {'raises' if sign > 0 else 'lowers'}"
                    f" {WORDS[metric]}", scope_of_kind(corridors, "corridor"),
                    f"mean {WORDS[metric]}, low minus high complexity (all ILPs); the "
                    "ANOVA's complexity main effect",
                    f"holds when p < {ALPHA:g} and the difference is "
                    f"{'> 0' if sign > 0 else '< 0'}")
        term, why, design = anova_term(corridors, metric, "level")
        if low.empty or high.empty or term is None or term["p"] is None:
            row.note = why or "needs low and high complexity"
            rows.append(row)
            continue
        values, paired = samples([low, high], metric)
        diff = point(values, mean_difference)
        lo, hi = bootstrap(values, mean_difference, paired, cid)
        row.value, row.low, row.high, row.p = diff, optional(lo), optional(hi), term["p"]
        row.shown = fmt(diff)
        row.interval = f"{num_interval(lo, hi)}; p = {fmt(term['p'])} ({design})"
        row.verdict = verdict(term["p"] < ALPHA and sign * diff > 0)
        rows.append(row)
    return rows


def scope_of_kind(part: pd.DataFrame, kind: str) -> str:
    """A kind's trials in words: levels, ILPs, trials."""
    if part.empty:
        return f"{kind}: no trials"
    levels = ", ".join(dict.fromkeys(
        sorted(part["level"].unique(), key=lambda v: tables.LEVEL_ORDER.get(v, 3))))
    ilps = ", ".join(f"{i:g}" for i in sorted(part["ilp_s"].unique()))
    return f"{kind}: levels {levels}; ILP {ilps} s; {len(part):,} trials"


def coverage_ilp_claims(envs: dict[str, pd.DataFrame]) -> list[Claim]:
    """C3: per kind, the ANOVA's ILP main effect on coverage is not significant."""
    rows = []
    for kind in ("corridor", "open", "mixed"):
        part = of_kind(envs, kind)
        row = Claim(f"C3-{kind}", "C3", f"{kind}: the ILP has no significant effect on mean "
                    "coverage area", scope_of_kind(part, kind),
                    "ANOVA of coverage area: the ILP's main effect (F, p)",
                    f"holds when p >= {ALPHA:g}")
        term, why, design = anova_term(part, "coverage", "ilp")
        if term is None or term["p"] is None:
            row.note = why or "the ANOVA gives no p"
        else:
            row.value, row.p = term["F"], term["p"]
            row.shown = f"F = {fmt(term['F'])} (df {term['df']:g}, {term['df_resid']:g})"
            row.interval = f"p = {fmt(term['p'])} ({design})"
            row.verdict = verdict(term["p"] >= ALPHA)
        rows.append(row)
    return rows


# ---------------------------------------------------------------- C4: Pearson's r


def fisher_interval(r: float, n: int) -> tuple[float, float]:
    """The 95 % interval of Pearson's r by Fisher's z (NaN below four conditions)."""
    if n < 4 or abs(r) >= 1:
        return (r, r) if abs(r) >= 1 else (math.nan, math.nan)
    from scipy.stats import norm

    z, half = math.atanh(r), float(norm.ppf((1 + LEVEL) / 2)) / math.sqrt(n - 3)
    return math.tanh(z - half), math.tanh(z + half)


def correlation_claim(envs: dict[str, pd.DataFrame]) -> Claim:
    """C4: across the corridor conditions mean flight time predicts mean energy."""
    corridors = of_kind(envs, "corridor")
    row = Claim("C4", "C4", "across the corridor conditions, mean flight time predicts mean "
                "total energy", scope_of_kind(corridors, "corridor"),
                "Pearson's r of the conditions' mean flight time and mean total energy",
                f"holds when r >= {R_MIN:g}; 95 % interval by Fisher's z")
    if corridors.empty:
        row.note = "no corridor trials"
        return row
    found = tables.Report(study={}, conditions=[])
    tables.correlations(tables.condition_summary(corridors), found)
    result = [c for c in found.correlations if c["scope"] == "all conditions"]
    if not result:
        row.note = "fewer than three conditions with distinct means"
        return row
    r, n = result[0]["r"], result[0]["n_conditions"]
    low, high = fisher_interval(r, n)
    row.value, row.low, row.high, row.p = r, optional(low), optional(high), result[0]["p"]
    row.shown, row.interval = f"r = {r:.3f} ({n} conditions)", num_interval(low, high)
    row.verdict = verdict(r >= R_MIN)
    return row


# ---------------------------------------------------------------- C5: open spaces' curves

C5_ILPS = (3.0, 6.0, 12.0)


def open_drop_claims(envs: dict[str, pd.DataFrame]) -> list[Claim]:
    """C5: per density, flight time drops more from 3 to 6 s than from 6 to 12 s."""
    rows = []
    for env in (e for e in ENVIRONMENTS if e.kind == "open"):
        part, cid = envs[env.name], f"C5-flight-{env.level}"
        row = Claim(cid, "C5", f"{env.name}: flight time's largest drop is from 3 to 6 s, "
                    "then it levels off", scope(part, env.name),
                    "mean flight time: drop 3 -> 6 s minus drop 6 -> 12 s (s)",
                    "holds when the drop from 3 to 6 s is larger than that from 6 to 12 s")
        parts = [at_ilp(part, i) for i in C5_ILPS]
        if any(p.empty for p in parts):
            row.note = "needs ILPs 3, 6 and 12 s"
            rows.append(row)
            continue
        values, paired = samples(parts, "flight_time_s")
        means = [float(v.mean()) for v in values]
        diff = point(values, drops_difference)
        low, high = bootstrap(values, drops_difference, paired, cid)
        row.value, row.low, row.high = diff, optional(low), optional(high)
        row.shown = (f"{fmt(diff)} (drops {fmt(means[0] - means[1])} and "
                     f"{fmt(means[1] - means[2])} s)")
        row.interval = num_interval(low, high)
        row.verdict = verdict(diff > 0)
        rows.append(row)
    return rows


def open_convex_claim(envs: dict[str, pd.DataFrame]) -> Claim:
    """C5: at medium density the energy's minimum over the ILPs is an interior one."""
    part = envs["open-medium"]
    row = Claim("C5-energy-medium", "C5", "open-medium: energy is convex in the ILP (an "
                "optimal ILP inside the range)", scope(part, "open-medium"),
                "the ILP of the smallest mean total energy (kJ at each ILP)",
                "holds when the minimum of the condition means lies at an interior ILP, "
                "strictly below both ends")
    means = part.groupby("ilp_s")["energy_total_j"].mean().sort_index() if len(part) else None
    if means is None or len(means) < 3:
        row.note = "needs three ILPs"
        return row
    best = float(means.idxmin())
    row.value = best
    row.shown = f"{best:g} s (" + ", ".join(f"{i:g} s: {fmt(m / 1000)}"
                                             for i, m in means.items()) + " kJ)"
    inside = means.index[0] < best < means.index[-1]
    row.verdict = verdict(inside and means.min() < min(means.iloc[0], means.iloc[-1]))
    return row


# ---------------------------------------------------------------- C6: hovering beacons


def hover_pairs(base: pd.DataFrame) -> list[tuple[str, float, pd.DataFrame, pd.DataFrame]]:
    """(environment, ILP, hover trials, ceiling trials) for each hover condition that has a
    ceiling condition of the same kind, level, swarm size and ILP."""
    if base.empty:
        return []
    hover = base[base["beacon_mode"] == "hover"]
    out = []
    for (kind, level, robots, ilp), part in hover.groupby(["kind", "level", "robots",
                                                          "ilp_s"], sort=True):
        ceiling = base[(base["beacon_mode"] == "ceiling") & (base["kind"] == kind) &
                       (base["level"] == level) & (base["robots"] == robots) &
                       (base["ilp_s"] == ilp)]
        if len(ceiling):
            name = "mixed" if kind == "mixed" and level == "medium" else f"{kind}-{level}"
            out.append((name, float(ilp), part, ceiling))
    return out


def hover_claims(base: pd.DataFrame) -> list[Claim]:
    """C6: hover/ceiling energy >= 2 everywhere, and similar across kinds."""
    rows, ratios, kinds = [], [], set()
    for name, ilp, hover, ceiling in hover_pairs(base):
        cid = f"C6-{name}-{ilp:g}s"
        values, paired = samples([hover, ceiling], "energy_total_j")
        ratio = point(values, mean_ratio)
        low, high = bootstrap(values, mean_ratio, paired, cid)
        how = "paired by seed" if paired else "independent buildings"
        rows.append(Claim(cid, "C6", f"{name} at {ilp:g} s: hovering beacons cost several "
                          "times the energy of ceiling beacons",
                          f"{name}, {int(hover['robots'].iloc[0])} robots, ILP {ilp:g} s, "
                          f"{len(values[0])} + {len(values[1])} trials ({how})",
                          "mean total energy, hover over ceiling",
                          f"holds when the ratio is >= {HOVER_RATIO_MIN:g}",
                          verdict(ratio >= HOVER_RATIO_MIN), ratio, optional(low),
                          optional(high), shown=f"{ratio:.2f}",
                          interval=num_interval(low, high)))
        ratios.append(ratio)
        kinds.add(str(hover["kind"].iloc[0]))
    if not rows:
        rows.append(Claim("C6-ratio", "C6", "hovering beacons cost several times the energy "
                          "of ceiling beacons", "no hover condition with a matching ceiling one",
                          "mean total energy, hover over ceiling",
                          f"holds when the ratio is >= {HOVER_RATIO_MIN:g}",
                          note="the study has no hover condition"))
    rows.append(spread_claim(ratios, kinds))
    return rows


def spread_claim(ratios: list[float], kinds: set[str]) -> Claim:
    """C6: the hover ratios are similar in every environment type and complexity."""
    row = Claim("C6-similar", "C6", "the gains are similar in every environment type and "
                "complexity", f"hover conditions: {len(ratios)}, in kinds: {len(kinds)}",
                "largest over smallest hover/ceiling energy ratio",
                f"holds when it is <= {HOVER_SPREAD_MAX:g}; not measured with fewer than "
                "two kinds")
    if len(kinds) < 2:
        row.note = "hover conditions in fewer than two kinds of building"
        return row
    spread = max(ratios) / min(ratios)
    row.value, row.shown = spread, f"{spread:.2f} ({min(ratios):.2f} to {max(ratios):.2f})"
    row.verdict = verdict(spread <= HOVER_SPREAD_MAX)
    return row


# ---------------------------------------------------------------- C7, C8: mixed buildings


def mixed_rise_claim(envs: dict[str, pd.DataFrame]) -> Claim:
    """C7: mixed coverage time rises from 6 to 24 s by clearly less than +100 %."""
    part = envs["mixed"]
    row = Claim("C7", "C7", "mixed buildings' coverage time grows much less from 6 to 24 s "
                "than the default's +144 %", scope(part, "mixed"),
                "relative change of the mean coverage time, 6 -> 24 s",
                f"holds when the upper 95 % bound is below {pct(MIXED_RISE_MAX)}")
    c = change(part, "coverage_time_s", "C7", 6.0, 24.0)
    if c is None or c.value is None or not known(c.high):
        row.note = "needs ILPs 6 and 24 s"
        return row
    row.scope = change_scope("mixed", part, c)
    row.value, row.low, row.high = c.value, optional(c.low), optional(c.high)
    row.shown, row.interval = pct(c.value), pct_interval(c.low, c.high)
    row.verdict = verdict(c.high < MIXED_RISE_MAX)
    return row


def model_value(condition: str, key: str) -> float:
    """A model parameter of a condition: its own value, its profile's, or the default."""
    values, _ = study_model.parse_spec(condition)
    if key in values:
        return float(values[key])
    if "profile" in values:
        from beaconswarm import core

        for p in core.profiles():
            for v in p["values"] if p["name"] == values["profile"] else []:
                if v["key"] == f"model.{key}":
                    return float(v["value"])
    return float(study_model.reference()[key]["default"])


def beacon_seconds(part: pd.DataFrame) -> pd.Series:
    """Each ceiling trial's beacon seconds: its beacon energy over a beacon's power."""
    power = part["condition"].map(lambda c: model_value(c, "energy.beacon_electronics_w"))
    return part["energy_beacon_j"] / power


def budget_claim(envs: dict[str, pd.DataFrame]) -> Claim:
    """C8: in mixed buildings at 6 s the beacons' seconds are >= 2.5 x the flight seconds."""
    part = at_ilp(envs["mixed"], 6.0)
    row = Claim("C8", "C8", "mixed buildings at 6 s: the beacons' seconds are about 3.2 times "
                "the flight seconds", scope(part, "mixed at 6 s"),
                "summed beacon seconds (beacon energy / beacon power) over summed flight "
                "seconds", f"holds when the ratio is >= {BUDGET_MIN:g}")
    if part.empty:
        row.note = "needs mixed buildings at 6 s"
        return row
    trials = part.assign(beacon_s=beacon_seconds(part))
    values, _ = samples([trials], ["beacon_s", "flight_time_s"])
    ratio = point(values, sum_ratio)
    low, high = bootstrap(values, sum_ratio, False, "C8")
    row.value, row.low, row.high = ratio, optional(low), optional(high)
    row.shown, row.interval = f"{ratio:.2f}", num_interval(low, high)
    row.verdict = verdict(ratio >= BUDGET_MIN)
    return row


# ---------------------------------------------------------------- L: livelocks


def livelock_counts(part: pd.DataFrame) -> dict[str, int | None]:
    """Trials with a spent battery (None where not recorded), over 50 collisions, capped."""
    spent = None
    if "spent_landings" in part and part["spent_landings"].notna().any():
        spent = int((part["spent_landings"] > 0).sum())
    return {"spent": spent,
            "collisions": int((part["collisions"] > COLLISIONS_LIVELOCK).sum()),
            "time_cap": int((part["end_reason"] == "time_cap").sum())}


def livelock_claim(name: str, part: pd.DataFrame) -> Claim:
    """L-ENV: no trial of the environment is livelocked."""
    row = Claim(f"L-{name}", "L", f"{name}: no livelocked trial", scope(part, name),
                f"trials with a spent battery / over {COLLISIONS_LIVELOCK} collisions / "
                "stopped by the time cap",
                "holds when every count is 0 (spent batteries only where the trials record "
                "them)")
    if part.empty:
        row.note = "no trials"
        return row
    counts = livelock_counts(part)
    row.value = float(sum(v for v in counts.values() if v is not None))
    row.shown = " / ".join("n/a" if v is None else str(v) for v in counts.values())
    row.verdict = verdict(row.value == 0)
    if counts["spent"] is None:
        row.note = "spent batteries not recorded (no spent_landings): the verdict counts " \
                   "the other two classes"
    return row


def livelock_claims(base: pd.DataFrame, envs: dict[str, pd.DataFrame]) -> list[Claim]:
    """L: one row per paper environment, and one per hover environment measured."""
    rows = [livelock_claim(e.name, envs[e.name]) for e in ENVIRONMENTS]
    for env in ENVIRONMENTS:
        hover = environment(base, env, "hover")
        if len(hover):
            rows.append(livelock_claim(f"{env.name}-hover", hover))
    return rows


# ---------------------------------------------------------------- the ledger


def ledger(frame: pd.DataFrame, source: str) -> Ledger:
    """Every claim of the paper measured on a trial frame (frame.py's columns)."""
    notes: list[str] = []
    base = baseline(frame, notes)
    envs = environments(base)
    rows, changes = direction_claims(envs)
    rows += complexity_claims(changes)
    rows += corridor_complexity_claims(envs)
    rows += coverage_ilp_claims(envs)
    rows.append(correlation_claim(envs))
    rows += open_drop_claims(envs)
    rows.append(open_convex_claim(envs))
    rows += hover_claims(base)
    rows.append(mixed_rise_claim(envs))
    rows.append(budget_claim(envs))
    rows += livelock_claims(base, envs)
    return Ledger(rows, source, notes)


def with_spent(frame: pd.DataFrame, rows: list[dict[str, Any]]) -> pd.DataFrame:
    """The frame with each trial's spent-battery landings from the stored rows (NaN where
    a trial did not record them)."""
    spent = {(r["condition"], r["seed"]): (r["metrics"] or {}).get("spent_landings")
             for r in rows}
    keys = zip(frame["condition"], frame["seed"], strict=True)
    values = [spent.get(k) for k in keys]
    return frame.assign(spent_landings=pd.to_numeric(pd.Series(values, index=frame.index,
                                                               dtype=object)))


def frame_from_csv(path: Path) -> pd.DataFrame:
    """A report's trials.csv as the trial frame (the columns frame.py gives)."""
    frame = pd.read_csv(path, dtype={"level": str, "map_path": str, "condition": str})
    frame["level"] = frame["level"].fillna("")
    for metric in METRICS:
        column = frame[metric] if metric in frame else pd.Series(math.nan, index=frame.index)
        frame[metric] = pd.to_numeric(column, errors="coerce").astype(float)
    for flag in FLAG_METRICS:
        words = frame[flag].map({True: True, False: False, "True": True, "False": False})
        frame[flag] = words.astype("boolean")
    return frame if "model" in frame and "algorithm" in frame else with_extras(frame)


def ledger_from_csv(path: Path) -> Ledger:
    """The ledger of the trials in a report's trials.csv."""
    frame = frame_from_csv(path)
    return ledger(frame, f"`{path}` ({len(frame):,} trials)")


# ---------------------------------------------------------------- the files

CSV_COLUMNS = ("id", "section", "claim", "quote", "scope", "statistic", "value", "low", "high",
               "p", "excludes_zero", "rule", "verdict", "note")


def describe(book: Ledger) -> list[dict[str, Any]]:
    """The claims as plain data (the report's JSON and the CSV's rows)."""
    return [asdict(c) | {"quote": QUOTES[c.section]} for c in book.claims]


def write_csv(book: Ledger, path: Path) -> str:
    """claims.csv: one line per claim."""
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=CSV_COLUMNS, extrasaction="ignore")
        w.writeheader()
        for row in describe(book):
            w.writerow({k: "" if row[k] is None else row[k] for k in CSV_COLUMNS})
    return str(path)


def thresholds() -> list[str]:
    """The rules' fixed thresholds, as the Markdown lists them."""
    return [f"- ANOVAs (tables.py, type II): complexity significant when p < {ALPHA:g} (C2); "
            f"the ILP not significant when p >= {ALPHA:g} (C3).",
            f"- Pearson's r >= {R_MIN:g} (C4), its interval by Fisher's z.",
            f"- Hover / ceiling energy >= {HOVER_RATIO_MIN:g} at every hover condition; "
            f"largest / smallest ratio <= {HOVER_SPREAD_MAX:g} across kinds (C6).",
            f"- Mixed coverage time 6 -> 24 s: upper 95 % bound below {pct(MIXED_RISE_MAX)} "
            "(C7).",
            f"- Beacon seconds / flight seconds >= {BUDGET_MIN:g}, mixed at 6 s (C8).",
            f"- Livelocks: a spent battery, more than {COLLISIONS_LIVELOCK} collisions, the "
            "time cap; 0 of each (L).",
            f"- Intervals: 95 % percentile bootstrap, {BOOTSTRAP:,} resamples of trials "
            f"(seed {LEDGER_SEED}, one stream per claim), paired by seed where two conditions "
            "fly the same buildings, else resampled independently.",
            "- Directions (D) and orderings (C1, C5) are decided on point estimates; the D "
            "rows also say whether the interval excludes 0.",
            "- C1's open spaces: the mean of the savings of the densities measured."]


def markdown(book: Ledger) -> list[str]:
    """claims.md's lines."""
    held, measured, unmeasured = book.counts()
    lines = ["# Claims ledger", "",
             f"**{held} of {measured} claims hold** ({measured - held} fail, {unmeasured} not "
             f"measured; {len(book.claims)} rows).", "",
             f"Trials: {book.source}: finished trials of generated buildings; each environment "
             "is the kind and level of the paper's (mixed: medium branching) at the paper's "
             "swarm size (15/18/20 robots in open spaces, 20 elsewhere), ceiling beacons "
             "unless a row says hover.", ""]
    lines += [f"Note: {n}." for n in book.notes] + ([""] if book.notes else [])
    lines += ["Rules and thresholds, fixed in `python/beaconswarm/study/claims.py` before "
              "any result was looked at:", "", *thresholds(), "",
              "Columns of `claims.csv`: " + ", ".join(f"`{c}`" for c in CSV_COLUMNS) + ".", ""]
    for section, title in SECTIONS.items():
        part = [c for c in book.claims if c.section == section]
        if not part:
            continue
        lines += [f"## {section}: {title}", "", QUOTES[section], "",
                  "| id | claim | trials | statistic | value | 95 % interval / p | rule | "
                  "verdict |", "|---|---|---|---|---|---|---|---|"]
        lines += [row_line(c) for c in part] + [""]
    return lines


def cell(text: str) -> str:
    """Text made safe for a Markdown table cell (pipes escaped, one line)."""
    return " ".join(str(text).replace("\\", "\\\\").replace("|", "\\|").split())


def row_line(c: Claim) -> str:
    """One claim as a Markdown table row (the note after the verdict)."""
    zero = "" if c.excludes_zero is None else (
        " (excludes 0)" if c.excludes_zero else " (includes 0)")
    note = f": {c.note}" if c.note else ""
    cells = [f"`{c.id}`", cell(c.claim), cell(c.scope), cell(c.statistic), cell(c.shown),
             cell(c.interval + zero), cell(c.rule), f"**{c.verdict}**{cell(note)}"]
    return "| " + " | ".join(cells) + " |"


def write(book: Ledger, out: Path) -> list[str]:
    """claims.md and claims.csv in `out`; their paths."""
    out.mkdir(parents=True, exist_ok=True)
    path = out / "claims.md"
    path.write_text("\n".join(markdown(book)) + "\n", encoding="utf-8")
    return [str(path), write_csv(book, out / "claims.csv")]
