"""Property-based tests (Hypothesis) of the command line, study files and map texts.

Whatever a user types, the command line ends with status 0, 1 or 2 and, on 2, one line on
stderr; never a traceback. The suite runs ~150 examples per property; scripts/fuzz.sh runs
the same properties with the `fuzz` profile (BEACONSWARM_FUZZ_EXAMPLES examples each).
"""

from __future__ import annotations

import io
import json
import math
import os
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from beaconswarm import cli, core
from beaconswarm.errors import UserError
from beaconswarm.study import runner
from beaconswarm.study.config import parse_study

COMMON = {"deadline": None, "database": None,
          "suppress_health_check": [HealthCheck.too_slow, HealthCheck.data_too_large]}
settings.register_profile("suite", max_examples=150, **COMMON)
settings.register_profile(
    "fuzz", max_examples=int(os.environ.get("BEACONSWARM_FUZZ_EXAMPLES", "2500")), **COMMON)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "suite"))

# Values: valid small ones, and at the edges: zero and negatives, beyond the limits, not numbers.
INTS = ["1", "2", "3", "4", "7", "12"]
BAD_INTS = ["-1", "0", "1001", "100001", "10000000000", str(2**64), "1e3", "x", ""]
FLOATS = ["0.5", "3", "6", "1e-300"]
BAD_FLOATS = ["-2", "0", "nan", "inf", "-inf", "1e9", "x", ""]
LEVELS = ["low", "medium", "high"]
BAD_LEVELS = ["extreme"]
OUTPUT = Path(os.environ.get("TMPDIR", "/tmp")) / "beaconswarm-property"


def flag(name: str, good: list[str], bad: list[str]) -> st.SearchStrategy[list[str]]:
    """A flag: mostly absent, often a good value, sometimes a bad one."""
    values = {"absent": st.just([]), "good": st.sampled_from(good).map(lambda v: [name, v]),
              "bad": st.sampled_from(bad).map(lambda v: [name, v])}
    pick = st.integers(0, 99).map(lambda n: "absent" if n < 75 else "good" if n < 96 else "bad")
    return pick.flatmap(values.__getitem__)


APPLIES = {"corridor": ["--complexity", "--corridor-cells", "--grid"],
           "mixed": ["--complexity", "--cells", "--rooms", "--room-side", "--grid"],
           "open": ["--obstacles", "--open-width", "--height", "--obstacle-count"]}
ALL_BUILDING = sorted({f for flags in APPLIES.values() for f in flags})
PATHS = [str(OUTPUT), str(OUTPUT / "out.file"), "/proc/nope/x", "", str(OUTPUT / "new" / "f")]


def building_flag(name: str) -> st.SearchStrategy[list[str]]:
    """A building flag with a good or (sometimes) a bad value."""
    if name in ("--complexity", "--obstacles"):
        return flag(name, LEVELS, BAD_LEVELS)
    return flag(name, INTS, BAD_INTS)


@st.composite
def building(draw: st.DrawFn, kind_optional: bool = False) -> list[str]:
    """A building kind and flags: mostly those that apply to it, now and then one that does not."""
    kind = draw(st.sampled_from(["corridor", "open", "mixed"] * 6 + ["attic"]
                                + ([""] * 3 if kind_optional else [])))
    argv = [kind] if kind else []
    for name in APPLIES.get(kind, ALL_BUILDING):
        argv += draw(building_flag(name))
    if draw(st.integers(0, 9)) == 0:
        argv += draw(building_flag(draw(st.sampled_from(ALL_BUILDING))))
    return argv + draw(flag("--seed", INTS, BAD_INTS))


MAPS = [str(OUTPUT / "m.txt")], ["/dev/null", "", "/nonexistent", str(OUTPUT)]
RUN = [st.one_of(building(kind_optional=True), flag("--map", *MAPS),
                 st.tuples(building(), flag("--map", *MAPS)).map(lambda t: t[0] + t[1])),
       flag("--ilp", FLOATS, BAD_FLOATS), flag("--robots", INTS, BAD_INTS),
       st.sampled_from([["--time-cap", v] for v in ("2", "8", "8", "nan", "-1", "1e9", "x")]),
       flag("--replay", PATHS[1:2], PATHS), flag("--replay-hz", FLOATS, BAD_FLOATS),
       flag("--beacon-mode", ["ceiling", "hover", "land"], BAD_LEVELS),
       st.sampled_from([[], ["--json"]])]
COMMANDS = st.one_of(
    st.tuples(st.just(["run"]), *RUN),
    st.tuples(st.just(["env", "generate"]), building(), flag("-o", PATHS[1:2], PATHS)),
    # Always a small --samples: the default (1,000 buildings) of a building that barely
    # fits (12 rooms of 12 x 12) takes minutes, which says nothing more about errors.
    st.tuples(st.just(["env", "stats"]), building(),
              st.sampled_from([["--samples", v] for v in ("1", "2", "2", "0", "x", "100000001")])),
)


def main(argv: list[str]) -> tuple[int, str]:
    """The command line in-process: its exit status and stderr (any other exception escapes)."""
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        try:
            code = cli.main(argv)
        except SystemExit as exc:  # argparse: --help, or a bad flag
            code = exc.code if isinstance(exc.code, int) else 2
    return code, err.getvalue()


@pytest.fixture(scope="module", autouse=True)
def output_dir():
    """A folder the generated output flags point into, and a small map."""
    OUTPUT.mkdir(parents=True, exist_ok=True)
    (OUTPUT / "m.txt").write_text("#####\n#B..#\n#.#.#\n#...#\n#####\n")


@given(COMMANDS)
def test_any_command_line_ends_cleanly(parts):
    argv = [a for part in parts for a in part]
    code, err = main(argv)
    assert code in (0, 1, 2), (argv, code, err)
    if code == 2:
        lines = err.strip().splitlines()
        assert len(lines) == 1 and "Traceback" not in err, (argv, err)


def toml_value() -> st.SearchStrategy[str]:
    """A TOML value as text: numbers (non-finite too), strings, booleans, lists, tables."""
    scalar = st.one_of(
        st.integers(-3, 30).map(str), st.sampled_from(["0", "-1", "10000000000", "1001"]),
        st.sampled_from(["inf", "nan", "-inf", "2.5", "0.0", "1e9"]),
        st.sampled_from(["corridor", "open", "mixed", "low", "high", "hover", "x", "",
                         "a\nb", "<b>", "maps/none.txt"]).map(json.dumps),
        st.sampled_from(["true", "false"]))
    listed = st.lists(scalar, max_size=3).map(lambda xs: "[" + ", ".join(xs) + "]")
    return st.one_of(scalar, listed)


GROUP_KEYS = ["kind", "complexity", "obstacles", "map", "robots", "ilp_s", "beacon_mode",
              "trials", "time_cap_s", "size", "colour"]
SIZE_KEYS = ["corridor_cells", "mixed_corridor_cells", "rooms", "room_side", "open_width",
             "open_height", "obstacles", "obstacle_count", "grid", "floors"]


@st.composite
def study_text(draw: st.DrawFn) -> str:
    """A study file: mostly well-formed, with wrong keys, types and values mixed in."""
    lines = []
    for key in draw(st.lists(st.sampled_from(["name", "base_seed", "trials", "time_cap_s",
                                              "seed"]), unique=True)):
        lines.append(f"{key} = {draw(toml_value())}")
    if draw(st.booleans()):
        lines.append(f"base_seed = {draw(st.integers(0, 5))}")
    for g in range(draw(st.integers(0, 2))):
        name = draw(st.sampled_from(["a", "b-1", '"x y"', '"abc\\n"', "c.d"])) + str(g)
        lines.append(f"[groups.{name}]")
        lines.append(f'kind = "{draw(st.sampled_from(["corridor", "open", "mixed"]))}"')
        lines.append(f"ilp_s = [{draw(st.sampled_from(['4', '2, 6', 'inf', '-1', '4, 4']))}]")
        for key in draw(st.lists(st.sampled_from(GROUP_KEYS), unique=True, max_size=3)):
            if key == "size":
                sizes = draw(st.lists(st.sampled_from(SIZE_KEYS), unique=True, max_size=2))
                body = ", ".join(f"{k} = {draw(st.sampled_from(INTS + BAD_INTS[:6]))}"
                                 for k in sizes)
                lines.append(f"size = {{{body}}}")
            elif key not in ("kind", "ilp_s"):
                lines.append(f"{key} = {draw(toml_value())}")
    return "\n".join(lines) + "\n"


@given(study_text())
def test_any_study_file_loads_or_is_one_clear_error(text):
    try:
        study = parse_study(text, "fuzz.toml", Path(OUTPUT))
    except UserError as exc:
        assert "\n" not in str(exc).strip() and str(exc).startswith("fuzz.toml"), str(exc)
        return
    for cond in study.conditions:
        assert math.isfinite(cond.ilp_s) and cond.ilp_s > 0 and cond.robots >= 1
    spec = next(runner.plan(study))
    try:
        config = runner.trial_config(spec)  # generates the building, through the real core
    except UserError as exc:  # a size the generator cannot fit: a failed trial, not a crash
        assert "\n" not in str(exc)
        return
    assert core.parse_map(config["map"])


@given(st.text(alphabet=st.sampled_from(list("#.B ;\t\r\n\ufeffx")), max_size=200))
def test_any_map_text_is_valid_or_names_line_and_column(text):
    try:
        canonical = core.parse_map(text, "m.txt")
    except UserError as exc:
        head = str(exc).split(": ")[0]
        assert head.startswith("m.txt:") and len(head.split(":")) == 3, str(exc)
        return
    assert core.parse_map(canonical) == canonical
