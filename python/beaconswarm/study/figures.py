"""Figures after the paper's Figs. 6-10, drawn so that they cannot mislead a reader.

Coverage time is shown over complete trials only, beside the share of trials that were
complete; collisions as medians with quartiles (one trial can rule a mean); flight time and
collisions per robot where a family's swarm sizes differ; x ticks at the measured ILPs;
levels in their natural order; energy in kJ; every figure says its n and its error bars.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402 - after choosing the backend
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402

from beaconswarm.study.frame import EXTRAS, line_name  # noqa: E402

ENERGY_STACK = (("flight", "tab:red"), ("beacon", "tab:blue"), ("ground", "tab:gray"))
BAR_NOTES = {"mean": "error bars: \u00b11 standard error of the mean",
             "median": "error bars: interquartile range (25th to 75th percentile)"}
DODGE = 0.012  # horizontal offset between groups, as a share of the ILP range
CAPTION_LINE_IN = 0.16  # height of one caption line (inches), at matplotlib's "small" size
CAPTION_PAD_IN = 0.08
LEGEND_IN = 1.0  # width kept free at the right of panel figures for their legend
# Past these, a figure could not be read (and would take minutes to lay out): it is left out
# and the report says so under "Skipped"; the CSV files hold every number.
MAX_LINES = 24  # lines (or panels) of one figure: groups and their settings
MAX_BARS = 60  # bars of one comparison figure
MAX_SECTION_FIGURES = 40  # figures of one extra section (swept parameters, failures)
# A figure's file stem, in bytes: beyond it a name (a family after a map named in 240
# characters) loses its middle to a hash of the whole, within every file system's 255.
FIGURE_STEM_MAX = 150
FIGURE_STEM_TAIL = 40  # bytes of a cut stem's end kept (what the figure shows)


@dataclass(frozen=True)
class Measure:
    """A summary column to plot: its base name, axis label, centre (mean or median)."""

    metric: str
    label: str
    centre: str = "mean"
    style: str = "-"
    short: str = ""  # the legend's name for it, where a figure shows several measures


FLIGHT = Measure("flight_time_s", "Mean total flight time (s)")
FLIGHT_PER_ROBOT = Measure("flight_time_per_robot_s", "Mean flight time per robot (s)")
COLLISIONS = Measure("collisions", "Median collisions", "median")
COLLISIONS_PER_ROBOT = Measure("collisions_per_robot", "Median collisions per robot", "median")
COVERAGE = Measure("coverage", "Mean coverage (share of the floor seen)", short="area")
COVERAGE_CELLS = Measure("coverage_cells", "Mean coverage (share of the floor or its cells)",
                         style="--", short="cells")
COMPLETE_TIME = Measure("coverage_time_complete_s", "Mean time to complete coverage (s)")


def study_figures(frame: pd.DataFrame, summary: pd.DataFrame, out: Path,
                  skipped: list[str]) -> list[str]:
    """Every family's figures; families without data are noted in `skipped`."""
    ok = summary[summary["n_ok"] > 0]
    if ok.empty:
        skipped.append("figures: no finished trials")
        return []
    paths = []
    for family, part in ok.groupby("family", sort=True):
        count = len(part[line_keys(part)].drop_duplicates())
        if count > MAX_LINES:
            skipped.append(too_many(f"figures of {family}", count, "lines (groups and "
                                    "settings)", MAX_LINES, "conditions.csv"))
            continue
        trials = frame[(frame["family"] == family) & (frame["status"] == "ok")]
        paths += family_figures(str(family), part, trials, out)
    return [str(p) for p in paths]


def too_many(what: str, count: int, of: str, most: int, csv: str) -> str:
    """The "Skipped" note of a figure left out because it would be unreadable."""
    return (f"{what}: {count:,} {of}, more than the {most} a figure can show legibly; "
            f"{csv} has their numbers")


def family_figures(family: str, part: pd.DataFrame, trials: pd.DataFrame,
                   out: Path) -> list[Path]:
    """One family's figures: coverage time, completion, flight, collisions, coverage, energy."""
    figures = draw_family(part, trials)
    return [save_png(fig, figure_path(out, f"fig_{family}_{name}"))
            for name, fig in figures.items()]


def draw_family(part: pd.DataFrame, trials: pd.DataFrame) -> dict[str, plt.Figure]:
    """One family's figures by name (file stem after fig_FAMILY_), drawn, not yet saved."""
    per_robot = part["robots"].nunique() > 1
    coverage = [COVERAGE] + ([COVERAGE_CELLS] if _has(part, "coverage_cells_mean") else [])
    return {
        "coverage_time_s": coverage_time_figure(part),
        "completion": completion_figure(part, trials),
        "flight_time_s": line_figure(part, [FLIGHT_PER_ROBOT if per_robot else FLIGHT]),
        "collisions": line_figure(part, [COLLISIONS_PER_ROBOT if per_robot else COLLISIONS]),
        "coverage": line_figure(part, coverage),
        "energy": energy_figure(part),
    } | ({"flight_parts": flight_parts_figure(part)}
         if _has(part, "flight_travel_s_mean") else {})


def _has(part: pd.DataFrame, column: str) -> bool:
    """Whether the summary has any value in `column` (old databases lack the cell measures)."""
    return column in part and bool(part[column].notna().any())


def lines(part: pd.DataFrame) -> list[tuple[str, pd.DataFrame]]:
    """One line per group (and model setting), in the summary's natural order, by ILP."""
    keys = line_keys(part)
    groups = {k: rows for k, rows in part.groupby(keys, sort=False, dropna=False)}
    order = dict.fromkeys(part[keys].itertuples(index=False, name=None))
    return [(str(k[0]), groups[k].sort_values("ilp_s")) for k in order]


def line_keys(part: pd.DataFrame) -> list[str]:
    """The columns that tell a family's lines apart: the group and its model setting."""
    return ["group_name"] + [c for c in EXTRAS if c in part]


def group_label(part: pd.DataFrame, rows: pd.DataFrame) -> str:
    """A line's legend entry: group (and model setting), swarm size where sizes differ, mode."""
    first = rows.iloc[0]
    label = line_name(first)
    if part["robots"].nunique() > 1:
        label += f" ({int(first['robots'])} robots)"
    if first["beacon_mode"] != "ceiling":
        label += f", {first['beacon_mode']} beacons"
    return label


def n_text(counts: pd.Series) -> str:
    """'n = 100' or 'n = 3-100' for the trials behind each point."""
    lo, hi = int(counts.min()), int(counts.max())
    return f"n = {lo}" if lo == hi else f"n = {lo}-{hi}"


def error_bars(rows: pd.DataFrame, measure: Measure) -> tuple[np.ndarray, np.ndarray]:
    """The centre values and their error bars (SE, or distance to the quartiles)."""
    centre = rows[f"{measure.metric}_{measure.centre}"].to_numpy(dtype=float)
    if measure.centre == "mean":
        return centre, rows[f"{measure.metric}_se"].to_numpy(dtype=float)
    low = centre - rows[f"{measure.metric}_q1"].to_numpy(dtype=float)
    high = rows[f"{measure.metric}_q3"].to_numpy(dtype=float) - centre
    return centre, np.vstack([low, high])


def _offsets(part: pd.DataFrame, count: int) -> np.ndarray:
    """Small horizontal shifts so that the error bars of different groups do not overlap."""
    span = float(part["ilp_s"].max() - part["ilp_s"].min()) or 1.0
    return (np.arange(count) - (count - 1) / 2) * DODGE * span


def plot_lines(ax: Axes, part: pd.DataFrame, measures: list[Measure],
               empty: str = "no data") -> None:
    """Each group's `measures` against the ILP, one colour per group, one style per measure.

    A group without any value keeps its legend entry, marked with `empty`.
    """
    groups = lines(part)
    for (_, rows), shift in zip(groups, _offsets(part, len(groups)), strict=True):
        color = None
        for measure in measures:
            y, err = error_bars(rows, measure)
            label = group_label(part, rows)
            if len(measures) > 1:
                label += f", {measure.short}"
            if np.isnan(y).all():
                label += f" ({empty})"
            drawn = ax.errorbar(rows["ilp_s"] + shift, y, yerr=err, marker="o", capsize=3,
                                linestyle=measure.style, color=color, label=label)
            color = drawn.lines[0].get_color()


def ilp_axis(ax: Axes, part: pd.DataFrame) -> None:
    """x axis: ticks at the measured inter-launch periods only."""
    ilps = sorted(part["ilp_s"].unique())
    ax.set_xticks(ilps, [f"{v:g}" for v in ilps])
    ax.set_xlabel("Inter-launch period (s)")
    ax.grid(alpha=0.3)


def line_figure(part: pd.DataFrame, measures: list[Measure]) -> plt.Figure:
    """One family's measure(s) against the ILP, one line per group, with n and error bars."""
    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    plot_lines(ax, part, measures)
    ilp_axis(ax, part)
    ax.set_ylabel(measures[-1].label)
    ax.set_title(_title(part, measures))
    ax.legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.01, 1.0))
    caption = f"{n_text(part['n_ok'])} trials per point; {BAR_NOTES[measures[0].centre]}."
    if len(measures) > 1:
        caption += ("\nSolid: share of the floor area seen; dashed: share of the free 3 m cells "
                    "of which some part was seen.")
    return caption_below(fig, caption)


def _title(part: pd.DataFrame, measures: list[Measure]) -> str:
    """The family and what is plotted."""
    what = measures[-1].label.removeprefix("Mean ").removeprefix("Median ")
    return f"{part['family'].iloc[0]}: {what}"


def wilson(successes: np.ndarray, trials: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """95 % Wilson score intervals of shares (successes out of trials)."""
    from statsmodels.stats.proportion import proportion_confint

    return proportion_confint(successes, trials, alpha=0.05, method="wilson")


def plot_shares(ax: Axes, part: pd.DataFrame) -> None:
    """Each group's share of complete trials against the ILP, with 95 % Wilson intervals."""
    cells = _has(part, "complete_cells_share")
    groups = lines(part)
    for (_, rows), shift in zip(groups, _offsets(part, len(groups)), strict=True):
        n = rows["n_ok"].to_numpy(dtype=float)
        color = None
        for column, style in (("complete_share", "-"), ("complete_cells_share", "--")):
            if column == "complete_cells_share" and not cells:
                continue
            share = rows[column].to_numpy(dtype=float)
            lo, hi = wilson(np.round(share * n), n)
            drawn = ax.errorbar(rows["ilp_s"] + shift, share, yerr=[share - lo, hi - share],
                                marker="o", capsize=3, linestyle=style, color=color)
            color = drawn.lines[0].get_color()
    ax.set_ylim(-0.03, 1.03)
    ax.set_ylabel("Share complete")


def coverage_time_figure(part: pd.DataFrame) -> plt.Figure:
    """Time to complete coverage over complete trials (top) and the share complete (bottom)."""
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7.5, 6.2), sharex=True,
                                      gridspec_kw={"height_ratios": [2, 1]})
    plot_lines(top, part, [COMPLETE_TIME], empty="none complete")
    top.set_ylabel(COMPLETE_TIME.label)
    top.set_title(f"{part['family'].iloc[0]}: time to complete coverage")
    top.grid(alpha=0.3)
    top.legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.01, 1.0))
    plot_shares(bottom, part)
    ilp_axis(bottom, part)
    some = part.loc[part["n_complete"] > 0, "n_complete"]
    counts = n_text(some) if len(some) else "n = 0"
    caption = (f"Top: complete trials only ({counts} per point; no point "
               "where none was complete); \u00b11 standard error.\n"
               f"Bottom: share of the {n_text(part['n_ok'])} trials per point that saw the "
               "whole floor; bars: 95 % Wilson interval.")
    if _has(part, "complete_cells_share"):
        caption += "\nDashed: share of trials that saw some part of every free 3 m cell."
    return caption_below(fig, caption)


def completion_curve(trials: pd.DataFrame, grid: np.ndarray) -> np.ndarray:
    """The share of `trials` that had complete coverage by each time of `grid`."""
    done = np.sort(trials.loc[trials["complete"].fillna(False).astype(bool),
                              "coverage_time_s"].to_numpy(dtype=float))
    return np.searchsorted(done, grid, side="right") / max(1, len(trials))


def _completion_end(trials: pd.DataFrame) -> float:
    """Where the completion figure's time axis ends: past the last complete trial."""
    done = trials.loc[trials["complete"].fillna(False).astype(bool), "coverage_time_s"]
    end = done.max() if len(done) else trials["coverage_time_s"].max()
    return 1.1 * float(end) if np.isfinite(end) and end > 0 else 1.0


def completion_figure(part: pd.DataFrame, trials: pd.DataFrame) -> plt.Figure:
    """Per group, the share of trials with complete coverage against time, one line per ILP."""
    groups = lines(part)
    fig, axes = plt.subplots(1, len(groups), figsize=(3.6 * len(groups) + 1.2, 3.8),
                             squeeze=False, sharey=True)
    grid = np.linspace(0.0, _completion_end(trials), 400)
    ilps = sorted(part["ilp_s"].unique())
    colours = plt.get_cmap("viridis")(np.linspace(0, 0.9, len(ilps)))
    for ax, (_, rows) in zip(axes[0], groups, strict=True):
        for cond, ilp in zip(rows["condition"], rows["ilp_s"], strict=True):
            these = trials[trials["condition"] == cond]
            ax.step(grid, completion_curve(these, grid), where="post",
                    color=colours[ilps.index(ilp)], label=f"ILP {ilp:g} s")
        ax.set_title(group_label(part, rows), fontsize="medium")
        ax.set_xlabel("Simulated time (s)")
        ax.grid(alpha=0.3)
        ax.set_ylim(-0.02, 1.02)
    axes[0][0].set_ylabel("Share of trials complete")
    handles, labels = unique_legend(axes[0])
    fig.legend(handles, labels, fontsize="small", loc="center right")
    fig.suptitle(f"{part['family'].iloc[0]}: how soon trials reach complete coverage")
    caption = (f"{n_text(part['n_ok'])} trials per line; a line rises at each trial's time to "
               "complete coverage; it stays below 1 by the share of trials never complete.")
    return caption_below(fig, caption, right=1 - LEGEND_IN / fig.get_figwidth())


def unique_legend(axes: np.ndarray) -> tuple[list, list[str]]:
    """The legend entries of several axes, each label once, in order of first appearance."""
    entries: dict[str, object] = {}
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            entries.setdefault(label, handle)
    return list(entries.values()), list(entries)


@dataclass(frozen=True)
class Stack:
    """A stacked-bar figure: its parts (column, colour, label), the total's column, a unit."""

    parts: tuple[tuple[str, str, str], ...]
    total: str
    scale: float
    ylabel: str
    title: str
    note: str = ""


ENERGY_BARS = Stack(tuple((f"energy_{p}_j", c, p) for p, c in ENERGY_STACK), "energy_total_j",
                    1000.0, "Mean swarm energy (kJ)", "swarm energy")
# The parts of the flight time, bottom to top, and their colours.
FLIGHT_STACK = (("take_off", "tab:gray"), ("travel", "tab:green"), ("hold", "tab:orange"),
                ("lost", "tab:red"), ("attach", "tab:purple"), ("redeploy", "tab:blue"),
                ("landing", "tab:brown"))
FLIGHT_BARS = Stack(tuple((f"flight_{p}_s", c, p.replace("_", " ")) for p, c in FLIGHT_STACK),
                    "flight_time_s", 1.0, "Mean swarm flight time (s)",
                    "where the flight time goes",
                    '\nParts: docs/model.md, "Where the flight time goes".')


def energy_figure(part: pd.DataFrame) -> plt.Figure:
    """Mean swarm energy per ILP in kJ as stacked flight/beacon/ground bars, SE on the total."""
    return stacked_figure(part, ENERGY_BARS)


def flight_parts_figure(part: pd.DataFrame) -> plt.Figure:
    """Mean swarm flight time per ILP as stacked parts (where it goes), SE on the total."""
    return stacked_figure(part, FLIGHT_BARS)


def stacked_figure(part: pd.DataFrame, stack: Stack) -> plt.Figure:
    """One panel per group: at each ILP the mean parts stacked, the total's SE on top."""
    groups = lines(part)
    widths = [len(rows) + 1 for _, rows in groups]
    fig, axes = plt.subplots(1, len(groups), figsize=(0.55 * sum(widths) + 2.2, 4),
                             squeeze=False, sharey=True, gridspec_kw={"width_ratios": widths})
    for ax, (_, rows) in zip(axes[0], groups, strict=True):
        _stacked_bars(ax, rows, stack)
        ax.set_title(group_label(part, rows), fontsize="medium")
        ax.set_xlabel("Inter-launch period (s)")
    axes[0][0].set_ylabel(stack.ylabel)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles[::-1], labels[::-1], fontsize="small", loc="center right")
    fig.suptitle(f"{part['family'].iloc[0]}: {stack.title}")
    caption = (f"{n_text(part['n_ok'])} trials per bar;\nerror bars: \u00b11 standard error "
               "of the mean total." + stack.note)
    return caption_below(fig, caption, right=1 - LEGEND_IN / fig.get_figwidth())


def _stacked_bars(ax: Axes, rows: pd.DataFrame, stack: Stack) -> None:
    """Stacked bars of the parts at each ILP, labelled with the measured ILPs."""
    x = np.arange(len(rows))
    bottom = np.zeros(len(rows))
    for column, color, label in stack.parts:
        values = rows[f"{column}_mean"].fillna(0).to_numpy() / stack.scale
        ax.bar(x, values, bottom=bottom, color=color, label=label, width=0.7)
        bottom += values
    ax.errorbar(x, rows[f"{stack.total}_mean"] / stack.scale,
                yerr=rows[f"{stack.total}_se"] / stack.scale, fmt="none", ecolor="black",
                capsize=3)
    ax.set_xticks(x, [f"{v:g}" for v in rows["ilp_s"]])
    ax.set_xlim(-0.8, len(rows) - 0.2)
    ax.grid(alpha=0.3, axis="y")


def caption_below(fig: plt.Figure, caption: str, right: float = 1.0) -> plt.Figure:
    """Put `caption` (explicit line breaks) under the axes and lay the figure out."""
    lines = caption.count("\n") + 1
    bottom = (CAPTION_LINE_IN * lines + CAPTION_PAD_IN) / fig.get_figheight()
    fig.text(0.01, 0.01, caption, fontsize="small", va="bottom", ha="left")
    fig.tight_layout(rect=(0, bottom, right, 1))
    return fig


def figure_path(out: Path, stem: str) -> Path:
    """`out/STEM.png`; a stem longer than FIGURE_STEM_MAX bytes keeps its start and its
    end (what the figure shows), cut on characters, with a hash of the whole between them:
    two long names stay two files."""
    raw = stem.encode("utf-8", "surrogateescape")
    if len(raw) > FIGURE_STEM_MAX:
        digest = hashlib.blake2b(raw, digest_size=5).hexdigest()
        head = FIGURE_STEM_MAX - FIGURE_STEM_TAIL - len(digest) - 2
        start = raw[:head].decode("utf-8", "ignore")
        end = raw[-FIGURE_STEM_TAIL:].decode("utf-8", "ignore")
        stem = f"{start}-{digest}-{end}"
    return out / f"{stem}.png"


def save_png(fig: plt.Figure, path: Path) -> Path:
    """Write a figure as PNG and free it."""
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
