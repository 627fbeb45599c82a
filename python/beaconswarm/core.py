"""The Python face of the Rust core: dicts in, dicts out, errors as UserError."""

from __future__ import annotations

import functools
import json
import math
import os
from collections.abc import Callable
from typing import Any

from beaconswarm import _core
from beaconswarm.errors import UserError, short

KINDS = ("corridor", "open", "mixed")
LEVELS = ("low", "medium", "high")
SEED_MAX = 2**64 - 1

# Each limit: the environment variable that raises it, and what it counts.
LIMIT_VARS = {
    "robots": ("BEACONSWARM_MAX_ROBOTS", "robots"),
    "cells": ("BEACONSWARM_MAX_CELLS", "corridor cells"),
    "grid": ("BEACONSWARM_MAX_GRID", "cells of grid side"),
    "samples": ("BEACONSWARM_MAX_SAMPLES", "samples"),
    "map_cells": ("BEACONSWARM_MAX_MAP_CELLS", "map cells"),
    "time_cap_s": ("BEACONSWARM_MAX_TIME_CAP_S", "simulated seconds"),
    "replay_robot_frames": ("BEACONSWARM_MAX_REPLAY_ROBOT_FRAMES", "robot-frames"),
    "stats_cells": ("BEACONSWARM_MAX_STATS_CELLS", "building cells"),
    "open_cells": ("BEACONSWARM_MAX_OPEN_CELLS", "open-space cells"),
    "raster_cells": ("BEACONSWARM_MAX_RASTER_CELLS", "raster pixels"),
}


@functools.cache
def _core_limits() -> dict[str, dict[str, float]]:
    """The core's default limits and the ceiling they may be raised to."""
    return json.loads(_core.default_limits())


def limits() -> dict[str, float]:
    """The size limits in force: the core's defaults, raised by BEACONSWARM_MAX_* variables."""
    table = _core_limits()
    out = dict(table["default"])
    for name, (var, _) in LIMIT_VARS.items():
        text = os.environ.get(var)
        if text is None:
            continue
        ceiling = table["ceiling"][name]
        try:
            value = float(text) if name == "time_cap_s" else int(text)
        except ValueError:
            raise UserError(f"{var}={text!r}: expected a number") from None
        if not (math.isfinite(value) and 0 < value <= ceiling):
            raise UserError(f"{var}={text}: must be positive and at most {ceiling:g}")
        out[name] = value
    return out


def check_limit(value: float, name: str, what: str) -> None:
    """Raise UserError naming `what` (a flag or key) when `value` is above limit `name`."""
    limit = limits()[name]
    if value > limit:
        var, noun = LIMIT_VARS[name]
        raise UserError(f"{what}: {_num(value)} is above the limit of {_num(limit)} {noun} "
                        f"(set {var} to raise it)")


def _num(value: float) -> str:
    """A number as people write it: integers in full (a huge one by its length), others
    briefly."""
    if isinstance(value, int):
        return short(value)
    return str(int(value)) if float(value).is_integer() else f"{value:g}"


MIN_GRID = 3  # a border and one cell: the core's smallest grid side


def check_sizes(size: dict[str, int | None], name: Callable[[str], str]) -> None:
    """Refuse generator sizes above the limits (or a grid too small); `name` words a key."""
    given = {k: v for k, v in size.items() if v is not None}
    if "corridor_cells" in given:
        check_limit(given["corridor_cells"], "cells", name("corridor_cells"))
    if "grid" in given:
        if given["grid"] < MIN_GRID:
            raise UserError(f"{name('grid')}: {given['grid']} is too small "
                            f"(at least {MIN_GRID} cells)")
        check_limit(given["grid"], "grid", name("grid"))
    if "rooms" in given or "room_side" in given:
        area = given.get("rooms", 1) * given.get("room_side", 1) ** 2
        check_limit(area, "map_cells", f"{name('rooms')} x {name('room_side')}^2")
    if "open_width" in given or "open_height" in given:
        area = given.get("open_width", 1) * given.get("open_height", 1)
        check_limit(area, "open_cells", f"{name('open_width')} x {name('open_height')}")


def check_seed(value: int, what: str) -> int:
    """A seed the core takes: an integer from 0 to 2^64 - 1."""
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= SEED_MAX:
        raise UserError(f"{what}: expected an integer from 0 to 2^64 - 1, got {value!r}")
    return value


def _size_json(kind: str, size: dict[str, Any]) -> str:
    """Size parameters and limits as the JSON the core takes.

    `corridor_cells` is the corridor cells of any kind; the core calls a mixed building's
    `mixed_corridor_cells` (also taken here, as the core's name).
    """
    clean = {k: v for k, v in size.items() if v is not None}
    if kind == "mixed" and "corridor_cells" in clean:
        clean["mixed_corridor_cells"] = clean.pop("corridor_cells")
    return json.dumps({**clean, "limits": _core_payload_limits()})


def _core_payload_limits() -> dict[str, Any]:
    """The limits in force, in the core's types."""
    out: dict[str, Any] = {}
    for name, value in limits().items():
        out[name] = float(value) if name == "time_cap_s" else int(value)
    return out


class CoreError(Exception):
    """The core failed on an input it accepted (a bug in beaconswarm, not the user's)."""


# pyo3 raises a Rust panic as PanicException, a BaseException: `except Exception` misses it.
PanicException: type[BaseException] = getattr(_core, "PanicException", BaseException)


def _limit_hint(message: str) -> str:
    """The core's `(limits.NAME)` turned into the variable that raises that limit."""
    for name, (var, _) in LIMIT_VARS.items():
        message = message.replace(f"(limits.{name})", f"(set {var} to raise it)")
    return message


def _call(func: Any, *args: Any) -> Any:
    """Calls the core; its errors (ValueError) become UserError, its panics CoreError."""
    try:
        return func(*args)
    except ValueError as e:
        raise UserError(_limit_hint(str(e))) from None
    except (KeyboardInterrupt, SystemExit):
        raise
    except PanicException as e:
        raise CoreError(f"the core panicked: {e}") from None
    except OverflowError as e:  # a number too big for the core's integer type
        raise UserError(f"a number is out of range: {e}") from None


def generate_map(
    kind: str, seed: int, complexity: str = "medium", obstacles: str = "medium", **size: Any
) -> str:
    """A random building of the paper's kinds, as map text."""
    return _call(_core.generate_map, kind, seed, complexity, obstacles, _size_json(kind, size))


def map_stats(
    kind: str,
    samples: int,
    seed: int = 1,
    complexity: str = "medium",
    obstacles: str = "medium",
    **size: Any,
) -> dict[str, Any]:
    """Statistics over `samples` generated buildings."""
    return json.loads(
        _call(_core.map_stats, kind, samples, seed, complexity, obstacles, _size_json(kind, size))
    )


def parse_map(text: str, source: str = "<map>") -> str:
    """Validates map text; returns its canonical form or raises UserError naming line and column."""
    return _call(_core.parse_map, text, source, json.dumps(_core_payload_limits()))


def read_map_text(path: str | os.PathLike[str]) -> str:
    """A map file's text: a regular UTF-8 file of sensible size (a BOM is allowed)."""
    from beaconswarm.checks import read_text_input

    return read_text_input(path, "map file")


def load_map(path: str | os.PathLike[str]) -> str:
    """Reads and validates a map file; errors name the file, line and column."""
    return parse_map(read_map_text(path), str(path))


def _words_for_nonfinite(value: Any) -> Any:
    """Model values with inf, -inf and nan as the words the core reads ("inf"): JSON has no
    such numbers, and the core checks each against its parameter's domain, naming the key."""
    if isinstance(value, dict):
        return {k: _words_for_nonfinite(v) for k, v in value.items()}
    if isinstance(value, float) and not math.isfinite(value):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")
    return value


def _trial_json(config: dict[str, Any]) -> str:
    """A trial config as the core's JSON, with the limits in force (NaN and inf refused,
    except as model values, which the core checks by key)."""
    if isinstance(config.get("model"), dict):
        config = {**config, "model": _words_for_nonfinite(config["model"])}
    try:
        return json.dumps({**config, "limits": _core_payload_limits()}, allow_nan=False)
    except ValueError:
        raise UserError(f"{_find(config, _non_finite) or 'config'}: not a finite number"
                        ) from None
    except TypeError:
        bad = _find(config, _not_json)
        raise UserError(f"{bad or 'config'}: expected a number, true/false or text, got "
                        f"{type(_at(config, bad)).__name__ if bad else 'another type'}"
                        ) from None
    except RecursionError:
        raise UserError("config: nested too deeply") from None


def _non_finite(value: Any) -> bool:
    """Whether a value is a NaN or an infinity."""
    return isinstance(value, float) and not math.isfinite(value)


def _not_json(value: Any) -> bool:
    """Whether a value is none of JSON's (a NumPy scalar, bytes, an object...)."""
    return not isinstance(value, (dict, list, tuple, str, int, float, bool, type(None)))


def _find(value: Any, bad: Callable[[Any], bool], path: str = "") -> str | None:
    """The key path of the first value in a config for which `bad` holds, or None."""
    if bad(value):
        return path or None
    items = (value.items() if isinstance(value, dict)
             else enumerate(value) if isinstance(value, (list, tuple)) else ())
    for key, inner in items:
        where = f"{path}[{key}]" if isinstance(key, int) else (f"{path}.{key}" if path
                                                                else str(key))
        found = _find(inner, bad, where)
        if found:
            return found
    return None


def _at(config: Any, path: str) -> Any:
    """The value at a key path that `_find` gave."""
    value = config
    for part in path.replace("[", ".").replace("]", "").split("."):
        value = value[int(part)] if isinstance(value, (list, tuple)) else value[part]
    return value


def bench_rays(map_: str | dict[str, Any], casts: int) -> dict[str, Any]:
    """Times `casts` infrared rays on a building (map text or a plan object): casts per
    second, their mean length (beaconswarm bench)."""
    payload = {"map": map_, "casts": casts, "limits": _core_payload_limits()}
    return json.loads(_call(_core.bench_rays, json.dumps(payload)))


def profiles() -> list[dict[str, Any]]:
    """Every profile: name, description and values, each with the paper's words."""
    return json.loads(_core.profiles())


def _python_algorithm(config: dict[str, Any]) -> bool:
    """Whether the config names a Python controller pair (beaconswarm.controllers)."""
    from beaconswarm import controllers

    return controllers.is_python(config.get("algorithm"))


def run_trial(config: dict[str, Any]) -> dict[str, Any]:
    """Runs one trial (a pure function of its config and seed) and returns its metrics."""
    if _python_algorithm(config):
        from beaconswarm import controllers

        return controllers.run_trial(config)
    return json.loads(_call(_core.run_trial, _trial_json(config)))


def check_trial(config: dict[str, Any]) -> None:
    """Raise UserError (naming the key path) if the core would refuse `config`."""
    if _python_algorithm(config):
        from beaconswarm import controllers

        controllers.check_trial(config)
        return
    _call(_core.check_trial, _trial_json(config))


class TrialsError(UserError):
    """Some trials of a batch failed; `results` keeps every other one (None where one failed)."""

    def __init__(self, errors: dict[int, str], results: list[dict[str, Any] | None]) -> None:
        self.errors = errors
        self.results = results
        first = min(errors)
        more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
        kept = len(results) - len(errors)
        super().__init__(f"configs[{first}]: {errors[first]}{more}; the other {kept} "
                         "results are kept in this error's `results`")


def run_trials(configs: list[dict[str, Any]], threads: int = 0) -> list[dict[str, Any]]:
    """Runs many trials in parallel in the core; results in input order.

    A config the core refuses is named by its index before any trial runs; a trial that
    fails while running raises TrialsError, which keeps every other result.
    """
    if any(_python_algorithm(c) for c in configs if isinstance(c, dict)):
        return _batch(_run_each, configs, threads)
    return _batch(_core.run_trials, configs, threads)


def _run_each(texts: list[str], threads: int) -> list[tuple[bool, str]]:
    """`_core.run_trials` for configs some of which name Python controller pairs: each trial
    on a thread of a pool (the core releases the GIL while it works), outcomes in order."""
    from concurrent.futures import ThreadPoolExecutor

    def one(text: str) -> tuple[bool, str]:
        try:
            return True, json.dumps(run_trial(json.loads(text)))
        except UserError as e:
            return False, str(e)

    with ThreadPoolExecutor(max_workers=threads or os.cpu_count() or 1) as pool:
        return list(pool.map(one, texts))


def audit_trials(configs: list[dict[str, Any]], threads: int = 0) -> list[dict[str, Any]]:
    """Audits many trials in parallel in the core (docs/audit.md); audits in input order."""
    return _batch(_core.audit_trials, configs, threads)


def _batch(func: Any, configs: list[dict[str, Any]], threads: int) -> list[dict[str, Any]]:
    """`func` of the core over many trial configs, in parallel; outputs in input order."""
    texts = []
    for i, config in enumerate(configs):
        try:
            text = _trial_json(config)
            check_trial(config)
        except UserError as exc:
            raise UserError(f"configs[{i}]: {exc}") from None
        texts.append(text)
    outcomes = _call(func, texts, threads)
    errors = {i: _limit_hint(out) for i, (ok, out) in enumerate(outcomes) if not ok}
    results = [json.loads(out) if ok else None for ok, out in outcomes]
    if errors:
        raise TrialsError(errors, results)
    return results  # type: ignore[return-value]
