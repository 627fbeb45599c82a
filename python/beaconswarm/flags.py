"""The command line's shared flags: argument types, the building and trial flags,
`--set`, and the paper's defaults (`cli.py` and `audit.py` both use them)."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from typing import Any

from beaconswarm.errors import UserError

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


def add_building_args(p: argparse.ArgumentParser, kind_required: bool = True,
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


def building_given(args: argparse.Namespace) -> list[str]:
    """The building flags given on the command line (as keys)."""
    keys = ["complexity", "obstacles", "generator", *(key for _, key, _ in SIZE_FLAGS)]
    return [k for k in keys if getattr(args, k, None) is not None]


def check_building_flags(args: argparse.Namespace) -> None:
    """Refuse building flags that do not apply to the kind, and sizes above the limits."""
    from beaconswarm import core

    for key in building_given(args):
        if key not in APPLIES[args.kind]:
            raise UserError(f"{FLAG_OF[key]} does not apply to {args.kind} buildings")
    core.check_sizes(size_params(args), FLAG_OF.__getitem__)


def size_params(args: argparse.Namespace) -> dict[str, Any]:
    """The size flags as the Python size parameters."""
    return {key: getattr(args, key) for _, key, _ in SIZE_FLAGS} | {"generator": args.generator}


def level_args(args: argparse.Namespace) -> tuple[str, str]:
    """Complexity and obstacle density, the defaults filled in."""
    return args.complexity or "medium", args.obstacles or "medium"


def generate(args: argparse.Namespace) -> str:
    """The building the flags describe, as map text."""
    from beaconswarm import core

    check_building_flags(args)
    return core.generate_map(args.kind, args.seed, *level_args(args), **size_params(args))


def default_ilp() -> float:
    """The core's default inter-launch period (s)."""
    from beaconswarm.params import trial_defaults

    return float(trial_defaults()["ilp_s"])


def add_set_arg(p: argparse.ArgumentParser) -> None:
    """`--set model.SECTION.NAME=VALUE`, repeatable: a model parameter's value; and
    `--profile NAME`, the named set of values the `--set` values are laid over."""
    p.add_argument("--set", action="append", metavar="KEY=VALUE", dest="set",
                   help="a model parameter, e.g. model.radio.range_m=5 (repeatable; "
                        "`beaconswarm params` lists them)")
    add_profile_arg(p)


def add_profile_arg(p: argparse.ArgumentParser) -> None:
    """`--profile NAME`: a named set of model values (`beaconswarm params --profile NAME`)."""
    p.add_argument("--profile", type=profile_arg, metavar="NAME",
                   help="a named set of model values under the --set ones: paper (the "
                        "paper's rules as written) or default; `beaconswarm params "
                        "--profile paper` shows it")


def profile_arg(text: str) -> str:
    """An argparse type: the name of a profile the core has."""
    from beaconswarm import core

    names = [p["name"] for p in core.profiles()]
    if text not in names:
        raise argparse.ArgumentTypeError(f"expected one of {', '.join(names)}, got {text!r}")
    return text


def model_overrides(args: argparse.Namespace) -> dict[str, Any]:
    """The `--set` values as a trial config's `model`, checked by the core."""
    from beaconswarm.params import check_model, parse_sets

    model = parse_sets(getattr(args, "set", None))
    check_model(model)
    return model


def with_model(config: dict[str, Any], model: dict[str, Any],
               profile: str | None = None) -> dict[str, Any]:
    """`config` with the model overrides and the profile, where there are any (no key when
    none: such configs are those of earlier versions)."""
    out = {**config, "model": model} if model else dict(config)
    if profile not in (None, "default"):
        out["profile"] = profile
    return out


def add_trial_args(p: argparse.ArgumentParser) -> None:
    """The flags of one trial (`run`, `audit`): the building or a map, ILP, robots, beacons."""
    add_building_args(p, kind_required=False, seed_help=SEED_HELP)
    p.add_argument("--map", help="a map file instead of a generated building")
    p.add_argument("--ilp", type=positive_float, help="inter-launch period, s (default 6)")
    p.add_argument("--robots", type=positive_int,
                   help="robots (default: the paper's for the building)")
    p.add_argument("--beacon-mode", choices=["ceiling", "hover", "land"], default="ceiling")
    add_set_arg(p)


def run_map(args: argparse.Namespace) -> tuple[str, str]:
    """The map of `run` (a file or a generated building) and its kind."""
    from beaconswarm import core

    if args.map is None:
        args.kind = args.kind or "mixed"
        return generate(args), args.kind
    if not args.map:
        raise UserError("--map: empty path")
    given = building_given(args)
    if args.kind or given:
        flag = args.kind or FLAG_OF[given[0]]
        raise UserError(f"{flag} does not apply with --map (the map file is the building)")
    return core.load_map(args.map), "map"
