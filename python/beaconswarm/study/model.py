"""A group's model parameters: the `[groups.NAME.model]` table, fixed values and sweeps.

Key paths and values are checked against the core's parameter tree (`model_reference()`,
`check_trial()`), so the study file names exactly what the trial config takes.
"""

from __future__ import annotations

import functools
import itertools
import json
import math
from collections.abc import Callable
from typing import Any

from beaconswarm.checks import short
from beaconswarm.errors import UserError

Assignment = tuple[tuple[str, Any], ...]  # (("radio.range_m", 5.0), ...), sorted by key
TINY_MAP = "#####\n#B..#\n#####\n"  # the smallest valid building: values are checked on it
Fail = Callable[[str, str], UserError]


@functools.cache
def reference() -> dict[str, dict[str, Any]]:
    """The core's model parameters by key path without `model.` (e.g. radio.range_m)."""
    from beaconswarm import _core

    return {row["key"].removeprefix("model."): row
            for row in json.loads(_core.model_reference())}


@functools.cache
def trial_defaults() -> dict[str, Any]:
    """The core's top-level trial defaults and its registered algorithm names."""
    from beaconswarm import _core

    return json.loads(_core.trial_defaults())


def nested(assignment: Assignment) -> dict[str, dict[str, Any]]:
    """Flat key paths as the trial config's nested `model` table."""
    out: dict[str, dict[str, Any]] = {}
    for path, value in assignment:
        section, name = path.split(".", 1)
        out.setdefault(section, {})[name] = value
    return out


def spec_parts(assignment: Assignment) -> list[str]:
    """The assignment as parts of a condition's spec: `model.radio.range_m=5.0`."""
    return [f"model.{path}={json.dumps(value)}" for path, value in assignment]


def parse_spec(key: str) -> tuple[dict[str, Any], str | None]:
    """The model values and algorithm recorded in a condition's key (or spec); a profile
    counts among the values, as `profile`."""
    spec = key.split("|", 1)[-1]
    values: dict[str, Any] = {}
    algorithm = None
    for part in spec.split(";"):
        name, _, text = part.partition("=")
        if name.startswith("model."):
            values[name.removeprefix("model.")] = json.loads(text)
        elif name == "algorithm":
            algorithm = text
        elif name == "profile":
            values["profile"] = text
    return values, algorithm


def label(values: dict[str, Any] | Assignment) -> str:
    """A short human label: `flight.max_xy_n=0.5, radio.range_m=5`."""
    items = values.items() if isinstance(values, dict) else values
    return ", ".join(f"{k}={show(v)}" for k, v in sorted(items))


def show(value: Any) -> str:
    """A value as people write it (5 not 5.0; true, not True)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


def unit(path: str) -> str:
    """The unit of a model parameter ('' when it has none or is unknown)."""
    return str(reference().get(path, {}).get("unit", ""))


def algorithm(value: Any, fail: Fail, key: str) -> str | None:
    """A registered algorithm's name (the core's or a Python pair's) or a Python pair's
    `python:package.module:Class` (imported now); None for the core's default (keys stay
    unchanged)."""
    from beaconswarm import controllers

    defaults = trial_defaults()
    if not isinstance(value, str) or not controllers.known(value):
        raise fail(key, f"expected {controllers.describe_known()}, got {short(value)}")
    if controllers.is_python(value):
        try:
            controllers.resolve(value)
        except UserError as e:
            raise fail(key, str(e).removeprefix(f"algorithm {value!r}: ")) from None
    return None if value == defaults["algorithm"] else value


def pair_source(name: str | None, fail: Fail, key: str) -> str | None:
    """The source digest of a Python pair's module (None for the core's algorithms)."""
    from beaconswarm import controllers

    if name is None or not controllers.is_python(name):
        return None
    try:
        return controllers.source_digest(name)
    except UserError as e:
        raise fail(key, str(e).removeprefix(f"algorithm {name!r}: ")) from None


def profile(value: Any, fail: Fail, key: str) -> str | None:
    """A profile's name (`beaconswarm params --profile`); None for the defaults."""
    from beaconswarm import core

    names = [p["name"] for p in core.profiles()]
    if not isinstance(value, str) or value not in names:
        raise fail(key, f"expected one of {', '.join(names)}, got {short(value)}")
    return None if value == "default" else value


def assignments(table: Any, fail: Fail, where: str) -> list[Assignment]:
    """Every combination of the table's values (lists sweep, scalars fix); one if no list."""
    if not isinstance(table, dict):
        raise fail(where, f"expected a table of model parameters, got {short(table)}")
    leaves = _leaves(table, "", fail, where)
    keys: dict[tuple[str, str], str] = {}  # (path, value) -> where the file gives that value
    choices = {path: _values(path, raw, fail, f"{where}.{path}", keys)
               for path, raw in sorted(leaves.items())}
    combos = [tuple(zip(choices, values, strict=True))
              for values in itertools.product(*choices.values())]
    for combo in combos:
        _check_combination(combo, fail, where, keys)
    return combos


def _leaves(table: dict[str, Any], prefix: str, fail: Fail, where: str) -> dict[str, Any]:
    """The table's values by dotted key path (nested tables and quoted dotted keys alike)."""
    out: dict[str, Any] = {}
    for key, value in table.items():
        path = f"{prefix}.{key}" if prefix else key
        found = _leaves(value, path, fail, where) if isinstance(value, dict) else {path: value}
        for leaf, leaf_value in found.items():
            if leaf in out:
                raise fail(f"{where}.{leaf}", "given twice")
            out[leaf] = leaf_value
    return out


def _values(path: str, raw: Any, fail: Fail, key: str,
            keys: dict[tuple[str, str], str]) -> list[Any]:
    """The value(s) of one parameter: a list sweeps it (distinct values), a scalar fixes it.

    Each value's key in the file goes into `keys`, to name it if the core refuses it.
    """
    _known(path, fail, key)
    if not isinstance(raw, list):
        value = _value(path, raw, fail, key)
        keys[(path, json.dumps(value))] = key
        return [value]
    if not raw:
        raise fail(key, "expected a value or a non-empty list of values, got []")
    values = [_value(path, v, fail, f"{key}[{i}]") for i, v in enumerate(raw)]
    if len({json.dumps(v) for v in values}) != len(values):
        raise fail(key, f"values repeat: {short(raw)}")
    for i, v in enumerate(values):
        keys[(path, json.dumps(v))] = f"{key}[{i}]"
    return values


def _known(path: str, fail: Fail, key: str) -> None:
    """Refuse a key path that is not one of the core's parameters, saying what is."""
    ref = reference()
    if path in ref:
        return
    section = path.split(".", 1)[0]
    inside = [k.split(".", 1)[1] for k in ref if k.startswith(f"{section}.")]
    if any(k.startswith(f"{path}.") for k in ref) and "." not in path:
        raise fail(key, f"a section, not a parameter (its parameters: {', '.join(inside)})")
    if inside:
        raise fail(key, f"unknown parameter (section {section} has: {', '.join(inside)})")
    sections = ", ".join(dict.fromkeys(k.split(".", 1)[0] for k in ref))
    raise fail(key, f"unknown parameter (sections: {sections}; docs/model.md lists all)")


def _value(path: str, value: Any, fail: Fail, key: str) -> Any:
    """One value in the parameter's type (an integer for a real parameter becomes a float)."""
    default = reference()[path]["default"]
    if isinstance(value, (dict, list)):
        raise fail(key, f"expected a single value, got {short(value)}")
    if isinstance(default, float) and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if isinstance(value, float) and math.isnan(value):
        raise fail(key, f"expected a finite number, got {short(value)}")
    if isinstance(value, float) and math.isinf(value):
        # JSON has no such number: the core reads the word and checks the parameter allows it.
        value = "inf" if value > 0 else "-inf"
    return value


def _check_combination(combo: Assignment, fail: Fail, where: str,
                       keys: dict[tuple[str, str], str]) -> None:
    """Let the core check a combination on a tiny building; its message, under the key of
    the value it names (or of the combination).

    The values are checked together: one value's range can depend on another's (a sector
    kept at least as wide as it is given), so a value checked beside the other's default
    could be refused though the file sets both.
    """
    from beaconswarm import _core

    config = {"map": TINY_MAP, "model": nested(combo)}
    try:
        _core.check_trial(json.dumps(config))
    except ValueError as exc:
        message = str(exc).removeprefix("bad trial config: ")
        for path, value in combo:
            head = f"model.{path}"
            if message.startswith((f"{head} = ", f"{head}: ")):
                raise fail(keys[(path, json.dumps(value))],
                           _reworded(message, ((path, value),))) from None
        raise fail(f"{where} {label(combo)}", _reworded(message, combo)) from None


def _reworded(message: str, combo: Assignment) -> str:
    """The core's message without its own prefix and key path (ours names the key)."""
    message = message.removeprefix("bad trial config: ")
    for path, _ in combo:
        head = f"model.{path}"
        if message.startswith(f"{head} = "):
            value, _, why = message.removeprefix(f"{head} = ").partition(": ")
            return f"{why} (got {value})" if len(combo) == 1 else f"{head}: {why} (got {value})"
        if message.startswith(f"{head}: ") and len(combo) == 1:
            return message.removeprefix(f"{head}: ")
    return message
