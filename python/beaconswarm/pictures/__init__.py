"""Pictures of a trial: videos (mp4, GIF), still snapshots (SVG, PDF, PNG) and the replay
files they are made from (docs/viewer.md, "Videos and figures")."""

from __future__ import annotations

from beaconswarm.pictures.replay_file import load_replay, write_replay
from beaconswarm.pictures.scene import SceneStyle, Track, save_snapshot
from beaconswarm.pictures.video import write_video

__all__ = ["SceneStyle", "Track", "load_replay", "save_snapshot", "write_replay", "write_video"]
