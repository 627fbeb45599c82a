"""The `study` command: run, report, optimal-ilp."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from beaconswarm.errors import UserError, output_path, writing

MAX_WORKERS = 1024
INTERRUPT_GRACE_S = 0.5  # how long an interrupted run waits for the trials in flight

if TYPE_CHECKING:
    from beaconswarm.study.runner import Executor


def add_study_parser(subparsers: argparse._SubParsersAction) -> None:
    """Add `study run|report|optimal-ilp` to the main parser's subcommands."""
    study = subparsers.add_parser("study", help="run, report and optimise studies",
                                  description="Run studies (many trials), report them, "
                                  "find the optimal inter-launch period.")
    commands = study.add_subparsers(dest="study_command", metavar="COMMAND", required=True)
    _add_run(commands)
    _add_report(commands)
    _add_optimal(commands)


def _positive(text: str) -> int:
    """An argparse type: a positive integer."""
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
    return value


def _add_run(commands: argparse._SubParsersAction) -> None:
    """The `study run` subcommand."""
    run = commands.add_parser("run", help="run a study's missing trials (resumable)")
    run.add_argument("study_file", metavar="STUDY.toml")
    run.add_argument("--db", metavar="FILE.sqlite",
                     help="results database (default: STUDY.sqlite in the current directory)")
    run.add_argument("--workers", type=_positive, metavar="N",
                     help="local worker threads (default: all cores)")
    run.add_argument("--trials", type=_positive, metavar="N",
                     help="trials per condition (overrides the study file)")
    run.add_argument("--scheduler", metavar="ADDRESS",
                     help="run on the Dask cluster at ADDRESS (e.g. tcp://host:8786)")
    run.add_argument("--batch-size", type=_positive, metavar="N",
                     help="trials per Dask task (default: automatic)")
    run.add_argument("--retry-failed", action="store_true",
                     help="run failed trials again instead of keeping their failure")
    run.add_argument("--update", action="store_true",
                     help="if the database holds this study with other conditions (the "
                     "study file changed), keep the trials of the conditions it still has "
                     "and run only the rest")
    run.add_argument("--force", action="store_true",
                     help="if the database holds another study (or this one with other "
                     "conditions), discard its trials and start over")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.set_defaults(func=cmd_run)


def _add_report(commands: argparse._SubParsersAction) -> None:
    """The `study report` subcommand."""
    report = commands.add_parser("report", help="statistics, figures and tables of a study")
    report.add_argument("db", metavar="FILE.sqlite")
    report.add_argument("--out", metavar="DIR",
                        help="output directory (default: FILE-report beside the database)")
    report.add_argument("--json", action="store_true", help="print the report as JSON")
    from beaconswarm.study.sequence import add_sequence_args

    add_sequence_args(report)
    report.set_defaults(func=cmd_report)


def _add_optimal(commands: argparse._SubParsersAction) -> None:
    """The `study optimal-ilp` subcommand."""
    opt = commands.add_parser("optimal-ilp", help="the optimal inter-launch period of a group")
    opt.add_argument("db", metavar="FILE.sqlite")
    opt.add_argument("--env", required=True, metavar="NAME",
                     help="a group of the study file (e.g. corridor-high, open-low, mixed)")
    opt.add_argument("--weights", default="time=1,energy=1,collisions=1",
                     help="relative weights (default: time=1,energy=1,collisions=1)")
    opt.add_argument("--interp", choices=("spline", "pchip"), default="spline",
                     help="cubic interpolation: not-a-knot spline (the paper's, default) or "
                     "shape-preserving PCHIP (no overshoot between ILPs)")
    opt.add_argument("--out", metavar="FILE.png",
                     help="the curves' PNG (default: FILE-optimal-ilp-NAME.png beside the "
                     "database)")
    opt.add_argument("--json", action="store_true", help="print the result as JSON")
    opt.set_defaults(func=cmd_optimal)


def _executor(args: argparse.Namespace) -> Executor:
    """Where the trials run: the Dask cluster of --scheduler, or local threads."""
    from beaconswarm.study.runner import default_workers, local_executor

    if args.scheduler is not None:
        from beaconswarm.study.dask_runner import run_dask

        return run_dask(args.scheduler, args.batch_size)
    if args.batch_size is not None:
        raise UserError("--batch-size does not apply without --scheduler")
    if args.workers is not None and args.workers > MAX_WORKERS:
        raise UserError(f"--workers: {args.workers} is above {MAX_WORKERS} threads")
    return local_executor(args.workers or default_workers())


def cmd_run(args: argparse.Namespace) -> int:
    """Run a study; exit 0 when every trial is stored and none failed, else 1."""
    from beaconswarm.study.config import load_study
    from beaconswarm.study.runner import claim_store, run_study
    from beaconswarm.study.store import Store

    study = load_study(args.study_file, trials_override=args.trials)
    db = Path(args.db) if args.db else Path(Path(args.study_file).stem + ".sqlite")
    output_path(db, "--db")
    execute = _executor(args)
    try:
        with Store(db, writer=True) as store:
            # before anything is deleted
            forgotten = claim_store(store, study, force=args.force, update=args.update)
            if forgotten and not args.quiet:
                print(f"{db}: forgot {forgotten} trials of conditions the study no longer has",
                      file=sys.stderr)
            if args.retry_failed:
                store.delete_failed()
            summary = run_study(study, store, execute, quiet=args.quiet, force=args.force)
            counts, versions = store.counts(), store.code_versions()
    except KeyboardInterrupt:
        print(f"interrupted; finished trials are stored in {db}: run again to resume",
              file=sys.stderr)
        return _interrupted()
    if len(versions) > 1:
        print(f"warning: {db} mixes trials of {len(versions)} code versions: "
              + " | ".join(versions), file=sys.stderr)
    print(f"{study.name}: {summary.planned} trials planned, {summary.already} already stored, "
          f"{summary.ran} run now in {summary.wall_s:.1f} s; {db} holds "
          f"{counts.get('ok', 0)} finished and {counts.get('failed', 0)} failed trials")
    return 0 if summary.lost == 0 and not counts.get("failed") else 1


def _interrupted() -> int:
    """Exit status 130 after Ctrl-C, the store closed; at once if a worker thread still runs
    a trial after a moment (a Python pair can block for ever, and the interpreter would wait
    for its thread at exit): every finished trial is committed already."""
    from beaconswarm.study.runner import trials_still_running

    if trials_still_running(INTERRUPT_GRACE_S):
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(130)
    return 130


def cmd_report(args: argparse.Namespace) -> int:
    """Write the report's files and print where (or the whole report as JSON)."""
    from dataclasses import asdict

    from beaconswarm.study.report import build_report
    from beaconswarm.study.store import Store
    from beaconswarm.study.tables import jsonable

    db = Path(args.db)
    out = Path(args.out) if args.out else db.with_name(db.stem + "-report")
    output_path(out, "--out", directory=True)
    from beaconswarm.study.sequence import report_sequence

    with Store(db) as store, writing(out, "--out"):
        sequence = report_sequence(store, args, out)  # first: a bad --trial stops before work
        report = build_report(store, out)
    report.files += sequence
    if args.json:
        print(json.dumps(jsonable(asdict(report)), indent=2, allow_nan=False))
    else:
        info = report.study
        print(f"{info['name']}: {info['trials_ok']} trials ({info['trials_failed']} failed), "
              f"{len(report.conditions)} conditions; report in {out}/summary.md "
              f"({len(report.skipped)} analyses skipped for lack of data)")
    return 0


def cmd_optimal(args: argparse.Namespace) -> int:
    """Print the optimal ILP of one group and save its curves as a PNG."""
    from beaconswarm.study.frame import trials_frame
    from beaconswarm.study.optimal import optimal_ilp, parse_weights, plot
    from beaconswarm.study.store import Store

    weights = parse_weights(args.weights)
    db = Path(args.db)
    png_path = Path(args.out) if args.out else db.with_name(
        f"{db.stem}-optimal-ilp-{args.env}.png")
    output_path(png_path, "--out")
    with Store(db) as store:
        frame = trials_frame(store)
    opt = optimal_ilp(frame, args.env, weights, args.interp)
    with writing(png_path, "--out"):
        png = plot(opt, png_path)
    if args.json:
        print(json.dumps({**opt.to_json(), "png": str(png)}, indent=2))
    else:
        interval = "no bootstrap interval" if opt.interval is None else opt.interval.text()
        print(f"{args.env}: optimal inter-launch period {opt.ilp_s:.2f} s, "
              f"{interval} (weighted sum {opt.score:.3f}); curves in {png}")
        if opt.note:
            print(f"note: {opt.note}", file=sys.stderr)
    return 0
