"""Makes docs/results/floorplans/ from a database of experiments/floorplans.toml.

    beaconswarm study run experiments/floorplans.toml --db floorplans.sqlite
    python scripts/floorplans-results.py floorplans.sqlite docs/results/floorplans

The study's report (`beaconswarm study report`: summary.md, conditions.csv, trials.csv,
trials.parquet; without its per-ILP figures, which one ILP makes empty), a figure of the
plans' coverage, complete share, time and energy (fig_plans.png), the paper's algorithm
against the scanner beacons plan by plan, paired by seed, with the livelock classes
(comparison.md, comparison.csv), and per plan the first trial again with its replay
(replays/NAME.html) and its end drawn (replays/NAME.png).
"""

from __future__ import annotations

import argparse
import json
import math
import sqlite3
import subprocess
import sys
from pathlib import Path

import pandas as pd

from beaconswarm import core
from beaconswarm.pictures import SceneStyle, Track, save_snapshot
from beaconswarm.study.config import load_study
from beaconswarm.study.runner import plan, trial_config
from beaconswarm.viewer import write_replay_html

REPLAY_HZ = 2.0
STUDY = Path("experiments/floorplans.toml")


def report(db: str, out: Path) -> None:
    """The study's report into `out`, its per-ILP figures left out."""
    subprocess.run([sys.executable, "-m", "beaconswarm", "study", "report", db, "--out",
                    str(out)], check=True)
    for figure in out.glob("fig_map-*.png"):
        figure.unlink()


def plans_figure(out: Path) -> None:
    """Per plan: mean coverage (area and cells), complete share, time to the end, energy."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    trials = pd.read_csv(out / "trials.csv")
    order = load_study(STUDY).groups()
    by = trials.groupby("group_name")
    means = by[["coverage", "coverage_cells", "complete", "complete_cells",
                "sim_time_s"]].mean().reindex(order)
    means["energy_kj"] = by["energy_total_j"].mean().reindex(order) / 1e3
    sems = by[["coverage", "sim_time_s"]].sem().reindex(order)
    fig, axes = plt.subplots(1, 4, figsize=(15, 7.5), sharey=True)
    names = list(means.index)
    y = range(len(names))
    axes[0].barh(y, means["coverage"], xerr=sems["coverage"], color="#20aaa0", label="area")
    axes[0].plot(means["coverage_cells"], y, "k|", ms=12, label="3 m cells")
    axes[0].set(xlim=(0, 1), xlabel="coverage (mean)")
    axes[0].legend(loc="upper right", fontsize=8)
    axes[1].barh(y, means["complete"], color="#7c3aed", label="area")
    axes[1].plot(means["complete_cells"], y, "k|", ms=12, label="3 m cells")
    axes[1].set(xlim=(0, 1), xlabel="complete (share of trials)")
    axes[1].legend(loc="upper right", fontsize=8)
    axes[2].barh(y, means["sim_time_s"], xerr=sems["sim_time_s"], color="#1c7ed6")
    axes[2].set(xlabel="time to the end of the search (s)")
    axes[3].barh(y, means["energy_kj"], color="#e8590c")
    axes[3].set(xlabel="swarm energy (kJ)")
    axes[0].set_yticks(list(y), names)
    axes[0].invert_yaxis()
    fig.suptitle("The paper's algorithm and the scanner beacons (-scanner) on floor plans "
                 "(20 robots, ILP 6 s, 50 trials each)")
    fig.tight_layout()
    fig.savefig(out / "fig_plans.png", dpi=100)
    plt.close(fig)


SCANNER = "-scanner"


def _stored(db: str) -> pd.DataFrame:
    """One row per finished trial: group, seed and the metrics the comparison needs."""
    rows = []
    with sqlite3.connect(db) as con:
        for group, seed, metrics in con.execute(
                "SELECT group_name, seed, metrics FROM trials WHERE status = 'ok'"):
            m = json.loads(metrics)
            rows.append({"group": group, "seed": seed, "coverage": m["coverage"],
                         "complete": m["complete"], "time_s": m["coverage_time_s"],
                         "energy_kj": m["energy_j"]["total"] / 1e3,
                         "collisions": m["collisions"], "end": m["end_reason"],
                         "spent": m["spent_landings"] > 0})
    return pd.DataFrame(rows)


def _mean_se(x: pd.Series, digits: int = 3) -> str:
    """'mean ± standard error' of a column."""
    return f"{x.mean():.{digits}f} ± {x.sem():.{digits}f}"


def comparison(db: str, out: Path) -> pd.DataFrame:
    """The paper's algorithm against the scanner beacons on each plan, paired by seed."""
    t = _stored(db)
    plans = [g for g in load_study(STUDY).groups() if SCANNER not in g]
    rows, lines = [], [
        "| plan | algorithm | coverage | paired difference | complete | time (s) | energy (kJ) "
        "| collisions (median) | spent batteries | > 50 collisions | time caps | ends |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for name in plans:
        base = t[t.group == name].set_index("seed")
        for alg, group in (("stirling2010", name), ("scanner", name + SCANNER),
                           ("scanner, patience 10", name + SCANNER + "-patience"),
                           ("scanner, way rules", name + SCANNER + "-ways"),
                           ("scanner, office switches", name + SCANNER + "-office")):
            g = t[t.group == group].set_index("seed")
            if g.empty:
                continue
            d = (g.coverage - base.coverage.reindex(g.index)).dropna()
            diff = "" if alg == "stirling2010" else f"{d.mean():+.3f} ± {d.sem():.3f}"
            ends = ", ".join(f"{k} {v}" for k, v in g.end.value_counts().items())
            row = {"plan": name, "algorithm": alg, "trials": len(g),
                   "coverage": g.coverage.mean(), "coverage_se": g.coverage.sem(),
                   "coverage_diff": d.mean() if diff else math.nan,
                   "coverage_diff_se": d.sem() if diff else math.nan,
                   "complete": g.complete.mean(), "time_s": g.time_s.mean(),
                   "energy_kj": g.energy_kj.mean(), "collisions_median": g.collisions.median(),
                   "spent": int(g.spent.sum()),
                   "over_50_collisions": int((g.collisions > 50).sum()),
                   "time_caps": int((g.end == "time_cap").sum()), "ends": ends}
            rows.append(row)
            lines.append(f"| `{name}` | {alg} | {_mean_se(g.coverage)} | {diff} | "
                         f"{g.complete.mean():.2f} | {g.time_s.mean():.0f} | "
                         f"{g.energy_kj.mean():.0f} | {g.collisions.median():.0f} | "
                         f"{row['spent']} | {row['over_50_collisions']} | {row['time_caps']} | "
                         f"{ends} |")
    frame = pd.DataFrame(rows)
    frame.to_csv(out / "comparison.csv", index=False)
    (out / "comparison.md").write_text(
        "# The paper's algorithm and the scanner beacons on the floor plans\n\n"
        "Made by scripts/floorplans-results.py from experiments/floorplans.toml (50 seeds a "
        "plan, the same seeds for both algorithms). Coverage: mean ± standard error; the "
        "paired difference is the scanner's minus the paper's, seed by seed; 'patience 10' "
        "is the scanner with `model.beacon.frontier_patience_ilps = 10`; 'way rules' the scanner "
        "with `model.scanner.via_guide`, `path_fits` and `keep_search_over` on; 'office switches' "
        "those and `over_without_frontier`, `attach_clear`, `path_between_rays` and "
        "`over_still_land_s = 10` (docs/model.md). "
        "Livelock classes: trials "
        "with a spent battery, with more than 50 collisions, ended by the time cap.\n\n"
        + "\n".join(lines) + "\n", encoding="utf-8")
    return frame


def replays(out: Path) -> None:
    """Each plan's first trial again, with its replay page and its last moment drawn."""
    folder = out / "replays"
    folder.mkdir(parents=True, exist_ok=True)
    study = load_study(STUDY, trials_override=1)
    for spec in plan(study):
        name = spec.condition.group
        result = core.run_trial({**trial_config(spec), "replay_hz": REPLAY_HZ})
        write_replay_html(result, folder / f"{name}.html", title=f"floor plan: {name}")
        track = Track.from_replay(result["replay"])
        save_snapshot(track, track.end, folder / f"{name}.png", SceneStyle(trail_s=0.0))
        print(f"{name}: coverage {result['coverage']:.3f}, {result['end_reason']}")


def main() -> None:
    """The command line above."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("db")
    p.add_argument("out")
    args = p.parse_args()
    out = Path(args.out)
    report(args.db, out)
    plans_figure(out)
    comparison(args.db, out)
    replays(out)


if __name__ == "__main__":
    main()
