"""The command line's trial flags, declared once, and how they become a `TrialConfig`.

The commands (`cli.py`, `audit.py`) do not check values themselves: they build the typed
`TrialConfig` of the Python API (api.py), whose checks (checks.py) and the core's are the
only validation path; a refused field is worded as the flag that set it.

A new top-level key of the trial config is one field of `TrialConfig` and one line of
TRIAL_FLAGS here (the flag, the field, the commands that take it, its argparse options).
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

from beaconswarm.errors import UserError, short

SEED_HELP = "seed of the building and of the trial (sensor noise, launches)"
SET_HELP = ("a model parameter, e.g. model.radio.range_m=5 (repeatable, each key once; "
            "`beaconswarm params` lists them)")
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
FLAG_OF = {key: flags[0] for flags, key, _ in SIZE_FLAGS} | {
    "complexity": "--complexity", "obstacles": "--obstacles", "generator": "--generator",
    "kind": "KIND", "seed": "--seed", "base": "--base", "resolution": "--resolution"}
EXTERNAL = "stirling2010_external"  # its explorers are steered from Python (Sim) only


def _typed(text: str, convert: Callable[[str], Any], ok: Callable[[Any], bool],
           expected: str) -> Any:
    """`text` converted, or an argparse error saying what was expected."""
    try:
        value = convert(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {expected}, got {short(text)}") from None
    if not ok(value):
        raise argparse.ArgumentTypeError(f"expected {expected}, got {text[:60]}")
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


STEERED = (EXTERNAL, "stirling2010_learner")  # explorers steered from Python only


def algorithm_arg(text: str) -> str:
    """An argparse type: an algorithm the command line can run on its own: a registered
    one, or a Python controller pair's `python:package.module:Class` (imported now)."""
    from beaconswarm import controllers
    from beaconswarm.params import trial_defaults

    if text in STEERED:
        raise argparse.ArgumentTypeError(
            f"{text}'s explorers are steered from Python (beaconswarm.Sim, "
            "docs/core-api.md; beaconswarm.envs); on the command line nothing would steer them")
    if text.startswith(controllers.PREFIX):
        try:
            controllers.resolve(text)
        except UserError as e:
            raise argparse.ArgumentTypeError(str(e)) from None
        return text
    names = [n for n in trial_defaults()["algorithms"] if n not in STEERED]
    if text not in names:
        raise argparse.ArgumentTypeError(f"expected one of {', '.join(names)}, or "
                                         f"python:package.module:Class, got {short(text)}")
    return text


def profile_arg(text: str) -> str:
    """An argparse type: the name of a profile the core has."""
    from beaconswarm import core

    names = [p["name"] for p in core.profiles()]
    if text not in names:
        raise argparse.ArgumentTypeError(f"expected one of {', '.join(names)}, got "
                                         f"{short(text)}")
    return text


PROFILE_HELP = ("a named set of model values under the --set ones: paper (the paper's rules "
                "as written) or default; `beaconswarm params --profile paper` shows it")


@dataclass(frozen=True)
class TrialFlag:
    """One flag that sets one top-level field of the trial config."""

    flag: str
    field: str  # the TrialConfig field (and the core's key)
    commands: tuple[str, ...]  # the commands that take it
    options: dict[str, Any] = field(default_factory=dict)  # argparse's


TRIAL_FLAGS = (
    TrialFlag("--ilp", "ilp_s", ("run", "audit"),
              {"type": positive_float, "help": "inter-launch period, s (default 6)"}),
    TrialFlag("--robots", "robots", ("run", "audit"),
              {"type": positive_int, "help": "robots (default: the paper's for the building)"}),
    TrialFlag("--beacon-mode", "beacon_mode", ("run", "audit"),
              {"choices": ["ceiling", "hover", "land"],
               "help": "where beacons wait: attached to the ceiling (the paper's, default), "
                       "hovering, or landed on the floor"}),
    TrialFlag("--algorithm", "algorithm", ("run",),
              {"type": algorithm_arg, "metavar": "NAME",
               "help": "the controller pair: stirling2010 (the paper's, default), "
                       "stirling2010_scanner (K scanned directions, docs/model.md), "
                       "random_walk, potential_field (docs/model.md, Baselines), "
                       "stirling2010_batched, or a Python pair's python:package.module:Class "
                       "(docs/controllers.md); "
                       f"{EXTERNAL} is for Python's beaconswarm.Sim only"}),
    TrialFlag("--time-cap", "time_cap_s", ("run",),
              {"type": positive_float, "help": "simulated seconds before giving up"}),
    TrialFlag("--profile", "profile", ("run", "audit", "demo", "bench"),
              {"type": profile_arg, "metavar": "NAME", "help": PROFILE_HELP}),
)
FIELD_FLAG = {f.field: f.flag for f in TRIAL_FLAGS} | {
    "seed": "--seed", "replay_hz": "--replay-hz", "map": "--map"}
MAP_HELP = ("a map file instead of a generated building: 3 m-cell text, or a floor plan "
            "(ROS map YAML with its PGM/PNG, an image with --resolution, polygons in JSON or "
            "GeoJSON; docs/floorplans.md) with --base")
BASE_HELP = ("the base beacon's place on a floor plan: X,Y in the map's frame (m); "
             "a negative X as --base=-5,2")
RESOLUTION_HELP = "a plain image's pixel side, or a polygon plan's (m; polygons: 0.05)"


def add_trial_flags(p: argparse.ArgumentParser, command: str, model: bool = True) -> None:
    """The TRIAL_FLAGS that `command` takes, and (with `model`) `--set`."""
    for f in TRIAL_FLAGS:
        if command in f.commands:
            p.add_argument(f.flag, dest=f.field, **f.options)
    if model:
        add_set_arg(p)


def trial_fields(args: argparse.Namespace) -> dict[str, Any]:
    """The trial fields the flags gave (those left out keep the config's defaults)."""
    return {f.field: getattr(args, f.field) for f in TRIAL_FLAGS
            if getattr(args, f.field, None) is not None}


def add_set_arg(p: argparse.ArgumentParser) -> None:
    """`--set model.SECTION.NAME=VALUE`, repeatable: a model parameter's value."""
    p.add_argument("--set", action="append", metavar="KEY=VALUE", dest="set", help=SET_HELP)


def add_profile_arg(p: argparse.ArgumentParser) -> None:
    """`--profile NAME` for a command without a trial config (params)."""
    p.add_argument("--profile", type=profile_arg, metavar="NAME", help=PROFILE_HELP)


def model_overrides(args: argparse.Namespace) -> dict[str, Any]:
    """The `--set` values as a trial config's `model`, checked by the core."""
    from beaconswarm.params import check_model, parse_sets

    model = parse_sets(getattr(args, "set", None))
    check_model(model)
    return model


@contextmanager
def as_flags() -> Iterator[None]:
    """A field the typed config refuses, worded as the flag that set it."""
    from beaconswarm.checks import FieldError

    try:
        yield
    except FieldError as exc:
        flag = FIELD_FLAG.get(exc.key, "--set " + exc.key if exc.key.startswith("model")
                              else exc.key)
        raise UserError(f"{flag}: {exc.problem}") from None


def config(args: argparse.Namespace, text: Any, swarm: int, **fields: Any) -> Any:
    """The TrialConfig of the flags on the map `text` (or a FloorPlan): `swarm` robots
    unless `--robots` says otherwise, the flags' fields, then `fields` over them."""
    from beaconswarm.api import TrialConfig

    model = model_overrides(args)
    with as_flags():
        return TrialConfig(map=text, **{"robots": swarm, "seed": args.seed,
                                        **trial_fields(args), **fields}).with_model(model)


def add_building_args(p: argparse.ArgumentParser, kind_required: bool = True,
                      seed_help: str = "the building's seed") -> None:
    """Flags that choose a generated building: kind, level, seed and sizes."""
    p.add_argument(
        "kind", choices=["corridor", "open", "mixed"], nargs=None if kind_required else "?"
    )
    p.add_argument("--complexity", choices=["low", "medium", "high"],
                   help="corridor branching (corridor and mixed buildings; default medium)")
    p.add_argument("--obstacles", choices=["low", "medium", "high"],
                   help="obstacle density (open spaces; default medium)")
    p.add_argument("--seed", type=seed_arg, default=1, metavar="N",
                   help=seed_help + "; an integer from 0 to 2^64 - 1 (default 1)")
    p.add_argument("--generator", choices=["compact", "tree"],
                   help="corridor generator (default compact; tree: the first one; "
                        "docs/model.md)")
    size = p.add_argument_group("size (defaults: the paper's)")
    for flags, key, text in SIZE_FLAGS:
        size.add_argument(*flags, dest=key, type=positive_int, metavar="N", help=text)


def building_given(args: argparse.Namespace) -> list[str]:
    """The building flags given on the command line (as keys)."""
    keys = ["complexity", "obstacles", "generator", *(key for _, key, _ in SIZE_FLAGS)]
    return [k for k in keys if getattr(args, k, None) is not None]


def size_params(args: argparse.Namespace) -> dict[str, Any]:
    """The size flags (and the generator) as the Python size parameters."""
    return {key: getattr(args, key) for _, key, _ in SIZE_FLAGS} | {"generator": args.generator}


def level_args(args: argparse.Namespace) -> tuple[str, str]:
    """Complexity and obstacle density, the defaults filled in."""
    return args.complexity or "medium", args.obstacles or "medium"


def generate(args: argparse.Namespace, seed: int | None = None) -> str:
    """The building the flags describe, as map text (checked by the typed API)."""
    from beaconswarm.api import generated_map

    return generated_map(args.kind, args.seed if seed is None else seed, args.complexity,
                         args.obstacles, name=FLAG_OF.__getitem__, **size_params(args))


def default_ilp() -> float:
    """The core's default inter-launch period (s)."""
    from beaconswarm.params import trial_defaults

    return float(trial_defaults()["ilp_s"])


def add_trial_args(p: argparse.ArgumentParser, command: str) -> None:
    """The flags of one trial (`run`, `audit`): the building or a map, and TRIAL_FLAGS."""
    add_building_args(p, kind_required=False, seed_help=SEED_HELP)
    add_map_args(p)
    add_trial_flags(p, command)


def add_map_args(p: argparse.ArgumentParser) -> None:
    """`--map FILE`, and a floor plan's `--base X,Y` and `--resolution M`."""
    p.add_argument("--map", help=MAP_HELP)
    p.add_argument("--base", metavar="X,Y", help=BASE_HELP)
    p.add_argument("--resolution", type=positive_float, metavar="M", help=RESOLUTION_HELP)


def map_file(args: argparse.Namespace) -> Any:
    """The map of `--map` (text or a FloorPlan at `--base`); the plan flags need `--map`."""
    from beaconswarm.plans import load_map_file, parse_point

    if not args.map:
        raise UserError("--map: empty path")
    base = None if args.base is None else parse_point(args.base, "--base")
    return load_map_file(args.map, base, args.resolution, FLAG_OF.__getitem__)


def refuse_plan_flags(args: argparse.Namespace) -> None:
    """`--base` and `--resolution` belong to a floor plan given with `--map`."""
    for flag, value in (("--base", args.base), ("--resolution", args.resolution)):
        if value is not None:
            raise UserError(f"{flag} applies to a floor plan given with --map")


def run_map(args: argparse.Namespace) -> tuple[Any, str]:
    """The map of `run` (a file, text or a FloorPlan, or a generated building) and its kind."""
    if args.map is None:
        refuse_plan_flags(args)
        args.kind = args.kind or "mixed"
        return generate(args), args.kind
    given = building_given(args)
    if args.kind or given:
        flag = args.kind or FLAG_OF[given[0]]
        raise UserError(f"{flag} does not apply with --map (the map file is the building)")
    return map_file(args), "map"


def run_config(args: argparse.Namespace, **fields: Any) -> tuple[Any, str]:
    """The TrialConfig of `run`'s (or `audit`'s) flags, and its building's kind: the map
    file or the generated building, the paper's swarm for it, the flags, then `fields`."""
    text, kind = run_map(args)
    return config(args, text, paper_robots(args, kind), **fields), kind


def paper_robots(args: argparse.Namespace, kind: str) -> int:
    """`--robots`, or the paper's swarm for the building (open spaces: by obstacle density)."""
    from beaconswarm.params import default_robots

    return args.robots if args.robots is not None else default_robots(kind, level_args(args)[1])
