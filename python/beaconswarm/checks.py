"""The one validation path of a trial's config: the checks `TrialConfig` runs on every
field, and those of a generated building. The command line builds a `TrialConfig` and
so runs the same checks; it only words the keys as its flags (`FieldError.key`).

Here too are the checks of what a user hands in besides: points in a map's frame
(bounded, so no arithmetic on them overflows), input files (a regular file of a
sensible size, checked before a byte is read) and a video's size and frames."""

from __future__ import annotations

import math
import os
import stat
import sys
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from beaconswarm import core
from beaconswarm.errors import UserError, short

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
# A place in a map's frame (m) lies within this of its origin: any frame on Earth (UTM's
# northings reach 1e7 m), and far from where a float's arithmetic overflows.
MAX_COORDINATE_M = 1e8
TEXT_FILE_MAX_BYTES = 64 * 1024 * 1024  # a map, plan, study file or pair module
VIDEO_FPS = (0.1, 240.0)  # frames per second of a video
VIDEO_SIDE_MIN, VIDEO_PIXELS_MAX = 64, 3840 * 2160  # a video's side and its area (4K)
MAX_VIDEO_FRAMES = 50_000  # 42 minutes at 20 frames per second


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
        raise FieldError(key, f"expected an integer of at least {low}, got {short(value)}")
    return value


def number(value: Any, key: str, low: float = 0.0, high: float = math.inf,
           low_ok: bool = False) -> float:
    """A finite real number above `low` (or at it, with `low_ok`) and at most `high`."""
    if hasattr(value, "dtype") and hasattr(value, "item"):
        value = value.item()
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise FieldError(key, f"expected a number, got {short(value)}")
    given = value  # an integer too big for a float is no finite number
    huge = isinstance(value, int) and abs(value) > sys.float_info.max
    value = math.inf if huge else float(value)
    above = value >= low if low_ok else value > low
    if not (math.isfinite(value) and above and value <= high):
        bound = f"at least {low:g}" if low_ok else f"above {low:g}"
        top = "" if math.isinf(high) else f" and at most {high:g}"
        raise FieldError(key, f"expected a finite number {bound}{top}, got "
                         f"{short(value if isinstance(given, float) else given)}")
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


def coordinate(value: Any, key: str) -> float:
    """A coordinate in a map's frame (m): a finite number within MAX_COORDINATE_M of 0."""
    return number(value, key, -MAX_COORDINATE_M, MAX_COORDINATE_M, low_ok=True)


def point(value: Any, key: str) -> tuple[float, float]:
    """A point (x, y) of two coordinates (m); FieldError naming `key`."""
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise FieldError(key, f"expected a point (x, y) of two numbers (m), got {short(value)}")
    x, y = (coordinate(v, f"{key}[{i}]") for i, v in enumerate(value))
    return x, y


def input_file(path: str | os.PathLike[str], what: str, most: int | None = None) -> Path:
    """An input file that exists and is a regular file (no folder, FIFO or device such as
    /dev/zero) of at most `most` bytes (None: any size): checked before a byte is read;
    UserError naming it."""
    p = Path(path)
    try:
        info = p.stat()
    except FileNotFoundError:
        raise UserError(f"{p}: no such {what}") from None
    except OSError as e:
        raise UserError(f"{p}: cannot read {what}: {e.strerror or e}") from None
    if not stat.S_ISREG(info.st_mode):
        kind = "is a directory" if stat.S_ISDIR(info.st_mode) else "not a regular file"
        raise UserError(f"{p}: {kind}, expected a {what}")
    if most is not None and info.st_size > most:
        raise UserError(f"{p}: {info.st_size} bytes, too big for a {what} "
                        f"(at most {most} bytes)")
    return p


def read_input(path: str | os.PathLike[str], what: str,
               most: int = TEXT_FILE_MAX_BYTES) -> bytes:
    """The bytes of an `input_file` (a file that grows past `most` while read is refused)."""
    p = input_file(path, what, most)
    try:
        with open(p, "rb") as f:
            data = f.read(most + 1)
    except OSError as e:
        raise UserError(f"{p}: cannot read {what}: {e.strerror or e}") from None
    if len(data) > most:
        raise UserError(f"{p}: too big for a {what} (at most {most} bytes)")
    return data


def read_text_input(path: str | os.PathLike[str], what: str,
                    most: int = TEXT_FILE_MAX_BYTES) -> str:
    """The UTF-8 text (a BOM allowed) of an `input_file`."""
    data = read_input(path, what, most)
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise UserError(f"{path}: not a UTF-8 text file ({e.reason} at byte {e.start})"
                        ) from None


def video_size(value: Any, key: str) -> tuple[int, int]:
    """A video's (width, height) in pixels: each side at least 64, at most 3840 x 2160 in all."""
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise FieldError(key, f"expected (width, height) in pixels, got {short(value)}")
    width, height = (whole(v, key, 0) for v in value)
    if min(width, height) < VIDEO_SIDE_MIN or width * height > VIDEO_PIXELS_MAX:
        raise FieldError(key, f"expected a size from 64x64 up to 3840x2160 pixels, got "
                         f"{width}x{height}")
    return width, height


def video_frames(duration_s: float, fps: Any, speed: Any, name: Callable[[str], str] = str,
                 most: int = MAX_VIDEO_FRAMES, why: str = "") -> int:
    """The frames of a video of `duration_s` simulated seconds at `fps` frames per second,
    `speed` simulated seconds per video second: refused (naming both) above `most`
    (`why`: what sets that limit, if not MAX_VIDEO_FRAMES)."""
    fps = number(fps, name("fps"), VIDEO_FPS[0], VIDEO_FPS[1], low_ok=True)
    speed = number(speed, name("speed"))
    count = math.ceil(max(0.0, duration_s) * fps / speed - 1e-9) + 1
    if count > most:
        raise UserError(f"{name('fps')} {fps:g} with {name('speed')} {speed:g}: {count:,} "
                        f"frames for {duration_s:g} s of trial, above the limit of {most:,}"
                        f"{why}: "
                        f"lower {name('fps')} or raise {name('speed')}")
    return count



def algorithm(value: Any, key: str) -> str:
    """An algorithm a trial can run: the core's, a registered Python pair's, or
    `python:package.module:Class` (imported now, so that a bad path is named at once)."""
    from beaconswarm import controllers

    if not controllers.known(value):
        raise FieldError(key, f"expected {controllers.describe_known()}, got {short(value)}")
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
        raise FieldError(key, f"expected one of {', '.join(options)}, got {short(value)}")
    return value


def model_values(model: Any) -> dict[str, dict[str, Any]]:
    """`model` as plain nested dicts of JSON scalars (NumPy scalars become Python ones).

    FieldError names the key path of a section that is no table, of a value that is no
    JSON scalar (bytes, a list, ...) and of a NaN or infinity; the core then checks every
    value's type and range against its parameter tree, naming the key path too."""
    if not isinstance(model, Mapping):
        raise FieldError("model", f"expected a table of sections, got {short(model)}")
    out: dict[str, dict[str, Any]] = {}
    for section, entries in model.items():
        where = f"model.{section}"
        if not isinstance(section, str):
            raise FieldError("model", f"section names are strings, got {short(section)}")
        if not isinstance(entries, Mapping):
            raise FieldError(where, f"expected a table of parameters, got {short(entries)}")
        out[section] = {_name(name, where): scalar(v, f"{where}.{name}")
                        for name, v in entries.items()}
    return out


def _name(name: Any, where: str) -> str:
    """A parameter's name: a string."""
    if not isinstance(name, str):
        raise FieldError(where, f"parameter names are strings, got {short(name)}")
    return name


def scalar(value: Any, key: str) -> bool | int | float | str:
    """One model value: a boolean, a number or a string (NumPy scalars taken). NaN is
    refused; an infinity becomes the word the core reads ("inf"), and the core refuses it
    by key where the parameter needs a finite number."""
    if hasattr(value, "dtype") and hasattr(value, "item"):
        value = value.item()
    if isinstance(value, float) and math.isnan(value):
        raise FieldError(key, f"not a number ({short(value)})")
    if isinstance(value, float) and math.isinf(value):
        return "inf" if value > 0 else "-inf"
    if not isinstance(value, (bool, int, float, str)):
        raise FieldError(key, f"expected a number, true/false or a name, got {short(value)}")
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
