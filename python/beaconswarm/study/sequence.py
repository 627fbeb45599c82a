"""A sequence figure of one stored trial, after the paper's Fig. 5: snapshots in a row.

The store keeps no replays: a trial is a pure function of its config and seed, so the
figure re-runs the stored trial's config (rebuilt from the study file kept in the store)
with a replay, and says so if the re-run's metrics differ from the stored ones.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from beaconswarm.errors import UserError

if TYPE_CHECKING:  # loaded when a figure is asked for: the command line starts without them
    from beaconswarm.pictures.scene import SceneStyle, Track
    from beaconswarm.study.config import Condition
    from beaconswarm.study.store import Store

DEFAULT_PANELS = 5
MAX_PANELS = 8
REPLAY_HZ = 4.0
CHECKED = ("coverage", "sim_time_s", "collisions", "end_reason")  # re-run against stored


@dataclass(frozen=True)
class Sequence:
    """A written sequence figure: its files, the times drawn, and a note if the re-run differs."""

    files: list[str]
    times: list[float]
    note: str | None
    result: dict[str, Any] | None = None  # the re-run's result, with its replay


def add_sequence_args(report: argparse.ArgumentParser) -> None:
    """`study report --trial ID [--times T,T,...]`."""
    report.add_argument("--trial", metavar="SEED[@GROUP]",
                        help="also draw this trial as a sequence of snapshots (its seed in "
                        "trials.csv; @GROUP or @CONDITION when several trials share the seed)")
    report.add_argument("--times", type=_times_arg, metavar="T,T,...",
                        help=f"the snapshots' times in s (with --trial; default "
                        f"{DEFAULT_PANELS} evenly up to the trial's end)")
    report.add_argument("--export", action="append", metavar="FILE",
                        help="with --trial: also write the trial as an MCAP file of ROS 2 "
                        "messages (.mcap) or a Rerun recording (.rrd); repeatable; needs "
                        "pip install -e '.[robotics]' (docs/viewer.md)")


def _times_arg(text: str) -> list[float]:
    """An argparse type: 2 to MAX_PANELS comma-separated times (s)."""
    try:
        times = [float(part) for part in text.split(",")]
    except ValueError:
        times = []
    if not 2 <= len(times) <= MAX_PANELS or not all(math.isfinite(t) and t >= 0 for t in times):
        raise argparse.ArgumentTypeError(
            f"expected 2 to {MAX_PANELS} times in seconds, e.g. 30,60,120,240; got {text!r}")
    return sorted(times)


def parse_trial_id(text: str) -> tuple[int, str | None]:
    """`SEED` or `SEED@GROUP` / `SEED@CONDITION` as (seed, the part after @ or None)."""
    seed_text, _, where = text.partition("@")
    if not seed_text.strip().isdigit():
        raise UserError(f"--trial {text}: expected SEED or SEED@GROUP (the seed as in "
                        "trials.csv)")
    return int(seed_text), (where or None)


def find_trial(store: Store, text: str) -> dict[str, Any]:
    """The one stored, finished trial that `--trial` names; UserError otherwise."""
    seed, where = parse_trial_id(text)
    rows = [r for r in store.rows() if r["seed"] == seed
            and where in (None, r["group_name"], r["condition"])]
    if not rows:
        raise UserError(f"--trial {text}: {store.path} holds no trial of that seed"
                        + ("" if where is None else " in that group or condition"))
    if len(rows) > 1:
        groups = ", ".join(sorted({r["group_name"] for r in rows}))
        raise UserError(f"--trial {text}: {len(rows)} trials have that seed (groups {groups}): "
                        "give SEED@GROUP, or SEED@CONDITION (the condition column of trials.csv)")
    if rows[0]["status"] != "ok":
        raise UserError(f"--trial {text}: that trial failed ({rows[0]['error']}): nothing to draw")
    return rows[0]


def stored_condition(store: Store, row: dict[str, Any]) -> Condition:
    """The trial's condition, from the study file the store keeps."""
    from beaconswarm.study.config import parse_study

    text, source = store.get_meta("study_toml"), store.get_meta("study_file")
    if text is None or source is None:
        raise UserError(f"{store.path}: keeps no study file (written by an older version): "
                        "cannot re-run its trials")
    from beaconswarm.study.runner import earlier_key

    study = parse_study(text, source, Path(source).parent)
    for cond in study.conditions:
        if row["condition"] in (cond.key, earlier_key(cond)):  # a store of an earlier version
            return cond
    raise UserError(f"{store.path}: the study file kept in it has no condition "
                    f"{row['condition']!r} (its map file or its Python pair changed?)")


def rerun(store: Store, row: dict[str, Any]) -> tuple[dict[str, Any], str | None]:
    """The stored trial run again with a replay, and a note if its metrics differ."""
    from beaconswarm import core
    from beaconswarm.study.runner import TrialSpec, trial_config

    spec = TrialSpec(stored_condition(store, row), int(row["trial_index"]), int(row["seed"]))
    result = core.run_trial({**trial_config(spec), "replay_hz": REPLAY_HZ})
    stored = row["metrics"] or {}
    differ = [k for k in CHECKED if k in stored and stored[k] != result.get(k)]
    note = None if not differ else (
        f"the re-run differs from the stored trial in {', '.join(differ)} (stored by "
        f"{row['code_version']}): the figure shows the re-run")
    return result, note


def default_times(end: float, panels: int = DEFAULT_PANELS) -> list[float]:
    """Evenly spaced times up to the end, the first one step after the start."""
    return [end * (j + 1) / panels for j in range(panels)]


def sequence_figure(track: Track, times: list[float], heading: str,
                    style: SceneStyle | None = None) -> Any:
    """The snapshots of a trial at `times` side by side, under a heading."""
    from beaconswarm.pictures.scene import scene_row

    titles = [f"t = {t:.0f} s · {100 * track.arrays.coverage[track.frame_at(t)]:.0f} % seen"
              for t in times]
    fig = scene_row(track, times, titles, style, panel_in=2.6)
    fig.suptitle(heading, fontsize=9, x=0.01, ha="left")
    return fig


def _heading(row: dict[str, Any], result: dict[str, Any]) -> str:
    """The figure's heading: the condition, the seed and how the trial ended."""
    return (f"{row['group_name']} · {row['robots']} robots · ILP {row['ilp_s']:g} s · seed "
            f"{row['seed']} · {result['end_reason']} at {result['sim_time_s']:.0f} s, "
            f"coverage {100 * result['coverage']:.1f} %")


def write_sequence(store: Store, trial: str, out: Path,
                   times: list[float] | None = None) -> Sequence:
    """Re-run the trial `trial` names and write its sequence figure (PNG and PDF) into `out`."""
    from beaconswarm.pictures.scene import Track, save_figure

    row = find_trial(store, trial)
    result, note = rerun(store, row)
    track = Track.from_replay(result["replay"], result)
    times = times or default_times(track.end)
    late = [t for t in times if t > track.end + 1e-9]
    if late:
        raise UserError(f"--times {late[0]:g}: after the trial's end ({track.end:.1f} s)")
    fig = sequence_figure(track, times, _heading(row, result))
    files = []
    for suffix in (".png", ".pdf"):
        path = out / f"sequence-{row['seed']}{suffix}"
        save_figure(fig, path, "--out")
        files.append(str(path))
    return Sequence(files=files, times=times, note=note, result=result)


def report_sequence(store: Store, args: argparse.Namespace, out: Path) -> list[str]:
    """`study report --trial ID`: the trial's sequence figure; its files (none without --trial)."""
    import sys

    exports = getattr(args, "export", None) or []
    if args.trial is None:
        if args.times is not None:
            raise UserError("--times applies with --trial (the trial to draw)")
        if exports:
            raise UserError("--export applies with --trial (the trial to export)")
        return []
    if exports:
        from beaconswarm.robotics import check_export

        for path in exports:
            check_export(path, "--export")
    sequence = write_sequence(store, args.trial, out, args.times)
    if sequence.note:
        print(f"note: --trial {args.trial}: {sequence.note}", file=sys.stderr)
    return sequence.files + _export(sequence.result or {}, exports)


def _export(result: dict[str, Any], paths: list[str]) -> list[str]:
    """`--export FILE`: the re-run trial as .mcap or .rrd files; the files written."""
    from beaconswarm.robotics import export

    summary = {k: v for k, v in result.items() if k != "replay"}
    return [str(export(result["replay"], path, summary, "--export")) for path in paths]
