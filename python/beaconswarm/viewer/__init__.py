"""Self-contained HTML replay viewer for beaconswarm trials.

`write_replay_html` turns a trial result (with its ``replay``, see docs/core-api.md)
into one HTML file that works offline: the page, its script, its style and the
compacted replay are all inlined.
"""

from __future__ import annotations

import html
import json
import math
import os
from importlib import resources
from pathlib import Path
from typing import Any

from beaconswarm.errors import writing
from beaconswarm.viewer.compact import compact_replay, validate_replay

__all__ = ["compact_replay", "render_replay_html", "validate_replay", "write_replay_html"]

MAX_BYTES = 4_900_000  # a page above this keeps fewer frames (the issue asks for < 5 MB)
_SUMMARY_KEYS = (
    "coverage",
    "complete",
    "coverage_time_s",
    "end_reason",
    "flight_time_s",
    "collisions",
    "energy_j",
    "robots",
    "ilp_s",
    "seed",
    "beacon_mode",
    "sim_time_s",
    "redeployments",
    "beacons_final",
    "landed",
    "wall_violations",
    "faults",
    "core_version",
)


def _asset(name: str) -> str:
    """Read one of the viewer's package data files."""
    return resources.files(__package__).joinpath(name).read_text(encoding="utf-8")


def _summary(result: dict[str, Any]) -> dict[str, Any]:
    """The trial's metrics, without its replay."""
    return {key: result[key] for key in _SUMMARY_KEYS if key in result}


def _json_for_script(payload: dict[str, Any]) -> str:
    """Compact JSON that is safe inside a <script> element."""
    text = json.dumps(payload, separators=(",", ":"), allow_nan=False)
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def _inline_code(text: str, what: str) -> str:
    """Guard an inlined asset against closing its own element."""
    if "</script" in text.lower() or "</style" in text.lower():
        raise ValueError(f"viewer {what} must not contain a closing script/style tag")
    return text


def _page(payload: dict[str, Any], title: str) -> str:
    """Fill the page template with the assets and the payload."""
    page = _asset("template.html")
    page = page.replace("{{TITLE}}", html.escape(title))
    page = page.replace("/*{{CSS}}*/", _inline_code(_asset("viewer.css"), "style"))
    page = page.replace("/*{{JS}}*/", _inline_code(_asset("viewer.js"), "script"))
    return page.replace("{{DATA}}", _json_for_script(payload))


def render_replay_html(
    result: dict[str, Any], title: str = "beaconswarm replay", *, max_bytes: int | None = MAX_BYTES
) -> str:
    """Return the viewer page for a trial result, thinning frames if it would exceed max_bytes."""
    replay = result.get("replay")
    if replay is None:
        raise ValueError("trial result has no 'replay'; run the trial with replay_hz > 0")
    summary = _summary(result)
    step = 1
    while True:
        payload = {"title": title, "summary": summary, "replay": compact_replay(replay, step)}
        text = _page(payload, title)
        size = len(text.encode("utf-8"))
        if max_bytes is None or size <= max_bytes or payload["replay"]["n"] <= 2:
            return text
        step = max(step + 1, math.ceil(step * size / max_bytes))


def write_replay_html(
    result: dict[str, Any],
    path: str | os.PathLike,
    title: str = "beaconswarm replay",
    *,
    max_bytes: int | None = MAX_BYTES,
) -> Path:
    """Write a self-contained offline HTML replay of a trial result and return its path."""
    out = Path(path)
    text = render_replay_html(result, title, max_bytes=max_bytes)
    with writing(out, "replay file"):
        if out.parent != Path(""):
            out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(text, encoding="utf-8")
    return out
