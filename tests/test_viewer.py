"""Tests of the HTML replay viewer: the writer, its compact encoding, and the page in Chromium."""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
from playwright.sync_api import sync_playwright

from beaconswarm.viewer import render_replay_html, write_replay_html

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
REPO = Path(__file__).resolve().parents[1]
SCREENSHOT = REPO / "docs" / "images" / "viewer.png"
POS_TOL_M = 0.006  # positions are embedded rounded to whole centimetres

# ---------------------------------------------------------------- fixture replay

FIXTURE_MAP = [
    "##########",
    "#B.......#",
    "#.######.#",
    "#.#....#.#",
    "#........#",
    "##########",
]
CELL_M, RES_M, HZ, CEILING_Z, GROUND_Z = 3.0, 0.5, 4.0, 2.75, 0.1


def _centre(col: int, row: int) -> tuple[float, float]:
    return ((col + 0.5) * CELL_M, (row + 0.5) * CELL_M)


# robot -> (launch time, waypoints (cell col,row), attach?, desired dir as a beacon, fwd)
ROBOT_PLANS = {
    1: (0.0, [(1, 1), (4, 1)], True, 1, 2),
    2: (3.0, [(1, 1), (7, 1)], True, 1, 3),
    3: (6.0, [(1, 1), (8, 1), (8, 3)], True, 2, 4),
    4: (9.0, [(1, 1), (1, 4), (5, 4)], False, -1, 0),
}
SPEED = 1.5
REDEPLOY_AT = 16.0  # robot 1 turns redeploying (state 3) then


def _along(points: list[tuple[float, float]], dist: float) -> tuple[tuple[float, float], bool]:
    """Point at a distance along a polyline, and whether its end is reached."""
    for (x0, y0), (x1, y1) in zip(points, points[1:], strict=False):
        seg = math.hypot(x1 - x0, y1 - y0)
        if dist <= seg:
            w = dist / seg
            return (x0 + w * (x1 - x0), y0 + w * (y1 - y0)), False
        dist -= seg
    return points[-1], True


def _robot_at(i: int, t: float) -> tuple[float, float, float, int, int, int, int]:
    """(x, y, z, state, dir, fwd, rev) of a fixture robot at time t."""
    launch, cells, attach, beacon_dir, fwd = ROBOT_PLANS[i]
    points = [_centre(c, r) for c, r in cells]
    bx, by = points[0]
    if t < launch:
        return bx + 0.9 * (i - 2.5), by + 1.1, GROUND_Z, 0, -1, 0, 0
    (x, y), arrived = _along(points, SPEED * (t - launch))
    climb = min(1.0, (t - launch) / 2.0)
    if arrived and attach:
        state = 3 if (i == 1 and t >= REDEPLOY_AT) else 2
        direction = 3 if state == 3 else beacon_dir
        return x, y, CEILING_Z, state, direction, fwd, 127 - fwd
    return x, y, GROUND_Z + climb * 1.4, 1, -1, 0, 0


def _raster_cells_near(beacons: list[tuple[float, float]], cols: int, rows: int) -> set[int]:
    """Free raster cells within 3.5 m of any beacon (no line of sight: a fixture)."""
    seen = set()
    for bx, by in beacons:
        for r in range(rows):
            for c in range(cols):
                x, y = (c + 0.5) * RES_M, (r + 0.5) * RES_M
                cell_char = FIXTURE_MAP[int(y // CELL_M)][int(x // CELL_M)]
                if cell_char != "#" and math.hypot(x - bx, y - by) <= 3.5:
                    seen.add(r * cols + c)
    return seen


def make_fixture_result(duration_s: float = 20.0) -> dict:
    """A small trial result whose replay follows docs/core-api.md exactly."""
    cols = int(len(FIXTURE_MAP[0]) * CELL_M / RES_M)
    rows = int(len(FIXTURE_MAP) * CELL_M / RES_M)
    free = sum(
        FIXTURE_MAP[int((r + 0.5) * RES_M // CELL_M)][int((c + 0.5) * RES_M // CELL_M)] != "#"
        for r in range(rows)
        for c in range(cols)
    )
    base = _centre(1, 1)
    seen: set[int] = set()
    frames, energy, collisions = [], 0.0, 0
    for k in range(int(duration_s * HZ) + 1):
        t = k / HZ
        robots = [(base[0], base[1], CEILING_Z, 2, 1, 1, 126)]
        robots += [_robot_at(i, t) for i in sorted(ROBOT_PLANS)]
        cols_ = list(zip(*robots, strict=True))
        beacons = [(r[0], r[1]) for r in robots if r[3] in (2, 3)]
        new = sorted(_raster_cells_near(beacons, cols, rows) - seen)
        seen.update(new)
        flying = sum(1 for r in robots if r[3] == 1)
        energy += (50.0 * flying + 1.0 * len(beacons)) / HZ
        collisions = 2 if t >= 7.0 else 0
        frames.append(
            {
                "t": t,
                "x": list(cols_[0]),
                "y": list(cols_[1]),
                "z": list(cols_[2]),
                "state": list(cols_[3]),
                "dir": list(cols_[4]),
                "fwd": list(cols_[5]),
                "rev": list(cols_[6]),
                "cov_new": new,
                "coverage": len(seen) / free,
                "collisions": collisions,
                "energy_j": energy,
                "flying": flying,
            }
        )
    replay = {
        "version": 1,
        "hz": HZ,
        "cell_m": CELL_M,
        "map": FIXTURE_MAP,
        "coverage_grid": {"res_m": RES_M, "cols": cols, "rows": rows, "free": free},
        "robots": 5,
        "frames": frames,
    }
    last = frames[-1]
    return {
        "coverage": last["coverage"],
        "complete": False,
        "coverage_time_s": last["t"],
        "end_reason": "finished",
        "flight_time_s": 30.0,
        "collisions": last["collisions"],
        "energy_j": {"flight": 1.0, "beacon": 1.0, "ground": 0.0, "total": last["energy_j"]},
        "robots": 4,
        "ilp_s": 3.0,
        "seed": 7,
        "replay": replay,
    }


# ---------------------------------------------------------------- helpers


def seen_up_to(replay: dict, k: int) -> int:
    """Distinct raster cells seen in frames 0..k."""
    return len({c for f in replay["frames"][: k + 1] for c in f["cov_new"]})


def assert_robots_match(state: dict, frame: dict) -> None:
    """The robots the page drew are those of a replay frame."""
    drawn = sorted(state["robots"], key=lambda r: r["i"])
    assert len(drawn) == len(frame["x"])
    for r in drawn:
        i = r["i"]
        for key in ("x", "y", "z"):
            assert abs(r[key] - frame[key][i]) <= POS_TOL_M, (i, key, r[key], frame[key][i])
        for key in ("state", "dir", "fwd", "rev"):
            assert r[key] == frame[key][i], (i, key, r[key], frame[key][i])


def assert_percent(text: str, share: float) -> None:
    """A panel text like '12.3 %' shows a share (0..1) to one decimal."""
    assert text.endswith(" %")
    assert abs(float(text[:-2]) - 100 * share) <= 0.05 + 1e-6, (text, share)


class Page:
    """A viewer page opened from disk, recording errors and network requests."""

    def __init__(self, browser, html_path: Path, viewport=(1280, 800)):
        self.errors: list[str] = []
        self.requests: list[str] = []
        self.context = browser.new_context(
            viewport={"width": viewport[0], "height": viewport[1]}, device_scale_factor=1
        )
        self.page = self.context.new_page()
        self.page.on("console", lambda m: self.errors.append(m.text) if m.type == "error" else None)
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.on("request", lambda r: self.requests.append(r.url))
        self.page.goto(html_path.resolve().as_uri())
        self.page.wait_for_function("window.beaconswarmViewer !== undefined")

    def state(self) -> dict:
        return self.page.evaluate("window.beaconswarmViewer.state()")

    def seek(self, t: float) -> dict:
        return self.page.evaluate("t => window.beaconswarmViewer.seek(t)", t)

    def pixel(self, px: float, py: float) -> list[int]:
        return self.page.evaluate(
            """([x, y]) => Array.from(document.getElementById('view').getContext('2d')
                 .getImageData(Math.round(x), Math.round(y), 1, 1).data)""",
            [px, py],
        )


# ---------------------------------------------------------------- fixtures


@pytest.fixture(scope="module")
def browser():
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        yield b
        b.close()


@pytest.fixture(scope="module")
def fixture_result() -> dict:
    return make_fixture_result()


@pytest.fixture(scope="module")
def fixture_html(tmp_path_factory, fixture_result) -> Path:
    return write_replay_html(fixture_result, tmp_path_factory.mktemp("v") / "replay.html")


@pytest.fixture()
def page(browser, fixture_html):
    p = Page(browser, fixture_html)
    yield p
    p.context.close()


# ---------------------------------------------------------------- writer tests


def test_write_returns_path_and_creates_parents(tmp_path, fixture_result):
    out = write_replay_html(fixture_result, tmp_path / "a" / "b" / "r.html", title="T & <x>")
    assert out == tmp_path / "a" / "b" / "r.html"
    text = out.read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>")
    assert "<title>T &amp; &lt;x&gt;</title>" in text


def test_page_is_self_contained(fixture_result):
    text = render_replay_html(fixture_result)
    assert not re.search(r"<(script|img|iframe)[^>]*\bsrc\s*=", text, re.I)
    assert not re.search(r"<link\b", text, re.I)
    assert "@import" not in text and "url(" not in text
    assert "http://" not in text and "https://" not in text
    assert "{{" not in text and "/*{{" not in text


def test_embedded_data_cannot_close_its_script(fixture_result):
    result = dict(fixture_result, end_reason="</script><script>alert(1)</script>")
    text = render_replay_html(result)
    assert text.lower().count("</script>") == 2  # the data element and the viewer script


def test_missing_replay_is_a_clear_error(fixture_result):
    result = {k: v for k, v in fixture_result.items() if k != "replay"}
    with pytest.raises(ValueError, match="replay_hz"):
        render_replay_html(result)


def test_frame_that_breaks_the_contract_is_rejected(fixture_result):
    replay = json.loads(json.dumps(fixture_result["replay"]))
    replay["frames"][3]["x"].pop()
    with pytest.raises(ValueError, match="frame 3: 'x' has 4 values, expected 5"):
        render_replay_html(dict(fixture_result, replay=replay))


def test_unknown_replay_version_is_rejected(fixture_result):
    replay = dict(fixture_result["replay"], version=2)
    with pytest.raises(ValueError, match="version 2"):
        render_replay_html(dict(fixture_result, replay=replay))


def test_embedded_replay_is_much_smaller_than_the_raw_json(fixture_result):
    raw = len(json.dumps(fixture_result["replay"], separators=(",", ":")))
    assert len(render_replay_html(fixture_result)) - _page_overhead() < raw / 3


def embedded_payload(text: str) -> dict:
    """The JSON payload a page embeds."""
    match = re.search(r'<script id="bs-data" type="application/json">(.*?)</script>', text, re.S)
    assert match
    return json.loads(match.group(1))


def test_page_over_budget_keeps_fewer_frames_but_all_coverage(fixture_result):
    full = render_replay_html(fixture_result, max_bytes=None)
    budget = _page_overhead() + (len(full) - _page_overhead()) // 2
    text = render_replay_html(fixture_result, max_bytes=budget)
    assert len(text.encode("utf-8")) <= budget
    data = embedded_payload(text)["replay"]
    frames = fixture_result["replay"]["frames"]
    assert data["step"] > 1 and data["n"] < len(frames)
    assert sum(data["t"]) == round(1000 * frames[-1]["t"])  # the last frame is kept
    assert sum(len(cells) for cells in data["cov"]) == seen_up_to(fixture_result["replay"], 80)


def _page_overhead() -> int:
    """Size of the page around the embedded data (template, script, style)."""
    tiny = make_fixture_result(duration_s=0.0)
    return len(render_replay_html(tiny))


# ---------------------------------------------------------------- browser tests


def test_page_loads_offline_without_console_errors(page, fixture_html):
    state = page.state()
    assert page.errors == []
    assert page.requests == [fixture_html.resolve().as_uri()]
    assert state["frames"] == 81 and state["duration"] == pytest.approx(20.0)
    assert state["playing"] is False


@pytest.mark.parametrize("t", [0.0, 2.5, 5.0, 9.75, 12.0, 16.0, 20.0])
def test_drawn_robots_match_the_replay_at_frame_times(page, fixture_result, t):
    frames = fixture_result["replay"]["frames"]
    k = round(t * HZ)
    state = page.seek(t)
    assert state["frame"] == k and state["t"] == pytest.approx(t)
    assert_robots_match(state, frames[k])
    assert page.errors == []


def test_between_frames_positions_interpolate_and_states_hold(page, fixture_result):
    frames = fixture_result["replay"]["frames"]
    state = page.seek(2.5 + 0.125)  # halfway between frames 10 and 11
    assert state["frame"] == 10
    for r in state["robots"]:
        i = r["i"]
        mid = (frames[10]["x"][i] + frames[11]["x"][i]) / 2
        assert abs(r["x"] - mid) <= POS_TOL_M
        assert r["state"] == frames[10]["state"][i]


def test_panel_shows_the_frame_metrics(page, fixture_result):
    frame = fixture_result["replay"]["frames"][40]
    page.seek(10.0)
    panel = page.state()["panel"]
    assert panel["time"] == "10.0 s"
    assert_percent(panel["coverage"], frame["coverage"])
    assert panel["collisions"] == str(frame["collisions"])
    assert panel["flying"] == str(frame["flying"])
    assert panel["energy"] == f"{frame['energy_j']:.0f} J"
    assert page.page.inner_text("#p-coverage") == panel["coverage"]


FAILED = 4  # a failed robot's state code


def _rgb(colour: str) -> list[int]:
    """'#rrggbb' as [r, g, b]."""
    return [int(colour[j : j + 2], 16) for j in (1, 3, 5)]


def assert_colour(page: Page, x: float, y: float, colour: str, what: object) -> None:
    """The canvas pixel at (x, y) is `colour` (within antialiasing)."""
    rgba = page.pixel(x, y)
    close = all(abs(a - b) <= 6 for a, b in zip(rgba[:3], _rgb(colour), strict=True))
    assert close, (what, rgba, colour)


def painted_states(page: Page, state: dict) -> set[int]:
    """Check the canvas colour of every robot no other robot overlaps.

    A robot's disc is its state's colour at its centre; a failed robot's disc is that colour
    beside its centre, and its centre is the red of the cross drawn over it.
    """
    colours = page.page.evaluate("window.beaconswarmViewer.colors")
    checked = set()
    for r in state["robots"]:
        others = [o for o in state["robots"] if o["i"] != r["i"]]
        if any(math.hypot(o["px"] - r["px"], o["py"] - r["py"]) < r["r"] + o["r"] for o in others):
            continue
        expected = colours["states"][r["state"]]
        if r["state"] == FAILED:
            assert_colour(page, r["px"], r["py"], colours["failedCross"], r)
            assert_colour(page, r["px"] + 0.6 * r["r"], r["py"], expected, r)
        else:
            assert_colour(page, r["px"], r["py"], expected, r)
        checked.add(r["state"])
    return checked


@pytest.mark.parametrize("t", [1.0, 12.0, 17.0])  # waiting; beacons and explorers; redeploying
def test_robots_are_painted_in_their_state_colour(page, fixture_result, t):
    state = page.seek(t)
    frame = fixture_result["replay"]["frames"][round(t * HZ)]
    assert {r["state"] for r in state["robots"]} == set(frame["state"])
    assert painted_states(page, state) == set(frame["state"])


def test_robots_sit_where_they_are_on_the_drawn_map(page, fixture_result):
    state = page.seek(12.0)
    left, top, right, bottom = page.page.evaluate(
        """() => {
          const c = document.getElementById('view'), d = c.getContext('2d')
            .getImageData(0, 0, c.width, c.height).data;
          let box = [c.width, c.height, -1, -1];
          for (let y = 0; y < c.height; y++) for (let x = 0; x < c.width; x++) {
            const o = 4 * (y * c.width + x);
            if (d[o] === 0x2b && d[o + 1] === 0x30 && d[o + 2] === 0x3b) {
              box = [Math.min(box[0], x), Math.min(box[1], y),
                     Math.max(box[2], x), Math.max(box[3], y)];
            }
          }
          return box;
        }"""
    )
    width_m, height_m = len(FIXTURE_MAP[0]) * CELL_M, len(FIXTURE_MAP) * CELL_M
    assert (right - left) / width_m == pytest.approx((bottom - top) / height_m, rel=0.02)
    frame = fixture_result["replay"]["frames"][48]
    for r in state["robots"]:
        i = r["i"]
        assert abs(r["px"] - (left + frame["x"][i] / width_m * (right + 1 - left))) <= 2
        assert abs(r["py"] - (top + frame["y"][i] / height_m * (bottom + 1 - top))) <= 2


def test_coverage_overlay_holds_the_cells_seen_so_far(page, fixture_result):
    replay = fixture_result["replay"]
    fresh = [k for k, f in enumerate(replay["frames"]) if f["cov_new"]]
    assert len(fresh) >= 3
    for k in fresh:  # forwards frame by frame, then jumping back from the end
        for before in (k - 1, len(replay["frames"]) - 1):
            page.seek(replay["frames"][before]["t"])
            page.seek(replay["frames"][k]["t"])
            drawn = page.page.evaluate("window.beaconswarmViewer.coverageLayerCells()")
            assert drawn == seen_up_to(replay, k) > 0, (before, k)
            assert page.state()["coverageCellsDrawn"] == drawn


def test_hop_count_toggle_labels_forwards_or_reverse(page, fixture_result):
    frame = fixture_result["replay"]["frames"][60]
    page.seek(15.0)
    assert {r["label"] for r in page.state()["robots"]} == {0}
    for value, key in (("fwd", "fwd"), ("rev", "rev")):
        page.page.check(f"input[name=hops][value={value}]")
        state = page.state()
        assert state["hops"] == value
        for r in state["robots"]:
            assert r["label"] == frame[key][r["i"]]
    page.page.check("input[name=hops][value=none]")
    assert {r["label"] for r in page.state()["robots"]} == {0}


def test_play_advances_time_and_space_pauses(page):
    page.seek(0.0)
    page.page.select_option("#speed", "4")
    page.page.click("#play")
    page.page.wait_for_timeout(600)
    running = page.state()
    assert running["playing"] is True and running["t"] > 0.0
    page.page.keyboard.press("Space")
    paused = page.state()
    page.page.wait_for_timeout(300)
    assert paused["playing"] is False
    assert page.state()["t"] == paused["t"] >= running["t"]
    page.page.keyboard.press("Space")
    assert page.state()["playing"] is True
    assert page.errors == []


def test_playback_speed_bounds_the_advance(page):
    page.seek(0.0)
    page.page.select_option("#speed", "0.5")
    assert page.state()["speed"] == 0.5
    t, wall_s = page.page.evaluate(
        """async () => {
          const v = window.beaconswarmViewer, start = performance.now();
          v.play();
          await new Promise(done => setTimeout(done, 800));
          const t = v.pause().t;
          return [t, (performance.now() - start) / 1000];
        }"""
    )
    assert 0.0 < t <= 0.5 * wall_s + 1e-6  # never faster than the chosen speed


def test_space_on_the_focused_play_button_toggles_once(page):
    page.page.focus("#play")
    page.page.keyboard.press("Space")
    assert page.state()["playing"] is True
    page.page.keyboard.press("Space")
    assert page.state()["playing"] is False


def test_playing_stops_at_the_end(page):
    page.seek(19.5)
    page.page.select_option("#speed", "64")
    page.page.click("#play")
    page.page.wait_for_function("!window.beaconswarmViewer.state().playing", timeout=5000)
    assert page.state()["t"] == pytest.approx(20.0)


def test_slider_seeks(page, fixture_result):
    frames = fixture_result["replay"]["frames"]
    box = page.page.locator("#slider").bounding_box()
    page.page.mouse.click(box["x"] + 0.5 * box["width"], box["y"] + box["height"] / 2)
    state = page.state()
    assert abs(state["frame"] - 40) <= 3
    assert state["t"] == pytest.approx(frames[state["frame"]]["t"])
    assert page.page.input_value("#slider") == str(state["frame"])
    assert_robots_match(state, frames[state["frame"]])


def test_hovering_a_robot_names_it(page, fixture_result):
    state = page.seek(16.0)
    robot = next(r for r in state["robots"] if r["i"] == 2)
    box = page.page.locator("#view").bounding_box()
    page.page.mouse.move(box["x"] + robot["px"], box["y"] + robot["py"])
    tip = page.page.locator("#tip")
    assert tip.is_visible()
    assert tip.inner_text().startswith("robot 2 · beacon · (22.5, 4.5, 2.8) m · fwd 3 rev 124")
    page.page.mouse.move(box["x"] + 2, box["y"] + 2)
    assert not tip.is_visible()


def test_arrow_keys_step_frames(page):
    page.seek(5.0)
    page.page.keyboard.press("ArrowRight")
    assert page.state()["frame"] == 21
    page.page.keyboard.press("Shift+ArrowLeft")
    assert page.state()["frame"] == 11


def test_thinned_page_ends_on_the_last_frame(browser, tmp_path, fixture_result):
    full = len(render_replay_html(fixture_result, max_bytes=None))
    html_path = write_replay_html(fixture_result, tmp_path / "thin.html", max_bytes=full // 2)
    p = Page(browser, html_path)
    try:
        frames = fixture_result["replay"]["frames"]
        state = p.seek(1e9)
        assert state["frames"] < len(frames)
        assert state["t"] == pytest.approx(frames[-1]["t"])
        assert_robots_match(state, frames[-1])
        cells = p.page.evaluate("window.beaconswarmViewer.coverageLayerCells()")
        assert cells == seen_up_to(fixture_result["replay"], len(frames) - 1)
        assert "thinned" in p.page.inner_text("#summary")
        assert p.errors == []
    finally:
        p.context.close()


FAIL_AT = 18.0  # in the failure fixture, beacon 2 fails then and falls to the floor


@pytest.fixture(scope="module")
def failed_html(tmp_path_factory, fixture_result) -> tuple[Path, dict]:
    """The fixture replay with beacon 2 failed from FAIL_AT on (on the floor, state 4)."""
    result = json.loads(json.dumps(fixture_result))
    for frame in result["replay"]["frames"]:
        if frame["t"] >= FAIL_AT:
            frame["state"][2], frame["dir"][2], frame["fwd"][2], frame["rev"][2] = FAILED, -1, 0, 0
            frame["z"][2] = 0.0
    result["faults"] = {"beacon_failures": 1, "explorer_failures": 0, "detections": 1,
                        "false_detections": 0, "repairs": 0, "repair_times_s": [],
                        "disconnected_s": 2.0, "failed": [
                            {"id": 2, "t_s": FAIL_AT, "x": 22.5, "y": 4.5, "role": "beacon"}]}
    path = write_replay_html(result, tmp_path_factory.mktemp("failed") / "replay.html")
    return path, result


def test_a_failed_robot_is_drawn_named_and_counted(browser, failed_html):
    html_path, result = failed_html
    frames = result["replay"]["frames"]
    p = Page(browser, html_path)
    try:
        before = p.seek(FAIL_AT - 0.5)
        assert before["failed"] == 0 and before["panel"]["failed"] == "0"
        state = p.seek(FAIL_AT + 1.0)
        assert_robots_match(state, frames[round((FAIL_AT + 1.0) * HZ)])
        failed = [r for r in state["robots"] if r["state"] == FAILED]
        assert [r["i"] for r in failed] == [2] and failed[0]["name"] == "failed"
        assert state["failed"] == 1 and p.page.inner_text("#p-failed") == "1"
        assert FAILED in painted_states(p, state)
        assert failed[0]["label"] == 0  # no hop-count label on a failed robot
        names = p.page.evaluate("window.beaconswarmViewer.colors.names")
        assert names[FAILED] == "failed"
        assert "1 failed, 0 repaired" in p.page.inner_text("#summary")
        box = p.page.locator("#view").bounding_box()
        p.page.mouse.move(box["x"] + failed[0]["px"], box["y"] + failed[0]["py"])
        assert p.page.inner_text("#tip").startswith("robot 2 · failed · (22.5, 4.5, 0.0) m")
        assert p.errors == []
    finally:
        p.context.close()


def test_the_legend_shows_a_failed_robot(browser, failed_html):
    p = Page(browser, failed_html[0])
    try:
        colours = p.page.evaluate("window.beaconswarmViewer.colors")
        found = p.page.evaluate(
            """([grey, red]) => {
              const c = document.getElementById('legend'), d = c.getContext('2d')
                .getImageData(0, 0, c.width, c.height).data;
              const near = (o, hex) => [1, 3, 5].every((j, k) =>
                Math.abs(d[o + k] - parseInt(hex.slice(j, j + 2), 16)) <= 6);
              let seen = [false, false];
              for (let o = 0; o < d.length; o += 4) {
                if (d[o + 3] === 255 && near(o, grey)) seen[0] = true;
                if (d[o + 3] === 255 && near(o, red)) seen[1] = true;
              }
              return seen;
            }""",
            [colours["states"][FAILED], colours["failedCross"]],
        )
        assert found == [True, True]
    finally:
        p.context.close()


# ---------------------------------------------------------------- against the real core

DEMO_SEED = 1  # `beaconswarm demo`'s default seed


@pytest.fixture(scope="module")
def demo_result() -> dict:
    from beaconswarm import core

    text = core.generate_map("mixed", DEMO_SEED)
    config = {"map": text, "robots": 20, "ilp_s": 6.0, "seed": DEMO_SEED, "replay_hz": 4.0}
    return core.run_trial(config)


@pytest.fixture(scope="module")
def demo_html(tmp_path_factory, demo_result) -> Path:
    return write_replay_html(demo_result, tmp_path_factory.mktemp("demo") / "replay.html")


def test_default_demo_page_is_small_and_complete(demo_html, demo_result):
    text = demo_html.read_text(encoding="utf-8")
    assert len(text.encode("utf-8")) < 5_000_000
    data = embedded_payload(text)["replay"]
    assert data["step"] == 1 and data["n"] == len(demo_result["replay"]["frames"])


def test_real_trial_is_drawn_as_replayed(browser, demo_html, demo_result):
    replay = demo_result["replay"]
    frames = replay["frames"]
    p = Page(browser, demo_html)
    try:
        seen_states: set[int] = set()
        for frac in (0.0, 0.1, 0.25, 0.4, 0.5, 0.75, 0.9, 1.0):
            k = round(frac * (len(frames) - 1))
            state = p.seek(frames[k]["t"])
            assert state["frame"] == k
            assert_robots_match(state, frames[k])
            seen_states |= painted_states(p, state)
            assert_percent(state["panel"]["coverage"], frames[k]["coverage"])
            cells = p.page.evaluate("window.beaconswarmViewer.coverageLayerCells()")
            assert cells == seen_up_to(replay, k)
        assert {1, 2} <= seen_states
        assert_percent(p.state()["panel"]["coverage"], frames[-1]["coverage"])
        assert p.errors == [] and p.requests == [demo_html.resolve().as_uri()]
    finally:
        p.context.close()


def test_real_trial_plays(browser, demo_html):
    p = Page(browser, demo_html)
    try:
        p.page.click("#play")
        p.page.wait_for_timeout(500)
        state = p.state()
        assert state["playing"] and state["t"] > 0.0 and state["frame"] > 0
        assert p.errors == []
    finally:
        p.context.close()


FAULTY = {"beacon_per_h": 10.0, "explorer_per_h": 5.0}  # per hour: robots fail in this search


def test_real_trial_with_failures_draws_and_counts_the_failed(browser, tmp_path):
    from beaconswarm import core

    text = core.generate_map("corridor", 3)
    result = core.run_trial({"map": text, "robots": 20, "ilp_s": 6.0, "seed": 3,
                             "replay_hz": 4.0, "model": {"faults": FAULTY}})
    failed = result["faults"]["failed"]
    assert failed, "no robot failed: raise FAULTY"
    frames = result["replay"]["frames"]
    html_path = write_replay_html(result, tmp_path / "faulty.html")
    p = Page(browser, html_path)
    try:
        first = min(f["t_s"] for f in failed)
        assert p.seek(first - 0.5)["failed"] == 0
        state = p.seek(1e9)
        assert_robots_match(state, frames[-1])
        assert state["failed"] == len(failed) == sum(s == FAILED for s in frames[-1]["state"])
        assert state["panel"]["failed"] == str(len(failed))
        drawn = {r["i"]: r for r in state["robots"]}
        colours = p.page.evaluate("window.beaconswarmViewer.colors")
        for f in failed:  # each lies where it failed, drawn as failed
            r = drawn[f["id"]]
            assert r["state"] == FAILED and r["name"] == "failed"
            assert abs(r["x"] - f["x"]) <= 0.01 and abs(r["y"] - f["y"]) <= 0.01
            # Its cross is drawn over beacons (a replacement often hangs right above it),
            # under robots on the ground or in the air only.
            over = [o for o in state["robots"] if o["state"] in (0, 1) and o["i"] != r["i"]
                    and math.hypot(o["px"] - r["px"], o["py"] - r["py"]) < r["r"] + o["r"]]
            if not over:
                assert_colour(p, r["px"], r["py"], colours["failedCross"], r)
        painted_states(p, state)  # every robot no other overlaps is in its state's colour
        assert f"{len(failed)} failed" in p.page.inner_text("#summary")
        assert p.errors == []
    finally:
        p.context.close()


def _cli(*args: str) -> subprocess.CompletedProcess:
    """Run the command line as users do."""
    env = dict(os.environ, PYTHONPATH=str(REPO / "python"))
    return subprocess.run(
        [sys.executable, "-m", "beaconswarm", *args],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
        check=False,
    )


@pytest.mark.parametrize(
    "args",
    [
        ("demo", "--out", "{tmp}"),
        ("run", "corridor", "--seed", "3", "--replay", "{tmp}/replay.html"),
        ("run", "open", "--seed", "2", "--beacon-mode", "hover", "--replay", "{tmp}/replay.html"),
    ],
)
def test_command_line_writes_a_working_replay(browser, tmp_path, args):
    done = _cli(*(a.format(tmp=tmp_path) for a in args))
    assert done.returncode == 0, done.stderr
    html_path = tmp_path / "replay.html"
    assert html_path.stat().st_size < 5_000_000
    p = Page(browser, html_path)
    try:
        state = p.seek(1e9)
        assert state["frames"] > 1 and state["robots"]
        assert p.errors == [] and p.requests == [html_path.resolve().as_uri()]
    finally:
        p.context.close()


def test_screenshot_for_people(browser, demo_html, demo_result):
    p = Page(browser, demo_html, viewport=(1400, 860))
    try:
        p.page.check("input[name=hops][value=fwd]")
        p.seek(0.45 * demo_result["sim_time_s"])
        SCREENSHOT.parent.mkdir(parents=True, exist_ok=True)
        p.page.screenshot(path=str(SCREENSHOT))
        assert p.errors == []
    finally:
        p.context.close()
    assert SCREENSHOT.stat().st_size > 20_000


# ---------------------------------------------------------------- trails, the 3-D view, PNG

VIEW_3D = 'input[name=view][value="3d"]'
SCREENSHOT_3D = REPO / "docs" / "images" / "viewer-3d.png"


def _blue_excess(page: Page, x: float, y: float) -> int:
    """How much bluer than red a canvas pixel is (an explorer's trail is blue)."""
    r, _, b, _ = page.pixel(x, y)
    return b - r


def test_trails_draw_each_explorers_recent_path(page, fixture_result):
    frames = fixture_result["replay"]["frames"]
    state = page.seek(5.0)
    assert state["show"]["trails"] is True and state["trailSegments"] > 0
    flying = {r["i"] for r in state["robots"] if r["state"] == 1}
    assert flying == {1, 2}
    x, y = page.page.evaluate("([x, y]) => window.beaconswarmViewer.project(x, y, 0)",
                              [frames[12]["x"][1], frames[12]["y"][1]])  # robot 1, 2 s ago
    assert all(math.hypot(r["px"] - x, r["py"] - y) > r["r"] + 3 for r in state["robots"])
    with_trail = _blue_excess(page, x, y)
    page.page.uncheck("#show-trails")
    off = page.state()
    assert off["trailSegments"] == 0 and off["show"]["trails"] is False
    assert with_trail > _blue_excess(page, x, y) + 40
    page.page.check("#show-trails")
    assert page.seek(1.0)["trailSegments"] > 0  # robot 1 flies from t = 0
    assert page.seek(20.0)["trailSegments"] > 0 and page.errors == []


def test_the_3d_view_draws_heights(page, fixture_result):
    top = {r["i"]: (r["px"], r["py"]) for r in page.seek(12.0)["robots"]}
    page.page.check(VIEW_3D)
    state = page.state()
    assert state["view"] == "3d" and state["ceiling"] == 3 and state["zScale"] >= 1
    assert_robots_match(state, fixture_result["replay"]["frames"][48])
    lifts = []
    for r in state["robots"]:
        px, py = page.page.evaluate("a => window.beaconswarmViewer.project(...a)",
                                    [r["x"], r["y"], r["z"]])
        assert abs(r["px"] - px) < 0.01 and abs(r["py"] - py) < 0.01
        gx, gy = page.page.evaluate("a => window.beaconswarmViewer.project(...a)",
                                    [r["x"], r["y"], 0])
        assert abs(r["gx"] - gx) < 0.01 and abs(r["gy"] - gy) < 0.01
        assert r["gx"] == pytest.approx(r["px"], abs=0.01)  # straight up on the screen
        lifts.append((r["z"], r["gy"] - r["py"]))
    per_m = [lift / z for z, lift in lifts]
    assert max(per_m) == pytest.approx(min(per_m), rel=1e-6) and per_m[0] > 5  # px per metre up
    assert {1, 2} <= painted_states(page, state)
    assert any((r["px"], r["py"]) != top[r["i"]] for r in state["robots"])
    assert page.errors == []


def test_the_3d_view_shows_the_climb(page):
    page.page.check(VIEW_3D)
    lifts = []
    for t in (9.0, 9.5, 10.0, 10.5, 11.0):  # robot 4 takes off at 9 s and climbs for 2 s
        r = next(r for r in page.seek(t)["robots"] if r["i"] == 4)
        lifts.append(r["gy"] - r["py"])
    assert lifts == sorted(lifts) and lifts[-1] > lifts[0] + 20
    ceiling = next(r for r in page.state()["robots"] if r["i"] == 1)  # a ceiling beacon
    assert ceiling["gy"] - ceiling["py"] > lifts[-1]


def test_the_3d_view_names_a_hovered_robot_and_returns_to_the_top(page):
    state = page.seek(16.0)
    page.page.check(VIEW_3D)
    robot = next(r for r in page.state()["robots"] if r["i"] == 2)
    box = page.page.locator("#view").bounding_box()
    page.page.mouse.move(box["x"] + robot["px"], box["y"] + robot["py"])
    assert page.page.inner_text("#tip").startswith("robot 2 · beacon · (22.5, 4.5, 2.8) m")
    page.page.check("input[name=view][value=top]")
    back = page.state()
    assert back["view"] == "top"
    assert [(r["px"], r["py"]) for r in back["robots"]] == [
        (r["px"], r["py"]) for r in state["robots"]]


def _png_size(data: bytes) -> tuple[int, int]:
    """A PNG's width and height, from its header."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


def test_the_png_button_saves_the_view_as_drawn(page):
    page.seek(12.0)
    page.page.check(VIEW_3D)
    with page.page.expect_download() as download:
        page.page.click("#save-png")
    saved = download.value
    assert saved.suggested_filename == "beaconswarm-t12.0s-3d.png"
    size = page.page.evaluate("[document.getElementById('view').width, "
                              "document.getElementById('view').height]")
    assert _png_size(Path(saved.path()).read_bytes()) == tuple(size)
    assert page.errors == [] and all(u.startswith(("file:", "blob:")) for u in page.requests)


def test_screenshot_of_the_3d_view(browser, demo_html, demo_result):
    p = Page(browser, demo_html, viewport=(1400, 860))
    try:
        p.page.check("input[name=hops][value=fwd]")
        p.page.check(VIEW_3D)
        state = p.seek(0.45 * demo_result["sim_time_s"])
        assert state["view"] == "3d" and {1, 2} <= {r["state"] for r in state["robots"]}
        p.page.screenshot(path=str(SCREENSHOT_3D))
        assert p.errors == []
    finally:
        p.context.close()
    assert SCREENSHOT_3D.stat().st_size > 20_000


SCREENSHOT_SNAPSHOT = REPO / "docs" / "images" / "snapshot.png"


def test_a_vector_snapshot_opens_in_the_browser(browser, tmp_path, demo_result):
    from beaconswarm.pictures import Track, save_snapshot

    track = Track.from_replay(demo_result["replay"], demo_result)
    t = 0.45 * demo_result["sim_time_s"]
    svg = save_snapshot(track, t, tmp_path / "snapshot.svg")
    context = browser.new_context(viewport={"width": 900, "height": 1200}, device_scale_factor=1)
    try:
        page = context.new_page()
        errors: list[str] = []
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.goto(svg.resolve().as_uri())
        texts = [x.strip() for x in page.locator("text").all_text_contents()]
        assert any(text.startswith(f"t = {t:.1f} s") for text in texts)
        k = track.frame_at(t)
        hops = sorted(int(track.arrays.fwd[k][i]) for i in range(track.arrays.fwd.shape[1])
                      if track.arrays.state[k][i] in (2, 3) and track.arrays.fwd[k][i] > 0)
        assert sorted(int(x) for x in texts if x.isdigit()) == hops
        page.locator("svg").screenshot(path=str(SCREENSHOT_SNAPSHOT))
        assert errors == []
    finally:
        context.close()
    assert SCREENSHOT_SNAPSHOT.stat().st_size > 20_000


@pytest.fixture(scope="module")
def swarm_2000(tmp_path_factory) -> tuple[Path, dict]:
    """A short trial of 2,000 robots, all flying (the benchmark's workload), as a page."""
    from beaconswarm import core

    text = core.generate_map("open", 2, open_width=20, open_height=20)
    result = core.run_trial({"map": text, "robots": 2000, "seed": 2, "replay_hz": 2.0,
                             "time_cap_s": 20.0, "model": {"launch": {"policy": "bench_scatter"}}})
    return write_replay_html(result, tmp_path_factory.mktemp("big") / "big.html"), result


def test_a_2000_robot_replay_plays_in_both_views(browser, swarm_2000):
    html_path, result = swarm_2000
    frames = result["replay"]["frames"]
    p = Page(browser, html_path)
    try:
        for view in ("top", "3d"):
            p.page.evaluate("v => window.beaconswarmViewer.setView(v)", view)
            assert p.page.is_checked(f'input[name=view][value="{view}"]')
            state = p.seek(frames[20]["t"])
            assert state["view"] == view and len(state["robots"]) == 2001
            assert_robots_match(state, frames[20])
            assert state["trailSegments"] > 1000
        p.seek(0.0)
        p.page.click("#play")
        p.page.wait_for_timeout(500)
        assert p.state()["t"] > 0.0 and p.errors == []
    finally:
        p.context.close()


def test_a_2000_robot_replay_exports(swarm_2000, tmp_path):
    html_path, result = swarm_2000
    done = _cli("replay", "export", str(html_path), "--video", str(tmp_path / "big.gif"),
                "--size", "320x240", "--speed", "10")
    assert done.returncode == 0, done.stderr
    from PIL import Image

    with Image.open(tmp_path / "big.gif") as gif:
        assert gif.size == (320, 240) and gif.n_frames == 1 + math.ceil(
            result["sim_time_s"] / 1.0 - 1e-9)
