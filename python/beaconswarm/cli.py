"""The command line: `beaconswarm demo | env | run | study | bench`."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from beaconswarm import __version__
from beaconswarm.errors import UserError

OPEN_ROBOTS = {"low": 15, "medium": 18, "high": 20}


def _add_building_args(p: argparse.ArgumentParser, kind_required: bool = True) -> None:
    """Flags that choose a generated building: kind, level, seed and sizes."""
    p.add_argument(
        "kind", choices=["corridor", "open", "mixed"], nargs=None if kind_required else "?"
    )
    p.add_argument(
        "--complexity",
        choices=["low", "medium", "high"],
        default="medium",
        help="corridor branching (corridor and mixed buildings)",
    )
    p.add_argument(
        "--obstacles",
        choices=["low", "medium", "high"],
        default="medium",
        help="obstacle density (open spaces)",
    )
    p.add_argument("--seed", type=int, default=1, help="the building's seed")
    p.add_argument(
        "--generator",
        choices=["compact", "tree"],
        help="corridor generator (default compact; tree: the first one; docs/model.md)",
    )
    size = p.add_argument_group("size (defaults: the paper's)")
    size.add_argument("--cells", type=int, help="corridor cells (corridor: 40, mixed: 22)")
    size.add_argument("--rooms", type=int, help="rooms of a mixed building (2)")
    size.add_argument("--room-side", type=int, help="side of a room in cells (3)")
    size.add_argument("--width", type=int, help="open space width in cells (5)")
    size.add_argument("--height", type=int, help="open space height in cells (5)")
    size.add_argument("--obstacle-count", type=int, help="obstacles in an open space")
    size.add_argument("--grid", type=int, help="side of the grid corridors grow in")


def _size_params(args: argparse.Namespace) -> dict[str, Any]:
    """The size flags as the core's size parameters."""
    cells_key = "mixed_corridor_cells" if args.kind == "mixed" else "corridor_cells"
    return {
        cells_key: args.cells,
        "rooms": args.rooms,
        "room_side": args.room_side,
        "open_width": args.width,
        "open_height": args.height,
        "obstacle_count": args.obstacle_count,
        "grid": args.grid,
        "generator": args.generator,
    }


def _generate(args: argparse.Namespace) -> str:
    """The building the flags describe, as map text."""
    from beaconswarm import core

    return core.generate_map(
        args.kind, args.seed, args.complexity, args.obstacles, **_size_params(args)
    )


def cmd_env_generate(args: argparse.Namespace) -> int:
    """Writes or prints a generated building, and optionally its picture."""
    from beaconswarm.maps import render_png

    text = _generate(args)
    if args.output:
        Path(args.output).write_text(text, encoding="utf-8")
    else:
        sys.stdout.write(text)
    if args.png:
        render_png(text, args.png, title=f"{args.kind} (seed {args.seed})")
    return 0


def cmd_env_stats(args: argparse.Namespace) -> int:
    """Prints statistics over many generated buildings."""
    from beaconswarm import core

    if args.samples < 1:
        raise UserError("--samples must be at least 1")
    size = {**_size_params(args), "robots": args.robots}
    stats = core.map_stats(
        args.kind, args.samples, args.seed, args.complexity, args.obstacles, **size
    )
    if args.json:
        print(json.dumps(stats, indent=2))
    else:
        for key, value in stats.items():
            print(f"{key:>20}: {value:.3f}" if isinstance(value, float) else f"{key:>20}: {value}")
    return 0


def default_robots(kind: str, obstacles: str) -> int:
    """The paper's swarm size: 20 in corridor and mixed buildings; 15/18/20 in open spaces."""
    return OPEN_ROBOTS[obstacles] if kind == "open" else 20


def cmd_run(args: argparse.Namespace) -> int:
    """Runs one search and prints its metrics."""
    from beaconswarm import core
    from beaconswarm.report_text import print_metrics

    if args.map:
        text = core.load_map(args.map)
        kind = "map"
    else:
        args.kind = args.kind or "mixed"
        text = _generate(args)
        kind = args.kind
    robots = args.robots if args.robots is not None else default_robots(kind, args.obstacles)
    if robots < 1:
        raise UserError("--robots must be at least 1")
    if args.ilp <= 0:
        raise UserError("--ilp must be positive")
    config = {
        "map": text,
        "robots": robots,
        "ilp_s": args.ilp,
        "seed": args.seed,
        "beacon_mode": args.beacon_mode,
        "replay_hz": args.replay_hz if args.replay else 0,
    }
    if args.time_cap is not None:
        config["time_cap_s"] = args.time_cap
    result = core.run_trial(config)
    if args.replay:
        _write_replay(result, args.replay)
    result.pop("replay", None)
    if args.json:
        print(json.dumps(result))
    else:
        print_metrics(result)
        if args.replay:
            print(f"replay: {args.replay}")
    return 0


def _write_replay(result: dict[str, Any], path: str) -> None:
    """Writes the trial's replay as a self-contained HTML viewer."""
    from beaconswarm.viewer import write_replay_html

    write_replay_html(result, path)


def cmd_demo(args: argparse.Namespace) -> int:
    """The main job: one mixed-building search on defaults, its metrics and a replay."""
    from beaconswarm import core
    from beaconswarm.report_text import print_metrics

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    text = core.generate_map("mixed", args.seed)
    (out / "map.txt").write_text(text, encoding="utf-8")
    print("A mixed building (rooms and corridors), the base beacon at B:")
    print(text)
    result = core.run_trial(
        {"map": text, "robots": 20, "ilp_s": 6.0, "seed": args.seed, "replay_hz": 4.0}
    )
    _write_replay(result, str(out / "replay.html"))
    result.pop("replay", None)
    (out / "metrics.json").write_text(json.dumps(result, indent=2), encoding="utf-8")
    print_metrics(result)
    print(f"\nreplay: {out / 'replay.html'} (open it in a browser)")
    return 0


def cmd_not_yet(args: argparse.Namespace) -> int:
    """A command a later release fills in."""
    raise UserError(f"'{args.command}' is not yet available in this version")


def build_parser() -> argparse.ArgumentParser:
    """The whole command line."""
    parser = argparse.ArgumentParser(prog="beaconswarm", description=__doc__)
    parser.add_argument("--version", action="version", version=f"beaconswarm {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)

    demo = sub.add_parser("demo", help="one mixed-building search: metrics and a replay")
    demo.add_argument("--out", default="out/demo", help="folder for replay.html, map.txt, metrics")
    demo.add_argument("--seed", type=int, default=1)
    demo.set_defaults(func=cmd_demo)

    env = sub.add_parser("env", help="generate and measure buildings")
    env_sub = env.add_subparsers(dest="env_command", required=True)
    gen = env_sub.add_parser("generate", help="a random building as map text")
    _add_building_args(gen)
    gen.add_argument("-o", "--output", help="write the map here (default: print it)")
    gen.add_argument("--png", help="also draw the map into this PNG file")
    gen.set_defaults(func=cmd_env_generate)
    stats = env_sub.add_parser("stats", help="statistics over many generated buildings")
    _add_building_args(stats)
    stats.add_argument("--samples", type=int, default=1000)
    stats.add_argument(
        "--robots", type=int, help="swarm size N of reach_share (default: the paper's)"
    )
    stats.add_argument("--json", action="store_true")
    stats.set_defaults(func=cmd_env_stats)

    run = sub.add_parser("run", help="one search trial")
    _add_building_args(run, kind_required=False)
    run.add_argument("--map", help="a map file instead of a generated building")
    run.add_argument("--ilp", type=float, default=6.0, help="inter-launch period, seconds")
    run.add_argument("--robots", type=int, help="robots (default: the paper's for the building)")
    run.add_argument("--beacon-mode", choices=["ceiling", "hover", "land"], default="ceiling")
    run.add_argument("--time-cap", type=float, help="simulated seconds before giving up")
    run.add_argument("--json", action="store_true", help="print the metrics as one JSON object")
    run.add_argument("--replay", help="write a replay viewer (HTML) here")
    run.add_argument("--replay-hz", type=float, default=4.0, help="replay frames per second")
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


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the command line; user errors print one line and exit with status 2."""
    parser = build_parser()
    args = parser.parse_args(argv)
    func: Callable[[argparse.Namespace], int] = args.func
    try:
        return func(args)
    except UserError as e:
        print(f"beaconswarm: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("beaconswarm: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
