"""Replay files: the viewer's HTML page (the replay is embedded in it) or JSON.

A JSON replay file is a trial result with its `replay` (what `run --replay FILE.json`
writes) or a bare core replay (docs/core-api.md, "Replay").
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

from beaconswarm.checks import read_text_input
from beaconswarm.errors import UserError, parsing, said, writing
from beaconswarm.viewer.compact import expand_replay, validate_replay

_DATA = re.compile(r'<script id="bs-data" type="application/json">(.*?)</script>', re.S)
# The biggest replay file read: well above what the default replay limit (10 million
# robot-frames) writes as JSON or as a page.
REPLAY_FILE_MAX_BYTES = 2 * 1024**3


def write_replay(result: dict[str, Any], path: str | os.PathLike[str], flag: str,
                 title: str = "beaconswarm replay") -> Path:
    """Write a trial's replay: JSON (the whole result) for a .json path, else the HTML viewer."""
    from beaconswarm.viewer import write_replay_html

    out = Path(path)
    if out.suffix.lower() != ".json":
        with writing(out, flag):
            return write_replay_html(result, out, title=title)
    with writing(out, flag):
        if out.parent != Path(""):
            out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(result, separators=(",", ":")), encoding="utf-8")
    return out


def _from_html(text: str, path: Path) -> tuple[dict[str, Any], dict[str, Any]]:
    """The replay and the summary embedded in a viewer page."""
    match = _DATA.search(text)
    if match is None:
        raise UserError(f"{path}: not a beaconswarm replay page (no embedded replay data)")
    payload = _json(match.group(1), path)
    if not isinstance(payload, dict) or not isinstance(payload.get("replay"), dict):
        raise UserError(f"{path}: the page's embedded data holds no replay")
    summary = payload.get("summary") if isinstance(payload.get("summary"), dict) else {}
    return _checked(lambda: expand_replay(payload["replay"]), path), summary


def _from_json(text: str, path: Path) -> tuple[dict[str, Any], dict[str, Any]]:
    """The replay (and the metrics beside it) of a JSON result or bare replay."""
    data = _json(text, path)
    if isinstance(data, dict) and isinstance(data.get("replay"), dict):
        summary = {k: v for k, v in data.items() if k != "replay"}
        replay = data["replay"]
    elif isinstance(data, dict) and "frames" in data:
        summary, replay = {}, data
    else:
        raise UserError(f"{path}: not a replay (JSON without 'replay' or 'frames'; "
                        "run the trial with --replay FILE.json)")
    _checked(lambda: validate_replay(replay), path)
    return replay, summary


def _json(text: str, path: Path) -> Any:
    """Parsed JSON, or a UserError naming the file and the place."""
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise UserError(f"{path}: damaged replay data ({exc.msg} at line {exc.lineno}, "
                        f"column {exc.colno})") from None


def _checked(read: Callable[[], Any], path: Path) -> Any:
    """Run `read`; a replay that breaks the contract becomes a UserError naming the file."""
    try:
        return read()
    except (ValueError, KeyError, TypeError, IndexError, OverflowError) as exc:
        what = f"lacks {said(exc)}" if isinstance(exc, KeyError) else said(exc)
        raise UserError(f"{path}: damaged replay ({what})") from None


def load_replay(path: str | os.PathLike[str]) -> tuple[dict[str, Any], dict[str, Any]]:
    """Read a replay file (viewer HTML or JSON): the core replay and the trial's metrics."""
    p = Path(path)
    text = read_text_input(p, "replay file (.html or .json)", REPLAY_FILE_MAX_BYTES)
    with parsing(str(p)):
        if text.lstrip().startswith(("{", "[")):
            return _from_json(text, p)
        return _from_html(text, p)
