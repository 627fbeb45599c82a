"""The report's Markdown summary (summary.md)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from beaconswarm.study import adaptive, departures

if TYPE_CHECKING:
    from beaconswarm.study.tables import Report

# The condition tables' columns: (summary key, header, how to show it).
COVERAGE_COLUMNS = (
    ("group_name", "group", "plain"), ("ilp_s", "ILP (s)", "plain"),
    ("robots", "robots", "plain"), ("beacon_mode", "beacons", "plain"),
    ("n_ok", "trials", "plain"), ("n_failed", "failed", "plain"),
    ("coverage", "coverage (area)", "mean"), ("coverage_cells", "coverage (cells)", "mean"),
    ("complete_share", "complete (area)", "plain"),
    ("complete_cells_share", "complete (cells)", "plain"),
    ("time_cap_share", "capped", "plain"),
    ("coverage_time_s", "time to the end, all trials (s)", "mean"),
    ("coverage_time_complete_s", "time to complete coverage, complete trials (s)", "mean"),
)
EFFORT_COLUMNS = (
    ("group_name", "group", "plain"), ("ilp_s", "ILP (s)", "plain"),
    ("flight_time_s", "flight time (s)", "mean"),
    ("flight_time_per_robot_s", "per robot (s)", "mean"),
    ("collisions", "collisions, median [quartiles]", "median"),
    ("collisions", "collisions, mean", "mean"),
    ("collisions_per_robot", "per robot, median [quartiles]", "median"),
    ("energy_flight_j", "E flight (kJ)", "kj"), ("energy_beacon_j", "E beacon (kJ)", "kj"),
    ("energy_ground_j", "E ground (kJ)", "kj"), ("energy_total_j", "E total (kJ)", "kj"),
)
CELL_KEYS = ("coverage_cells", "complete_cells_share")
NO_CELLS = ("Coverage per 3 m cell (`coverage_cells`, `complete_cells`): not recorded by this "
            "database's trials (made by a core that did not report it).")


def fmt(value: Any, digits: int = 3) -> str:
    """A number to `digits` significant figures, without exponents; '-' for missing."""
    if value is None:
        return "-"
    if isinstance(value, float):
        if value != value:
            return "-"
        if abs(value) >= 10 ** digits:
            return f"{float(f'{value:.{digits}g}'):,.0f}"
        return f"{value:.{digits}g}"
    return str(value)


MARKDOWN_SPECIALS = set("\\`*_[]()#|<>&!{}~")


def md(value: Any) -> str:
    """User text (a study, group or map name) made inert in Markdown: specials escaped."""
    return "".join(f"\\{c}" if c in MARKDOWN_SPECIALS else c for c in str(value))


def table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> list[str]:
    """A Markdown table."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(fmt(v) for v in row) + " |" for row in rows]
    return lines + [""]


def mean_se(row: dict[str, Any], metric: str, scale: float = 1.0) -> str:
    """'mean ± se' of a metric in a condition row (both divided by `scale`)."""
    mean, se = row.get(f"{metric}_mean"), row.get(f"{metric}_se")
    mean = None if mean is None else mean / scale
    return fmt(mean) if se is None else f"{fmt(mean)} ± {fmt(se / scale, 2)}"


def median_quartiles(row: dict[str, Any], metric: str) -> str:
    """'median [q1, q3]' of a metric in a condition row."""
    median, q1, q3 = (row.get(f"{metric}_{s}") for s in ("median", "q1", "q3"))
    return fmt(median) if q1 is None else f"{fmt(median)} [{fmt(q1)}, {fmt(q3)}]"


def cell(row: dict[str, Any], key: str, how: str) -> Any:
    """One table cell of a condition row, shown as `how` says."""
    if how == "mean":
        return mean_se(row, key)
    if how == "median":
        return median_quartiles(row, key)
    if how == "kj":
        return mean_se(row, key, 1000.0)
    value = row.get(key)
    return md(value) if isinstance(value, str) else value


def has_cells(report: Report) -> bool:
    """Whether the trials recorded the per-cell coverage measures."""
    return any(row.get("coverage_cells_mean") is not None for row in report.conditions)


def columns_of(report: Report, columns: Sequence[tuple[str, str, str]]) -> list[tuple]:
    """The columns to show: per-cell ones if recorded; model and algorithm if set (after group)."""
    shown = [c for c in columns if has_cells(report) or c[0] not in CELL_KEYS]
    rows = report.conditions
    extra = [(k, k, "plain") for k in ("model", "algorithm") if rows and k in rows[0]]
    at = 1 if shown and shown[0][0] == "group_name" else 0
    return shown[:at] + extra + shown[at:]


def condition_table(report: Report, columns: Sequence[tuple[str, str, str]]) -> list[str]:
    """A table of every condition with the given columns."""
    shown = columns_of(report, columns)
    return table([h for _, h, _ in shown],
                 [[cell(row, k, how) for k, _, how in shown] for row in report.conditions])


def anova_rows(report: Report) -> list[list[Any]]:
    """One row per ANOVA term."""
    return [[md(a["family"]) if a["beacon_mode"] == "ceiling" else f"{md(a['family'])} "
             f"({a['beacon_mode']})", a["metric"], a["design"], t["term"], t["F"],
             f"{t['df']:g}, {t['df_resid']:g}", t["p"]]
            for a in report.anova for t in a["terms"]]


def percent(value: float | None) -> str:
    """A relative change as a signed percentage."""
    return "-" if value is None else f"{100 * value:+.1f} %"


def write(report: Report, path: Path) -> str:
    """Write summary.md and return its path."""
    info = report.study
    db = str(info["db"]).replace("`", "'")  # shown as code: only a backtick could break it
    lines = [f"# Study report: {md(info['name'])}", "",
             f"Database `{db}`, base seed {info['base_seed']}, "
             f"{info['trials_ok']} trials finished, {info['trials_failed']} failed.",
             f"Code: {md(', '.join(info['code_versions']) or '-')}.", "",
             "Means are given ± their standard error; collisions also as the median "
             "[25th, 75th percentile], since a few trials with thousands of collisions "
             "rule their mean. Energy in kJ.", ""]
    if not has_cells(report):
        lines += [NO_CELLS, ""]
    lines += ["## Conditions: coverage and time", "",
              "Complete: share of trials that saw the whole floor (area) or some part of every "
              "free 3 m cell (cells); capped: share that hit the time cap. The time to complete "
              "coverage is over complete trials only; the time to the end of all trials is "
              "also when incomplete searches stopped.", ""]
    lines += condition_table(report, COVERAGE_COLUMNS)
    lines += ["## Conditions: flight, collisions and energy", ""]
    lines += condition_table(report, EFFORT_COLUMNS)
    lines += ["## Coverage per group (all its inter-launch periods)", ""]
    group_columns = columns_of(report, (
        ("group_name", "group", "plain"), ("robots", "robots", "plain"),
        ("beacon_mode", "beacons", "plain"), ("n_ok", "trials", "plain"),
        ("coverage", "coverage (area)", "mean"), ("coverage_cells", "coverage (cells)", "mean"),
        ("complete_share", "complete (area)", "plain"),
        ("complete_cells_share", "complete (cells)", "plain"),
        ("time_cap_share", "capped", "plain")))
    lines += table([h for _, h, _ in group_columns],
                   [[cell(g, k, how) for k, _, how in group_columns] for g in report.groups])
    lines += ["## ANOVA (ILP x complexity or obstacle density; one-way with one level)", ""]
    lines += table(["environment", "metric", "design", "term", "F", "df", "p"],
                   anova_rows(report))
    lines += ["## Relative change of the means between inter-launch periods", "",
              "Coverage time here is over all trials (to the end of the search), as in the "
              "paper's definition; collisions are means, ruled by their outliers.", ""]
    lines += table(["group", "from (s)", "to (s)", "flight time", "collisions",
                    "coverage time", "energy"],
                   [[md(c["group"]), c["from_ilp_s"], c["to_ilp_s"], percent(c["flight_time_s"]),
                     percent(c["collisions"]), percent(c["coverage_time_s"]),
                     percent(c["energy_total_j"])] for c in report.relative_changes])
    lines += ["## Mean flight time against mean energy (Pearson's r)", ""]
    lines += table(["conditions", "n", "r", "p"],
                   [[c["scope"], c["n_conditions"], c["r"], c["p"]] for c in report.correlations])
    lines += ["## Beacon mode: energy against ceiling beacons", ""]
    lines += table(["group", "mode", "ILP (s)", "energy (kJ)", "ceiling energy (kJ)", "ratio"],
                   [[md(b["group"]), b["beacon_mode"], b["ilp_s"], _kj(b["energy_total_j"]),
                     _kj(b["ceiling_energy_total_j"]), b["ratio"]]
                    for b in report.beacon_mode_energy])
    lines += factor_sections(report)
    lines += comparison_sections(report)
    lines += failure_sections(report)
    lines += departures.markdown(report.departures)
    lines += adaptive.markdown(report.adaptive)
    lines += ["## Files", ""] + [f"- `{Path(f).name}`" for f in report.files] + [""]
    lines += ["## Skipped (not enough data, or an optional package missing)", ""]
    lines += [f"- {s}" for s in report.skipped] or ["- nothing"]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return str(path)


def _kj(joules: float | None) -> float | None:
    """Joules as kilojoules (None stays None)."""
    return None if joules is None else joules / 1000


# A factor table's columns: (summary key, header, how to show it).
FACTOR_COLUMNS = (
    ("ilp_s", "ILP (s)", "plain"), ("n_ok", "n", "plain"),
    ("coverage", "coverage, mean", "mean"), ("coverage", "median", "median_only"),
    ("complete_share", "complete", "plain"),
    ("coverage_time_s", "coverage time, all trials (s), mean", "mean"),
    ("coverage_time_s", "median", "median_only"),
    ("coverage_time_complete_s", "time to complete, complete trials (s)", "mean"),
    ("flight_time_s", "flight time (s), mean", "mean"), ("flight_time_s", "median", "median_only"),
    ("energy_total_j", "E total (kJ), mean", "kj"), ("energy_total_j", "median", "kj_median"),
    ("collisions", "collisions, mean", "mean"),
    ("collisions", "median [quartiles]", "median"),
)


def factor_cell(row: dict[str, Any], key: str, how: str) -> Any:
    """One cell of a factor table (medians alone, and in kJ, besides the condition cells)."""
    if how == "median_only":
        return row.get(f"{key}_median")
    if how == "kj_median":
        return _kj(row.get(f"{key}_median"))
    return cell(row, key, how)


COMPARE_COLUMNS = (("n", "n", "plain"), ("coverage", "coverage", "mean"),
                   ("complete_share", "complete", "plain"),
                   ("coverage_time_complete_s", "time to complete (s)", "median"),
                   ("flight_time_s", "flight time (s)", "median"),
                   ("collisions", "collisions", "median"), ("energy_total_j", "energy (kJ)", "kj"))


def comparison_sections(report: Report) -> list[str]:
    """Per building family whose groups run different settings: the groups side by side."""
    if not report.comparisons:
        return []
    lines = ["## Algorithms and launch policies compared", "",
             "Per building family, every group's setting (algorithm, with its model values) "
             "on the same buildings: coverage as mean ± SE, times and collisions as "
             "median [25th, 75th percentile] (time to complete over complete trials only), "
             "energy as mean ± SE in kJ. Figures: `fig_compare_FAMILY.png`; rows in "
             "`comparison.csv`.", ""]
    for c in report.comparisons:
        lines += [f"### {md(c['family'])}", ""]
        header = ["group", "setting", "ILP (s)"] + [h for _, h, _ in COMPARE_COLUMNS]
        lines += table(header, [[md(r["group_name"]), md(r["setting"]), r["ilp_s"]]
                                + [cell(r, k, how) for k, _, how in COMPARE_COLUMNS]
                                for r in c["rows"]])
        lines += compare_paired_table(c)
    return lines


def compare_paired_table(c: dict[str, Any]) -> list[str]:
    """Each group against the family's reference group, building by building."""
    if not c.get("paired"):
        return []
    ref = c["paired"][0]["reference_group"]
    lines = [f"Paired against {md(ref)} ({md(c['reference'])}), building by building (group "
             "minus reference, same seeds): the differences' mean ± standard error, and "
             "whether the mean lies within 2 standard errors of 0.", ""]
    header = ["group", "setting", "pairs"]
    for _, name, _ in PAIRED_COLUMNS:
        header += [f"Δ {name}", "within 2 SE"]
    rows = []
    for row in c["paired"]:
        cells = [md(row["group_name"]), md(row["setting"]), row["n_pairs"]]
        for metric, _, scale in PAIRED_COLUMNS:
            within = row[f"{metric}_within_2se"]
            cells += [_mean_se(row[f"{metric}_diff_mean"], row[f"{metric}_diff_se"], scale),
                      "-" if within is None else ("yes" if within else "no")]
        rows.append(cells)
    return lines + table(header, rows)


def factor_sections(report: Report) -> list[str]:
    """A table per swept model parameter and group (value x ILP), and its ANOVAs."""
    if not report.factors:
        return []
    lines = ["## Swept model parameters", "",
             "Per group and swept parameter, every value x ILP: means ± their standard error "
             "and medians, n trials each. A group's values fly the same buildings (the seeds "
             "leave model values out), so they compare paired. Figures: "
             "`fig_factor_GROUP_PARAMETER.png`; all rows in `factors.csv`.", ""]
    for f in report.factors:
        unit = f" ({f['unit']})" if f["unit"] else ""
        lines += [f"### {md(f['group'])}: `{f['parameter']}`{unit}", ""]
        if f["pooled_over"]:
            lines += ["Pooled over the group's other swept parameter(s): "
                      + ", ".join(f"`{p}`" for p in f["pooled_over"]) + ".", ""]
        header = [f"{f['parameter']}{unit}"] + [h for _, h, _ in FACTOR_COLUMNS]
        lines += table(header, [[row["value"]] + [factor_cell(row, k, how)
                                                  for k, _, how in FACTOR_COLUMNS]
                                for row in f["rows"]])
        lines += paired_table(f)
        lines += factor_anova_table(f)
    return lines


PAIRED_COLUMNS = (("coverage", "coverage", 1.0), ("coverage_time_s", "coverage time (s)", 1.0),
                  ("flight_time_s", "flight time (s)", 1.0),
                  ("energy_total_j", "E total (kJ)", 1000.0))


def paired_table(f: dict[str, Any]) -> list[str]:
    """Per value and ILP, the paired differences against the reference value."""
    if not f["paired"]:
        return []
    unit = f" {f['unit']}" if f["unit"] else ""
    lines = [f"Paired against `{f['parameter']}` = {fmt(f['reference'])}{unit}, building by "
             "building (value minus reference, same seeds): median, mean ± standard error, "
             "and the Wilcoxon signed-rank p.", ""]
    header = [f"{f['parameter']} ({f['unit']})" if unit else f["parameter"], "ILP (s)", "pairs"]
    for _, name, _ in PAIRED_COLUMNS:
        header += [f"Δ {name}, median", "mean", "p"]
    rows = []
    for row in f["paired"]:
        cells = [row["value"], row["ilp_s"], row["n_pairs"]]
        for metric, _, scale in PAIRED_COLUMNS:
            cells += [_scaled(row[f"{metric}_diff_median"], scale),
                      _mean_se(row[f"{metric}_diff_mean"], row[f"{metric}_diff_se"], scale),
                      row[f"{metric}_diff_p"]]
        rows.append(cells)
    return lines + table(header, rows)


def _scaled(value: float | None, scale: float) -> float | None:
    """A value divided by `scale` (None stays None)."""
    return None if value is None else value / scale


def _mean_se(mean: float | None, se: float | None, scale: float) -> str:
    """'mean ± se', both divided by `scale`."""
    return mean_se({"x_mean": mean, "x_se": se}, "x", scale)


def factor_anova_table(f: dict[str, Any]) -> list[str]:
    """The factor's ANOVA terms, and the metrics whose ANOVA could not be computed."""
    rows = [[a["metric"], a["design"], t["term"], t["F"], f"{t['df']:g}, {t['df_resid']:g}",
             t["p"]] for a in f["anova"] if "terms" in a for t in a["terms"]]
    lines = [f"ANOVA (type II) of {md(f['group'])} over ILP and `{f['parameter']}`:", ""]
    lines += table(["metric", "design", "term", "F", "df", "p"], rows)
    skipped = [f"{a['metric']} ({a['skipped']})" for a in f["anova"] if "skipped" in a]
    return lines + ([f"Not computed: {', '.join(skipped)}.", ""] if skipped else [])


def _lost_cell(row: dict[str, Any]) -> str:
    """The coverage lost against the reference rate: 'mean ± se (pairs)'; '-' at the reference."""
    if row.get("n_pairs") is None:
        return "-"
    text = _mean_se(row["coverage_lost_mean"], row["coverage_lost_se"], 1.0)
    return f"{text} ({int(row['n_pairs'])})"


# A failure table's columns after rate and repair: (header, how to get the cell from a row).
FAILURE_COLUMNS: tuple[tuple[str, Any], ...] = (
    ("n", lambda r: r["n"]),
    ("failures per trial", lambda r: r["failures_mean"]),
    ("share failed", lambda r: r["failed_share_mean"]),
    ("coverage, mean", lambda r: mean_se(r, "coverage")),
    ("median", lambda r: r["coverage_median"]),
    ("complete", lambda r: r["complete_share"]),
    ("time to complete, median (s) [n complete]",
     lambda r: f"{fmt(r['coverage_time_complete_s_median'])} [{r['n_complete']}]"),
    ("flight time (s)", lambda r: mean_se(r, "flight_time_s")),
    ("E total (kJ)", lambda r: mean_se(r, "energy_total_j", 1000.0)),
    ("repairs per trial", lambda r: r["repairs_mean"]),
    ("repair time, median (s)", lambda r: r["repair_s_median_median"]),
    ("disconnected, median (s)", lambda r: r["disconnected_s_median"]),
    ("false detections", lambda r: r["false_detections_sum"]),
    ("coverage lost (pairs)", _lost_cell),
)
LINE_HEADERS = {"level": "level", "robots": "robots", "ilp_s": "ILP (s)", "rest": "model"}


def failure_sections(report: Report) -> list[str]:
    """Per building family whose failure rate is swept: rate x repair on/off side by side."""
    if not report.failures:
        return []
    lines = ["## Robot failures", "",
             "Per building family, every failure rate with the repair of the beacon network on "
             "and off. Share failed: robots that failed over the swarm size (mean over trials). "
             "Coverage, flight time and energy: mean ± SE; time to complete coverage: median "
             "over the complete trials only (incomplete trials have none; their number in "
             "brackets). Repair time: median over trials of each trial's median time from a "
             "beacon's failure to its replacement attached; disconnected: median over trials of "
             "the time some attached beacon had no radio path to the base. False detections: "
             "summed over the trials. Coverage lost: the reference rate's coverage minus this "
             "rate's, trial by trial on the same buildings (same seeds) with the same repair "
             "setting, mean ± SE (pairs). Figures: `fig_failures_FAMILY.png`; rows in "
             "`failures.csv`.", ""]
    for f in report.failures:
        unit = f" ({f['unit']})" if f["unit"] else ""
        lines += [f"### {md(f['family'])}: `{f['parameter']}`{unit}", "",
                  f"Coverage lost against `{f['parameter']}` = {fmt(f['reference'])}.", ""]
        header = ([LINE_HEADERS[c] for c in f["lines"]] + [f"{f['parameter']}{unit}", "repair"]
                  + [h for h, _ in FAILURE_COLUMNS])
        rows = [[cell(r, c, "plain") for c in f["lines"]]
                + [r["rate"], "on" if r["repair"] else "off"]
                + [get(r) for _, get in FAILURE_COLUMNS] for r in f["rows"]]
        lines += table(header, rows)
    return lines
