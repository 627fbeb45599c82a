"""The command line: `beaconswarm demo | env | run | params | study | bench | audit`."""

from __future__ import annotations

import argparse
import errno
import json
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import IO, Any, NoReturn

from beaconswarm import __version__
from beaconswarm.errors import UserError, output_path, writing
from beaconswarm.flags import (
    SEED_HELP,
    add_building_args,
    add_map_args,
    add_profile_arg,
    add_trial_args,
    add_trial_flags,
    config,
    default_ilp,
    generate,
    positive_float,
    positive_int,
    run_config,
    seed_arg,
    size_params,
)
from beaconswarm.params import default_robots


class Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line (the usage is in --help)."""

    def error(self, message: str) -> NoReturn:
        """Print one line naming the problem and exit with status 2."""
        self.exit(2, f"{self.prog}: error: {message}\n")

    def _print_message(self, message: str, file: IO[str] | None = None) -> None:
        """Print the help or the version; a write that fails (a full disk) raises, where
        argparse would ignore it and exit 0."""
        if message:
            (file or sys.stderr).write(message)


def cmd_env_generate(args: argparse.Namespace) -> int:
    """Writes or prints a generated building, and optionally its picture."""
    from beaconswarm.maps import render_png

    if args.output:
        output_path(args.output, "-o")
    if args.png:
        output_path(args.png, "--png")
    text = generate(args)
    if args.output:
        with writing(args.output, "-o"):
            Path(args.output).write_text(text, encoding="utf-8")
        print(f"map: {args.output} ({args.kind}, seed {args.seed}, "
              f"{sum(text.count(c) for c in '.B')} floor cells)")
    else:
        sys.stdout.write(text)
    if args.png:
        with writing(args.png, "--png"):
            render_png(text, args.png, title=f"{args.kind} (seed {args.seed})")
        if args.output:
            print(f"picture: {args.png}")
    return 0


def cmd_env_stats(args: argparse.Namespace) -> int:
    """Prints statistics over many generated buildings, or of one floor plan (`--map`)."""
    from beaconswarm import core
    from beaconswarm.checks import building_settings
    from beaconswarm.flags import FLAG_OF, refuse_plan_flags

    if args.map is not None:
        return _print_stats(_plan_stats(args), args.json)
    refuse_plan_flags(args)
    if args.kind is None:
        raise UserError("env stats: give a building kind (corridor, open, mixed) or --map")

    complexity, obstacles, size = building_settings(args.kind, args.complexity, args.obstacles,
                                                    size_params(args), FLAG_OF.__getitem__)
    core.check_limit(args.samples, "samples", "--samples")
    stats = core.map_stats(args.kind, args.samples, args.seed, complexity, obstacles,
                           **size, robots=args.robots)
    return _print_stats(stats, args.json)


def _print_stats(stats: dict[str, Any], as_json: bool) -> int:
    """Prints statistics as JSON or as aligned lines."""
    if as_json:
        print(json.dumps(stats, indent=2))
    else:
        for key, value in stats.items():
            print(f"{key:>20}: {value:.3f}" if isinstance(value, float) else f"{key:>20}: {value}")
    return 0


def _plan_stats(args: argparse.Namespace) -> dict[str, Any]:
    """One floor plan's measures (`env stats --map PLAN [--base X,Y]`)."""
    from beaconswarm.flags import FLAG_OF, building_given
    from beaconswarm.params import by_key
    from beaconswarm.plans import is_plan_path, parse_point, plan_stats, read_occupancy

    given = building_given(args)
    if args.kind or given:
        flag = args.kind or "--" + given[0].replace("_", "-")
        raise UserError(f"{flag} does not apply with --map (the map file is the building)")
    if not is_plan_path(args.map):
        raise UserError(f"--map {args.map}: env stats measures floor plans (YAML, images, "
                        "polygons); a map of 3 m cells is measured by run and audit")
    occupancy = read_occupancy(args.map, args.resolution, FLAG_OF.__getitem__)
    base = None if args.base is None else parse_point(args.base, "--base")
    radius = float(by_key()["model.body.radius_m"].default)
    robots = args.robots or default_robots("map")
    return plan_stats(occupancy, base, radius, robots, name=FLAG_OF.__getitem__)


def _check_replay_flags(args: argparse.Namespace) -> None:
    """Refuse replay and picture flags that do not apply, and outputs that cannot be written."""
    from beaconswarm.pictures.cli import check_picture_args, wants_pictures

    if args.replay_hz is not None and not (args.replay or wants_pictures(args) or args.record):
        raise UserError("--replay-hz does not apply without --replay, --record, --video or "
                        "--snapshot")
    check_picture_args(args)
    if args.replay:
        output_path(args.replay, "--replay")


def cmd_run(args: argparse.Namespace) -> int:
    """Runs one search and prints its metrics."""
    from beaconswarm import core
    from beaconswarm.pictures.cli import wants_pictures
    from beaconswarm.report_text import print_metrics, tidy

    _check_replay_flags(args)
    _check_robotics_flags(args)
    shown = args.replay or wants_pictures(args) or args.record
    cfg, _ = run_config(args, replay_hz=(args.replay_hz or 4.0) if shown else 0.0)
    sampled = bool(args.record) and args.record.lower().endswith(".mcap")
    if args.live is not None or sampled:
        result, sensors = _run_stepped(cfg, args, sampled)
    else:
        result, sensors = core.run_trial(cfg.to_dict()), None
    if args.record:
        from beaconswarm.robotics import export

        summary = {k: v for k, v in result.items() if k != "replay"}
        export(result["replay"], args.record, summary, "--record", sensors)
    if args.replay:
        _write_replay(result, args.replay, "--replay")
    pictures = _pictures(result, args)
    result.pop("replay", None)
    if args.json:
        print(json.dumps(tidy(result)))
    else:
        print_metrics(result)
        if args.replay:
            print(f"replay: {args.replay}")
        if args.record:
            print(f"record: {args.record}")
        for path in pictures:
            print(f"wrote {path}")
    return 0


def _check_robotics_flags(args: argparse.Namespace) -> None:
    """`--record FILE` and `--live`: the file, the libraries and the algorithm, before work."""
    from beaconswarm import robotics

    if args.no_wait and args.live is None:
        raise UserError("--no-wait applies with --live")
    if args.record:
        robotics.check_export(args.record, "--record")
    if args.live is not None:
        from beaconswarm.robotics.live import parse_address

        parse_address(args.live)
        robotics.need("live", "--live")
    algorithm = getattr(args, "algorithm", None) or ""
    if (args.record or args.live is not None) and algorithm.startswith("python:"):
        flag = "--record" if args.record else "--live"
        raise UserError(f"{flag} steps the trial through beaconswarm.Sim, which runs the "
                        "core's algorithms, not a Python pair: write a replay with --replay "
                        "FILE.json and export it with `replay export`")


def _run_stepped(cfg: Any, args: argparse.Namespace, sampled: bool) -> tuple[dict[str, Any], Any]:
    """`--record FILE.mcap` and `--live`: the trial stepped through Sim (the same result, bit
    for bit), streamed live, its sensors sampled (`sampled`); its result and the samples."""
    from beaconswarm.sim import Sim

    sim = Sim(cfg)
    hz = cfg.replay_hz if sampled else None
    if args.live is not None:
        from beaconswarm.robotics.live import parse_address, serve_recorded

        host, port = parse_address(args.live)
        sensors = serve_recorded(sim, host=host, port=port, speed=args.speed or 1.0,
                                 wait=not args.no_wait, keys=True, record_hz=hz)
        result = sim.result_dict()
    else:
        from beaconswarm.robotics.recording import run_sampled

        result, sensors = run_sampled(sim, hz)
    return result, sensors


def _pictures(result: dict[str, Any], args: argparse.Namespace) -> list[str]:
    """The video and snapshot of `run --video / --snapshot` (beaconswarm.pictures)."""
    from beaconswarm.pictures.cli import export_result, wants_pictures

    return [str(p) for p in export_result(result, args)] if wants_pictures(args) else []


def _write_replay(result: dict[str, Any], path: str, flag: str) -> None:
    """Writes the trial's replay: the HTML viewer, or JSON for a .json path."""
    from beaconswarm.pictures.replay_file import write_replay

    output_path(path, flag)
    write_replay(result, path, flag)


def cmd_demo(args: argparse.Namespace) -> int:
    """The main job: one mixed-building search on defaults, its metrics and a replay."""
    from beaconswarm import core
    from beaconswarm.report_text import print_metrics, tidy

    out = output_path(args.out, "--out", directory=True)
    with writing(out, "--out"):
        out.mkdir(parents=True, exist_ok=True)
    text = core.generate_map("mixed", args.seed)
    with writing(out / "map.txt", "--out"):
        (out / "map.txt").write_text(text, encoding="utf-8")
    print("A mixed building (rooms and corridors), the base beacon at B:")
    print(text)
    cfg = config(args, text, default_robots("mixed", "medium"), ilp_s=default_ilp(),
                 replay_hz=4.0)
    result = core.run_trial(cfg.to_dict())
    _write_replay(result, str(out / "replay.html"), "--out")
    result.pop("replay", None)
    with writing(out / "metrics.json", "--out"):
        (out / "metrics.json").write_text(json.dumps(tidy(result), indent=2), encoding="utf-8")
    print_metrics(result)
    print(f"\nreplay: {out / 'replay.html'} (open it in a browser)")
    return 0


def cmd_params(args: argparse.Namespace) -> int:
    """Prints every model parameter with its default, unit and source."""
    from dataclasses import asdict

    from beaconswarm import params

    if args.profile is not None:
        print(params.profile_text(args.profile, "json" if args.json else
                                  "markdown" if args.markdown else "text"))
    elif args.json:
        print(json.dumps([asdict(p) for p in params.reference()], indent=2))
    elif args.markdown:
        print(params.markdown())
    else:
        print(params.text_table())
    return 0


def cmd_not_yet(args: argparse.Namespace) -> int:
    """A command a later release fills in."""
    raise UserError(f"'{args.command}' is not yet available in this version")


def build_parser() -> argparse.ArgumentParser:
    """The whole command line."""
    parser = Parser(prog="beaconswarm", description=__doc__)
    parser.add_argument("--version", action="version", version=f"beaconswarm {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)

    demo = sub.add_parser("demo", help="one mixed-building search: metrics and a replay")
    demo.add_argument("--out", default="out/demo", help="folder for replay.html, map.txt, metrics")
    demo.add_argument("--seed", type=seed_arg, default=1, metavar="N",
                      help=SEED_HELP + "; an integer from 0 to 2^64 - 1 (default 1)")
    add_trial_flags(demo, "demo")
    demo.set_defaults(func=cmd_demo)

    params = sub.add_parser("params", help="every model parameter: default, unit, source")
    fmt = params.add_mutually_exclusive_group()
    fmt.add_argument("--json", action="store_true", help="as a JSON list")
    fmt.add_argument("--markdown", action="store_true", help="as docs/model.md's tables")
    add_profile_arg(params)
    params.set_defaults(func=cmd_params)

    env = sub.add_parser("env", help="generate and measure buildings")
    env_sub = env.add_subparsers(dest="env_command", required=True)
    gen = env_sub.add_parser("generate", help="a random building as map text")
    add_building_args(gen)
    gen.add_argument("-o", "--output", help="write the map here (default: print it)")
    gen.add_argument("--png", help="also draw the map into this PNG file")
    gen.set_defaults(func=cmd_env_generate)
    stats = env_sub.add_parser("stats", help="statistics over many generated buildings, or "
                                             "of one floor plan (--map PLAN --base X,Y)")
    add_building_args(stats, kind_required=False,
                      seed_help="seed of the first building (the next ones: +1, +2...)")
    add_map_args(stats)
    stats.add_argument("--samples", type=positive_int, default=1000,
                       help="buildings to measure (default 1000)")
    stats.add_argument(
        "--robots", type=positive_int, help="swarm size N of reach_share (default: the paper's)"
    )
    stats.add_argument("--json", action="store_true", help="print the statistics as JSON")
    stats.set_defaults(func=cmd_env_stats)

    run = sub.add_parser("run", help="one search trial")
    add_trial_args(run, "run")
    run.add_argument("--json", action="store_true", help="print the metrics as one JSON object")
    run.add_argument("--replay", help="write a replay viewer (HTML) here, or JSON (FILE.json)")
    run.add_argument("--replay-hz", type=positive_float,
                     help="replay frames per second (with --replay, --video, --snapshot; "
                          "default 4, at most 10)")
    from beaconswarm.pictures.cli import VIDEO_SPEED, add_picture_args, add_replay_parser

    add_picture_args(run, "also write the trial as a video: .mp4 or .gif",
                     speed_help=f"simulated seconds per second: of the video (default "
                     f"{VIDEO_SPEED:g}), of --live (default 1: real time)")
    _add_robotics_args(run)
    run.set_defaults(func=cmd_run)
    add_replay_parser(sub)

    _add_study(sub)
    _add_bench(sub)
    from beaconswarm.audit import add_audit_parser

    add_audit_parser(sub)
    return parser


def _add_robotics_args(run: argparse.ArgumentParser) -> None:
    """`run --record FILE.mcap|.rrd` and `run --live [HOST:PORT] [--no-wait]`."""
    g = run.add_argument_group("robotics tools (docs/viewer.md; pip install -e '.[robotics]')")
    g.add_argument("--record", metavar="FILE",
                   help="also write the trial as an MCAP file of ROS 2 messages (.mcap: "
                   "Foxglove, ros2 bag; with the infrared rays and radio messages) or a "
                   "Rerun recording (.rrd)")
    g.add_argument("--live", nargs="?", const="127.0.0.1:8765", metavar="HOST:PORT",
                   help="stream the trial while it runs through a Foxglove WebSocket server "
                   "(default 127.0.0.1:8765; port 0: a free one), at --speed; keys: space "
                   "pause, s step, + and - speed, q stop streaming")
    g.add_argument("--no-wait", action="store_true",
                   help="with --live: start at once, not when a viewer subscribes")


def _add_study(sub: Any) -> None:
    """The `study` commands, from the study package."""
    try:
        from beaconswarm.study.cli import add_study_parser
    except ImportError:
        p = sub.add_parser("study", help="not yet available")
        p.add_argument("rest", nargs=argparse.REMAINDER)
        p.set_defaults(func=cmd_not_yet)
        return
    add_study_parser(sub)


def _add_bench(sub: Any) -> None:
    """The `bench` command."""
    try:
        from beaconswarm.bench import add_bench_parser
    except ImportError:
        p = sub.add_parser("bench", help="not yet available")
        p.add_argument("--json", action="store_true")
        p.set_defaults(func=cmd_not_yet)
        return
    add_bench_parser(sub)


INPUT_ARGS = ("map", "replay", "study_file", "db")  # the arguments that name input files


def _quiet_broken_pipe() -> int:
    """A reader that went away (`| head`): stop quietly, as other command-line tools do."""
    _stdout_to_devnull()
    return 0


def _stdout_to_devnull() -> None:
    """Point file descriptor 1 at /dev/null: what is left unwritten goes nowhere, and the
    interpreter's last flush cannot fail again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass


def _flushed(code: int) -> int:
    """`code` once standard output is written out; 2 and one line if it cannot be (a full
    disk: `beaconswarm --version > /dev/full`)."""
    try:
        sys.stdout.flush()
    except OSError as e:
        return _unwritten(e)
    return code


def _unwritten(e: OSError) -> int:
    """The status of a command whose output could not be written: 0 for a reader that went
    away, 2 and one line otherwise."""
    if isinstance(e, BrokenPipeError):
        return _quiet_broken_pipe()
    _stdout_to_devnull()
    try:
        print(f"beaconswarm: error: cannot write standard output: {e.strerror or e}",
              file=sys.stderr)
    except OSError:
        pass
    return 2


def _too_deep(args: argparse.Namespace) -> str:
    """The one line of a RecursionError no reader caught: it names the command's inputs."""
    inputs = [str(v) for v in (getattr(args, k, None) for k in INPUT_ARGS) if v]
    return (f"an input ({', '.join(inputs)}) is nested too deeply" if inputs
            else "an input is nested too deeply")


def _standard_streams() -> bool:
    """Make sure file descriptors 0-2 are open, so no file the command opens takes their
    number (a database opened as fd 2 would take a Rust panic's text). A closed stdin or
    stderr becomes /dev/null; a closed stdout is refused (False): the output has nowhere
    to go, and a command that silently printed nothing would hide it."""
    closed = []
    for fd in (0, 1, 2):
        try:
            os.fstat(fd)
        except OSError:
            closed.append(fd)
            os.open(os.devnull, os.O_RDWR)  # takes the lowest free number: this one
    if 2 in closed:
        sys.stderr = open(2, "w", encoding="utf-8", errors="backslashreplace", closefd=False)
    if 0 in closed:
        sys.stdin = open(0, encoding="utf-8", closefd=False)
    if 1 in closed:
        print("beaconswarm: error: standard output is closed: redirect it to a file or "
              "to /dev/null instead", file=sys.stderr)
        return False
    return True


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the command line; user errors print one line and exit with status 2."""
    if not _standard_streams():
        return 2
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as done:  # --help, --version, or a usage error (printed on stderr)
        return _flushed(done.code if isinstance(done.code, int) else 2)
    except OSError as e:  # the help or the version could not be written
        return _unwritten(e)
    func: Callable[[argparse.Namespace], int] = args.func
    from beaconswarm.core import CoreError

    try:
        return _flushed(func(args))
    except UserError as e:
        print(f"beaconswarm: error: {e}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        return _quiet_broken_pipe()
    except CoreError as e:
        print(f"beaconswarm: internal error: {e} (a bug: please report it)", file=sys.stderr)
        return 3
    except OSError as e:
        if e.errno == errno.EPIPE:
            return _quiet_broken_pipe()
        where = f"{e.filename}: " if e.filename else ""
        print(f"beaconswarm: error: {where}{e.strerror or e}", file=sys.stderr)
        return 2
    except MemoryError:
        print("beaconswarm: error: out of memory (lower the sizes, or the limits)",
              file=sys.stderr)
        return 2
    except RecursionError:
        print(f"beaconswarm: error: {_too_deep(args)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("beaconswarm: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
