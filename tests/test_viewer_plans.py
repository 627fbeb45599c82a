"""The replay viewer on floor plans: walls at any angle drawn from the raster, in the page
and in pictures, and a 200 m x 200 m plan at 0.05 m (4000 x 4000 pixels) that the page
draws shrunk and plays."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import test_viewer
from beaconswarm.api import TrialConfig
from beaconswarm.pictures import Track
from beaconswarm.plans import Occupancy, load_map_file
from beaconswarm.viewer import render_replay_html, write_replay_html
from beaconswarm.viewer.compact import compact_replay, expand_replay
from test_viewer import Page

REPO = Path(__file__).resolve().parents[1]
browser = test_viewer.browser  # Chromium, one per module: the viewer tests' fixture
WALL, FLOOR = (0x2B, 0x30, 0x3B), (0xF8, 0xF6, 0xF1)


@pytest.fixture(scope="module")
def hall():
    """The hall with pillars at random angles (30 m x 20 m, walls on its bounding box)."""
    return load_map_file(REPO / "experiments" / "maps" / "hall-pillars.yaml", (2.5, 10.0))


@pytest.fixture(scope="module")
def hall_result(hall) -> dict:
    """A search of the hall, with its replay."""
    from beaconswarm import core

    cfg = TrialConfig(map=hall, robots=8, time_cap_s=120, replay_hz=4.0)
    return core.run_trial(cfg.to_dict())


def big_plan() -> Occupancy:
    """200 m x 200 m at 0.05 m: rooms of 10 m with 1.5 m doors, walls 0.15 m."""
    n, room, wall, door = 4000, 200, 3, 15
    free = np.ones((n, n), dtype=bool)
    free[:wall], free[-wall:], free[:, :wall], free[:, -wall:] = False, False, False, False
    for k in range(room, n, room):
        free[k:k + wall], free[:, k:k + wall] = False, False
        for j in range(room // 2, n, room):
            free[k:k + wall, j - door:j + door] = True
            free[j - door:j + door, k:k + wall] = True
    return Occupancy("big", 0.05, free, (0.0, 0.0))


def colour_near(page: Page, x: float, y: float) -> tuple[int, int, int]:
    """The page's colour where the plan's point (x east, y south; m) is drawn."""
    px, py = page.page.evaluate("([x, y]) => window.beaconswarmViewer.project(x, y, 0)", [x, y])
    return tuple(page.pixel(px, py)[:3])


def test_a_plan_replay_keeps_its_raster_through_the_compact_page(hall, hall_result):
    replay = hall_result["replay"]
    assert replay["map"] == [] and replay["raster"]["width"] == hall.width
    again = expand_replay(compact_replay(replay))
    assert again["raster"] == replay["raster"]


def test_the_page_draws_a_plans_walls_and_pillars(browser, tmp_path, hall, hall_result):
    html = write_replay_html(hall_result, tmp_path / "hall.html")
    page = Page(browser, html)
    try:
        state = page.page.evaluate("window.beaconswarmViewer.setView('top')")
        assert state["plan"] == {"width": hall.width, "height": hall.height,
                                 "drawnWidth": hall.width, "drawnHeight": hall.height}
        page.page.evaluate("() => { for (const id of ['show-coverage', 'show-cameras']) "
                           "document.getElementById(id).click(); }")
        page.seek(0.0)
        # the hall's west wall (x 0 of the map frame) and its floor, in the plan's frame
        west, north = -hall.origin[0], hall.height * 0.05 + hall.origin[1]
        assert colour_near(page, west, north - 10.0) == WALL
        assert colour_near(page, west + 15.0, north - 18.0) == FLOOR
        assert not page.errors and not [r for r in page.requests if not r.startswith("file:")]
    finally:
        page.context.close()


def test_pictures_draw_a_plan(tmp_path, hall, hall_result):
    track = Track.from_replay(hall_result["replay"])
    assert track.plan is not None and track.plan.shape == (hall.height, hall.width)
    x0, y0, x1, y1 = track.view_box_m()
    assert 0 <= x0 < 1 and x1 > 29 and y1 > 19
    from beaconswarm.pictures import SceneStyle, save_snapshot

    out = save_snapshot(track, 60.0, tmp_path / "hall.png", SceneStyle())
    assert out.stat().st_size > 5_000


def test_a_200_m_plan_at_5_cm_is_drawn_shrunk_and_plays(browser, tmp_path):
    plan = big_plan().place((5.0, 5.0))
    from beaconswarm import core

    result = core.run_trial(TrialConfig(map=plan, robots=20, time_cap_s=150,
                                        replay_hz=4.0).to_dict())
    html = tmp_path / "big.html"
    html.write_text(render_replay_html(result), encoding="utf-8")
    page = Page(browser, html)
    try:
        state = page.state()
        assert state["plan"]["width"] == 4000 and state["plan"]["drawnWidth"] <= 2048
        times = page.page.evaluate("window.beaconswarmViewer.times()")
        for t in np.linspace(times[0], times[-1], 12):
            assert page.seek(float(t))["frame"] >= 0
        page.page.evaluate("window.beaconswarmViewer.setView('3d')")
        page.page.evaluate("window.beaconswarmViewer.play()")
        page.page.wait_for_timeout(500)
        assert page.page.evaluate("window.beaconswarmViewer.pause()")["t"] > times[0]
        assert not page.errors
    finally:
        page.context.close()


def test_the_page_draws_the_scanners_k_direction_arrows(browser, tmp_path):
    """A scanner search (K = 16) of the corridor building turned by 30 degrees: the replay
    says 16 directions, survives the compact page, and each beacon's arrow is drawn
    along its own bearing (360 d / 16 degrees clockwise from North), not a cardinal."""
    from beaconswarm import core

    plan = load_map_file(REPO / "experiments" / "maps" / "corridor-r30.yaml", (32.128, 13.353))
    cfg = TrialConfig(map=plan, robots=10, time_cap_s=90, replay_hz=2.0,
                      algorithm="stirling2010_scanner")
    result = core.run_trial(cfg.to_dict())
    replay = result["replay"]
    assert replay["directions"] == 16
    assert expand_replay(compact_replay(replay))["directions"] == 16
    # the pictures (matplotlib) draw the same arrows: a marker's tip along its bearing
    from beaconswarm.pictures.scene import arrow_marker

    assert Track.from_replay(replay).directions == 16
    tip = max(arrow_marker(6, 16).vertices, key=lambda v: float(np.hypot(*v)))
    assert np.allclose(tip / np.hypot(*tip), [np.sin(3 * np.pi / 4), np.cos(3 * np.pi / 4)])
    html = write_replay_html(result, tmp_path / "scanner.html")
    page = Page(browser, html)
    try:
        page.page.evaluate("window.beaconswarmViewer.setView('top')")
        state = page.seek(replay["frames"][-1]["t"])
        assert state["directions"] == 16
        beacons = [r for r in state["robots"] if r["dir"] >= 0 and r["state"] in (2, 3)]
        oblique = [r for r in beacons if r["dir"] % 4 != 0]
        assert oblique, [r["dir"] for r in beacons]
        for r in oblique:
            vx, vy = page.page.evaluate("d => window.beaconswarmViewer.arrow(d)", r["dir"])
            a = 2 * np.pi * r["dir"] / 16
            assert abs(vx - np.sin(a)) < 1e-9 and abs(vy + np.cos(a)) < 1e-9, r
            # along the arrow's shaft, past the robot's disc: the arrow's dark ink, there
            # with the arrows shown and gone with them hidden
            def ink(r: dict = r, vx: float = vx, vy: float = vy) -> int:
                return min(sum(page.pixel(r["px"] + vx * s, r["py"] + vy * s)[:3])
                           for s in range(int(r["r"]) + 3, int(r["r"]) + 9))
            shown = ink()
            page.page.evaluate("document.getElementById('show-arrows').click()")
            page.seek(state["t"])
            hidden = ink()
            page.page.evaluate("document.getElementById('show-arrows').click()")
            page.seek(state["t"])
            assert shown < 300 and hidden > shown + 100, (r["dir"], shown, hidden)
        assert not page.errors
    finally:
        page.context.close()
