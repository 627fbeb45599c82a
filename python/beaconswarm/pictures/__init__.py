"""Pictures of a trial: videos (mp4, GIF), still snapshots (SVG, PDF, PNG) and the replay
files they are made from (docs/viewer.md, "Videos and figures").

The names below load on first use, so that the command line starts without matplotlib.
"""

from __future__ import annotations

import importlib
from typing import Any

_WHERE = {"load_replay": "replay_file", "write_replay": "replay_file", "SceneStyle": "scene",
          "Track": "scene", "save_snapshot": "scene", "write_video": "video"}
__all__ = sorted(_WHERE)


def __getattr__(name: str) -> Any:
    """A public name, imported from its module when first asked for."""
    if name not in _WHERE:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f"{__name__}.{_WHERE[name]}"), name)
