"""The command line: `beaconswarm demo | env | run | params | study | bench | audit`."""

from __future__ import annotations

import argparse
import errno
import json
import math
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn

from beaconswarm import __version__
from beaconswarm.errors import UserError, output_path, writing

OPEN_ROBOTS = {"low": 15, "medium": 18, "high": 20}
SEED_HELP = "seed of the building and of the trial (sensor noise, launches)"

# The size flags: (flag and its older spelling, key in Python and study files, help).
SIZE_FLAGS = (
    (("--corridor-cells", "--cells"), "corridor_cells", "corridor cells (corridor: 40, mixed: 22)"),
    (("--rooms",), "rooms", "rooms of a mixed building (2)"),
    (("--room-side",), "room_side", "side of a room in cells (3)"),
    (("--open-width", "--width"), "open_width", "open space width in cells (5)"),
    (("--open-height", "--height"), "open_height", "open space height in cells (5)"),
    (("--obstacle-count",), "obstacle_count", "obstacles in an open space (5, 7, 10)"),
    (("--grid",), "grid", "side of the grid corridors grow in (default: sized to the cells)"),
)
# Which building flags apply to which kind.
APPLIES = {
    "corridor": {"complexity", "corridor_cells", "grid", "generator"},
    "mixed": {"complexity", "corridor_cells", "rooms", "room_side", "grid", "generator"},
    "open": {"obstacles", "open_width", "open_height", "obstacle_count"},
}
FLAG_OF = {key: flags[0] for flags, key, _ in SIZE_FLAGS} | {
    "complexity": "--complexity", "obstacles": "--obstacles", "generator": "--generator"}


class Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line (the usage is in --help)."""

    def error(self, message: str) -> NoReturn:
        """Print one line naming the problem and exit with status 2."""
        self.exit(2, f"{self.prog}: error: {message}\n")


def _typed(text: str, convert: Callable[[str], Any], ok: Callable[[Any], bool],
           expected: str) -> Any:
    """`text` converted, or an argparse error saying what was expected."""
    try:
        value = convert(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}") from None
    if not ok(value):
        raise argparse.ArgumentTypeError(f"expected {expected}, got {text}")
    return value


def seed_arg(text: str) -> int:
    """An argparse type: a seed, an integer from 0 to 2^64 - 1."""
    return _typed(text, int, lambda v: 0 <= v < 2**64, "an integer from 0 to 2^64 - 1")


def positive_int(text: str) -> int:
    """An argparse type: an integer of at least 1."""
    return _typed(text, int, lambda v: v >= 1, "a positive integer")


def positive_float(text: str) -> float:
    """An argparse type: a finite number above 0 (nan and inf refused)."""
    return _typed(text, float, lambda v: math.isfinite(v) and v > 0, "a finite number above 0")


def _add_building_args(p: argparse.ArgumentParser, kind_required: bool = True,
                       seed_help: str = "the building's seed") -> None:
    """Flags that choose a generated building: kind, level, seed and sizes."""
    p.add_argument(
        "kind", choices=["corridor", "open", "mixed"], nargs=None if kind_required else "?"
    )
    p.add_argument(
        "--complexity",
        choices=["low", "medium", "high"],
        help="corridor branching (corridor and mixed buildings; default medium)",
    )
    p.add_argument(
        "--obstacles",
        choices=["low", "medium", "high"],
        help="obstacle density (open spaces; default medium)",
    )
    p.add_argument("--seed", type=seed_arg, default=1, metavar="N",
                   help=seed_help + "; an integer from 0 to 2^64 - 1 (default 1)")
    p.add_argument(
        "--generator",
        choices=["compact", "tree"],
        help="corridor generator (default compact; tree: the first one; docs/model.md)",
    )
    size = p.add_argument_group("size (defaults: the paper's)")
    for flags, key, text in SIZE_FLAGS:
        size.add_argument(*flags, dest=key, type=positive_int, metavar="N", help=text)


def _building_given(args: argparse.Namespace) -> list[str]:
    """The building flags given on the command line (as keys)."""
    keys = ["complexity", "obstacles", "generator", *(key for _, key, _ in SIZE_FLAGS)]
    return [k for k in keys if getattr(args, k, None) is not None]


def _check_building_flags(args: argparse.Namespace) -> None:
    """Refuse building flags that do not apply to the kind, and sizes above the limits."""
    from beaconswarm import core

    for key in _building_given(args):
        if key not in APPLIES[args.kind]:
            raise UserError(f"{FLAG_OF[key]} does not apply to {args.kind} buildings")
    core.check_sizes(_size_params(args), FLAG_OF.__getitem__)


def _size_params(args: argparse.Namespace) -> dict[str, Any]:
    """The size flags as the Python size parameters."""
    return {key: getattr(args, key) for _, key, _ in SIZE_FLAGS} | {"generator": args.generator}


def _level_args(args: argparse.Namespace) -> tuple[str, str]:
    """Complexity and obstacle density, the defaults filled in."""
    return args.complexity or "medium", args.obstacles or "medium"


def _generate(args: argparse.Namespace) -> str:
    """The building the flags describe, as map text."""
    from beaconswarm import core

    _check_building_flags(args)
    return core.generate_map(args.kind, args.seed, *_level_args(args), **_size_params(args))


def cmd_env_generate(args: argparse.Namespace) -> int:
    """Writes or prints a generated building, and optionally its picture."""
    from beaconswarm.maps import render_png

    if args.output:
        output_path(args.output, "-o")
    if args.png:
        output_path(args.png, "--png")
    text = _generate(args)
    if args.output:
        with writing(args.output, "-o"):
            Path(args.output).write_text(text, encoding="utf-8")
    else:
        sys.stdout.write(text)
    if args.png:
        with writing(args.png, "--png"):
            render_png(text, args.png, title=f"{args.kind} (seed {args.seed})")
    return 0


def cmd_env_stats(args: argparse.Namespace) -> int:
    """Prints statistics over many generated buildings."""
    from beaconswarm import core

    _check_building_flags(args)
    core.check_limit(args.samples, "samples", "--samples")
    size = {**_size_params(args), "robots": args.robots}
    stats = core.map_stats(
        args.kind, args.samples, args.seed, *_level_args(args), **size
    )
    if args.json:
        print(json.dumps(stats, indent=2))
    else:
        for key, value in stats.items():
            print(f"{key:>20}: {value:.3f}" if isinstance(value, float) else f"{key:>20}: {value}")
    return 0


def default_robots(kind: str, obstacles: str) -> int:
    """The paper's swarm size: the core's default (20) in corridor and mixed buildings and
    on map files; 15/18/20 in open spaces of low/medium/high obstacle density (paper 3.5)."""
    from beaconswarm.params import trial_defaults

    return OPEN_ROBOTS[obstacles] if kind == "open" else int(trial_defaults()["robots"])


def default_ilp() -> float:
    """The core's default inter-launch period (s)."""
    from beaconswarm.params import trial_defaults

    return float(trial_defaults()["ilp_s"])


def add_set_arg(p: argparse.ArgumentParser) -> None:
    """`--set model.SECTION.NAME=VALUE`, repeatable: a model parameter's value."""
    p.add_argument("--set", action="append", metavar="KEY=VALUE", dest="set",
                   help="a model parameter, e.g. model.radio.range_m=5 (repeatable; "
                        "`beaconswarm params` lists them)")


def model_overrides(args: argparse.Namespace) -> dict[str, Any]:
    """The `--set` values as a trial config's `model`, checked by the core."""
    from beaconswarm.params import check_model, parse_sets

    model = parse_sets(getattr(args, "set", None))
    check_model(model)
    return model


def with_model(config: dict[str, Any], model: dict[str, Any]) -> dict[str, Any]:
    """`config` with the model overrides, if there are any (no key when none)."""
    return {**config, "model": model} if model else config


def add_trial_args(p: argparse.ArgumentParser) -> None:
    """The flags of one trial (`run`, `audit`): the building or a map, ILP, robots, beacons."""
    _add_building_args(p, kind_required=False, seed_help=SEED_HELP)
    p.add_argument("--map", help="a map file instead of a generated building")
    p.add_argument("--ilp", type=positive_float, help="inter-launch period, s (default 6)")
    p.add_argument("--robots", type=positive_int,
                   help="robots (default: the paper's for the building)")
    p.add_argument("--beacon-mode", choices=["ceiling", "hover", "land"], default="ceiling")
    add_set_arg(p)


def _run_map(args: argparse.Namespace) -> tuple[str, str]:
    """The map of `run` (a file or a generated building) and its kind."""
    from beaconswarm import core

    if args.map is None:
        args.kind = args.kind or "mixed"
        return _generate(args), args.kind
    if not args.map:
        raise UserError("--map: empty path")
    given = _building_given(args)
    if args.kind or given:
        flag = args.kind or FLAG_OF[given[0]]
        raise UserError(f"{flag} does not apply with --map (the map file is the building)")
    return core.load_map(args.map), "map"


def _check_run_flags(args: argparse.Namespace, robots: int) -> None:
    """Refuse run flags beyond the limits or that do not apply."""
    from beaconswarm import core

    core.check_limit(robots, "robots", "--robots")
    if args.time_cap is not None:
        core.check_limit(args.time_cap, "time_cap_s", "--time-cap")
    if args.replay_hz is not None and not args.replay:
        raise UserError("--replay-hz does not apply without --replay")
    if args.replay_hz is not None and args.replay_hz > 10:
        raise UserError(f"--replay-hz: {args.replay_hz:g} is above 10 frames per second")
    if args.replay:
        output_path(args.replay, "--replay")


def cmd_run(args: argparse.Namespace) -> int:
    """Runs one search and prints its metrics."""
    from beaconswarm import core
    from beaconswarm.report_text import print_metrics

    model = model_overrides(args)
    text, kind = _run_map(args)
    obstacles = args.obstacles or "medium"
    robots = args.robots if args.robots is not None else default_robots(kind, obstacles)
    _check_run_flags(args, robots)
    config = {
        "map": text,
        "robots": robots,
        "ilp_s": args.ilp if args.ilp is not None else default_ilp(),
        "seed": args.seed,
        "beacon_mode": args.beacon_mode,
        "replay_hz": (args.replay_hz or 4.0) if args.replay else 0,
    }
    if args.time_cap is not None:
        config["time_cap_s"] = args.time_cap
    result = core.run_trial(with_model(config, model))
    if args.replay:
        _write_replay(result, args.replay, "--replay")
    result.pop("replay", None)
    if args.json:
        print(json.dumps(result))
    else:
        print_metrics(result)
        if args.replay:
            print(f"replay: {args.replay}")
    return 0


def _write_replay(result: dict[str, Any], path: str, flag: str) -> None:
    """Writes the trial's replay as a self-contained HTML viewer."""
    from beaconswarm.viewer import write_replay_html

    output_path(path, flag)
    write_replay_html(result, path)


def cmd_demo(args: argparse.Namespace) -> int:
    """The main job: one mixed-building search on defaults, its metrics and a replay."""
    from beaconswarm import core
    from beaconswarm.report_text import print_metrics

    model = model_overrides(args)
    out = output_path(args.out, "--out", directory=True)
    with writing(out, "--out"):
        out.mkdir(parents=True, exist_ok=True)
    text = core.generate_map("mixed", args.seed)
    with writing(out / "map.txt", "--out"):
        (out / "map.txt").write_text(text, encoding="utf-8")
    print("A mixed building (rooms and corridors), the base beacon at B:")
    print(text)
    config = {"map": text, "robots": default_robots("mixed", "medium"), "ilp_s": default_ilp(),
              "seed": args.seed, "replay_hz": 4.0}
    result = core.run_trial(with_model(config, model))
    _write_replay(result, str(out / "replay.html"), "--out")
    result.pop("replay", None)
    with writing(out / "metrics.json", "--out"):
        (out / "metrics.json").write_text(json.dumps(result, indent=2), encoding="utf-8")
    print_metrics(result)
    print(f"\nreplay: {out / 'replay.html'} (open it in a browser)")
    return 0


def cmd_params(args: argparse.Namespace) -> int:
    """Prints every model parameter with its default, unit and source."""
    from dataclasses import asdict

    from beaconswarm import params

    if args.json:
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
    add_set_arg(demo)
    demo.set_defaults(func=cmd_demo)

    params = sub.add_parser("params", help="every model parameter: default, unit, source")
    fmt = params.add_mutually_exclusive_group()
    fmt.add_argument("--json", action="store_true", help="as a JSON list")
    fmt.add_argument("--markdown", action="store_true", help="as docs/model.md's tables")
    params.set_defaults(func=cmd_params)

    env = sub.add_parser("env", help="generate and measure buildings")
    env_sub = env.add_subparsers(dest="env_command", required=True)
    gen = env_sub.add_parser("generate", help="a random building as map text")
    _add_building_args(gen)
    gen.add_argument("-o", "--output", help="write the map here (default: print it)")
    gen.add_argument("--png", help="also draw the map into this PNG file")
    gen.set_defaults(func=cmd_env_generate)
    stats = env_sub.add_parser("stats", help="statistics over many generated buildings")
    _add_building_args(stats, seed_help="seed of the first building (the next ones: +1, +2...)")
    stats.add_argument("--samples", type=positive_int, default=1000)
    stats.add_argument(
        "--robots", type=positive_int, help="swarm size N of reach_share (default: the paper's)"
    )
    stats.add_argument("--json", action="store_true")
    stats.set_defaults(func=cmd_env_stats)

    run = sub.add_parser("run", help="one search trial")
    add_trial_args(run)
    run.add_argument("--time-cap", type=positive_float,
                     help="simulated seconds before giving up")
    run.add_argument("--json", action="store_true", help="print the metrics as one JSON object")
    run.add_argument("--replay", help="write a replay viewer (HTML) here")
    run.add_argument("--replay-hz", type=positive_float,
                     help="replay frames per second (with --replay; default 4, at most 10)")
    run.set_defaults(func=cmd_run)

    _add_study(sub)
    _add_bench(sub)
    from beaconswarm.audit import add_audit_parser

    add_audit_parser(sub)
    return parser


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


def _quiet_broken_pipe() -> int:
    """A reader that went away (`| head`): stop quietly, as other command-line tools do."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except OSError:
        pass
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the command line; user errors print one line and exit with status 2."""
    parser = build_parser()
    args = parser.parse_args(argv)
    func: Callable[[argparse.Namespace], int] = args.func
    from beaconswarm.core import CoreError

    try:
        code = func(args)
        sys.stdout.flush()
        return code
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
    except KeyboardInterrupt:
        print("beaconswarm: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
