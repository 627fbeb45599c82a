#!/usr/bin/env python3
"""Coverage area against swarm size (issue 36, item 5): docs/results/swarm-size/.

    beaconswarm study run experiments/swarm-size.toml --db out/swarm-size.sqlite --workers 1
    .venv/bin/python scripts/swarm-size.py out/swarm-size.sqlite --out docs/results/swarm-size

Reads the study store (beaconswarm.study.store and .frame), takes each trial's coverage
AREA in m^2 as its coverage share times the free floor area of its building, and fits the
area against the swarm size n on log-log axes per building type (a group `BUILDING-nN`):
the exponent b of A = a n^b with a 95 % interval, two ways: OLS on the log of the mean area
per n (one point per n; t interval on sizes - 2 df) and OLS on every trial's log area
(statsmodels, HC3 standard errors). The paper (Sect. 4): b = 1 at worst (long corridors
without junctions), b = 2 at best (corridors with numerous junctions).

The free floor area is not in the stored result: it is computed from each trial's
building, regenerated exactly as the study ran it (beaconswarm.study.runner.trial_config
from the study file the store keeps; a generated building from the trial's seed): free
3 m cells x 9 m^2. On these grid maps the coverage share is the share of the free floor's
0.5 m squares seen (docs/model.md, "Trial end and metrics"), 36 to a cell, so share x free
cells x 9 m^2 is the seen area exactly. From the same building, the *reach* area: the free
cells at most n steps from the base (4-neighbour moves), x 9 m^2: what a chain of n robots
could ever put a beacon over, the paper's "searchable" area, which its theory bounds.
"""

from __future__ import annotations

import argparse
import math
import re
from collections import deque
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats

from beaconswarm.study.config import Condition, parse_study
from beaconswarm.study.frame import trials_frame
from beaconswarm.study.runner import TrialSpec, trial_config
from beaconswarm.study.store import Store

CELL_M2 = 9.0  # a 3 m x 3 m cell
GROUP = re.compile(r"(?P<building>.+)-n(?P<n>\d+)$")
PAPER_SLOPES = (1.0, 2.0)
# What each building type of experiments/swarm-size.toml is (others: their group name).
BUILDINGS = {
    "straight": "one straight corridor of 200 cells (600 m), no junction, the base at its "
                "west end (`experiments/maps/corridor-straight-200.txt`); the paper's worst "
                "case",
    "high": "generated corridor buildings of high branching (the paper's high complexity, "
            "4.5 junctions per 40 cells), corridor cells = 6 n, a new building per trial",
    "high24": "the same with corridor cells = 24 n: the check that 6 n is not what limits "
              "the coverage",
    "lattice": "a 201 x 201-cell lattice of corridors 1 cell wide, a junction every 3 cells, "
               "the base on a junction near the centre "
               "(`experiments/maps/corridor-lattice-201.txt`): numerous junctions taken to "
               "the limit",
}


def map_grid(map_text: str) -> list[str]:
    """The rows of a map text of 3 m cells, comments (';') left out."""
    rows = [line.split(";", 1)[0] for line in map_text.splitlines()]
    return [r for r in rows if r.strip()]


def free_cells(map_text: str) -> int:
    """Free cells of a map text of 3 m cells: '.' and the base 'B'."""
    return sum(r.count(".") + r.count("B") for r in map_grid(map_text))


def reach_cells(map_text: str, steps: int) -> int:
    """Free cells at most `steps` 4-neighbour moves from the base (the base at step 0)."""
    rows = map_grid(map_text)
    start = next((r, row.index("B")) for r, row in enumerate(rows) if "B" in row)
    seen = {start: 0}
    queue = deque([start])
    while queue:
        r, c = queue.popleft()
        d = seen[(r, c)]
        if d == steps:
            continue
        for nr, nc in ((r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1)):
            if (0 <= nr < len(rows) and 0 <= nc < len(rows[nr]) and rows[nr][nc] in ".B"
                    and (nr, nc) not in seen):
                seen[(nr, nc)] = d + 1
                queue.append((nr, nc))
    return len(seen)


def stored_conditions(store: Store) -> tuple[dict[str, Condition], list[str]]:
    """The study's conditions by key and its groups in file order, from the kept study file."""
    text, source = store.get_meta("study_toml"), store.get_meta("study_file")
    if text is None or source is None:
        raise SystemExit(f"{store.path}: keeps no study file: cannot regenerate buildings")
    study = parse_study(text, source, Path(source).parent)
    return {c.key: c for c in study.conditions}, study.groups()


def trial_areas(db: str | Path) -> pd.DataFrame:
    """One row per finished trial: building type, n, coverage share, free, seen and reach
    area (m^2), redeployments and the robots still attached at the end."""
    with Store(db) as store:
        frame = trials_frame(store)
        conditions, groups = stored_conditions(store)
        extra = {(r["condition"], r["seed"]): r["metrics"] or {} for r in store.rows()}
    frame = frame[frame["status"] == "ok"].copy()
    parts = frame["group_name"].str.extract(GROUP)
    if parts["n"].isna().any():
        bad = sorted(frame.loc[parts["n"].isna(), "group_name"].unique())
        raise SystemExit(f"groups not named BUILDING-nN: {', '.join(bad)}")
    frame["building"] = parts["building"]
    frame["n"] = parts["n"].astype(int)
    if (frame["n"] != frame["robots"]).any():
        raise SystemExit("a group's -nN does not match its robots")
    fixed: dict[tuple[str, int], tuple[int, int]] = {}  # a map file: one building
    free, reach = [], []
    for row in frame.itertuples():
        cond = conditions[row.condition]
        if cond.map_text is not None:
            key = (row.condition, int(row.robots))
            if key not in fixed:
                fixed[key] = (free_cells(cond.map_text), reach_cells(cond.map_text, row.robots))
            cells = fixed[key]
        else:
            text = trial_config(TrialSpec(cond, int(row.trial_index), int(row.seed)))["map"]
            cells = (free_cells(text), reach_cells(text, int(row.robots)))
        free.append(cells[0])
        reach.append(cells[1])
    frame["free_m2"] = np.array(free, float) * CELL_M2
    frame["reach_m2"] = np.array(reach, float) * CELL_M2
    frame["area_m2"] = frame["coverage"] * frame["free_m2"]
    metrics = [extra[(c, s)] for c, s in zip(frame["condition"], frame["seed"], strict=True)]
    frame["redeployments"] = [float(m.get("redeployments", math.nan)) for m in metrics]
    frame["landed"] = [float(m.get("landed", math.nan)) for m in metrics]
    # beacons_final counts the base beacon, which is not one of the robots
    frame["attached_share"] = [(m.get("beacons_final", math.nan) - 1) / n
                               for m, n in zip(metrics, frame["n"], strict=True)]
    order = {g: i for i, g in enumerate(groups)}
    frame["building_order"] = frame["group_name"].map(order)
    frame = frame.sort_values(["building_order", "n", "trial_index"], kind="stable")
    return frame.drop(columns="building_order").reset_index(drop=True)


def _loglog(n: np.ndarray, values: np.ndarray) -> tuple[float, float, float, float, float]:
    """OLS of log(values) on log(n): slope, its 95 % t interval, prefactor, R^2."""
    x, y = np.log(n), np.log(values)
    fit = stats.linregress(x, y)
    dof = len(x) - 2
    half = stats.t.ppf(0.975, dof) * fit.stderr if dof > 0 else math.nan
    return (float(fit.slope), float(fit.slope - half), float(fit.slope + half),
            float(math.exp(fit.intercept)), float(fit.rvalue ** 2))


def fit_exponent(areas: pd.DataFrame, column: str = "area_m2") -> dict[str, dict[str, float]]:
    """Per building type, the exponent b of `column` = a n^b, with 95 % intervals.

    `*_means`: OLS of log(mean) on log(n), one point per n, t interval (sizes - 2 df; NaN
    with two sizes). `*_trials`: OLS of every trial's log on log(n) (statsmodels, HC3
    standard errors, normal interval). `local`: the slope between consecutive sizes' means.
    `per_robot`, `offset`: OLS of every trial's value on n (m^2 per robot and intercept).
    """
    import statsmodels.api as sm

    out: dict[str, dict[str, float]] = {}
    for building, part in areas.groupby("building", sort=False):
        part = part[part[column] > 0]
        means = part.groupby("n")[column].mean()
        ns = means.index.to_numpy(float)
        slope, lo, hi, prefactor, r2 = _loglog(ns, means.to_numpy(float))
        logs = sm.OLS(np.log(part[column].to_numpy(float)),
                      sm.add_constant(np.log(part["n"].to_numpy(float)))).fit(cov_type="HC3")
        tlo, thi = logs.conf_int(0.05)[1]
        linear = sm.OLS(part[column].to_numpy(float),
                        sm.add_constant(part["n"].to_numpy(float))).fit(cov_type="HC3")
        local = np.diff(np.log(means.to_numpy(float))) / np.diff(np.log(ns))
        out[str(building)] = {
            "slope_means": slope, "lo_means": lo, "hi_means": hi, "prefactor_means":
            prefactor, "r2_means": r2, "slope_trials": float(logs.params[1]),
            "lo_trials": float(tlo), "hi_trials": float(thi),
            "per_robot": float(linear.params[1]), "offset": float(linear.params[0]),
            "local_last": float(local[-1]) if len(local) else math.nan,
            "local": [float(v) for v in local], "trials": int(len(part)),
            "sizes": int(len(ns)),
        }
    return out


def size_table(areas: pd.DataFrame) -> pd.DataFrame:
    """Per building type and n: trials, area (mean, s.e.), reach, coverage share, ..."""
    by = areas.groupby(["building", "n"], sort=False)
    table = pd.DataFrame({
        "trials": by.size(),
        "area_m2": by["area_m2"].mean(),
        "area_se": by["area_m2"].sem(),
        "reach_m2": by["reach_m2"].mean(),
        "coverage": by["coverage"].mean(),
        "complete": by["complete"].mean(),
        "free_m2": by["free_m2"].mean(),
        "redeployments": by["redeployments"].mean(),
        "landed": by["landed"].mean(),
        "collisions_median": by["collisions"].median(),
        "attached_share": by["attached_share"].mean(),
        "exhausted": by["end_reason"].apply(lambda s: float((s == "exhausted").mean())),
    }).reset_index()
    table["cells_per_robot"] = table["area_m2"] / CELL_M2 / table["n"]
    table["reach_share"] = table["area_m2"] / table["reach_m2"]
    return table


def figure(areas: pd.DataFrame, fits: dict[str, dict[str, float]], path: Path) -> None:
    """Log-log: mean area (s.e. bars) against n per building type with its fit, and the
    reach area (the chain's bound), slopes 1 and 2 for reference."""
    import matplotlib
    import matplotlib.ticker

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    table = size_table(areas)
    ns = np.array(sorted(areas["n"].unique()), float)
    xs = np.linspace(ns.min(), ns.max(), 50)
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.2), sharey=True)
    for (building, part), marker in zip(table.groupby("building", sort=False), "osD^vP*",
                                        strict=False):
        fit = fits[building]
        line = axes[0].errorbar(part["n"], part["area_m2"], yerr=part["area_se"],
                                marker=marker, ls="none", capsize=3,
                                label=f"{building}: b = {fit['slope_means']:.2f}")
        color = line[0].get_color()
        axes[0].plot(xs, fit["prefactor_means"] * xs ** fit["slope_means"], color=color,
                     lw=1, alpha=0.8)
        axes[1].plot(part["n"], part["reach_m2"], marker=marker, color=color, label=building)
    anchor = float(table["area_m2"].min())
    for ax in axes:
        for slope, style in zip(PAPER_SLOPES, (":", "--"), strict=True):
            ax.plot(xs, anchor * (xs / ns.min()) ** slope, color="grey", ls=style, lw=1.2,
                    label=f"slope {slope:g} (the paper's {'worst' if slope == 1 else 'best'}"
                          " case)")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xticks(ns, [f"{n:g}" for n in ns])
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_xlabel("robots n")
        ax.legend(fontsize=8, loc="upper left")
    axes[0].set_ylabel("area (m²)")
    axes[0].set_title("coverage area (share × free floor), ILP 6 s")
    axes[1].set_title("reach: free floor within n cells of the base")
    per = int(table["trials"].min()) if len(table) else 0
    fig.text(0.01, 0.01, f"left: mean ± s.e. of {per} trials per point (bars mostly smaller "
             "than the markers), lines: OLS on log means; right: mean over the same "
             "buildings; grey: slopes 1 and 2 through the smallest mean area", fontsize=7)
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _interval(lo: float, hi: float) -> str:
    """`[lo, hi]`, or `-` where there is none."""
    return "-" if not (math.isfinite(lo) and math.isfinite(hi)) else f"[{lo:.2f}, {hi:.2f}]"


def _verdict(fit: dict[str, float]) -> str:
    """Which of the paper's exponents the per-trial interval holds, in words."""
    lo, hi = fit["lo_trials"], fit["hi_trials"]
    held = [f"{s:g}" for s in PAPER_SLOPES if lo <= s <= hi]
    if held:
        return "holds " + " and ".join(held)
    return "below 1" if hi < 1 else ("between 1 and 2" if hi < 2 else "above 2")


MEANING = """\
**What they mean.** In every building the coverage area grows linearly with the swarm, not
quadratically: the exponents lie a little below 1 and far from 2, and a robot adds one to
one and a half 3 m cells (9 to 13 m²) whatever the building. The numbers below are this
run's (the tables).

- *Straight corridor*: the paper's worst case, exactly. The chain puts one beacon per cell
  (I_r = one 3 m cell): A = 9.05 m² per robot x n + 15 m² (the base's cell and what the last
  camera sees beyond the last beacon), and every trial ends with all n robots attached at
  cells 1 ... n. That constant is what bends the log-log slope below 1 over n = 5 ... 80: the
  slope between consecutive sizes rises 0.81, 0.90, 0.95, 0.97 towards 1.
- *Lattice*: the building of the paper's best case. Its reach (the floor within n cells of
  the base, where a chain of n could ever be) grows as n^1.9 (right panel), but the swarm
  covers 12.4 m² per robot + 34 m², exponent 0.87 rising to 0.93 between 40 and 80 robots. The
  algorithm never redeploys there (0 redeployments in 500 trials): a junction every 3 cells
  leaves a frontier everywhere, no branch is ever searched to its end, so the swarm stays
  one depth-first chain, which sees its own cells and the stubs of the junctions it passes.
- *Generated, high branching*: the network does redeploy (69 times a trial at n = 80), but
  every trial ends `exhausted` (frontiers left, no robot left to send, no beacon free to
  detach), and large swarms lose robots: at n = 80, 36 of them are on the ground at the end
  (an explorer that hears no beacon for 10 s lands; spent batteries are 0.2 a trial), a
  median 502 collisions a trial against 0 up to n = 20, and
  only 55 % of the robots are beacons at the end. So the area per robot falls at the top
  (slope 0.87 from 40 to 80 robots; 0.71 in the 24 n buildings). Quadrupling the building
  (24 n cells) gives no more area (0.88 to 1.00 of the 6 n area), so the building does not
  limit the coverage; it does limit the reach (right panel: the 6 n buildings' reach is
  almost their whole floor at n = 80), which is why the 24 n check is there.

The paper's (n·I_r)² is the bound of a chain swept round the base: the area it *could*
search, which the lattice's reach shows. What the algorithm searches before its robots run
out grows as n·I_r in every building here, the paper's worst-case rate, with at most about
1.8 cells per robot (few robots in the high-branching buildings).
"""


def page(areas: pd.DataFrame, fits: dict[str, dict[str, float]], out: Path,
         wall: str = "", command: str = "", meaning: str = MEANING) -> Path:
    """Write README.md (design, exponents, table), fig_swarm_size.png and swarm_size.csv."""
    out.mkdir(parents=True, exist_ok=True)
    table = size_table(areas)
    table.to_csv(out / "swarm_size.csv", index=False, float_format="%.6g")
    figure(areas, fits, out / "fig_swarm_size.png")
    reach = fit_exponent(areas, "reach_m2")
    sizes = ", ".join(str(n) for n in sorted(areas["n"].unique()))
    lines = [
        "# Coverage area against swarm size (issue 36, item 5)",
        "",
        "The paper (Stirling et al. 2010, Sect. 4, *Theoretical Results*): the worst-case "
        "coverage area grows as n·I_r (a chain in a long corridor without junctions covers "
        "at most n·I_r of it), the best case as (n·I_r)² (corridors with numerous junctions: "
        "a chain of n robots swept round the base covers a disc of radius n·I_r). Measured "
        "here: the paper's algorithm with the core's defaults (no parameter tuned), the "
        "paper's shortest corridor ILP (6 s), ceiling beacons, n = " + sizes + " robots.",
        "",
        "## Design",
        "",
        "`experiments/swarm-size.toml`; its two hand-made maps are written by "
        "`scripts/make-swarm-size-maps.py`. Building types:",
        "",
    ]
    for building in table["building"].unique():
        lines.append(f"- **{building}**: {BUILDINGS.get(building, building)}.")
    lines += [
        "",
        "**Sizes.** No building may limit the swarm. The straight corridor has 200 cells, "
        "2.5 times the largest swarm (a chain of 80 beacons reaches cell 80; the far end is "
        "never seen). The lattice holds every cell within 99 steps of the base, more than "
        "the 80 steps the largest chain spans. The generated buildings have 6 n corridor "
        "cells (30 to 480; the issue's rule), and a second set 24 n (120 to 1,920) checks "
        "that rule: no trial of either is complete, and the coverage share falls as the "
        "building grows while the area stays. The study generators cannot make a corridor "
        "without junctions (their junctions scale with the cells: 1.5 per 40 cells at low "
        "complexity, and half the buildings have a ring; and a study's `size` has no "
        "`generator` key, so the tree generator cannot be chosen either), hence the map "
        "file; the map "
        "group's trials all fly the same corridor, with their own seeds (noise, launches).",
        "",
        "**Area.** Each trial's coverage area is its coverage share (the free floor's 0.5 m "
        "squares seen at least once by an attached beacon's camera) times its building's free "
        "floor area. The stored result has no floor area, so `scripts/swarm-size.py` "
        "regenerates every trial's building exactly as the study ran it "
        "(`study.runner.trial_config`, from the study file the store keeps) and counts its "
        "free 3 m cells x 9 m² (36 squares to a cell, so the area is exact). **Reach** is "
        "the free floor at most n cells (4-neighbour steps) from the base, from the same "
        "building: where a chain of n beacons could ever be.",
        "",
        "**Fits.** The exponent b of A = a·n^b with a 95 % interval, two ways: OLS of log "
        "mean area on log n (one point per n, t interval on sizes - 2 = 3 degrees of "
        "freedom), and OLS of every trial's log area on log n (statsmodels, HC3 standard "
        "errors; narrower, as it takes the trials as independent around a power law that "
        "the means bend away from). And OLS of the area on n: the slope in m² per robot.",
        "",
        "## Fitted exponents",
        "",
        "| building | b, log means | 95 % | R² | b, per-trial logs | 95 % | the paper's 1, 2 "
        "| last local slope | m² per robot (linear) | reach b |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for building, fit in fits.items():
        lines.append(
            f"| {building} | {fit['slope_means']:.3f} | "
            f"{_interval(fit['lo_means'], fit['hi_means'])} | {fit['r2_means']:.3f} | "
            f"{fit['slope_trials']:.3f} | {_interval(fit['lo_trials'], fit['hi_trials'])} | "
            f"{_verdict(fit)} | {fit['local_last']:.2f} | {fit['per_robot']:.1f} | "
            f"{reach[building]['slope_means']:.2f} |")
    lines += [
        "",
        "*Last local slope*: log(A(80) / A(40)) / log 2, the slope between the two largest "
        "swarms. *Reach b*: the same fit of the reach area (the buildings' geometry, not the "
        "search).",
        "",
        meaning.rstrip(),
        "",
        "## Coverage area per swarm size",
        "",
        "Means over the trials, the area ± its standard error; cells / robot = area / 9 m² "
        "/ n; of reach = area / reach area; attached = robots attached as beacons at the "
        "end / n; landed: robots on the ground at the end, not beacons (explorers that heard "
        "no beacon for 10 s, or spent), per trial; collisions: the median per trial; "
        "exhausted = share of trials that ended with frontiers left and no robot to send.",
        "",
        "| building | n | trials | area (m²) | cells / robot | reach (m²) | of reach | "
        "coverage share | complete | free floor (m²) | redeployments | attached | landed | "
        "collisions | exhausted |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- "
        "| --- |",
    ]
    for r in table.itertuples():
        se = r.area_se if math.isfinite(r.area_se) else 0.0
        lines.append(
            f"| {r.building} | {r.n} | {r.trials} | {r.area_m2:.0f} ± {se:.1f} | "
            f"{r.cells_per_robot:.2f} | {r.reach_m2:.0f} | {r.reach_share:.2f} | "
            f"{r.coverage:.4f} | {r.complete:.2f} | {r.free_m2:.0f} | "
            f"{r.redeployments:.1f} | {r.attached_share:.2f} | {r.landed:.1f} | "
            f"{r.collisions_median:.0f} | {r.exhausted:.2f} |")
    lines += ["", "![coverage area and reach against n](fig_swarm_size.png)", "",
              "`swarm_size.csv` holds this table.", ""]
    if wall or command:
        lines += ["## Reproduce", ""]
        if command:
            lines += ["```", command, "```", ""]
        if wall:
            lines += [wall, ""]
    path = out / "README.md"
    path.write_text("\n".join(lines))
    return path


def main() -> None:
    """Read the store, fit, write the page, print the exponents."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("db")
    p.add_argument("--out", default="docs/results/swarm-size")
    p.add_argument("--wall", default="", help="a sentence on the study's wall time")
    p.add_argument("--command", default="", help="the commands that made the store")
    args = p.parse_args()
    areas = trial_areas(args.db)
    fits = fit_exponent(areas)
    path = page(areas, fits, Path(args.out), args.wall, args.command)
    for building, fit in fits.items():
        print(f"{building}: b = {fit['slope_means']:.3f} "
              f"{_interval(fit['lo_means'], fit['hi_means'])} (log means); "
              f"{fit['slope_trials']:.3f} {_interval(fit['lo_trials'], fit['hi_trials'])} "
              f"(per-trial logs); local {[round(v, 2) for v in fit['local']]}; "
              f"{fit['per_robot']:.2f} m2/robot + {fit['offset']:.1f}")
    print(size_table(areas).to_string(index=False))
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
