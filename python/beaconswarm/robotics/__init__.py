"""Trials in the robotics tools: MCAP files of ROS 2 messages (Foxglove, `ros2 bag`), Rerun
recordings, and a live Foxglove WebSocket stream of a running trial (docs/viewer.md,
"Robotics tools"). Needs the `robotics` extra: `pip install -e '.[robotics]'`.

`export(replay, path)` writes a replay (a result's `replay`, or one read by
`pictures.replay_file.load_replay`) as `.mcap` or `.rrd`; `live.serve` streams a `Sim`.
"""

from __future__ import annotations

import importlib
import os
from collections.abc import Mapping
from pathlib import Path
from types import ModuleType
from typing import Any

from beaconswarm.errors import UserError

INSTALL = "pip install -e '.[robotics]'"
SUFFIXES = (".mcap", ".rrd")
# What each path imports, and the PyPI distribution it comes from.
LIBRARIES = {
    "mcap": {"mcap": "mcap"},
    "rrd": {"rerun": "rerun-sdk"},
    "live": {"foxglove": "foxglove-sdk"},
}


def need(what: str, flag: str) -> dict[str, ModuleType]:
    """The libraries of `what` (mcap, rrd, live), or a UserError that says what to install."""
    modules = {}
    for name, dist in LIBRARIES[what].items():
        try:
            modules[name] = importlib.import_module(name)
        except ImportError:
            raise UserError(f"{flag} needs the Python package {dist} (the robotics extra): "
                            f"{INSTALL}") from None
    return modules


def is_export_path(path: str | os.PathLike[str]) -> bool:
    """Whether the path names a robotics file (.mcap, .rrd)."""
    return Path(os.fspath(path)).suffix.lower() in SUFFIXES


def kind_of(path: str | os.PathLike[str], flag: str) -> str:
    """`mcap` or `rrd` by the path's suffix; UserError naming the flag otherwise."""
    suffix = Path(os.fspath(path)).suffix.lower()
    if suffix not in SUFFIXES:
        raise UserError(f"{flag} {os.fspath(path)}: expected a .mcap or .rrd file")
    return suffix[1:]


def check_export(path: str | os.PathLike[str], flag: str) -> str:
    """Check before any work that `path` can be written and its library is there; its kind."""
    from beaconswarm.errors import output_path

    kind = kind_of(path, flag)
    output_path(path, flag)
    need(kind, flag)
    return kind


def export(replay: Mapping[str, Any], path: str | os.PathLike[str],
           summary: Mapping[str, Any] | None = None, flag: str = "--out",
           sensors: Any = None, kind: str | None = None) -> Path:
    """Write a replay as an MCAP file of ROS 2 messages (.mcap) or a Rerun recording (.rrd).

    `sensors` (a `scene.Sensors`) adds the infrared rays and radio messages sampled while
    the trial ran (a replay holds neither); `kind` (mcap, rrd) overrides the suffix."""
    from beaconswarm.errors import output_path, writing

    if kind is None:
        kind = check_export(path, flag)
    else:
        output_path(path, flag)
        need(kind, flag)
    out = Path(os.fspath(path))
    with writing(out, flag):
        if out.parent != Path(""):
            out.parent.mkdir(parents=True, exist_ok=True)
        if kind == "mcap":
            from beaconswarm.robotics.mcap_file import write_mcap

            write_mcap(replay, out, summary, sensors)
        else:
            from beaconswarm.robotics.rerun_file import write_rrd

            write_rrd(replay, out, summary)
    return out
