"""A failed robot that lies under a live beacon still shows its red cross (issue 28): the
viewer draws failed robots over the beacons, and the test reads the canvas."""

from __future__ import annotations

import math

from test_viewer import FAILED, FAULTY, Page, browser, write_replay_html  # noqa: F401


def centre_colour(p: Page, r: dict) -> list[int]:
    """The canvas pixel at a robot's centre, as RGBA."""
    return p.page.evaluate(f"""(() => {{ const c = document.querySelector('canvas');
        const d = window.devicePixelRatio || 1;
        return Array.from(c.getContext('2d').getImageData({r['px']} * d, {r['py']} * d, 1, 1)
                          .data); }})()""")


def test_a_failed_robot_under_a_beacon_shows_its_cross(browser, tmp_path):  # noqa: F811
    from beaconswarm import core

    text = core.generate_map("corridor", 3)
    result = core.run_trial({"map": text, "robots": 20, "ilp_s": 6.0, "seed": 3,
                             "replay_hz": 4.0, "model": {"faults": FAULTY}})
    p = Page(browser, write_replay_html(result, tmp_path / "faulty.html"))
    try:
        cross = p.page.evaluate("window.beaconswarmViewer.colors")["failedCross"]
        red = [int(cross[i:i + 2], 16) for i in (1, 3, 5)]
        under = 0
        for t in (300.0, 400.0, 1e9):
            state = p.seek(t)
            for r in (r for r in state["robots"] if r["state"] == FAILED):
                beacons = [o for o in state["robots"] if o["state"] in (2, 3)
                           and math.hypot(o["px"] - r["px"], o["py"] - r["py"]) < r["r"] + o["r"]]
                under += bool(beacons)
                assert centre_colour(p, r)[:3] == red, (t, r["i"], beacons)
        assert under, "no failed robot lay under a beacon: pick another trial"
    finally:
        p.context.close()
