"""Floor plans from files: ROS map YAML with PGM or PNG, plain images, polygons (JSON and
GeoJSON), the base point, their one-line errors, and real trials on them."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image, ImageDraw

from beaconswarm import core
from beaconswarm.api import TrialConfig
from beaconswarm.errors import UserError
from beaconswarm.plans import load_map_file, occupancy_of_grid, read_occupancy
from beaconswarm.study.config import load_study

REPO = Path(__file__).resolve().parents[1]
MAPS = REPO / "experiments" / "maps"
ROS_YAML = ("image: {image}\nresolution: {res}\norigin: [{ox}, {oy}, 0.0]\nnegate: 0\n"
            "occupied_thresh: 0.65\nfree_thresh: 0.196\n")


def l_corridor_at_30(tmp_path: Path, suffix: str = "pgm") -> tuple[Path, tuple[float, float]]:
    """An L of 2.8 m corridors turned by 30 degrees, drawn with Pillow as a ROS map (the way
    any tool writes one: 254 free, 0 occupied, 205 unknown), and a base on its floor."""
    res, side = 0.05, 900
    img = Image.new("L", (side, side), 205)
    draw = ImageDraw.Draw(img)
    a = math.radians(30)
    turn = lambda x, y: (450 + (x * math.cos(a) - y * math.sin(a)) / res,  # noqa: E731
                         450 - (x * math.sin(a) + y * math.cos(a)) / res)
    outline = [(-15, -1.6), (8, -1.6), (8, 8), (4.8, 8), (4.8, 1.6), (-15, 1.6)]
    draw.polygon([turn(x, y) for x, y in outline], fill=0)
    inner = [(-14.8, -1.4), (7.8, -1.4), (7.8, 7.8), (5.0, 7.8), (5.0, 1.4), (-14.8, 1.4)]
    draw.polygon([turn(x, y) for x, y in inner], fill=254)
    image = tmp_path / f"l30.{suffix}"
    img.save(image)
    yaml = tmp_path / "l30.yaml"
    yaml.write_text(ROS_YAML.format(image=image.name, res=res, ox=-22.5, oy=-22.5))
    return yaml, (-12 * math.cos(a), -12 * math.sin(a))  # 12 m along the first leg


def point(base: tuple[float, float]) -> str:
    """A base as the --base flag takes it."""
    return f"--base={base[0]:.3f},{base[1]:.3f}"


def test_an_l_corridor_at_30_degrees_written_by_pillow_loads_and_runs(tmp_path, cli):
    yaml, base = l_corridor_at_30(tmp_path)
    done = cli("run", "--map", str(yaml), point(base), "--json", check=True)
    r = json.loads(done.stdout)
    assert r["wall_violations"] == 0
    assert 0 < r["coverage"] < 1
    stats = json.loads(cli("env", "stats", "--map", str(yaml), point(base), "--json",
                           check=True).stdout)
    assert stats["floor_m2"] == pytest.approx(2.8 * 23 + 2.8 * (9.4 - 2.8), rel=0.03)
    assert stats["unreachable_m2"] == 0
    assert 0 < stats["flyable_m2"] < stats["floor_m2"]
    assert stats["reach_m"] > 20


def test_png_and_pgm_and_the_polygons_give_the_same_raster(tmp_path):
    pgm, base = l_corridor_at_30(tmp_path, "pgm")
    png = tmp_path / "png.yaml"
    Image.open(tmp_path / "l30.pgm").save(tmp_path / "l30.png")
    png.write_text(pgm.read_text().replace("l30.pgm", "l30.png"))
    assert load_map_file(pgm, base).digest() == load_map_file(png, base).digest()
    office_yaml = load_map_file(MAPS / "office.yaml", (18.0, 7.2))
    office_json = load_map_file(MAPS / "office.json", (18.0, 7.2))
    assert office_yaml.runs == office_json.runs
    assert office_yaml.origin == pytest.approx(office_json.origin)


def test_ros_map_rules_unknown_is_wall_negate_and_scale(tmp_path):
    shades = np.array([[254, 205, 0, 100]], dtype=np.uint8)  # free, unknown, occupied, ~0.6
    Image.fromarray(shades, mode="L").save(tmp_path / "m.pgm")
    for negate, mode, want in ((0, "trinary", [True, False, False, False]),
                               (1, "trinary", [False, False, True, False])):
        y = tmp_path / f"m{negate}.yaml"
        y.write_text(ROS_YAML.format(image="m.pgm", res=0.1, ox=0, oy=0)
                     .replace("negate: 0", f"negate: {negate}") + f"mode: {mode}\n")
        assert read_occupancy(y).free[0].tolist() == want
    rgba = np.zeros((1, 2, 4), dtype=np.uint8)
    rgba[0, :, :3], rgba[0, :, 3] = 254, (255, 100)  # the second pixel half transparent
    Image.fromarray(rgba, mode="RGBA").save(tmp_path / "a.png")
    y = tmp_path / "a.yaml"
    y.write_text(ROS_YAML.format(image="a.png", res=0.1, ox=0, oy=0) + "mode: scale\n")
    assert read_occupancy(y).free[0].tolist() == [True, False]


BAD_YAML = {
    "resolution": ("resolution: 0.05\n", "", "resolution: missing"),
    "image": ("image: l30.pgm", "image: nowhere.pgm", "image: ", "no such plan image"),
    "occupied_thresh": ("occupied_thresh: 0.65", "occupied_thresh: 1.5",
                        "occupied_thresh: expected a number from 0 to 1"),
    "free_thresh": ("free_thresh: 0.196", "free_thresh: 0.8", "is not below occupied_thresh"),
    "mode": ("negate: 0\n", "negate: 0\nmode: raw\n", "raw is not supported"),
    "yaml": ("negate: 0\n", "negate: [0\n", "not valid YAML"),
}


@pytest.mark.parametrize("case", sorted(BAD_YAML))
def test_a_bad_ros_yaml_is_one_line_naming_the_file_and_field(tmp_path, cli, case):
    yaml, base = l_corridor_at_30(tmp_path)
    old, new, *words = BAD_YAML[case]
    yaml.write_text(yaml.read_text().replace(old, new))
    done = cli("run", "--map", str(yaml), point(base))
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in done.stderr
    assert str(yaml) in lines[0] and all(w in lines[0] for w in words), lines[0]


def test_a_base_in_a_wall_or_off_the_plan_or_too_near_a_wall_is_refused(tmp_path, cli):
    yaml, base = l_corridor_at_30(tmp_path)
    for where, words in (((0.0, 10.0), "inside a wall"), ((100.0, 0.0), "outside the plan")):
        done = cli("run", "--map", str(yaml), point(where))
        assert done.returncode == 2 and words in done.stderr, done.stderr
        assert len(done.stderr.strip().splitlines()) == 1
    # 1.2 m across the corridor from the axis: on the floor, 0.2 m from the wall
    a = math.radians(30)
    near = (base[0] - 1.2 * math.sin(a), base[1] + 1.2 * math.cos(a))
    done = cli("run", "--map", str(yaml), point(near))
    assert done.returncode == 2 and "does not fit" in done.stderr, done.stderr
    assert "needs the base" in cli("run", "--map", str(yaml)).stderr


def test_a_plan_over_the_raster_limit_names_the_variable_that_raises_it(tmp_path):
    yaml, base = l_corridor_at_30(tmp_path)
    env = {"BEACONSWARM_MAX_RASTER_CELLS": "100000", "PATH": "/usr/bin:/bin"}
    done = subprocess.run([sys.executable, "-m", "beaconswarm", "run", "--map", str(yaml),
                           point(base)], capture_output=True, text=True, cwd=REPO, env=env)
    assert done.returncode == 2
    assert "810000" in done.stderr and "BEACONSWARM_MAX_RASTER_CELLS" in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1


def test_a_plain_image_needs_its_resolution(tmp_path, cli):
    l_corridor_at_30(tmp_path)
    image = tmp_path / "l30.pgm"
    assert "--resolution" in cli("run", "--map", str(image), "--base=1,1").stderr
    yaml, base = l_corridor_at_30(tmp_path)
    # the image alone: its south-west corner at 0, 0 (the YAML put it at -22.5, -22.5)
    moved = (base[0] + 22.5, base[1] + 22.5)
    done = cli("run", "--map", str(image), "--resolution", "0.05", point(moved), "--json",
               check=True)
    assert json.loads(done.stdout)["wall_violations"] == 0


def test_geojson_walls_and_pillars(tmp_path):
    doc = {"type": "FeatureCollection", "wall_thickness_m": 0.2, "features": [
        {"type": "Feature", "properties": {},
         "geometry": {"type": "LineString",
                      "coordinates": [[0, 0], [12, 0], [12, 9], [0, 9], [0, 0]]}},
        {"type": "Feature", "properties": {},
         "geometry": {"type": "Polygon",
                      "coordinates": [[[5, 4], [7, 4], [7, 5], [5, 5], [5, 4]]]}},
        {"type": "Feature", "properties": {"thickness_m": 0.2},  # a closet with no door
         "geometry": {"type": "LineString",
                      "coordinates": [[8, 6], [10, 6], [10, 8], [8, 8], [8, 6]]}}]}
    path = tmp_path / "hall.geojson"
    path.write_text(json.dumps(doc))
    plan = load_map_file(path, (2.0, 2.0), resolution=0.1)
    area = plan.free().sum() * 0.01
    # the hall inside its walls, less the pillar and the closet (its walls and its inside)
    assert area == pytest.approx((12 - 0.2) * (9 - 0.2) - 2 - 2.2**2, abs=0.3)
    assert plan.dropped_px * 0.01 == pytest.approx(1.8**2, abs=0.1), "the closet is not floor"
    cfg = TrialConfig(map=plan, robots=6, time_cap_s=300)
    r = cfg.run()
    assert r.wall_violations == 0 and r.coverage > 0.5
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"walls": [[[0, 0], [1, "x"]]]}))
    with pytest.raises(UserError, match=r"bad.json: walls\[0\]\[1\]"):
        load_map_file(bad, (0.5, 0.5))


def test_a_grid_building_drawn_at_5_cm_flies_as_the_grid_does():
    text = core.generate_map("mixed", 1)
    occupancy, base = occupancy_of_grid(text, 0.05)
    drawn = load_map_file(MAPS / "mixed-r00.yaml", (16.5, -31.5))  # the script's polygons
    assert drawn.runs == occupancy.place(base).runs
    for seed in (1, 2):
        grid, fine = TrialConfig(map=text, seed=seed).run(), TrialConfig(map=drawn, seed=seed).run()
        assert (fine.coverage, fine.end_reason, fine.collisions) == (
            grid.coverage, grid.end_reason, grid.collisions)
        assert fine.sim_time_s == pytest.approx(grid.sim_time_s, rel=1e-9)


def test_the_api_reads_plans_and_the_study_runs_one_trial_per_plan(tmp_path):
    cfg = TrialConfig.from_map_file(MAPS / "hall-pillars.yaml", base=(2.5, 10.0), robots=5,
                                    time_cap_s=120)
    assert cfg.check() is None and cfg.run().wall_violations == 0
    with pytest.raises(UserError, match="inside a wall"):
        TrialConfig.from_map_file(MAPS / "hall-pillars.yaml", base=(0.0, 0.0))
    study = load_study(REPO / "experiments" / "floorplans.toml", trials_override=1)
    # 11 plans, each by the paper's algorithm, the scanner, the scanner with patience, the
    # scanner with the way rules and with those and the office switches
    assert len(study.conditions) == 55
    assert all(c.plan is not None and c.family.startswith("map-") for c in study.conditions)
    from beaconswarm.study.runner import plan, trial_config

    configs = [trial_config(s) for s in plan(study)]
    results = core.run_trials(configs)
    assert all(r["wall_violations"] == 0 for r in results)
    toml = tmp_path / "s.toml"
    toml.write_text(f'name = "s"\nbase_seed = 1\ntrials = 1\n[groups.g]\n'
                    f'map = "{MAPS / "office.yaml"}"\nilp_s = [6]\n')
    with pytest.raises(UserError, match=r"groups\.g\.base: missing"):
        load_study(toml)


def test_the_committed_plans_are_what_the_script_makes(tmp_path):
    study = tmp_path / "floorplans.toml"
    subprocess.run([sys.executable, str(REPO / "scripts" / "make-floorplans.py"), "--out",
                    str(tmp_path / "maps"), "--study", str(study)], check=True,
                   capture_output=True, cwd=REPO)
    for made in sorted((tmp_path / "maps").iterdir()):
        assert made.read_bytes() == (MAPS / made.name).read_bytes(), made.name
    assert study.read_text() == (REPO / "experiments" / "floorplans.toml").read_text()


def test_audit_refuses_a_plan_in_one_line(cli):
    done = cli("audit", "--map", str(MAPS / "office.yaml"), "--base", "18,7.2")
    assert done.returncode == 2 and "3 m cells only" in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1


def test_the_scanner_bridges_the_pillared_halls_radio_gaps():
    """In the pillared hall two beacons end up just beyond radio range of each other (4.2-4.4
    m), each offering a place about 1.4 m from the other. Without the bridge
    (`scanner.bridge_gaps = false`) an explorer flies between the two until its battery is
    spent; with it, its averaged reading of the far one says the guide cannot hear it, and
    it attaches there (docs/model.md, "Scanner beacons")."""
    from beaconswarm.study.runner import plan, trial_config

    study = load_study(REPO / "experiments" / "floorplans.toml", trials_override=23)
    specs = [s for s in plan(study)
             if s.condition.group == "hall-pillars-scanner" and s.index in (13, 16, 22)]
    assert len(specs) == 3
    on = [trial_config(s) for s in specs]
    off = [{**c, "model": {**c.get("model", {}), "scanner": {"bridge_gaps": False}}} for c in on]
    results = core.run_trials(on + off)
    bridged, unbridged = results[:3], results[3:]
    assert all(r["spent_landings"] > 0 for r in unbridged), [r["spent_landings"] for r in unbridged]
    assert all(r["spent_landings"] == 0 and r["sim_time_s"] < 600 for r in bridged)
