"""A trial as a video: mp4 (H.264, by the ffmpeg that the imageio-ffmpeg wheel ships) or GIF
(Pillow, no ffmpeg needed), drawn frame by frame by the same Scene as the snapshots."""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from tqdm import tqdm

from beaconswarm import checks
from beaconswarm.errors import UserError, writing
from beaconswarm.pictures.scene import Scene, SceneStyle, Track

VIDEO_SUFFIXES = (".mp4", ".gif")
DPI = 100
INSTALL_FFMPEG = "pip install 'beaconswarm[video]'"
GIF_MAX_BYTES = 2 * 1024**3  # a GIF's frames are kept (a byte a pixel) until it is written


@dataclass(frozen=True)
class VideoFormat:
    """Defaults of one video format: frames per second and size in pixels."""

    fps: float
    size: tuple[int, int]


FORMATS = {".mp4": VideoFormat(fps=20.0, size=(1280, 720)),
           ".gif": VideoFormat(fps=10.0, size=(640, 360))}


def video_format(path: str | os.PathLike[str], flag: str) -> VideoFormat:
    """The format of a video path by its suffix (.mp4 or .gif); UserError naming the flag."""
    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        raise UserError(f"{flag} {os.fspath(path)}: expected a .mp4 or .gif file name")
    return FORMATS[suffix]


def ffmpeg_exe(path: str | os.PathLike[str], flag: str) -> str:
    """The ffmpeg binary of the imageio-ffmpeg wheel; UserError saying how to install it."""
    try:
        import imageio_ffmpeg

        return imageio_ffmpeg.get_ffmpeg_exe()
    except (ImportError, RuntimeError):
        raise UserError(f"{flag} {os.fspath(path)}: an mp4 needs ffmpeg: {INSTALL_FFMPEG} "
                        "(a .gif needs nothing more)") from None


def check_video_path(path: str | os.PathLike[str], flag: str) -> None:
    """Refuse, before any work, a video path of an unknown format or an mp4 without ffmpeg."""
    video_format(path, flag)
    if Path(path).suffix.lower() == ".mp4":
        ffmpeg_exe(path, flag)


def frame_times(start: float, end: float, fps: float, speed: float) -> np.ndarray:
    """The simulated times of the video frames: `speed` simulated seconds per video second,
    the last frame at the end."""
    step = speed / fps
    count = max(1, math.ceil((end - start) / step - 1e-9))
    return np.append(start + step * np.arange(count), end)


class FrameRenderer:
    """Draws a track at given times into RGBA pixel arrays of a fixed size."""

    def __init__(self, track: Track, size: tuple[int, int], style: SceneStyle) -> None:
        """A figure of `size` pixels with the scene and a caption line above it."""
        width, height = (2 * (v // 2) for v in size)  # H.264 in yuv420p wants even sides
        self.size = (width, height)
        self.fig = Figure(figsize=(width / DPI, height / DPI), dpi=DPI)
        self.canvas = FigureCanvasAgg(self.fig)
        caption_share = min(0.12, 28 / height)
        ax = self.fig.add_axes((0.005, 0.005, 0.99, 0.99 - caption_share))
        self.scene = Scene(ax, track, style)
        self.text = self.fig.text(0.01, 1 - caption_share / 2, "", va="center", ha="left",
                                  fontsize=max(7.0, min(12.0, height / 60)))
        self.fig.set_facecolor("white")

    def render(self, t: float) -> np.ndarray:
        """The picture at time t as an (height, width, 4) uint8 array (a view: copy to keep)."""
        self.scene.show(t)
        self.text.set_text(self.scene.track.caption(t))
        self.canvas.draw()
        return np.asarray(self.canvas.buffer_rgba())


def _mp4_sink(path: Path, size: tuple[int, int], fps: float,
              flag: str) -> tuple[Callable[[np.ndarray], None], Callable[[], None]]:
    """Feed frames to ffmpeg (H.264, yuv420p, playable everywhere)."""
    ffmpeg_exe(path, flag)
    import imageio_ffmpeg

    writer = imageio_ffmpeg.write_frames(
        str(path), size, fps=fps, codec="libx264", pix_fmt_in="rgba", pix_fmt_out="yuv420p",
        macro_block_size=1, quality=7, ffmpeg_log_level="error",
        output_params=["-movflags", "+faststart"])
    writer.send(None)
    return (lambda frame: writer.send(frame.tobytes())), writer.close


def _gif_sink(path: Path, fps: float) -> tuple[Callable[[np.ndarray], None], Callable[[], None]]:
    """Collect frames (each in its own palette of 255 colours) and write an endless GIF."""
    from PIL import Image

    frames: list[Any] = []

    def add(frame: np.ndarray) -> None:
        """Keep one frame, quantised to a palette."""
        frames.append(_rgb(frame).quantize(colors=255, method=Image.Quantize.FASTOCTREE,
                                           dither=Image.Dither.NONE))

    def close() -> None:
        """Write the frames kept."""
        if frames:
            frames[0].save(path, save_all=True, append_images=frames[1:], loop=0,
                           duration=round(1000 / fps), optimize=False)

    return add, close


def _rgb(frame: np.ndarray) -> Any:
    """An RGBA pixel array as a Pillow RGB image."""
    from PIL import Image

    return Image.fromarray(frame[..., :3].copy(), "RGB")


def write_video(track: Track, path: str | os.PathLike[str], *, fps: float | None = None,
                speed: float = 10.0, size: tuple[int, int] | None = None,
                style: SceneStyle | None = None, progress: bool | None = None,
                flag: str = "--video", name: Callable[[str], str] = str) -> Path:
    """Write the track as an mp4 or a GIF (by the suffix) and return the path.

    `speed` is simulated seconds per video second; `fps` and `size` default by format
    (mp4 20 fps at 1280x720, GIF 10 fps at 640x360). `progress` None shows a bar on a
    terminal only. The frames and the size are checked before any is drawn (errors name
    them by `name`: the arguments', or the command line's flags).
    """
    out = Path(path)
    fmt = video_format(out, flag)
    size = checks.video_size(size or fmt.size, name("size"))
    fps = fmt.fps if fps is None else fps
    most, why = checks.MAX_VIDEO_FRAMES, ""
    kept = GIF_MAX_BYTES // (size[0] * size[1])  # a GIF's frames wait in memory
    if out.suffix.lower() == ".gif" and kept < most:
        most, why = kept, f" (of a GIF of {size[0]}x{size[1]} pixels)"
    checks.video_frames(track.end - track.start, fps, speed, name, most, why)
    renderer = FrameRenderer(track, size, style or SceneStyle())
    times = frame_times(track.start, track.end, fps, speed)
    with writing(out, flag):
        if out.parent != Path(""):
            out.parent.mkdir(parents=True, exist_ok=True)
        if out.suffix.lower() == ".mp4":
            add, close = _mp4_sink(out, renderer.size, fps, flag)
        else:
            add, close = _gif_sink(out, fps)
        try:
            for frame in _progress(renderer, times, progress, out):
                add(frame)
        finally:
            close()
    return out


def _progress(renderer: FrameRenderer, times: np.ndarray, progress: bool | None,
              out: Path) -> Iterator[np.ndarray]:
    """The rendered frames, with a progress bar on stderr."""
    disable = None if progress is None else not progress
    for t in tqdm(times, desc=out.name, unit="frame", file=sys.stderr, disable=disable,
                  dynamic_ncols=True, leave=False):
        yield renderer.render(float(t))
