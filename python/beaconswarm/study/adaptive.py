"""Launching by need (issue 25): the launch policies that read local cues against every
fixed inter-launch period, on the same buildings.

A study opts in by naming its groups `ENVIRONMENT.VARIANT`, with one `ENVIRONMENT.fixed`
group (the paper's staggered launch at every ILP of the paper's study) per environment
and `pair_ilps = true`, so that every point of an environment flies the same buildings
(experiments/adaptive.toml). Per environment, every condition is a point in the plane of
time to complete against energy (with collisions beside it):

- the **front** is the fixed ILPs' curve (means, joined linearly between the measured
  ILPs); a point lies *beyond* it when it needs less energy than the front at its time,
  or less time than the front at its energy, with a 95 % interval below zero; *behind*
  when every such gap is above zero; *on* it otherwise; a point whose time and energy
  both lie outside the front's span has no gap: it is beyond (or behind) the whole front
  if faster and cheaper (slower and costlier) than every fixed ILP, else it trades time
  for energy past the front's end (`faster, costlier` or `slower, cheaper`);
- the **regret** of a point is its weighted objective less the best fixed ILP's, on the
  scale of `study optimal-ilp` (its cubic interpolation of the fixed means, each
  objective normalised to [0, 1] over the fixed ILPs, its default weights), so that a
  negative regret beats the best fixed ILP chosen for that environment in hindsight;
- intervals are percentile bootstraps that resample the environment's buildings, the same
  draw for every point (the points are paired).

The section names the adaptive setting whose worst regret over the environments is
smallest, says in which environments it matches the best fixed ILP (its regret's interval
holds 0 or lies below it), and measures where it differs from the fixed ILP nearest the
best: time, energy, collisions, robots launched, flight held near a place and flight
after a redeployment (paired differences with 95 % intervals).
"""

from __future__ import annotations

import csv
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from beaconswarm.study import departures, optimal
from beaconswarm.study import model as study_model

BASELINE = "fixed"
POLICIES = ("density", "demand", "gated")
WEIGHTS = "time=1,energy=1,collisions=1"  # `study optimal-ilp`'s default weights
OBJECTIVES = ("time", "energy", "collisions")
RESAMPLES = 1000
BOOTSTRAP_SEED = 25
CONFIDENCE = 0.95
FRONT_POINTS = 481  # the front's ILP grid: the fixed means joined linearly
MECHANISM = ("time", "energy", "collisions", "launched", "hold_s", "redeploy_s")


@dataclass(frozen=True)
class Setting:
    """What a point runs: the launch policy, its k, and what beacons wait for to detach."""

    policy: str
    k: int | None
    detach: str  # "quiet", or the one-period wait such as "12 s"

    def label(self) -> str:
        """`gated k=1, detach 12 s`; `fixed 6 s` for the paper's launch."""
        if self.policy == BASELINE:
            return f"fixed {self.detach}"
        if self.policy == "fixed-quiet":
            return f"fixed {self.detach}, quiet detach"
        wait = "quiet detach" if self.detach == "quiet" else f"detach {self.detach}"
        return f"{self.policy} k={self.k}, {wait}"

    @property
    def adaptive(self) -> bool:
        """Whether the launches follow a local cue (not the clock)."""
        return self.policy in POLICIES


@dataclass
class Trial:
    """What the section reads of one stored trial."""

    env: str
    setting: Setting
    ilp_s: float
    seed: int
    values: dict[str, float]  # OBJECTIVES and the mechanism's measures
    coverage: float
    complete: bool
    spent: bool
    capped: bool


@dataclass
class Point:
    """One condition of an environment, with its place against the front and its regret."""

    env: str
    setting: str
    policy: str
    k: int | None
    detach: str
    ilp_s: float
    n: int
    time_s: float
    energy_kj: float
    collisions: float
    coverage: float
    complete: float
    launched: float
    hold_s: float  # flight held near a place, and flight after a redeployment (s, means)
    redeploy_s: float
    spent: int
    over_50_collisions: int
    time_caps: int
    energy_gap_kj: tuple[float, float, float] | None = None
    time_gap_s: tuple[float, float, float] | None = None
    verdict: str = ""
    regret: tuple[float, float, float] = (math.nan, math.nan, math.nan)


@dataclass
class Environment:
    """One environment: its best fixed ILP (optimal-ilp's method) and every point."""

    env: str
    ilps: list[float]
    best_ilp_s: float
    best_score: float
    n: int
    points: list[Point] = field(default_factory=list)
    mechanism: dict[str, tuple[float, float, float]] = field(default_factory=dict)
    nearest_ilp_s: float = math.nan


@dataclass
class Analysis:
    """The whole section: environments, the regret table and the setting used everywhere."""

    weights: dict[str, float]
    environments: list[Environment]
    regret: list[dict[str, Any]]
    chosen: str | None

    def to_json(self) -> dict[str, Any]:
        """Plain data for the report's --json."""
        return asdict(self)


def _setting(condition: str, group: str, ilp_s: float) -> Setting | None:
    """The setting of a stored condition of group `ENV.VARIANT` (None: not this study's)."""
    variant = group.rpartition(".")[2]
    values, _ = study_model.parse_spec(condition)
    policy = values.get("launch.policy", "staggered")
    quiet = values.get("beacon.detach_cue") == "quiet"
    wait = "quiet" if quiet else f"{ilp_s:g} s"
    if policy == "staggered":
        return Setting("fixed-quiet" if quiet else BASELINE, None, f"{ilp_s:g} s")
    if policy in POLICIES and variant.startswith(policy):
        return Setting(policy, int(values.get(f"launch.{policy}_k", 1)), wait)
    return None


def adaptive_trials(rows: list[dict[str, Any]]) -> list[Trial]:
    """The finished trials of `ENV.VARIANT` groups, with their settings."""
    out = []
    for r in rows:
        env, dot, _ = str(r["group_name"]).rpartition(".")
        m = r.get("metrics")
        if not dot or r["status"] != "ok" or not m:
            continue
        setting = _setting(str(r["condition"]), str(r["group_name"]), float(r["ilp_s"]))
        if setting is None:
            continue
        parts = m.get("flight_parts_s") or {}
        values = {"time": float(m["coverage_time_s"]),
                  "energy": float(m["energy_j"]["total"]) / 1000.0,
                  "collisions": float(m["collisions"]),
                  "launched": float(len(m.get("launches") or [])),
                  "hold_s": float(parts.get("hold", math.nan)),
                  "redeploy_s": float(parts.get("redeploy", math.nan))}
        out.append(Trial(env=env, setting=setting, ilp_s=float(r["ilp_s"]),
                         seed=int(r["seed"]), values=values,
                         coverage=float(m["coverage"]), complete=bool(m["complete"]),
                         spent=int(m.get("spent_landings", 0)) > 0,
                         capped=m["end_reason"] == "time_cap"))
    return out


def is_adaptive(trials: list[Trial]) -> bool:
    """Whether the trials hold the comparison: some environment has both kinds of launch."""
    envs = {t.env for t in trials if t.setting.policy == BASELINE}
    return any(t.setting.adaptive and t.env in envs for t in trials)


def _by_condition(trials: list[Trial]) -> dict[tuple[Setting, float], dict[int, Trial]]:
    """One environment's trials by (setting, ILP), each by seed."""
    out: dict[tuple[Setting, float], dict[int, Trial]] = {}
    for t in trials:
        out.setdefault((t.setting, t.ilp_s), {})[t.seed] = t
    return out


def _matrix(cells: dict[int, Trial], seeds: list[int], keys: tuple[str, ...]) -> np.ndarray:
    """The trials' values (a row per key, a column per seed)."""
    return np.array([[cells[s].values[k] for s in seeds] for k in keys], dtype=float)


def scale(curves: dict[str, np.ndarray], values: np.ndarray, weights: dict[str, float]
          ) -> np.ndarray:
    """Weighted objectives of points (`values`: OBJECTIVES x points) on optimal-ilp's scale:
    each normalised by the fixed ILPs' curve, as `optimal.normalise` does the curve."""
    total = np.zeros(values.shape[1:])
    for i, name in enumerate(OBJECTIVES):
        low, high = float(curves[name].min()), float(curves[name].max())
        span = high - low
        total = total + weights[name] * (np.zeros_like(total) if span == 0
                                         else (values[i] - low) / span)
    return total


def _optimum(ilps: np.ndarray, means: np.ndarray, weights: dict[str, float]
             ) -> tuple[float, float, dict[str, np.ndarray]]:
    """optimal-ilp's optimum of fixed means (OBJECTIVES x ILPs): ILP, score, curves."""
    grid = np.linspace(ilps.min(), ilps.max(), optimal.GRID_POINTS)
    named = dict(zip(optimal.OBJECTIVES, means, strict=True))
    curves, _, weighted = optimal.weighted_curves(ilps, named, weights, "spline", grid)
    best = int(np.argmin(weighted))
    return float(grid[best]), float(weighted[best]), curves


def front(ilps: np.ndarray, time: np.ndarray, energy: np.ndarray
          ) -> tuple[np.ndarray, np.ndarray]:
    """The fixed ILPs' curve in the (time, energy) plane: means joined linearly (the
    measured ILPs among its points)."""
    grid = np.union1d(np.linspace(ilps.min(), ilps.max(), FRONT_POINTS), ilps)
    return np.interp(grid, ilps, time), np.interp(grid, ilps, energy)


def gaps(curve: tuple[np.ndarray, np.ndarray], time: np.ndarray, energy: np.ndarray
         ) -> tuple[np.ndarray, np.ndarray]:
    """Each point's energy less the front's at equal time (the least energy of the curve
    at no more time), and its time less the front's at equal energy (the least time at no
    more energy); NaN where the point's time, or energy, lies outside the curve's span."""
    ft, fe = curve
    inf = np.inf
    # A point on a fixed ILP itself (the same trials) must meet that ILP: no rounding away.
    t_tol, e_tol = 1e-9 * (1 + np.abs(time)), 1e-9 * (1 + np.abs(energy))
    at_time = np.where(ft[None, :] <= (time + t_tol)[:, None], fe[None, :], inf).min(axis=1)
    at_energy = np.where(fe[None, :] <= (energy + e_tol)[:, None], ft[None, :], inf).min(axis=1)
    in_time = (time + t_tol >= ft.min()) & (time - t_tol <= ft.max())
    in_energy = (energy + e_tol >= fe.min()) & (energy - e_tol <= fe.max())
    de = np.where(in_time, energy - at_time, np.nan)
    dt = np.where(in_energy, time - at_energy, np.nan)
    return de, dt


def _interval(point: float, draws: np.ndarray) -> tuple[float, float, float] | None:
    """(point, low, high), the bootstrap's percentile interval; None if mostly undefined."""
    known = draws[np.isfinite(draws)]
    if math.isnan(point) or len(known) < 0.95 * len(draws):
        return None
    tail = 100 * (1 - CONFIDENCE) / 2
    low, high = np.percentile(known, [tail, 100 - tail])
    return float(point), float(low), float(high)


def verdict(p: Point, span: tuple[float, float, float, float]) -> str:
    """`beyond`, `on` or `behind` the front, from the gaps' intervals; outside the
    front's span (`span`: its least and most time, least and most energy) with neither
    gap, `beyond` if faster and cheaper than every fixed ILP, `behind` if slower and
    costlier, else `faster, costlier` or `slower, cheaper` (no point to compare with)."""
    known = [g for g in (p.energy_gap_kj, p.time_gap_s) if g is not None]
    if known:
        if any(g[2] < 0 for g in known):
            return "beyond"
        return "behind" if all(g[1] > 0 for g in known) else "on"
    t_min, t_max, e_min, e_max = span
    faster, cheaper = p.time_s < t_min, p.energy_kj < e_min
    slower, costlier = p.time_s > t_max, p.energy_kj > e_max
    if faster and cheaper:
        return "beyond"
    if slower and costlier:
        return "behind"
    return "faster, costlier" if faster else "slower, cheaper" if slower else "on"


def _point(env: str, setting: Setting, ilp_s: float, cells: dict[int, Trial],
           seeds: list[int]) -> Point:
    """A point's means and livelock counts over the environment's common buildings."""
    ts = [cells[s] for s in seeds]
    mean = {k: float(np.mean([t.values[k] for t in ts])) for k in (*OBJECTIVES, *MECHANISM[3:])}
    return Point(env=env, setting=setting.label(), policy=setting.policy, k=setting.k,
                 detach=setting.detach, ilp_s=ilp_s, n=len(ts), time_s=mean["time"],
                 energy_kj=mean["energy"], collisions=mean["collisions"],
                 coverage=float(np.mean([t.coverage for t in ts])),
                 complete=float(np.mean([t.complete for t in ts])),
                 launched=mean["launched"], hold_s=mean["hold_s"],
                 redeploy_s=mean["redeploy_s"], spent=sum(t.spent for t in ts),
                 over_50_collisions=sum(t.values["collisions"] > departures.COLLISIONS_LIVELOCK
                                        for t in ts),
                 time_caps=sum(t.capped for t in ts))


def environment(env: str, trials: list[Trial], weights: dict[str, float],
                rng: np.random.Generator) -> Environment | None:
    """One environment's points, gaps and regrets (None without two fixed ILPs)."""
    cells = _by_condition(trials)
    fixed = sorted((ilp, c) for (s, ilp), c in cells.items() if s.policy == BASELINE)
    if len(fixed) < 2:
        return None
    seeds = sorted(set.intersection(*(set(c) for c in cells.values())))
    if len(seeds) < 2:
        return None
    ilps = np.array([ilp for ilp, _ in fixed])
    fixed_values = np.array([_matrix(c, seeds, OBJECTIVES) for _, c in fixed])
    conds = sorted(cells, key=lambda sc: (sc[0].policy != BASELINE, sc[0].label(), sc[1]))
    values = np.array([_matrix(cells[c], seeds, OBJECTIVES) for c in conds])
    best_ilp, best, curves = _optimum(ilps, fixed_values.mean(axis=2).T, weights)
    out = Environment(env=env, ilps=ilps.tolist(), best_ilp_s=best_ilp, best_score=best,
                      n=len(seeds))
    out.points = [_point(env, s, ilp, cells[(s, ilp)], seeds) for s, ilp in conds]
    _place(out, ilps, fixed_values, values, weights, rng)
    return out


def _place(env: Environment, ilps: np.ndarray, fixed_values: np.ndarray,
           values: np.ndarray, weights: dict[str, float], rng: np.random.Generator) -> None:
    """Each point's gaps to the front and regret, with their paired bootstrap intervals."""
    n = fixed_values.shape[2]
    picks = [np.arange(n)] + [rng.integers(0, n, n) for _ in range(RESAMPLES)]
    draws = []
    for pick in picks:
        fm = fixed_values[:, :, pick].mean(axis=2)  # ILPs x OBJECTIVES
        pm = values[:, :, pick].mean(axis=2)  # points x OBJECTIVES
        _, best, curves = _optimum(ilps, fm.T, weights)
        regret = scale(curves, pm.T, weights) - best
        de, dt = gaps(front(ilps, fm[:, 0], fm[:, 1]), pm[:, 0], pm[:, 1])
        draws.append(np.array([regret, de, dt]))
    first, rest = draws[0], np.array(draws[1:])
    means = fixed_values.mean(axis=2)
    span = (means[:, 0].min(), means[:, 0].max(), means[:, 1].min(), means[:, 1].max())
    for i, p in enumerate(env.points):
        p.regret = _interval(first[0][i], rest[:, 0, i]) or (first[0][i], math.nan, math.nan)
        if p.policy == BASELINE:
            continue
        p.energy_gap_kj = _interval(first[1][i], rest[:, 1, i])
        p.time_gap_s = _interval(first[2][i], rest[:, 2, i])
        p.verdict = verdict(p, span)


def explain(env: Environment, trials: list[Trial], chosen: str) -> None:
    """Paired differences of the chosen setting from the fixed ILP nearest the best one."""
    cells = _by_condition([t for t in trials if t.env == env.env])
    nearest = min(env.ilps, key=lambda ilp: abs(ilp - env.best_ilp_s))
    fixed = next(c for (s, ilp), c in cells.items() if s.policy == BASELINE and ilp == nearest)
    mine = next((c for (s, _), c in cells.items() if s.label() == chosen), None)
    if mine is None:
        return
    seeds = sorted(set(fixed) & set(mine))
    env.nearest_ilp_s = nearest
    for key in MECHANISM:
        d = np.array([mine[s].values[key] - fixed[s].values[key] for s in seeds])
        half = departures.Z95 * d.std(ddof=1) / math.sqrt(len(d)) if len(d) > 1 else math.nan
        env.mechanism[key] = (float(d.mean()), float(d.mean() - half), float(d.mean() + half))


def regret_table(envs: list[Environment]) -> list[dict[str, Any]]:
    """Per setting run in every environment: its regret in each; the least worst first."""
    names = [{p.setting for p in e.points} for e in envs]
    common = set.intersection(*names) if names else set()
    rows = []
    for name in sorted(common):
        per = {e.env: next(p for p in e.points if p.setting == name) for e in envs}
        worst = max(p.regret[0] for p in per.values())
        first = next(iter(per.values()))
        rows.append({"setting": name, "policy": first.policy, "worst": worst,
                     "regret": {env: p.regret for env, p in per.items()},
                     "class": {env: classify(p.regret) for env, p in per.items()}})
    return sorted(rows, key=lambda r: (r["worst"], r["setting"]))  # ties by name: stable


def classify(regret: tuple[float, float, float]) -> str:
    """`better` (interval below 0), `matches` (interval holds 0) or `worse` than the best ILP."""
    point, low, high = regret
    if math.isnan(low):
        return "?"
    return "better" if high < 0 else "worse" if low > 0 else "matches"


def analyse(trials: list[Trial], weights_text: str = WEIGHTS) -> Analysis | None:
    """The whole section, or None if the trials hold no such comparison."""
    if not is_adaptive(trials):
        return None
    weights = optimal.parse_weights(weights_text)
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    names = sorted({t.env for t in trials})
    envs = [e for name in names
            if (e := environment(name, [t for t in trials if t.env == name], weights, rng))]
    table = regret_table(envs)
    adaptive = [r for r in table if r["policy"] in POLICIES]
    chosen = adaptive[0]["setting"] if adaptive else None
    for e in envs:
        if chosen is not None:
            explain(e, trials, chosen)
    return Analysis(weights=weights, environments=envs, regret=table, chosen=chosen)


def describe(analysis: Analysis | None) -> dict[str, Any]:
    """The section as plain data (empty without the comparison)."""
    return {} if analysis is None else analysis.to_json()


def _triple(t: tuple[float, float, float] | None) -> list[float | None]:
    """A (point, low, high) as three CSV cells."""
    return [None, None, None] if t is None else list(t)


def write_csv(analysis: Analysis | None, out: Path) -> list[str]:
    """adaptive_points.csv (a row per environment and point) and adaptive_regret.csv."""
    if analysis is None:
        return []
    points, regret = out / "adaptive_points.csv", out / "adaptive_regret.csv"
    with open(points, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["environment", "setting", "policy", "k", "detach", "ilp_s", "n", "time_s",
                    "energy_kj", "collisions", "coverage", "complete", "launched", "hold_s",
                    "redeploy_s", "spent",
                    "over_50_collisions", "time_caps", "energy_gap_kj", "energy_gap_low",
                    "energy_gap_high", "time_gap_s", "time_gap_low", "time_gap_high",
                    "front", "regret", "regret_low", "regret_high"])
        for e in analysis.environments:
            for p in e.points:
                w.writerow([e.env, p.setting, p.policy, p.k, p.detach, p.ilp_s, p.n, p.time_s,
                            p.energy_kj, p.collisions, p.coverage, p.complete, p.launched,
                            p.hold_s, p.redeploy_s, p.spent, p.over_50_collisions, p.time_caps,
                            *_triple(p.energy_gap_kj), *_triple(p.time_gap_s), p.verdict,
                            *p.regret])
    envs = [e.env for e in analysis.environments]
    with open(regret, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["setting", "worst", *(f"{e}{s}" for e in envs for s in ("", "_low",
                                                                              "_high"))])
        for r in analysis.regret:
            w.writerow([r["setting"], r["worst"], *(v for e in envs for v in r["regret"][e])])
    return [str(points), str(regret)]


def _ci(t: tuple[float, float, float] | None, digits: int = 2) -> str:
    """`-0.12 [-0.30, 0.05]`, or `-`."""
    if t is None or math.isnan(t[0]):
        return "-"
    if math.isnan(t[1]):
        return f"{t[0]:+.{digits}f}"
    return f"{t[0]:+.{digits}f} [{t[1]:+.{digits}f}, {t[2]:+.{digits}f}]"


def _env_table(e: Environment) -> list[str]:
    """One environment's points as a Markdown table, the fixed ILPs first, then by regret."""
    order = sorted(e.points, key=lambda p: (p.policy != BASELINE, p.regret[0]))
    lines = [f"### {e.env}: best fixed ILP {e.best_ilp_s:.1f} s ({e.n} buildings)", "",
             f"![front](fig_adaptive_{e.env}.png)", "",
             "| setting | time (s) | energy (kJ) | collisions | coverage | launched | "
             "energy at equal time (kJ) | time at equal energy (s) | front | regret | "
             "livelocks |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for p in order:
        lines.append(f"| {p.setting} | {p.time_s:.0f} | {p.energy_kj:.1f} | "
                     f"{p.collisions:.2f} | {p.coverage:.3f} | {p.launched:.1f} | "
                     f"{_ci(p.energy_gap_kj, 1)} | {_ci(p.time_gap_s, 0)} | "
                     f"{p.verdict or '-'} | {_ci(p.regret)} | "
                     f"{p.spent} / {p.over_50_collisions} / {p.time_caps} |")
    return lines + [""]


def _regret_lines(analysis: Analysis, most: int = 15) -> list[str]:
    """The regret table: the best adaptive settings by worst regret, and the fixed ones."""
    envs = [e.env for e in analysis.environments]
    adaptive = [r for r in analysis.regret if r["policy"] in POLICIES][:most]
    fixed = [r for r in analysis.regret if r["policy"] not in POLICIES]
    lines = ["| setting | worst | " + " | ".join(envs) + " |",
             "| --- | --- | " + " | ".join("---" for _ in envs) + " |"]
    for r in adaptive + fixed:
        lines.append(f"| {r['setting']} | {r['worst']:+.2f} | "
                     + " | ".join(f"{_ci(r['regret'][e])} {r['class'][e]}" for e in envs)
                     + " |")
    return lines + [""]


def _chosen_lines(analysis: Analysis) -> list[str]:
    """The setting used everywhere: its regret and where it differs, per environment."""
    name = analysis.chosen
    row = next(r for r in analysis.regret if r["setting"] == name)
    matched = [e for e, c in row["class"].items() if c in ("better", "matches")]
    lines = [f"**`{name}`** has the smallest worst regret, {row['worst']:+.2f}. It is better "
             f"than or matches the best fixed ILP of the environment (regret's 95 % "
             f"interval below or around 0) in {len(matched)} of {len(row['class'])} "
             "environments. Beside it, its paired differences from the fixed ILP nearest "
             "the best one (mean [95 % interval]): time, energy, collisions, robots "
             "launched, flight held near a place (`hold`) and flight after a redeployment.",
             "", "| environment | best ILP (s) | regret | | nearest ILP (s) | time (s) | "
             "energy (kJ) | collisions | launched | hold (s) | redeploy (s) |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for e in analysis.environments:
        m = e.mechanism
        cells = " | ".join(_ci(m.get(k), 1) for k in MECHANISM)
        lines.append(f"| {e.env} | {e.best_ilp_s:.1f} | {_ci(row['regret'][e.env])} | "
                     f"{row['class'][e.env]} | {e.nearest_ilp_s:g} | {cells} |")
    return lines + [""]


def _livelock_line(analysis: Analysis) -> str:
    """The livelock classes summed over the adaptive points."""
    pts = [p for e in analysis.environments for p in e.points if p.policy in POLICIES]
    n = sum(p.n for p in pts)
    return (f"Livelocks in the adaptive runs ({n:,} trials): {sum(p.spent for p in pts)} "
            f"with a spent battery, {sum(p.over_50_collisions for p in pts)} with more than "
            f"{departures.COLLISIONS_LIVELOCK} collisions, {sum(p.time_caps for p in pts)} "
            "at the time cap.")


def markdown(data: dict[str, Any]) -> list[str]:
    """The section as Markdown, from `describe`'s data (nothing without the comparison)."""
    if not data:
        return []
    analysis = _from_json(data)
    weights = ", ".join(f"{k}={v:g}" for k, v in analysis.weights.items())
    lines = ["## Launching by need (adaptive launch policies)", "",
             "Every point of an environment flies the same buildings. The front: the fixed "
             "ILPs' means joined linearly. A point's energy at equal time is its energy less "
             "the front's least energy at no more time (where its time lies within the "
             "front's), its time at equal energy likewise; `beyond` the front when one of "
             "them has its 95 % interval below 0, `behind` when all lie above; with "
             "neither, `beyond` (`behind`) if faster and cheaper (slower and costlier) than "
             "every fixed ILP, else `faster, costlier` or `slower, cheaper` than the "
             "front's ends. Regret: the weighted objective less the best fixed ILP's, "
             f"on `study optimal-ilp`'s scale (weights {weights}; cubic interpolation of the "
             "fixed means, each objective normalised to [0, 1] over the fixed ILPs), so that "
             "below 0 beats the best fixed ILP chosen in hindsight. Intervals: percentile "
             f"bootstrap of the buildings, {RESAMPLES} draws shared by every point. "
             "Livelocks: trials with a spent battery / more than "
             f"{departures.COLLISIONS_LIVELOCK} collisions / the time cap. Rows in "
             "`adaptive_points.csv` and `adaptive_regret.csv`.", "", _livelock_line(analysis),
             ""]
    if analysis.chosen is not None:
        lines += ["### One setting used everywhere", ""] + _chosen_lines(analysis)
    lines += ["### Regret of each setting, per environment", "",
              "The adaptive settings with the smallest worst regret, then the fixed ILPs run "
              "in every environment (better / matches / worse than the best fixed ILP).", ""]
    lines += _regret_lines(analysis)
    for e in analysis.environments:
        lines += _env_table(e)
    return lines


def _tuple(v: Any) -> tuple[float, float, float] | None:
    """A JSON list back as a (point, low, high), NaN for None."""
    return None if v is None else tuple(math.nan if x is None else float(x) for x in v)


def _from_json(data: dict[str, Any]) -> Analysis:
    """An Analysis back from its plain data (the report keeps only plain data)."""
    envs = []
    for e in data["environments"]:
        points = [Point(**{**p, "energy_gap_kj": _tuple(p["energy_gap_kj"]),
                           "time_gap_s": _tuple(p["time_gap_s"]),
                           "regret": _tuple(p["regret"])})
                  for p in e["points"]]
        mech = {k: _tuple(v) for k, v in e["mechanism"].items()}
        nearest = math.nan if e["nearest_ilp_s"] is None else e["nearest_ilp_s"]
        envs.append(Environment(**{**e, "points": points, "mechanism": mech,
                                   "nearest_ilp_s": nearest}))
    regret = [{**r, "regret": {k: _tuple(v) for k, v in r["regret"].items()}}
              for r in data["regret"]]
    return Analysis(weights=data["weights"], environments=envs, regret=regret,
                    chosen=data["chosen"])
