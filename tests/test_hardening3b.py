"""The third round of hardening (issue 40), items 3 and 5: sizes bounded before any work
(short error messages, regular files of a sensible size, frames and coordinates within
limits that name the flag or key), and errors that name where (the study file and group
of a floor plan, the file of a nesting too deep, the argument). Each root cause once, on
the command line (status 2, one line) or in Python (a UserError)."""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

import beaconswarm as bs
from beaconswarm import checks, cli, core
from beaconswarm.errors import UserError
from beaconswarm.plans import load_map_file
from beaconswarm.study.figures import FIGURE_STEM_MAX, figure_path
from test_errors import one_line_error
from test_hardening3 import cli_in, study_run

# A room of walls 10 m square (polygons) with room for the base at its centre.
ROOM = {"walls": [[[0, 0], [10, 0], [10, 10], [0, 10], [0, 0]]]}
ROS = {"image": "m.pgm", "resolution": 0.5, "origin": [0.0, 0.0, 0.0], "negate": 0,
       "occupied_thresh": 0.65, "free_thresh": 0.25}
STUDY = 'name = "s"\nbase_seed = 1\ntrials = 1\n[groups.hall]\nilp_s = [4]\nrobots = 3\n'


def write_pgm(path: Path, maxval: int = 255, side: int = 20) -> Path:
    """A plain PGM of free floor in a one-pixel wall (`maxval` as given, even a wrong one)."""
    rows = [" ".join("0" if r in (0, side - 1) or c in (0, side - 1) else str(maxval)
                     for c in range(side)) for r in range(side)]
    path.write_text(f"P2\n{side} {side}\n{maxval}\n" + "\n".join(rows) + "\n")
    return path


def alias_bomb(levels: int = 9) -> str:
    """YAML whose last anchor `bomb` stands for 9^levels strings (a billion laughs)."""
    lines = ['l0: &l0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    lines += [f"l{i}: &l{i} [{', '.join([f'*l{i - 1}'] * 9)}]" for i in range(1, levels)]
    return "\n".join(lines) + "\n"


def ros_yaml(where: Path, **fields: object) -> Path:
    """A ROS map YAML over m.pgm (written too), `fields` over the usual ones; a value that is
    the string BOMB stands for the alias bomb."""
    write_pgm(where / "m.pgm")
    doc = {**ROS, **fields}
    text = alias_bomb() + "".join(
        f"{k}: {'*l8' + chr(10) if v == 'BOMB' else yaml.safe_dump(v, default_flow_style=True)}"
        .replace("\n...", "") for k, v in doc.items())
    (where / "m.yaml").write_text(text)
    return where / "m.yaml"


# ---------------------------------------------------------------- 3. short messages


@pytest.mark.parametrize("key", ["origin", "resolution", "image", "mode"])
def test_an_alias_bomb_as_a_plan_field_fails_at_once_in_a_short_line(tmp_path, key):
    path = ros_yaml(tmp_path, **{key: "BOMB"})
    start = time.monotonic()
    with pytest.raises(UserError, match=f"m.yaml: {key}: expected") as err:
        load_map_file(path, (5.0, 5.0))
    assert time.monotonic() - start < 5.0
    assert len(str(err.value)) < 300 and "\n" not in str(err.value)


def test_short_quotes_any_value_at_a_bounded_cost():
    bomb = ["lol"] * 9
    for _ in range(12):  # 9^13 strings, all shared
        bomb = [bomb] * 9
    start = time.monotonic()
    for value in (bomb, "x" * 10**7, {i: i for i in range(10**6)}, 10**5000 - 1,
                  [10**5000] * 3):
        assert len(checks.short(value)) <= 63
    assert time.monotonic() - start < 1.0


# ---------------------------------------------------------------- 3. regular files, sizes


@pytest.fixture(scope="module")
def inputs(tmp_path_factory) -> Path:
    """A folder with a FIFO, a replay, a study and files just over their size limits (sparse)."""
    d = tmp_path_factory.mktemp("inputs")
    os.mkfifo(d / "fifo")
    done = cli_in(d, "run", "corridor", "--corridor-cells", "6", "--robots", "3",
                  "--replay", "r.json")
    assert done.returncode == 0, done.stderr
    (d / "s.toml").write_text(STUDY + 'kind = "corridor"\nsize = {corridor_cells = 6}\n')
    with open(d / "huge.toml", "wb") as f:
        f.truncate(checks.TEXT_FILE_MAX_BYTES + 1)
    return d


@pytest.mark.parametrize(("args", "words"), [
    (["replay", "export", "/dev/zero", "--video", "v.gif"], ["/dev/zero", "not a regular file",
                                                            "replay file"]),
    (["replay", "export", "fifo", "--snapshot", "t=1", "--out", "s.png"], ["fifo",
                                                                          "not a regular file"]),
    (["study", "run", "/dev/zero", "--db", "x.sqlite"], ["/dev/zero", "study file"]),
    (["study", "run", "fifo", "--db", "x.sqlite"], ["fifo", "not a regular file"]),
    (["study", "run", "huge.toml", "--db", "x.sqlite"], ["huge.toml", "too big for a study"]),
    (["run", "--map", "fifo"], ["fifo", "not a regular file", "map file"]),
    (["study", "report", "/dev/zero"], ["/dev/zero", "not a regular file", "study database"]),
    (["study", "report", "fifo"], ["fifo", "not a regular file", "study database"]),
])
def test_every_input_file_is_a_regular_file_of_a_sensible_size_before_it_is_read(
        inputs, args, words):
    one_line_error(cli_in(inputs, *args, timeout=60), *words)


def test_an_image_a_plan_names_must_be_a_regular_file(tmp_path):
    (tmp_path / "m.yaml").write_text("".join(f"{k}: {json.dumps(v)}\n" for k, v in
                                             {**ROS, "image": "fifo"}.items()))
    os.mkfifo(tmp_path / "fifo")
    with pytest.raises(UserError, match="m.yaml: image: .*fifo: not a regular file"):
        load_map_file(tmp_path / "m.yaml", (5.0, 5.0))
    with pytest.raises(UserError, match="m.png: no such plan image"):
        load_map_file(tmp_path / "m.png", (5.0, 5.0), resolution=0.1)


def test_replay_export_of_a_snapshot_alone_writes_it(inputs):
    done = cli_in(inputs, "replay", "export", "r.json", "--snapshot", "t=end", "--out",
                  "alone.png")
    assert done.returncode == 0 and "wrote alone.png" in done.stdout, done.stderr
    assert (inputs / "alone.png").read_bytes().startswith(b"\x89PNG")


# ---------------------------------------------------------------- 3. frames, coordinates


@pytest.mark.parametrize(("flags", "words"), [
    (["--fps", "1e9"], ["--fps", "at most 240"]),
    (["--speed", "1e-9"], ["--fps 10 with --speed 1e-09", "frames", "raise --speed"]),
    (["--fps", "200", "--speed", "0.001"], ["--fps 200", "above the limit", "lower --fps"]),
])
def test_a_video_of_too_many_frames_is_refused_naming_the_flags(inputs, flags, words):
    one_line_error(cli_in(inputs, "replay", "export", "r.json", "--video", "v.gif",
                          "--quiet", *flags, timeout=60), *words)
    assert not (inputs / "v.gif").exists()


def test_the_python_video_names_its_arguments(tmp_path):
    result = bs.TrialConfig.generated("corridor", 1, corridor_cells=6, robots=3,
                                      time_cap_s=40.0, replay_hz=2.0).run()
    for options, words in (({"speed": 1e-9}, "fps 10 with speed 1e-09"),
                           ({"fps": 1e9}, "fps: expected"),
                           ({"size": (10**6, 10**6)}, "size: expected a size from 64x64")):
        with pytest.raises(UserError, match=words):
            result.to_video(tmp_path / "v.gif", **options)
    assert not (tmp_path / "v.gif").exists()


@pytest.mark.parametrize(("doc", "words"), [
    ({"walls": [[[0, 0], [1e300, 0]]]}, r"p.json: walls\[0\]\[1\]\[0\]: .* at most 1e\+08"),
    ({"solids": [[[0, 0], [1e300, 0], [0, 1e300]]]}, r"p.json: solids\[0\]\[1\]\[0\]"),
    ({**ROOM, "wall_thickness_m": 1e300}, "p.json: wall_thickness_m: .* at most 1e"),
    ({"type": "LineString", "coordinates": [[0, 0], [-1e308, 0]]}, r"coordinates\[0\]\[1\]"),
])
def test_huge_coordinates_of_a_polygon_plan_are_refused_by_key(tmp_path, doc, words):
    (tmp_path / "p.json").write_text(json.dumps(doc))
    with pytest.raises(UserError, match=words):
        load_map_file(tmp_path / "p.json", (5.0, 5.0))


def test_a_huge_base_or_origin_is_refused_naming_the_flag_or_key(tmp_path):
    (tmp_path / "p.json").write_text(json.dumps(ROOM))
    one_line_error(cli_in(tmp_path, "run", "--map", "p.json", "--base=1e308,1e308"),
                   "--base 1e308,1e308", "at most 1e+08")
    one_line_error(cli_in(tmp_path, "env", "stats", "--map", "p.json", "--base=5,-1e300"),
                   "--base 5,-1e300")
    with pytest.raises(UserError, match=r"p.json: base\[0\]: expected a finite number"):
        load_map_file(tmp_path / "p.json", (math.inf, 5.0))
    with pytest.raises(UserError, match=r"m.yaml: origin\[1\]: .* at most 1e\+08"):
        load_map_file(ros_yaml(tmp_path, origin=[0.0, 1e300, 0.0]), (5.0, 5.0))
    with pytest.raises(UserError, match=r"m.yaml: origin\[2\]"):
        load_map_file(ros_yaml(tmp_path, origin=[0.0, 0.0, 1e300]), (5.0, 5.0))


@pytest.mark.parametrize(("content", "words"), [
    (None, "a damaged image (maxval must be greater than 0"),  # maxval 0
    (b"P5\n20 20\n255\n" + bytes(10), "cannot read: image file is truncated"),
    (b"\x89PNG\r\n\x1a\n" + bytes(40), "not an image Pillow can read"),
])
def test_a_damaged_image_is_one_line_naming_it(tmp_path, content, words):
    path = tmp_path / "m.pgm"
    if content is None:
        write_pgm(path, maxval=0)
    else:
        path.write_bytes(content)
    with pytest.raises(UserError, match=f"m.pgm: {re.escape(words)}"):
        load_map_file(path, (5.0, 5.0), resolution=0.5)
    one_line_error(cli_in(tmp_path, "run", "--map", "m.pgm", "--base=5,5", "--resolution",
                          "0.5"), "m.pgm", words.split(" (")[0])


# ---------------------------------------------------------------- 5. nested too deeply


def nested_geojson(depth: int) -> str:
    """GeometryCollections `depth` deep, a LineString at the bottom."""
    line = '{"type": "LineString", "coordinates": [[0, 0], [10, 0], [10, 10]]}'
    return ('{"type": "GeometryCollection", "geometries": [' * depth + line
            + "]}" * depth)


def test_a_plan_nested_thousands_deep_names_its_file_in_python_and_on_the_cli(tmp_path):
    (tmp_path / "deep.geojson").write_text(nested_geojson(3000))
    with pytest.raises(UserError, match="deep.geojson: nested too deeply"):
        bs.TrialConfig.from_map_file(tmp_path / "deep.geojson", base=(5.0, 5.0))
    one_line_error(cli_in(tmp_path, "run", "--map", "deep.geojson", "--base=5,5"),
                   "deep.geojson: nested too deeply")
    (tmp_path / "twenty.geojson").write_text(nested_geojson(20))  # parses; too deep for us
    with pytest.raises(UserError, match="twenty.geojson: GeometryCollections nested more "
                                        "than 16 deep"):
        load_map_file(tmp_path / "twenty.geojson", (5.0, 5.0))
    (tmp_path / "deep.yaml").write_text("[" * 5000 + "]" * 5000 + "\n")
    with pytest.raises(UserError, match="deep.yaml: "):
        load_map_file(tmp_path / "deep.yaml", (5.0, 5.0))


def test_a_replay_nested_thousands_deep_names_its_file(tmp_path):
    (tmp_path / "deep.json").write_text('{"frames": ' + "[" * 100000 + "]" * 100000 + "}")
    one_line_error(cli_in(tmp_path, "replay", "export", "deep.json", "--snapshot", "t=end",
                          "--out", "s.png"), "deep.json: nested too deeply")


def test_a_nesting_no_reader_caught_names_the_commands_input_files(monkeypatch, capsys):
    def deep(_args: object) -> int:
        raise RecursionError

    monkeypatch.setattr(cli, "cmd_run", deep)
    assert cli.main(["run", "--map", "some/plan.geojson"]) == 2
    assert capsys.readouterr().err == ("beaconswarm: error: an input (some/plan.geojson) is "
                                       "nested too deeply\n")


DIGITS = "1" * 5000  # more digits than Python converts to an integer


@pytest.mark.parametrize(("name", "text", "args"), [
    ("p.json", '{"walls": [[[0, ' + DIGITS + '], [1, 1]]]}', ["run", "--map", "p.json",
                                                         "--base=1,1"]),
    ("p.yaml", "image: m.pgm\nresolution: " + DIGITS + "\n", ["run", "--map", "p.yaml",
                                                           "--base=1,1"]),
    ("s.toml", "base_seed = " + DIGITS + "\n", ["study", "run", "s.toml"]),
    ("r.json", '{"frames": [' + DIGITS + ']}', ["replay", "export", "r.json", "--snapshot", "t=1",
                                            "--out", "s.png"]),
])
def test_a_number_of_thousands_of_digits_is_one_line_naming_the_file(tmp_path, name, text,
                                                                      args):
    (tmp_path / name).write_text(text)
    one_line_error(cli_in(tmp_path, *args), name, "a number of more than 4300 digits")


def test_huge_integers_are_no_finite_numbers_anywhere(tmp_path):
    one_line_error(cli_in(tmp_path, "run", "corridor", "--set",
                          f"model.radio.range_m={DIGITS}"), "--set", "4300 digits")
    (tmp_path / "p.json").write_text('{"walls": [[[0, 1' + "0" * 400 + '], [1, 1]]]}')
    with pytest.raises(UserError, match=r"walls\[0\]\[0\]\[1\]: .* got <an integer of "
                                        "about 400 digits>"):
        load_map_file(tmp_path / "p.json", (0.5, 0.5))
    with pytest.raises(UserError, match="robots: <an integer of about 5000 digits> is above"):
        bs.TrialConfig(map=core.generate_map("corridor", 1), robots=10**5000)


def test_a_stored_row_with_a_number_of_thousands_of_digits_is_named_damaged(tmp_path):
    import sqlite3

    from beaconswarm.study.store import Store

    (tmp_path / "s.toml").write_text(STUDY + 'kind = "corridor"\nsize = {corridor_cells = 6}\n')
    assert study_run(tmp_path, "s.toml", "s.sqlite").returncode == 0
    with sqlite3.connect(tmp_path / "s.sqlite") as db:
        db.execute("UPDATE trials SET metrics = ?", ('{"coverage": ' + DIGITS + '}',))
    with Store(tmp_path / "s.sqlite") as store, pytest.raises(
            UserError, match="s.sqlite: damaged study database .* 4300 digits"):
        store.rows()


# ---------------------------------------------------------------- 5. a plan in a study


@pytest.mark.parametrize(("group", "words"), [
    ('map = "m.pgm"\nbase = [5, 5]\n', ["s.toml: groups.hall.map: m.pgm: an image needs",
                                        "give groups.hall.resolution"]),
    ('map = "m.yaml"\nbase = [5, 5]\nresolution = 0.1\n',
     ["s.toml: groups.hall.map: m.yaml", "leave groups.hall.resolution out"]),
    ('map = "p.json"\nbase = [50, 5]\n', ["s.toml: groups.hall.map: p.json:",
                                          "groups.hall.base (50, 5) m: outside the plan"]),
    ('map = "p.json"\nbase = [5, 1e300]\n', ["s.toml: groups.hall.map: p.json:",
                                             "groups.hall.base[1]: expected a finite"]),
    ('map = "bad.yaml"\nbase = [5, 5]\n', ["s.toml: groups.hall.map: bad.yaml: origin:"]),
    ('map = "deep.geojson"\nbase = [5, 5]\n', ["s.toml: groups.hall.map: deep.geojson: "
                                               "nested too deeply"]),
    ('map = "gone.txt"\n', ["s.toml: groups.hall.map: gone.txt: no such map file"]),
])
def test_a_plan_mistake_in_a_study_names_the_study_file_and_group_never_a_flag(
        tmp_path, group, words):
    write_pgm(tmp_path / "m.pgm")
    (tmp_path / "m.yaml").write_text("".join(f"{k}: {json.dumps(v)}\n" for k, v in ROS.items()))
    (tmp_path / "bad.yaml").write_text("".join(f"{k}: {json.dumps(v)}\n" for k, v in
                                               {**ROS, "origin": "north"}.items()))
    (tmp_path / "p.json").write_text(json.dumps(ROOM))
    (tmp_path / "deep.geojson").write_text(nested_geojson(3000))
    (tmp_path / "s.toml").write_text(STUDY + group)
    done = study_run(tmp_path, "s.toml", "s.sqlite")
    one_line_error(done, *words)
    assert "--" not in done.stderr.replace("--db", "")  # no flag inside a study file


# ---------------------------------------------------------------- 5. long names, full disks


def test_a_map_named_in_240_characters_is_reported_with_short_distinct_figure_names(tmp_path):
    name = "m" * 236 + ".txt"
    (tmp_path / name).write_text(core.generate_map("corridor", 2, corridor_cells=6))
    (tmp_path / "s.toml").write_text(STUDY.replace("ilp_s = [4]", "ilp_s = [4, 8]")
                                     + f'map = "{name}"\ntime_cap_s = 60\n')
    assert study_run(tmp_path, "s.toml", "s.sqlite").returncode == 0
    done = cli_in(tmp_path, "study", "report", "s.sqlite", "--out", "rep")
    assert done.returncode == 0, done.stderr
    pngs = sorted(p.name for p in (tmp_path / "rep").glob("*.png"))
    assert len(pngs) >= 4 and all(len(p.encode()) <= FIGURE_STEM_MAX + 4 for p in pngs)
    assert all(re.fullmatch(r"fig_map-m+-[0-9a-f]{10}-m*_[a-z_]+\.png", p) for p in pngs)
    assert len({p.rsplit("-", 1)[1] for p in pngs}) == len(pngs)  # what each shows, kept
    summary = (tmp_path / "rep" / "summary.md").read_text()
    assert all(f"`{p}`" in summary for p in pngs)


def test_figure_names_are_cut_on_characters_and_stay_distinct(tmp_path):
    a, b = "fig_" + "é" * 200 + "_coverage", "fig_" + "é" * 201 + "_coverage"
    pa, pb = figure_path(tmp_path, a), figure_path(tmp_path, b)
    assert pa != pb and pa.name.endswith("_coverage.png")
    assert len(pa.stem.encode()) <= FIGURE_STEM_MAX and "\ufffd" not in pa.name
    assert figure_path(tmp_path, "fig_corridor_coverage").name == "fig_corridor_coverage.png"


@pytest.mark.parametrize("args", [["--version"], ["--help"], ["run", "--help"], ["params"]])
def test_output_to_a_full_disk_is_one_line_and_status_2(args):
    with open("/dev/full", "w") as full:
        done = subprocess.run([sys.executable, "-m", "beaconswarm", *args], stdout=full,
                              stderr=subprocess.PIPE, text=True, timeout=60)
    assert done.returncode == 2, done.stderr
    assert len(done.stderr.splitlines()) == 1 and "No space left on device" in done.stderr
    if args != ["params"]:  # argparse's own output, written before any command runs
        assert done.stderr.startswith("beaconswarm: error: cannot write standard output")


# ---------------------------------------------------------------- found by the fuzz script


class _Unprintable(Exception):
    """An exception whose message cannot be printed."""

    def __str__(self) -> str:
        raise RuntimeError("no")


@pytest.mark.parametrize("raised", [OverflowError("x" * 100_000), ValueError("a\n\nb"),
                                    _Unprintable()])
def test_a_pair_raising_a_huge_or_odd_message_fails_its_trial_in_one_short_line(raised):
    from beaconswarm import controllers
    from beaconswarm import controllers as c

    class Odd(c.Controller):
        def explore(self, obs: c.ExplorerObs) -> c.ExplorerActions:
            raise raised

        def relay(self, obs: c.BeaconObs) -> c.BeaconActions:
            return c.BeaconActions(msg=c.Messages.beacons(0, 0, 1, 0))

    controllers.register_algorithm("odd", Odd)
    cfg = bs.TrialConfig(map=core.generate_map("corridor", 1, corridor_cells=5), robots=3,
                         time_cap_s=20.0, algorithm="odd")
    with pytest.raises(UserError, match=f"explore: raised {type(raised).__name__}") as err:
        cfg.run()
    assert "\n" not in str(err.value) and len(str(err.value)) < 400


def test_a_geojson_polygon_without_rings_is_refused_by_key(tmp_path):
    doc = {"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {}, "geometry": {"type": "Polygon",
                                                         "coordinates": []}}]}
    (tmp_path / "g.geojson").write_text(json.dumps(doc))
    with pytest.raises(UserError, match=r"features\[0\]\.geometry\.coordinates\[0\]: "
                                        "expected its rings"):
        load_map_file(tmp_path / "g.geojson", (1.0, 1.0))


def test_short_is_one_line_for_an_object_whose_repr_spans_lines():
    import numpy as np

    text = checks.short(np.array(10**70, dtype=object))
    assert "\n" not in text and len(text) <= 63


@pytest.mark.parametrize(("edit", "words"), [
    (lambda r: r.update(cell_m=[]), "cell_m: expected a number"),
    (lambda r: r.update(hz=float("nan")), "hz: expected a finite number"),
    (lambda r: r["coverage_grid"].update(cols=10**9, rows=10**9), "coverage_grid: "),
    (lambda r: r.update(robots=10**9), "robots: "),
    (lambda r: r["frames"][1].update(x=["a"] * len(r["frames"][1]["x"])), "'x'"),
    (lambda r: r["frames"][0].update(state=[300] * len(r["frames"][0]["state"])),
     "'state' holds a value that is no integer from 0 to 255"),
    (lambda r: r["frames"][0].update(t=10**400), "'t'"),
    (lambda r: r.update(map=[1, 2]), "map: expected a list of rows"),
    (lambda r: r["frames"].__setitem__(0, []), "frame 0: expected an object"),
])
def test_a_replay_of_values_of_the_wrong_kind_is_named_damaged(inputs, tmp_path, edit, words):
    result = json.loads((inputs / "r.json").read_text())
    edit(result["replay"])
    (tmp_path / "bad.json").write_text(json.dumps(result))
    done = cli_in(tmp_path, "replay", "export", "bad.json", "--snapshot", "t=end", "--out",
                  "s.png")
    one_line_error(done, "bad.json: damaged replay", words)


def test_a_sim_asked_for_observations_after_its_result_says_so_in_a_user_error():
    sim = bs.Sim(bs.TrialConfig(map=core.generate_map("corridor", 1, corridor_cells=5),
                                robots=3, time_cap_s=20.0))
    sim.step(10**9)
    sim.result()
    assert sim.state().t == sim.time  # the final state stays readable
    for ask in (lambda: sim.observations(0), lambda: sim.observation_dict(1)):
        with pytest.raises(UserError, match="the trial is over"):
            ask()
