"""The report's Markdown summary (summary.md)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from beaconswarm.study.report import Report

CONDITION_COLUMNS = (
    ("group_name", "group"), ("ilp_s", "ILP (s)"), ("robots", "robots"),
    ("beacon_mode", "beacons"), ("n_ok", "trials"), ("n_failed", "failed"),
    ("complete_share", "complete"), ("time_cap_share", "capped"), ("coverage", "coverage"),
    ("coverage_time_s", "coverage time (s)"), ("flight_time_s", "flight time (s)"),
    ("collisions", "collisions"), ("energy_flight_j", "E flight (J)"),
    ("energy_beacon_j", "E beacon (J)"), ("energy_ground_j", "E ground (J)"),
    ("energy_total_j", "E total (J)"),
)


def fmt(value: Any, digits: int = 3) -> str:
    """A number to `digits` significant figures; '-' for missing."""
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.{digits}g}" if value == value else "-"
    return str(value)


def table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> list[str]:
    """A Markdown table."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(fmt(v) for v in row) + " |" for row in rows]
    return lines + [""]


def mean_se(row: dict[str, Any], metric: str) -> str:
    """'mean ± se' of a metric in a condition row."""
    mean, se = row.get(f"{metric}_mean"), row.get(f"{metric}_se")
    return fmt(mean) if se is None else f"{fmt(mean)} ± {fmt(se, 2)}"


def condition_rows(report: Report) -> list[list[Any]]:
    """The condition table's rows."""
    keys = [k for k, _ in CONDITION_COLUMNS]
    plain = set(keys[:8])
    return [[row[k] if k in plain else mean_se(row, k) for k in keys]
            for row in report.conditions]


def anova_rows(report: Report) -> list[list[Any]]:
    """One row per ANOVA term."""
    return [[a["family"] if a["beacon_mode"] == "ceiling" else f"{a['family']} "
             f"({a['beacon_mode']})", a["metric"], a["design"], t["term"], t["F"],
             f"{t['df']:g}, {t['df_resid']:g}", t["p"]]
            for a in report.anova for t in a["terms"]]


def percent(value: float | None) -> str:
    """A relative change as a signed percentage."""
    return "-" if value is None else f"{100 * value:+.1f} %"


def write(report: Report, path: Path) -> str:
    """Write summary.md and return its path."""
    info = report.study
    lines = [f"# Study report: {info['name']}", "",
             f"Database `{info['db']}`, base seed {info['base_seed']}, "
             f"{info['trials_ok']} trials finished, {info['trials_failed']} failed.",
             f"Code: {', '.join(info['code_versions']) or '-'}.", "",
             "## Conditions (mean ± standard error)", ""]
    lines += table([h for _, h in CONDITION_COLUMNS], condition_rows(report))
    lines += ["## Coverage per group (all its inter-launch periods)", ""]
    lines += table(["group", "robots", "beacons", "trials", "coverage", "complete", "capped"],
                   [[g["group_name"], g["robots"], g["beacon_mode"], g["n_ok"],
                     mean_se(g, "coverage"), g["complete_share"], g["time_cap_share"]]
                    for g in report.groups])
    lines += ["## ANOVA (ILP x complexity or obstacle density; one-way with one level)", ""]
    lines += table(["environment", "metric", "design", "term", "F", "df", "p"],
                   anova_rows(report))
    lines += ["## Relative change of the means between inter-launch periods", ""]
    lines += table(["group", "from (s)", "to (s)", "flight time", "collisions",
                    "coverage time", "energy"],
                   [[c["group"], c["from_ilp_s"], c["to_ilp_s"], percent(c["flight_time_s"]),
                     percent(c["collisions"]), percent(c["coverage_time_s"]),
                     percent(c["energy_total_j"])] for c in report.relative_changes])
    lines += ["## Mean flight time against mean energy (Pearson's r)", ""]
    lines += table(["conditions", "n", "r", "p"],
                   [[c["scope"], c["n_conditions"], c["r"], c["p"]] for c in report.correlations])
    lines += ["## Beacon mode: energy against ceiling beacons", ""]
    lines += table(["group", "mode", "ILP (s)", "energy (J)", "ceiling energy (J)", "ratio"],
                   [[b["group"], b["beacon_mode"], b["ilp_s"], b["energy_total_j"],
                     b["ceiling_energy_total_j"], b["ratio"]] for b in report.beacon_mode_energy])
    lines += ["## Files", ""] + [f"- `{Path(f).name}`" for f in report.files] + [""]
    lines += ["## Skipped (not enough data)", ""]
    lines += [f"- {s}" for s in report.skipped] or ["- nothing"]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return str(path)
