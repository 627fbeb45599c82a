"""Tests of the pictures of a trial: replay files, snapshots, videos (mp4, GIF), on real trials."""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from matplotlib.colors import to_rgb

import beaconswarm as bs
from beaconswarm import core
from beaconswarm.errors import UserError
from beaconswarm.pictures import SceneStyle, Track, load_replay, save_snapshot, write_video
from beaconswarm.pictures.scene import COLORS, STATE_COLORS
from beaconswarm.pictures.video import FrameRenderer, frame_times
from beaconswarm.viewer import write_replay_html

ROOT = Path(__file__).resolve().parents[1]
SMALL = ("corridor", "--corridor-cells", "12", "--robots", "4", "--seed", "3")


@pytest.fixture(scope="module")
def small() -> dict:
    """A small real trial with its replay (4 robots, a 12-cell corridor building)."""
    text = core.generate_map("corridor", 3, corridor_cells=12)
    return core.run_trial({"map": text, "robots": 4, "seed": 3, "replay_hz": 4.0})


@pytest.fixture(scope="module")
def track(small) -> Track:
    return Track.from_replay(small["replay"], small)


def cli(*args: str, cwd: Path, env: dict | None = None, code: str | None = None):
    """The command line as users run it (optionally with a Python prelude, e.g. hiding ffmpeg)."""
    program = "\n".join([code or "", "import sys", "from beaconswarm.cli import main",
                         "sys.exit(main(sys.argv[1:]))"])
    return subprocess.run([sys.executable, "-c", program, *args], capture_output=True, text=True,
                          cwd=cwd, env={**os.environ, **(env or {})}, timeout=300, check=False)


# ------------------------------------------------------------------ replay files


def assert_same_frames(a: dict, b: dict) -> None:
    """Two replays have the same frames (positions to the centimetre, energy to 0.1 J)."""
    assert len(a["frames"]) == len(b["frames"])
    for fa, fb in zip(a["frames"], b["frames"], strict=True):
        for key in ("x", "y", "z"):
            assert np.allclose(fa[key], fb[key], atol=0.006), key
        for key in ("state", "dir", "fwd", "rev", "collisions", "flying"):
            assert fa[key] == fb[key], key
        assert sorted(fa["cov_new"]) == sorted(fb["cov_new"])
        assert fa["t"] == pytest.approx(fb["t"], abs=1e-3)
        assert fa["energy_j"] == pytest.approx(fb["energy_j"], abs=0.06)


def test_a_viewer_page_reads_back_as_its_replay(tmp_path, small):
    page = write_replay_html(small, tmp_path / "r.html")
    replay, summary = load_replay(page)
    assert_same_frames(replay, small["replay"])
    assert replay["map"] == small["replay"]["map"]
    assert summary["seed"] == 3 and summary["coverage"] == small["coverage"]


def test_json_replays_read_back_whole_result_or_bare(tmp_path, small):
    done = cli("run", *SMALL, "--replay", "r.json", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    replay, summary = load_replay(tmp_path / "r.json")
    assert_same_frames(replay, small["replay"])  # a trial is a pure function of its config
    assert summary["end_reason"] == small["end_reason"]
    (tmp_path / "bare.json").write_text(json.dumps(small["replay"]))
    assert_same_frames(load_replay(tmp_path / "bare.json")[0], small["replay"])


@pytest.mark.parametrize(("content", "message"), [
    (None, "no such replay file"),
    ("<html><body>hello</body></html>", "not a beaconswarm replay page"),
    ('{"frames": [}', "damaged replay data"),
    ('{"coverage": 1}', "not a replay"),
    ('{"version": 1, "frames": []}', "damaged replay"),
])
def test_a_bad_replay_file_is_one_clear_error(tmp_path, content, message):
    path = tmp_path / "bad.html"
    if content is not None:
        path.write_text(content)
    with pytest.raises(UserError, match=message) as err:
        load_replay(path)
    assert str(path) in str(err.value)


def test_a_damaged_page_is_one_line_and_status_2(tmp_path, small):
    page = write_replay_html(small, tmp_path / "r.html").read_text()
    (tmp_path / "cut.html").write_text(page.replace('"pos":', '"pas":'))
    done = cli("replay", "export", "cut.html", "--video", "v.gif", cwd=tmp_path)
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "cut.html: damaged replay" in done.stderr


# ------------------------------------------------------------------ the scene


def pixel(rgba: np.ndarray, x: float, y: float) -> np.ndarray:
    """The RGB (0..1) of a rendered frame at display coordinates (origin bottom-left)."""
    height = rgba.shape[0]
    return rgba[int(round(height - y)), int(round(x)), :3] / 255


def test_robots_are_drawn_where_they_are_in_their_state_colour(track):
    renderer = FrameRenderer(track, (800, 600), SceneStyle(trail_s=0, hops="none", arrows=False))
    checked = set()
    for frac in (0.2, 0.5, 0.8):
        t = track.start + frac * (track.end - track.start)
        rgba = renderer.render(t).copy()
        k, pos = track.frame_at(t), track.positions(t)
        states = track.arrays.state[k]
        xy = renderer.scene.ax.transData.transform(pos[:, :2])
        for i, (x, y) in enumerate(xy):
            others = np.delete(xy, i, axis=0)
            if len(others) and np.min(np.hypot(*(others - (x, y)).T)) < 16:
                continue  # another robot overlaps it
            assert np.allclose(pixel(rgba, x, y), to_rgb(STATE_COLORS[states[i]]), atol=0.03), i
            checked.add(int(states[i]))
    assert {1, 2} <= checked


def test_the_seen_floor_grows_with_time(track):
    renderer = FrameRenderer(track, (640, 480), SceneStyle(trail_s=0))
    teal = np.array(COLORS["coverage"][:3]) / 255
    floor = np.array(to_rgb(COLORS["floor"]))
    tinted = floor + (teal - floor) * COLORS["coverage"][3] / 255

    def seen_pixels(t: float) -> int:
        rgb = renderer.render(t)[..., :3] / 255
        return int(np.all(np.abs(rgb - tinted) < 0.03, axis=-1).sum())

    counts = [seen_pixels(track.start + f * (track.end - track.start)) for f in (0.0, 0.5, 1.0)]
    assert counts[0] < counts[1] < counts[2]


def test_trails_follow_flying_robots_and_fade(track):
    a = track.arrays
    k = next(k for k in range(len(a.t)) if (a.state[k] == 1).sum() >= 2 and a.t[k] > 10)
    t = float(a.t[k])
    segments, ages = track.trails(t, 5.0)
    flying = np.flatnonzero(a.state[k] == 1)
    assert len(segments) == len(ages) > 0 and ages.max() <= 5.0 + 1 / a.t.size
    ends = {tuple(np.round(s[1], 2)) for s, age in zip(segments, ages, strict=True) if age == 0}
    assert ends == {tuple(np.round(a.pos[k, i, :2].astype(float), 2)) for i in flying}
    assert len(track.trails(t, 0.0)[0]) == 0
    blue = np.array(to_rgb(COLORS["explorer"]))

    def bluish(style: SceneStyle) -> int:
        rgb = FrameRenderer(track, (640, 480), style).render(t)[..., :3] / 255
        return int((np.linalg.norm(rgb - blue, axis=-1) < 0.35).sum())

    assert bluish(SceneStyle(trail_s=5.0)) > bluish(SceneStyle(trail_s=0.0))


def test_a_vector_snapshot_names_the_beacons_hop_counts(tmp_path, track):
    t = 0.6 * track.end
    k = track.frame_at(t)
    beacons = np.flatnonzero(np.isin(track.arrays.state[k], (2, 3)))
    expected = sorted(str(int(track.arrays.fwd[k][i])) for i in beacons if track.arrays.fwd[k][i])
    svg = save_snapshot(track, t, tmp_path / "fig.svg").read_text()
    texts = re.findall(r"<text[^>]*>([^<]*)</text>", svg)
    assert sorted(x for x in texts if x.isdigit()) == expected
    assert f"t = {t:.1f} s" in " ".join(texts)
    assert "<image" in svg and svg.count("<path") > 20  # the seen floor a raster, the rest vector
    pdf = save_snapshot(track, t, tmp_path / "fig.pdf").read_bytes()
    assert pdf.startswith(b"%PDF") and b"/FontFile2" in pdf  # text as embedded TrueType
    png = save_snapshot(track, t, tmp_path / "fig.png").read_bytes()
    assert png.startswith(b"\x89PNG")


def test_frame_times_end_at_the_end():
    times = frame_times(0.0, 10.0, fps=4, speed=10)
    assert times[0] == 0 and times[-1] == 10.0 and np.allclose(np.diff(times)[:-1], 2.5)
    assert len(frame_times(0.0, 10.0, fps=20, speed=10)) == 21


# ------------------------------------------------------------------ videos


def read_mp4(path: Path) -> tuple[tuple[int, int], float, int]:
    """An mp4's size, frame rate and number of frames, read back by ffmpeg."""
    import imageio_ffmpeg

    frames = imageio_ffmpeg.read_frames(str(path))
    meta = next(frames)
    frames.close()
    count, _ = imageio_ffmpeg.count_frames_and_secs(str(path))
    return tuple(meta["size"]), meta["fps"], count


def test_run_writes_a_playable_mp4(tmp_path):
    # Its time (under a minute on a 2-core machine) is measured in docs/viewer.md, not here:
    # a timed test fails on a busy machine for reasons that are not the code's.
    done = cli("run", "mixed", "--seed", "7", "--video", "out/demo.mp4", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert "wrote out/demo.mp4" in done.stdout
    metrics = json.loads(cli("run", "mixed", "--seed", "7", "--json", cwd=tmp_path).stdout)
    size, fps, count = read_mp4(tmp_path / "out" / "demo.mp4")
    assert size == (1280, 720) and fps == 20
    assert count == len(frame_times(0.0, metrics["sim_time_s"], 20, 10))


def test_an_mp4_from_python_has_the_asked_size_and_rate(tmp_path, small):
    result = bs.TrialResult.from_dict(small)
    path = result.to_video(tmp_path / "v.mp4", fps=10, speed=30, size=(321, 200))
    assert read_mp4(path) == ((320, 200), 10, len(frame_times(0.0, small["sim_time_s"], 10, 30)))


HIDE_FFMPEG = "import sys; sys.modules['imageio_ffmpeg'] = None"


def test_a_gif_needs_no_ffmpeg(tmp_path, small):
    page = write_replay_html(small, tmp_path / "r.html")
    done = cli("replay", "export", page.name, "--video", "v.gif", "--speed", "30", cwd=tmp_path,
               code=HIDE_FFMPEG, env={"PATH": "/nonexistent"})
    assert done.returncode == 0, done.stderr
    from PIL import Image

    with Image.open(tmp_path / "v.gif") as gif:
        assert gif.size == (640, 360)
        assert gif.n_frames == len(frame_times(0.0, small["sim_time_s"], 10, 30))
        assert gif.info["duration"] == 100 and gif.info["loop"] == 0


def test_an_mp4_without_ffmpeg_says_how_to_install_it(tmp_path):
    done = cli("run", *SMALL, "--video", "v.mp4", cwd=tmp_path, code=HIDE_FFMPEG)
    assert done.returncode == 2 and done.stdout == ""  # refused before the trial ran
    assert done.stderr == ("beaconswarm: error: --video v.mp4: an mp4 needs ffmpeg: pip install "
                           "'beaconswarm[video]' (a .gif needs nothing more)\n")


@pytest.mark.parametrize(("args", "message"), [
    (("--video", "v.avi"), "--video v.avi: expected a .mp4 or .gif file name"),
    (("--snapshot", "t=3"), "--snapshot needs --out FIG"),
    (("--out", "f.svg"), "--out applies with --snapshot"),
    (("--snapshot", "t=3", "--out", "f.jpg"), "--out f.jpg: expected a .svg, .pdf or .png"),
    (("--snapshot", "t=1e6", "--out", "f.svg"), "--snapshot t=1e+06: after the trial's end"),
    (("--snapshot", "t=soon", "--out", "f.svg"), "expected t=SECONDS or t=end"),
    (("--video", "v.gif", "--size", "12x9"), "expected a size from 64x64"),
    (("--video", "v.gif", "--speed", "0"), "expected a finite number above 0"),
])
def test_bad_picture_flags_are_one_line_and_status_2(tmp_path, args, message):
    done = cli("run", *SMALL, *args, cwd=tmp_path)
    assert done.returncode == 2 and message in done.stderr, done.stderr
    assert done.stderr.count("\n") == 1 and "Traceback" not in done.stderr


def test_replay_export_writes_snapshot_and_video_at_once(tmp_path, small):
    write_replay_html(small, tmp_path / "r.html")
    done = cli("replay", "export", "r.html", "--snapshot", "t=end", "--out", "figs/end.pdf",
               "--video", "v.gif", "--speed", "60", "--trail", "0", "--hops", "rev",
               cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split("\n")[:2] == ["wrote figs/end.pdf", "wrote v.gif"]
    assert (tmp_path / "figs" / "end.pdf").stat().st_size > 5000


def test_a_replay_needs_a_picture_to_make(tmp_path, small):
    write_replay_html(small, tmp_path / "r.html")
    done = cli("replay", "export", "r.html", cwd=tmp_path)
    assert done.returncode == 2 and "give --video FILE and/or --snapshot" in done.stderr


def test_write_video_refuses_an_unknown_format(tmp_path, track):
    with pytest.raises(UserError, match="expected a .mp4 or .gif"):
        write_video(track, tmp_path / "v.webm")
    assert not math.isnan(track.end)
