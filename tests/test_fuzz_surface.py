"""Property-based tests (Hypothesis) of the surface added since the API's fuzzing (issue
40, item 6): floor plans of arbitrary content (ROS YAML, images, polygons, GeoJSON),
Python controller pairs that return or raise anything, the vectorised and learner
environments fed arbitrary actions and seeds, pictures of damaged replays at arbitrary
video settings, and `study run --update` after arbitrary edits of a stored study.

Whatever comes in, the answer is a result or a `UserError` (one line naming what is
wrong; status 2 on the command line), and an update stores what a fresh run stores.
The suite runs a few examples per property; scripts/fuzz.sh runs them with the `fuzz`
profile: BEACONSWARM_FUZZ_EXAMPLES for plans and environments, a tenth of it for pairs
and pictures (a trial or a drawing each), a fortieth for the edits (three study runs).
"""

from __future__ import annotations

import io
import json
import os
import shutil
import sqlite3
from collections.abc import Iterator
from contextlib import contextmanager, redirect_stderr, redirect_stdout
from pathlib import Path
from typing import Any
from unittest import mock

import numpy as np
import pytest
import yaml
from hypothesis import event, given, settings
from hypothesis import strategies as st
from PIL import Image

import beaconswarm as bs
import test_property  # noqa: F401 - registers and loads the Hypothesis profiles
from beaconswarm import checks, cli, controllers, core
from beaconswarm import controllers as c
from beaconswarm.errors import UserError
from test_hardening3 import rows

FUZZ = int(os.environ.get("BEACONSWARM_FUZZ_EXAMPLES", "0"))
SOME = settings(max_examples=FUZZ or 25)  # fast examples: a file read, an env step
FEW = settings(max_examples=FUZZ // 10 or 8)  # a trial or a drawing each
FEWER = settings(max_examples=FUZZ // 40 or 4)  # three study runs each
MAP = "#######\n#B....#\n#.##..#\n#.....#\n#######\n"
NUMBERS = st.one_of(st.integers(-3, 12), st.floats(allow_nan=True, allow_infinity=True),
                    st.sampled_from([0.05, 0.5, 2**70, -(2**70), 1e300, 10**400, 1e8, 1e-9]))
SCALARS = st.one_of(NUMBERS, st.text(max_size=4), st.none(), st.booleans())
JUNK = st.recursive(SCALARS, lambda inner: st.lists(inner, max_size=3)
                    | st.dictionaries(st.text(max_size=3), inner, max_size=2), max_leaves=6)


def main(argv: list[str]) -> tuple[int, str]:
    """The command line in-process: its status and stderr (any other exception escapes)."""
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        try:
            code = cli.main(argv)
        except SystemExit as exc:  # argparse: a bad flag
            code = exc.code if isinstance(exc.code, int) else 2
    return code, err.getvalue()


def one_line(code: int, err: str, argv: list[str]) -> None:
    """A clean end: status 0, 1 or 2, and on 2 one line on stderr, no traceback."""
    event(f"status {code}")
    assert code in (0, 1, 2), (argv, code, err)
    if code == 2:
        assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, (argv, err)


@contextmanager
def small_rasters() -> Iterator[None]:
    """A raster limit of 200,000 pixels: a plan at its limit stays a fast example."""
    with mock.patch.dict(os.environ, {"BEACONSWARM_MAX_RASTER_CELLS": "200000"}):
        yield


# ---------------------------------------------------------------- floor plans


def pgm(width: int, height: int, maxval: Any, pixels: list[int]) -> bytes:
    """A plain PGM whose header says what it is given to say (a wrong maxval too)."""
    body = " ".join(str(p) for p in pixels[: width * height])
    return f"P2\n{width} {height}\n{maxval}\n{body}\n".encode()


@st.composite
def image_bytes(draw: st.DrawFn) -> bytes:
    """An image file: a real PGM or PNG of some pixels, a PGM whose header lies, or junk."""
    kind = draw(st.sampled_from(["png", "png", "pgm", "pgm", "lying", "junk"]))
    width, height = draw(st.integers(1, 30)), draw(st.integers(1, 30))
    shade = st.one_of(st.just(254), st.just(254), st.just(254), st.integers(0, 255))
    shades = draw(st.lists(shade, min_size=width * height, max_size=width * height))
    if kind == "png":
        out = io.BytesIO()
        mode = draw(st.sampled_from(["L", "RGB", "RGBA", "1", "I;16", "F", "P"]))
        img = Image.fromarray(np.array(shades, np.uint8).reshape(height, width), "L")
        img.convert(mode).save(out, "PNG" if mode != "F" else "TIFF")
        return out.getvalue()
    if kind == "pgm":
        return pgm(width, height, 255, shades)
    if kind == "lying":
        maxval = draw(st.sampled_from([0, -1, 1, 65535, 65536, 10**30, "x"]))
        return pgm(draw(st.sampled_from([width, 0, 10**9])), height, maxval, shades)
    return draw(st.sampled_from([b"P5\n", b"\x89PNG\r\n\x1a\n", b"GIF89a", b""])) + draw(
        st.binary(max_size=64))


ROS_VALUES = {"image": st.sampled_from(["m.pgm", "m.pgm", "", "nowhere.pgm", "/dev/zero",
                                        "."]),
              "resolution": st.one_of(st.sampled_from([0.1, 0.5, 1.0]), NUMBERS),
              "origin": st.one_of(st.lists(NUMBERS, max_size=4), JUNK),
              "negate": st.sampled_from([0, 1, True, 0.5, "no"]),
              "occupied_thresh": st.one_of(st.just(0.65), NUMBERS),
              "free_thresh": st.one_of(st.just(0.25), NUMBERS),
              "mode": st.sampled_from(["trinary", "scale", "raw", 3])}


@st.composite
def ros_yaml(draw: st.DrawFn) -> str:
    """A ROS map YAML: most keys usual, some junk, now and then hostile YAML."""
    doc = {k: draw(v) if draw(st.integers(0, 7)) == 0 else {
        "image": "m.pgm", "resolution": 0.5, "origin": [0.0, 0.0, 0.0], "negate": 0,
        "occupied_thresh": 0.65, "free_thresh": 0.25, "mode": "trinary"}[k]
        for k, v in ROS_VALUES.items() if draw(st.integers(0, 30))}
    text = yaml.safe_dump(doc)
    hostile = draw(st.sampled_from(["", "", "", "bomb: &b [*b]\n", ": : :\n",
                                    "x: !!python/object:os.system 1\n",
                                    "[" * 3000 + "]" * 3000 + "\n",
                                    "origin: " + "9" * 5000 + "\n"]))
    return hostile + text if hostile.startswith(("bomb", "x")) else text + hostile


# A point mostly within a room 6 m square, else any two numbers or anything.
ROOM_POINT = st.lists(st.floats(0, 6), min_size=2, max_size=2)
POINT = st.one_of(ROOM_POINT, ROOM_POINT, ROOM_POINT, st.lists(NUMBERS, min_size=2,
                                                               max_size=2))
POLYLINE = st.lists(st.one_of(POINT, POINT, POINT, JUNK), min_size=2, max_size=5)


@st.composite
def geometry(draw: st.DrawFn, depth: int = 0) -> Any:
    """A GeoJSON geometry, often a collection of more."""
    kind = draw(st.sampled_from(["LineString", "Polygon", "MultiLineString", "Point",
                                 "GeometryCollection", "Nonsense"] if depth < 20
                                else ["LineString"]))
    if kind == "GeometryCollection":
        return {"type": kind, "geometries": draw(st.lists(geometry(depth + 1), max_size=2))}
    coords = {"LineString": POLYLINE, "Polygon": st.lists(POLYLINE, max_size=2),
              "MultiLineString": st.lists(POLYLINE, max_size=2)}.get(kind, JUNK)
    return {"type": kind, "coordinates": draw(coords)}


@st.composite
def polygons(draw: st.DrawFn) -> str:
    """beaconswarm's polygon JSON or GeoJSON, with values from the usual to the hostile."""
    thick = st.one_of(st.just(0.2), NUMBERS, JUNK)
    if draw(st.booleans()):
        doc: dict[str, Any] = {"walls": draw(st.lists(POLYLINE, max_size=3)),
                               "solids": draw(st.lists(POLYLINE, max_size=2))}
    else:
        features = [{"type": "Feature", "properties": draw(st.sampled_from(
            [{}, {"thickness_m": draw(thick)}, None])), "geometry": draw(geometry())}
            for _ in range(draw(st.integers(0, 3)))]
        doc = {"type": "FeatureCollection", "features": features}
    for key in ("wall_thickness_m", "resolution_m"):
        if draw(st.integers(0, 3)) == 0:
            doc[key] = draw(thick)
    return json.dumps(doc)


# A room 6 m square, walls 0.2 m: a real plan that hostile values are mixed into.
ROOM = [[0, 0], [6, 0], [6, 6], [0, 6], [0, 0]]
RESOLUTIONS = st.one_of(st.none(), st.sampled_from([0.1, 0.5]), NUMBERS, JUNK)


def resolution(usual: float | None) -> st.SearchStrategy[Any]:
    """A format's usual resolution argument (an image's pixel, none for the others) three
    times in four, else any."""
    return st.one_of(st.just(usual), st.just(usual), st.just(usual), RESOLUTIONS)


# (file name, content, resolution) of each format.
PLANS = st.one_of(
    st.tuples(st.just("m.yaml"), ros_yaml(), resolution(None)),
    st.tuples(st.just("m.pgm"), image_bytes(), resolution(0.5)),
    st.tuples(st.just("p.json"), polygons(), resolution(None)),
    st.tuples(st.just("r.json"), st.just(json.dumps({"walls": [ROOM]})), resolution(None)),
    st.tuples(st.just("g.geojson"), polygons(), resolution(None)))
# Mostly the usual base (the plan's own mistakes are the point), else any.
BASES = st.one_of(st.just((3.0, 3.0)), st.just((3.0, 3.0)), st.just((1.0, 1.0)),
                  st.tuples(NUMBERS, NUMBERS), JUNK, st.none())


@SOME
@given(PLANS, image_bytes(), BASES, st.booleans())
def test_any_floor_plan_is_read_or_refused_in_one_line(tmp_path_factory, plan, image, base,
                                                       on_cli):
    d = tmp_path_factory.mktemp("plan")
    name, content, res = plan
    (d / name).write_bytes(content if isinstance(content, bytes) else content.encode())
    if name != "m.pgm":
        (d / "m.pgm").write_bytes(image)
    with small_rasters():
        if on_cli:
            argv = ["env", "stats", "--map", str(d / name)]
            if isinstance(base, tuple) and len(base) == 2:
                argv.append(f"--base={base[0]},{base[1]}")
            if isinstance(res, (int, float)) and not isinstance(res, bool):
                argv.append(f"--resolution={res}")
            one_line(*main(argv), argv)
            return
        try:
            cfg = bs.TrialConfig.from_map_file(d / name, base=base, resolution=res,
                                               robots=3, time_cap_s=20.0)
            cfg.check()
            event("a plan")
        except UserError as exc:
            event("refused")
            assert "\n" not in str(exc) and len(str(exc)) < 600, exc


# ---------------------------------------------------------------- Python pairs


class Unprintable(Exception):
    """An exception whose message cannot be printed."""

    def __str__(self) -> str:
        raise RuntimeError("no")


RAISED = [ValueError("bad"), ZeroDivisionError(), KeyError("k"), RecursionError(),
          MemoryError(), SystemExit(3), KeyboardInterrupt(), GeneratorExit(),
          StopIteration(), OverflowError("x" * 100000), UnicodeError("\n\n"), Unprintable()]
ARRAYS = st.one_of(
    st.sampled_from(["nan", "inf", "zeros3", "str", "object", "empty", "bool", "big"]),
    JUNK)


def junk_array(how: Any, n: int, width: int) -> Any:
    """An answer of the wrong kind for `n` robots, by `how` (or `how` itself)."""
    if not isinstance(how, str) or how not in ("nan", "inf", "zeros3", "str", "object",
                                               "empty", "bool", "big"):
        return how
    return {"nan": np.full((n, width), np.nan), "inf": np.full((n, width), np.inf),
            "zeros3": np.zeros((n, width + 1)), "str": np.full((n, width), "x"),
            "object": np.full((n, width), None, dtype=object), "empty": np.zeros((0, width)),
            "bool": np.ones((n, width), bool), "big": np.full((n, width), 1e300)}[how]


def hostile_pair(where: str, tick: int, raised: BaseException | None, field: str,
                 answer: Any) -> type:
    """A pair that flies east and, from `tick` on in `where`, raises `raised` or puts
    `answer` in `field` of its actions (or answers with `answer` itself)."""

    class Hostile(c.Controller):
        memory_size = 1

        def __init__(self, context: c.Context) -> None:
            super().__init__(context)
            if where == "init" and raised is not None:
                raise raised

        def base_memory(self) -> Any:
            if where == "base_memory":
                if raised is not None:
                    raise raised
                return answer
            return super().base_memory()

        def explore(self, obs: c.ExplorerObs) -> Any:
            n = len(obs)
            out = c.ExplorerActions(t=np.tile([1.0, 0.0], (n, 1)),
                                    act=np.where(obs.flown_s > 6.0, c.LAND, c.FLY))
            return self._wrong(obs, out, "explore", 2)

        def relay(self, obs: c.BeaconObs) -> Any:
            return self._wrong(obs, c.BeaconActions(msg=c.Messages.beacons(0, 0, 1, 0)),
                               "relay", 2)

        def _wrong(self, obs: Any, out: Any, role: str, width: int) -> Any:
            if where != role or obs.tick < tick:
                return out
            if raised is not None:
                raise raised
            if field == "self":
                return answer
            setattr(out, field, junk_array(answer, len(obs), width))
            return out

    return Hostile


@FEW
@given(st.sampled_from(["explore", "relay", "init", "base_memory"]), st.integers(0, 80),
       st.one_of(st.none(), st.sampled_from(RAISED)),
       st.sampled_from(["t", "act", "msg", "memory", "activity", "detach", "frontier",
                        "lost", "self"]), ARRAYS)
def test_a_pair_that_answers_or_raises_anything_fails_its_trial_in_one_line(
        where, tick, raised, field, answer):
    controllers.register_algorithm("fuzz-pair", hostile_pair(where, tick, raised, field,
                                                            answer))
    cfg = bs.TrialConfig(map=MAP, robots=3, seed=1, time_cap_s=20.0, algorithm="fuzz-pair")
    try:
        result = cfg.run()
    except UserError as exc:
        event("the trial failed")
        assert "\n" not in str(exc) and len(str(exc)) < 1000, exc
        assert "fuzz-pair" in str(exc), exc
        return
    event("a result")
    assert 0.0 <= result.coverage <= 1.0 and result.sim_time_s <= 20.0 + 1e-9


# ---------------------------------------------------------------- environments


@pytest.fixture(scope="module")
def vec_envs():
    """A VecSearchEnv of 2 and a LearnerEnv on a tiny building, reset."""
    from beaconswarm.envs import LearnerEnv, VecSearchEnv, env_config

    cfg = env_config(corridor_cells=6, robots=3, time_cap_s=30.0)
    vec, learner = VecSearchEnv(2, cfg), LearnerEnv(cfg)
    vec.reset()
    learner.reset(seed=1)
    return vec, learner


SEEDS = st.one_of(st.none(), st.integers(-2, 2**64 + 1), JUNK, st.just(np.int64(3)))
SHAPES = st.sampled_from([(2, 3, 2), (2, 3), (3, 2), (2,), (), (2, 3, 3), (1, 3, 2)])
DTYPES = st.sampled_from(["<f8", "<f4", "<i8", "?", "U2", "O", "<f2", "<c16"])


@st.composite
def env_action(draw: st.DrawFn, shape: tuple[int, ...]) -> Any:
    """An action: mostly `shape` of finite floats, else another shape, dtype or value."""
    if draw(st.integers(0, 3)):
        n = int(np.prod(shape))
        return np.asarray(draw(st.lists(st.floats(-3, 3), min_size=n, max_size=n)),
                          dtype=float).reshape(shape)
    other = draw(SHAPES)
    values = np.asarray(draw(st.lists(NUMBERS, min_size=int(np.prod(other)),
                                      max_size=int(np.prod(other)))), dtype=object)
    try:
        with np.errstate(all="ignore"):  # a huge number cast to float16 is the point
            return values.reshape(other).astype(draw(DTYPES))
    except (ValueError, TypeError, OverflowError):
        return draw(JUNK)


@SOME
@given(st.lists(st.tuples(st.sampled_from(["step", "step", "step", "reset"]), SEEDS,
                          st.data()), max_size=8), st.booleans())
def test_any_actions_and_seeds_step_the_vector_and_learner_envs_or_are_refused(
        vec_envs, calls, learner):
    vec, one = vec_envs
    for name, seed, data in calls:
        try:
            if name == "reset":
                (one.reset(seed=seed) if learner else vec.reset(seed=seed))
                continue
            if learner:
                obs, reward, *_ = one.step(data.draw(env_action((2,))))
            else:
                step = vec.step(data.draw(env_action((vec.num_envs, vec.n_agents, 2))))
                obs, reward = step[0], step[1]
        except UserError as exc:
            event("refused")
            assert "\n" not in str(exc), exc
            continue
        event("stepped")
        assert np.isfinite(obs).all() and np.isfinite(reward).all()


# ---------------------------------------------------------------- pictures


@pytest.fixture(scope="module")
def replay_result(tmp_path_factory) -> dict:
    """A small real trial's result with its replay (what `run --replay FILE.json` writes)."""
    text = core.generate_map("corridor", 3, corridor_cells=6)
    return core.run_trial({"map": text, "robots": 3, "seed": 3, "replay_hz": 2.0,
                           "time_cap_s": 60.0})


REPLAY_KEYS = ["hz", "cell_m", "camera_radius_m", "map", "robots", "launches", "version",
               "coverage_grid", "frames", "directions", "raster"]
RESULT_KEYS = ["coverage", "seed", "robots", "end_reason", "sim_time_s", "algorithm",
               "energy_j", "ilp_s", "beacon_mode", "replay"]
FRAME_KEYS = ["t", "x", "y", "z", "state", "dir", "fwd", "rev", "collisions", "flying",
              "cov_new", "energy_j", "nonsense"]
# Each flag mostly a good value, now and then a bad one.
PICTURE_FLAGS = st.lists(st.one_of(
    st.tuples(st.just("--fps"), st.sampled_from(["10", "2", "4", "0.05", "1e9", "nan", "x"])),
    st.tuples(st.just("--speed"), st.sampled_from(["10", "20", "40", "1e-9", "1e300", "inf"])),
    st.tuples(st.just("--size"), st.sampled_from(["64x64", "100x80", "80x64", "1x1",
                                                  "99999x99999", "axb"])),
    st.tuples(st.just("--trail"), st.sampled_from(["0", "5", "1e300", "2", "-1", "nan"])),
    st.tuples(st.just("--hops"), st.sampled_from(["none", "rev", "fwd", "all"]))), max_size=3)
NO_EDITS = st.just([])


@FEW
@given(st.one_of(NO_EDITS, st.lists(st.tuples(st.sampled_from(REPLAY_KEYS + RESULT_KEYS),
                                              JUNK), max_size=2)),
       st.one_of(NO_EDITS, st.lists(st.tuples(st.integers(0, 200), st.sampled_from(FRAME_KEYS),
                                              JUNK), max_size=3)),
       st.sampled_from(["snapshot", "svg", "video"]), PICTURE_FLAGS,
       st.sampled_from(["t=end", "t=end", "t=0", "t=3", "t=20", "t=1e300", "t=nan", "t=-1"]))
def test_any_replay_at_any_picture_settings_is_drawn_or_refused_in_one_line(
        tmp_path_factory, replay_result, edits, frame_edits, what, flags, at):
    d = tmp_path_factory.mktemp("pictures")
    result = json.loads(json.dumps(replay_result))
    replay = result["replay"]
    for key, value in edits:
        (replay if key in REPLAY_KEYS else result)[key] = value
    frames = replay.get("frames") if isinstance(replay, dict) else None
    for i, key, value in frame_edits:
        if isinstance(frames, list) and frames and isinstance(frames[i % len(frames)], dict):
            frames[i % len(frames)][key] = value
    (d / "r.json").write_text(json.dumps(result))
    out = {"snapshot": ["--snapshot", at, "--out", str(d / "s.png")],
           "svg": ["--snapshot", at, "--out", str(d / "s.svg")],
           "video": ["--video", str(d / "v.gif"), "--quiet"]}[what]
    argv = ["replay", "export", str(d / "r.json"), *out, *[a for f in flags for a in f]]
    with mock.patch.object(checks, "MAX_VIDEO_FRAMES", 12):  # a video of a few frames
        one_line(*main(argv), argv)


# ---------------------------------------------------------------- study run --update


BASE_STUDY: dict[str, Any] = {
    "name": "edits", "base_seed": 5, "trials": 1,
    "groups": {"gen": {"kind": "corridor", "robots": 3, "ilp_s": [4], "time_cap_s": 30,
                       "size": {"corridor_cells": 5}},
               "file": {"map": "a.txt", "robots": 3, "ilp_s": [4, 6], "time_cap_s": 30}}}


def toml_text(doc: dict[str, Any]) -> str:
    """A study as TOML: top-level values, then a table per group (and its sub-tables)."""
    def value(v: Any) -> str:
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, (int, float, str)):
            return json.dumps(v)
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        return "{" + ", ".join(f"{json.dumps(k)} = {value(x)}" for k, x in v.items()) + "}"

    lines = [f"{k} = {value(v)}" for k, v in doc.items() if k != "groups"]
    for name, group in doc.get("groups", {}).items():
        lines.append(f"[groups.{json.dumps(name)}]")
        lines += [f"{k} = {value(v)}" for k, v in group.items()]
    return "\n".join(lines) + "\n"


EDITS = st.sampled_from([
    ("trials", 2), ("trials", 0), ("pair_ilps", True), ("base_seed", 6), ("name", "other"),
    ("time_cap_s", 25), ("gen.trials", 2), ("gen.ilp_s", [4, 8]), ("gen.ilp_s", [8]),
    ("gen.robots", 4), ("gen.size", {"corridor_cells": 6}), ("gen.complexity", "high"),
    ("gen.beacon_mode", "hover"), ("gen.model", {"radio": {"range_m": 5.0}}),
    ("gen.model", {"radio": {"range_m": [4.0, 5.0]}}), ("gen.algorithm", "random_walk"),
    ("gen.algorithm", "stirling2010_scanner"), ("gen.time_cap_s", 1e300),
    ("file.map", "b.txt"), ("file.map", "c.txt"), ("file.ilp_s", [6]), ("file.base", [1, 1]),
    ("add", "extra"), ("drop", "gen"), ("drop", "file"), ("rename", "gen"),
    ("gen.profile", "paper"), ("gen.kind", "mixed"), ("gen.nonsense", 1)])


def edited(doc: dict[str, Any], edit: tuple[str, Any]) -> dict[str, Any]:
    """`doc` after one edit: a top key or a group's key set, a group added, dropped or
    renamed."""
    doc = json.loads(json.dumps(doc))
    key, value = edit
    groups = doc["groups"]
    if key == "add":
        groups[value] = {"kind": "corridor", "robots": 3, "ilp_s": [5], "time_cap_s": 20,
                         "size": {"corridor_cells": 4}}
    elif key == "drop":
        groups.pop(value, None)
    elif key == "rename" and value in groups:
        groups[value + "2"] = groups.pop(value)
    elif "." in key:
        group, field = key.split(".")
        if group in groups:
            groups[group][field] = value
    else:
        doc[key] = value
    return doc


@pytest.fixture(scope="module")
def stored(tmp_path_factory) -> Path:
    """A folder with the base study, its maps (b.txt a renamed copy of a.txt, c.txt
    another building) and its database, run."""
    d = tmp_path_factory.mktemp("stored")
    (d / "a.txt").write_text(core.generate_map("corridor", 7, corridor_cells=5))
    shutil.copy(d / "a.txt", d / "b.txt")
    (d / "c.txt").write_text(core.generate_map("corridor", 8, corridor_cells=5))
    (d / "s.toml").write_text(toml_text(BASE_STUDY))
    code, err = main(["study", "run", str(d / "s.toml"), "--db", str(d / "s.sqlite"),
                      "--quiet", "--workers", "2"])
    assert code == 0, err
    return d


@FEWER
@given(st.lists(EDITS, min_size=1, max_size=3))
def test_an_update_after_any_edit_equals_a_fresh_run_or_is_refused_in_one_line(
        tmp_path_factory, stored, edits):
    d = tmp_path_factory.mktemp("edit")
    for name in ("a.txt", "b.txt", "c.txt", "s.sqlite"):
        shutil.copy(stored / name, d / name)
    doc = BASE_STUDY
    for edit in edits:
        doc = edited(doc, edit)
    (d / "s.toml").write_text(toml_text(doc))
    before = rows(d / "s.sqlite")
    argv = ["study", "run", str(d / "s.toml"), "--db", str(d / "s.sqlite"), "--quiet",
            "--update", "--workers", "2"]
    code, err = main(argv)
    one_line(code, err, argv)
    if code == 2:
        assert rows(d / "s.sqlite") == before, err  # a refusal changes nothing
        return
    fresh = ["study", "run", str(d / "s.toml"), "--db", str(d / "fresh.sqlite"), "--quiet",
             "--workers", "2"]
    assert main(fresh)[0] == code, edits
    assert rows(d / "s.sqlite") == rows(d / "fresh.sqlite"), edits
    with sqlite3.connect(d / "s.sqlite") as db:
        assert not db.execute("SELECT condition, trial_index FROM trials GROUP BY condition, "
                              "trial_index HAVING COUNT(*) > 1").fetchall()
