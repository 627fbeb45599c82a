"""The one validation path of a trial's config: the checks `TrialConfig` runs on every
field, and those of a generated building. The command line builds a `TrialConfig` and
so runs the same checks; it only words the keys as its flags (`FieldError.key`)."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from beaconswarm import core
from beaconswarm.errors import UserError

BEACON_MODES = ("ceiling", "hover", "land")
# Which building settings apply to which kind (the rest are refused, naming the key).
APPLIES = {
    "corridor": {"complexity", "corridor_cells", "grid", "generator"},
    "mixed": {"complexity", "corridor_cells", "rooms", "room_side", "grid", "generator"},
    "open": {"obstacles", "open_width", "open_height", "obstacle_count"},
}
SIZE_KEYS = ("corridor_cells", "rooms", "room_side", "open_width", "open_height",
             "obstacle_count", "grid")
GENERATORS = ("compact", "tree")
MAX_REPLAY_HZ = 10.0


class FieldError(UserError):
    """A config value that is refused: `key` names it (a field, or a key path of `model`)."""

    def __init__(self, key: str, problem: str) -> None:
        self.key, self.problem = key, problem
        super().__init__(f"{key}: {problem}")


def whole(value: Any, key: str, low: int = 1) -> int:
    """An integer of at least `low` (a NumPy integer too); FieldError otherwise."""
    if hasattr(value, "dtype") and hasattr(value, "item"):
        value = value.item()
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise FieldError(key, f"expected an integer of at least {low}, got {value!r}")
    return value


def number(value: Any, key: str, low: float = 0.0, high: float = math.inf,
           low_ok: bool = False) -> float:
    """A finite real number above `low` (or at it, with `low_ok`) and at most `high`."""
    if hasattr(value, "dtype") and hasattr(value, "item"):
        value = value.item()
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise FieldError(key, f"expected a number, got {value!r}")
    value = float(value)
    above = value >= low if low_ok else value > low
    if not (math.isfinite(value) and above and value <= high):
        bound = f"at least {low:g}" if low_ok else f"above {low:g}"
        top = "" if math.isinf(high) else f" and at most {high:g}"
        raise FieldError(key, f"expected a finite number {bound}{top}, got {value!r}")
    return value


def seed(value: Any, key: str) -> int:
    """A trial's seed: an integer from 0 to 2^64 - 1 (a NumPy integer too; not a bool, not a
    float such as 1.7 or 2.0, not a string)."""
    if isinstance(value, np.integer):
        value = int(value)
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= core.SEED_MAX:
        raise FieldError(key, f"expected an integer from 0 to 2^64 - 1, got {short(value)}")
    return value


def actions(value: Any, shape: tuple[int, ...], key: str) -> np.ndarray:
    """Actions as float64 of exactly `shape`: real numbers (not bools, strings or objects),
    every one finite (NaN refused); FieldError naming `key` otherwise. Nothing is broadcast,
    reshaped or cut: three numbers where two are expected are refused."""
    try:
        array = np.asarray(value)
    except (ValueError, TypeError):  # ragged nesting
        raise FieldError(key, f"expected {shape} numbers, got {short(value)}") from None
    if array.dtype.kind not in "iuf":
        raise FieldError(key, f"expected {shape} real numbers, got {short(value)}")
    if array.shape != shape:
        raise FieldError(key, f"expected {shape}, got shape {array.shape}")
    array = array.astype("<f8")
    bad = ~np.isfinite(array)
    if bad.any():
        where = tuple(int(i) for i in np.argwhere(bad)[0])
        raise FieldError(key, f"expected finite numbers, got {array[where]} at {list(where)}")
    return array


def trial_config(value: Any, key: str = "config") -> Any:
    """A `TrialConfig` (FieldError naming `key` for anything else, a dict say)."""
    from beaconswarm.api import TrialConfig

    if not isinstance(value, TrialConfig):
        raise FieldError(key, "expected a beaconswarm.TrialConfig (e.g. beaconswarm.envs"
                         f".env_config(), TrialConfig.generated(...)), got a "
                         f"{type(value).__name__}")
    return value


def short(value: Any, most: int = 60) -> str:
    """A value's repr, cut to its first `most` characters (a huge value stays one line)."""
    if isinstance(value, np.ndarray):
        return f"an array of shape {value.shape} ({value.dtype})"
    text = repr(value)
    return text if len(text) <= most else text[:most] + "..."


def algorithm(value: Any, key: str) -> str:
    """An algorithm a trial can run: the core's, a registered Python pair's, or
    `python:package.module:Class` (imported now, so that a bad path is named at once)."""
    from beaconswarm import controllers

    if not controllers.known(value):
        raise FieldError(key, f"expected {controllers.describe_known()}, got {value!r}")
    if controllers.is_python(value):
        try:
            controllers.resolve(value)
        except UserError as e:
            raise FieldError(key, str(e)) from None
    return value


def within(value: float, limit: str, key: str) -> None:
    """Refuse a value above one of the core's limits (FieldError saying how to raise it)."""
    try:
        core.check_limit(value, limit, key)
    except UserError as exc:
        raise FieldError(key, str(exc).removeprefix(f"{key}: ")) from None


def choice(value: Any, options: tuple[str, ...] | list[str], key: str) -> str:
    """One of a few strings."""
    if not isinstance(value, str) or value not in options:
        raise FieldError(key, f"expected one of {', '.join(options)}, got {value!r}")
    return value


def model_values(model: Any) -> dict[str, dict[str, Any]]:
    """`model` as plain nested dicts of JSON scalars (NumPy scalars become Python ones).

    FieldError names the key path of a section that is no table, of a value that is no
    JSON scalar (bytes, a list, ...) and of a NaN or infinity; the core then checks every
    value's type and range against its parameter tree, naming the key path too."""
    if not isinstance(model, Mapping):
        raise FieldError("model", f"expected a table of sections, got {model!r}")
    out: dict[str, dict[str, Any]] = {}
    for section, entries in model.items():
        where = f"model.{section}"
        if not isinstance(section, str):
            raise FieldError("model", f"section names are strings, got {section!r}")
        if not isinstance(entries, Mapping):
            raise FieldError(where, f"expected a table of parameters, got {entries!r}")
        out[section] = {_name(name, where): scalar(v, f"{where}.{name}")
                        for name, v in entries.items()}
    return out


def _name(name: Any, where: str) -> str:
    """A parameter's name: a string."""
    if not isinstance(name, str):
        raise FieldError(where, f"parameter names are strings, got {name!r}")
    return name


def scalar(value: Any, key: str) -> bool | int | float | str:
    """One model value: a boolean, a number or a string (NumPy scalars taken). NaN is
    refused; an infinity becomes the word the core reads ("inf"), and the core refuses it
    by key where the parameter needs a finite number."""
    if hasattr(value, "dtype") and hasattr(value, "item"):
        value = value.item()
    if isinstance(value, float) and math.isnan(value):
        raise FieldError(key, f"not a number ({value!r})")
    if isinstance(value, float) and math.isinf(value):
        return "inf" if value > 0 else "-inf"
    if not isinstance(value, (bool, int, float, str)):
        raise FieldError(key, f"expected a number, true/false or a name, got {value!r}")
    return value


def building_settings(kind: str, complexity: str | None, obstacles: str | None,
                      size: Mapping[str, Any], name: Callable[[str], str] = str
                      ) -> tuple[str, str, dict[str, Any]]:
    """The levels (defaults filled in) and sizes of a generated building of `kind`.

    A setting that does not apply to the kind is refused (UserError naming it by `name`),
    and so are sizes beyond the limits."""
    choice(kind, tuple(APPLIES), name("kind"))
    given = {"complexity": complexity, "obstacles": obstacles, **size}
    for key, value in given.items():
        if value is None:
            continue
        if key not in APPLIES["mixed"] | APPLIES["open"]:
            raise UserError(f"{name(key)}: no such building setting (known: "
                            f"{', '.join(['complexity', 'obstacles', *SIZE_KEYS, 'generator'])})")
        if key not in APPLIES[kind]:
            raise UserError(f"{name(key)}: does not apply to {kind} buildings")
    levels = tuple(choice(v or "medium", core.LEVELS, name(k))
                   for k, v in (("complexity", complexity), ("obstacles", obstacles)))
    sizes = {k: v for k, v in size.items() if v is not None}
    for key in SIZE_KEYS:
        if key in sizes:
            sizes[key] = _size(sizes[key], name(key))
    if "generator" in sizes:
        choice(sizes["generator"], GENERATORS, name("generator"))
    core.check_sizes(sizes, name)
    return levels[0], levels[1], sizes


def _size(value: Any, key: str) -> int:
    """A positive integer size (FieldError naming the key)."""
    return whole(value, key)
