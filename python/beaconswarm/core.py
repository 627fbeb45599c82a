"""The Python face of the Rust core: dicts in, dicts out, errors as UserError."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from beaconswarm import _core
from beaconswarm.errors import UserError

KINDS = ("corridor", "open", "mixed")
LEVELS = ("low", "medium", "high")


def _size_json(size: dict[str, Any]) -> str | None:
    """Size parameters as the JSON the core takes, or None for the paper's defaults."""
    clean = {k: v for k, v in size.items() if v is not None}
    return json.dumps(clean) if clean else None


def generate_map(
    kind: str, seed: int, complexity: str = "medium", obstacles: str = "medium", **size: Any
) -> str:
    """A random building of the paper's kinds, as map text."""
    try:
        return _core.generate_map(kind, seed, complexity, obstacles, _size_json(size))
    except ValueError as e:
        raise UserError(str(e)) from None


def map_stats(
    kind: str,
    samples: int,
    seed: int = 1,
    complexity: str = "medium",
    obstacles: str = "medium",
    **size: Any,
) -> dict[str, Any]:
    """Statistics over `samples` generated buildings."""
    try:
        return json.loads(
            _core.map_stats(kind, samples, seed, complexity, obstacles, _size_json(size))
        )
    except ValueError as e:
        raise UserError(str(e)) from None


def parse_map(text: str, source: str = "<map>") -> str:
    """Validates map text; returns its canonical form or raises UserError naming line and column."""
    try:
        return _core.parse_map(text, source)
    except ValueError as e:
        raise UserError(str(e)) from None


def load_map(path: str | os.PathLike[str]) -> str:
    """Reads and validates a map file; errors name the file, line and column."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise UserError(f"{p}: no such map file") from None
    except UnicodeDecodeError as e:
        raise UserError(f"{p}: not a text file ({e.reason})") from None
    except OSError as e:
        raise UserError(f"{p}: cannot read: {e.strerror}") from None
    return parse_map(text, str(p))


def run_trial(config: dict[str, Any]) -> dict[str, Any]:
    """Runs one trial (a pure function of its config and seed) and returns its metrics."""
    try:
        return json.loads(_core.run_trial(json.dumps(config)))
    except ValueError as e:
        raise UserError(str(e)) from None


def run_trials(configs: list[dict[str, Any]], threads: int = 0) -> list[dict[str, Any]]:
    """Runs many trials in parallel in the core; results in input order."""
    try:
        out = _core.run_trials([json.dumps(c) for c in configs], threads)
    except ValueError as e:
        raise UserError(str(e)) from None
    return [json.loads(s) for s in out]
