#!/usr/bin/env python3
"""Hovering against ceiling-attached beacons in every kind and level (issue 36, item 5).

    beaconswarm study run experiments/hover.toml --db out/hover.sqlite --workers 1
    .venv/bin/python scripts/hover-study.py out/hover.sqlite --out docs/results/hover

Reads the study store (beaconswarm.study.store and .frame), pairs every hover trial with
the ceiling trial of the same environment (kind, level, robots, ILP) and the same trial
index and seed (the beacon mode is left out of the seeds, so the two fly the same building
from the same start), and computes per environment the ratio of the mean total energy,
hover over ceiling, with a 95 % percentile bootstrap interval that resamples the pairs
(a trial's two runs are drawn together). Then the spread of the ratios across the
environments, max / min, with its own interval from the same bootstrap draws. Writes
README.md and fig_hover_ratio.png into --out.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np
import pandas as pd

from beaconswarm.study.frame import trials_frame
from beaconswarm.study.store import Store

ENV = ["kind", "level", "robots", "ilp_s"]
PAIR = [*ENV, "trial_index", "seed"]
MEASURES = ("energy_total_j", "energy_flight_j", "energy_beacon_j", "coverage",
            "sim_time_s", "flight_time_s", "collisions")
RESAMPLES = 10_000
SEED = 2010
LEVEL_ORDER = {"low": 0, "medium": 1, "high": 2}
KIND_ORDER = {"corridor": 0, "open": 1, "mixed": 2}


def study_trials(db: str | Path) -> pd.DataFrame:
    """The store's finished trials (beaconswarm.study.frame)."""
    with Store(db) as store:
        frame = trials_frame(store)
    return frame[frame["status"] == "ok"].copy()


def pair_modes(frame: pd.DataFrame, mode: str = "hover", base: str = "ceiling") -> pd.DataFrame:
    """One row per trial run in both modes: the environment, trial index and seed, and each
    measure of both runs (`MEASURE_ceiling`, `MEASURE_hover`). Trials without their pair
    are left out; a pair whose seeds differ cannot occur (the seed is part of the key)."""
    cols = [*PAIR, *MEASURES]
    a = frame.loc[frame["beacon_mode"] == base, cols]
    b = frame.loc[frame["beacon_mode"] == mode, cols]
    if a.duplicated(PAIR).any() or b.duplicated(PAIR).any():
        raise ValueError("two trials of one mode share an environment, index and seed")
    return a.merge(b, on=PAIR, suffixes=(f"_{base}", f"_{mode}"), validate="one_to_one")


def env_name(kind: str, level: str) -> str:
    """An environment's label: the kind and its level (mixed buildings: medium branching)."""
    return kind if kind == "mixed" else f"{kind}-{level}"


def ratios(pairs: pd.DataFrame, measure: str = "energy_total_j", mode: str = "hover",
           base: str = "ceiling", resamples: int = RESAMPLES,
           seed: int = SEED) -> tuple[pd.DataFrame, dict[str, float]]:
    """Per environment, mean(mode) / mean(base) of `measure` with a 95 % percentile
    bootstrap over the pairs; and the spread max / min of the ratios across environments,
    with its interval from the same draws (each draw resamples every environment's pairs)."""
    rng = np.random.default_rng(seed)
    rows, draws = [], []
    groups = sorted(pairs.groupby(ENV, sort=False),
                    key=lambda kv: (KIND_ORDER.get(kv[0][0], 9), LEVEL_ORDER.get(kv[0][1], 9)))
    for (kind, level, robots, ilp), part in groups:
        x = part[f"{measure}_{mode}"].to_numpy(float)
        y = part[f"{measure}_{base}"].to_numpy(float)
        idx = rng.integers(0, len(x), size=(resamples, len(x)))
        boot = x[idx].mean(axis=1) / y[idx].mean(axis=1)
        draws.append(boot)
        per_trial = x / y
        rows.append({
            "environment": env_name(kind, level), "kind": kind, "level": level,
            "robots": int(robots), "ilp_s": float(ilp), "pairs": len(x),
            f"{base}_kj": y.mean() / 1e3, f"{mode}_kj": x.mean() / 1e3,
            "ratio": x.mean() / y.mean(), "lo": float(np.percentile(boot, 2.5)),
            "hi": float(np.percentile(boot, 97.5)),
            "median_trial_ratio": float(np.median(per_trial)),
        })
    table = pd.DataFrame(rows)
    spread: dict[str, float] = {"max_min": math.nan, "lo": math.nan, "hi": math.nan}
    if len(draws) >= 2:
        stack = np.vstack(draws)
        boot_spread = stack.max(axis=0) / stack.min(axis=0)
        spread = {"max_min": float(table["ratio"].max() / table["ratio"].min()),
                  "lo": float(np.percentile(boot_spread, 2.5)),
                  "hi": float(np.percentile(boot_spread, 97.5)),
                  "max_env": str(table.loc[table["ratio"].idxmax(), "environment"]),
                  "min_env": str(table.loc[table["ratio"].idxmin(), "environment"])}
    return table, spread


def paired_differences(pairs: pd.DataFrame, measure: str, mode: str = "hover",
                       base: str = "ceiling") -> pd.DataFrame:
    """Per environment, the mean and standard error of mode minus base, trial by trial."""
    rows = []
    for (kind, level, _, _), part in pairs.groupby(ENV, sort=False):
        d = part[f"{measure}_{mode}"].to_numpy(float) - part[f"{measure}_{base}"].to_numpy(float)
        rows.append({"environment": env_name(kind, level), "mean": d.mean(),
                     "se": d.std(ddof=1) / math.sqrt(len(d)) if len(d) > 1 else math.nan})
    return pd.DataFrame(rows).set_index("environment")


def figure(table: pd.DataFrame, pairs: pd.DataFrame, path: Path) -> None:
    """The hover / ceiling energy ratio per environment with its 95 % interval, and where
    the energy goes (flight and beacon energy of both modes)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(12, 4.6))
    x = np.arange(len(table))
    ax = axes[0]
    ax.errorbar(x, table["ratio"], yerr=[table["ratio"] - table["lo"], table["hi"] -
                table["ratio"]], marker="o", ls="none", capsize=4, color="tab:purple")
    ax.axhline(1.0, color="grey", lw=0.8)
    ax.set_xticks(x, table["environment"], rotation=30, ha="right")
    ax.set_ylabel("total energy, hover / ceiling")
    ax.set_ylim(0, max(3.5, float(table["hi"].max()) * 1.1))
    ax.set_title("energy ratio (shortest ILP of each kind)")
    ax = axes[1]
    means = pairs.groupby(ENV, sort=False).mean(numeric_only=True)
    order = [(r.kind, r.level, r.robots, r.ilp_s) for r in table.itertuples()]
    means = means.reindex(pd.MultiIndex.from_tuples(order, names=ENV))
    width = 0.38
    for offset, mode, hatch in ((-width / 2, "ceiling", ""), (width / 2, "hover", "//")):
        flight = means[f"energy_flight_j_{mode}"].to_numpy(float) / 1e3
        beacon = means[f"energy_beacon_j_{mode}"].to_numpy(float) / 1e3
        ax.bar(x + offset, flight, width, color="tab:blue", hatch=hatch, edgecolor="white",
               label=f"{mode}: flight")
        ax.bar(x + offset, beacon, width, bottom=flight, color="tab:orange", hatch=hatch,
               edgecolor="white", label=f"{mode}: beacon")
    ax.set_xticks(x, table["environment"], rotation=30, ha="right")
    ax.set_ylabel("mean energy (kJ)")
    ax.set_title("where it goes (left bar ceiling, right hatched bar hover)")
    ax.set_ylim(0, float(means["energy_total_j_hover"].max()) / 1e3 * 1.3)
    ax.legend(fontsize=8, ncol=2, loc="upper center")
    n = int(table["pairs"].min()) if len(table) else 0
    fig.text(0.01, 0.01, f"{n} paired trials per environment (same building and start); "
             f"left: 95 % percentile bootstrap of the pairs ({RESAMPLES} draws); right: means, "
             "the small ground energy left out", fontsize=7)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    fig.savefig(path, dpi=110)
    plt.close(fig)


def page(db: str | Path, out: Path, wall: str = "", command: str = "") -> Path:
    """README.md, fig_hover_ratio.png and hover_ratio.csv into `out`."""
    out.mkdir(parents=True, exist_ok=True)
    pairs = pair_modes(study_trials(db))
    table, spread = ratios(pairs)
    table.to_csv(out / "hover_ratio.csv", index=False, float_format="%.6g")
    figure(table, pairs, out / "fig_hover_ratio.png")
    coverage = paired_differences(pairs, "coverage")
    means = pairs.groupby(ENV, sort=False).mean(numeric_only=True)
    means.index = [env_name(k, lv) for k, lv, _, _ in means.index]
    waiting = means["energy_beacon_j_hover"] / means["energy_flight_j_ceiling"]
    time = paired_differences(pairs, "sim_time_s")
    beacon, _ = ratios(pairs, "energy_beacon_j")
    flight, _ = ratios(pairs, "energy_flight_j")
    lines = [
        "# Hovering against ceiling beacons, in every kind and level (issue 36, item 5)",
        "",
        "The paper (Sect. 4, after *Theoretical Results*) compares the swarm's energy with "
        "beacons that hover in place instead of attaching to the ceiling, in mixed buildings "
        "at ILP 6 s (its factor is withheld in our copy), and says that \"different "
        "environment types and complexities exhibit similar efficiency gains\". Here every "
        "kind and level of the paper's study at its shortest ILP (corridor and mixed 6 s, "
        "open 3 s), robots as in `experiments/paper.toml` (20; open spaces 15, 18, 20), "
        "ceiling and hover beacons paired: the beacon mode is left out of the trial seeds "
        "(docs/study.md, *Seeds*), so hover trial i flies the building and start of ceiling "
        "trial i. The core's defaults otherwise (`experiments/hover.toml`).",
        "",
        "**Ratio**: mean total energy of the hover trials over that of their ceiling trials; "
        f"95 % percentile bootstrap, {RESAMPLES} draws of the pairs (a trial's two runs drawn "
        "together). *Per-trial*: the median of the trials' own ratios. Energy in kJ, means.",
        "",
        "| environment | robots | ILP (s) | pairs | ceiling (kJ) | hover (kJ) | ratio | 95 % | "
        "per-trial median | beacon energy ratio | flight energy ratio | hover beacons / "
        "ceiling flight | coverage, hover - ceiling | end time (s), hover - ceiling |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r, b, f in zip(table.itertuples(), beacon.itertuples(), flight.itertuples(),
                       strict=True):
        c, t = coverage.loc[r.environment], time.loc[r.environment]
        lines.append(
            f"| {r.environment} | {r.robots} | {r.ilp_s:g} | {r.pairs} | {r.ceiling_kj:.1f} | "
            f"{r.hover_kj:.1f} | **{r.ratio:.2f}** | [{r.lo:.2f}, {r.hi:.2f}] | "
            f"{r.median_trial_ratio:.2f} | {b.ratio:.1f} | {f.ratio:.2f} | "
            f"{waiting[r.environment]:.2f} | "
            f"{c['mean']:+.3f} ± {c['se']:.3f} | {t['mean']:+.0f} ± {t['se']:.0f} |")
    lines += [
        "",
        f"**Spread across the environments**: max / min of the ratios = "
        f"{spread['max_min']:.2f}, 95 % [{spread['lo']:.2f}, {spread['hi']:.2f}] (the "
        f"bootstrap of the max / min over the same draws; highest {spread.get('max_env')}, "
        f"lowest {spread.get('min_env')}).",
        "",
        "VERDICT",
        "",
        "![hover / ceiling energy ratio](fig_hover_ratio.png)",
        "",
        "`hover_ratio.csv` holds the ratio table.",
        "",
    ]
    if wall or command:
        lines += ["## Reproduce", ""]
        if command:
            lines += ["```", command, "```", ""]
        if wall:
            lines += [wall, ""]
    text = "\n".join(lines).replace("VERDICT", verdict(table, spread, beacon, flight,
                                                        waiting))
    path = out / "README.md"
    path.write_text(text)
    return path


def verdict(table: pd.DataFrame, spread: dict[str, float], beacon: pd.DataFrame,
            flight: pd.DataFrame, waiting: pd.Series) -> str:
    """Whether the gains are similar in every environment, in words, from the numbers."""
    if not math.isfinite(spread["max_min"]):
        return "One environment only: no comparison across environments."
    lo, hi = table["ratio"].min(), table["ratio"].max()
    without = table[table["environment"] != spread["min_env"]]["ratio"]
    rest = without.max() / without.min() if len(without) > 1 else math.nan
    similar = "similar" if spread["max_min"] < 1.25 else "not the same"
    return (
        f"**Similar in every environment?** Hovering costs {lo:.2f} to {hi:.2f} times the "
        f"ceiling's energy: attaching saves {1 - 1 / lo:.0%} to {1 - 1 / hi:.0%} of the "
        f"hover energy in every kind and level, so the gain is there everywhere, in the "
        f"paper's sense. But the gains are {similar} in size: the ratio spreads by a factor "
        f"{spread['max_min']:.2f} [{spread['lo']:.2f}, {spread['hi']:.2f}] from "
        f"{spread['min_env']} to {spread['max_env']} (without {spread['min_env']}: "
        f"{rest:.2f}). The saving is the beacons' energy: hovering beacons draw "
        f"{beacon['ratio'].min():.0f} to {beacon['ratio'].max():.0f} times an attached "
        f"beacon's, and flight energy changes only by a factor {flight['ratio'].min():.2f} "
        f"to {flight['ratio'].max():.2f}, so the ratio is about the flight factor plus the "
        f"hovering beacons' energy over the ceiling trials' flight energy (column *hover "
        f"beacons / ceiling flight*: {waiting.min():.2f} in {waiting.idxmin()} to "
        f"{waiting.max():.2f} in {waiting.idxmax()}): how long beacons wait against how "
        f"long robots fly, which the environment sets (a trial's energy counts to its end, "
        f"at complete coverage or when the algorithm has no robot left to send).")


def main() -> None:
    """Read the store, pair, compute, write the page, print the table."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("db")
    p.add_argument("--out", default="docs/results/hover")
    p.add_argument("--wall", default="", help="a sentence on the study's wall time")
    p.add_argument("--command", default="", help="the commands that made the store")
    args = p.parse_args()
    path = page(args.db, Path(args.out), args.wall, args.command)
    table, spread = ratios(pair_modes(study_trials(args.db)))
    print(table.to_string(index=False))
    print(spread)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
