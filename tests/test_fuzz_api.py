"""Property-based tests (Hypothesis) of the Python API's surface: `Sim` driven by arbitrary
calls, `SearchEnv` fed arbitrary actions, `TrialConfig` fed arbitrary values, and study
databases whose rows hold arbitrary JSON. Whatever comes in, the answer is a result or a
`UserError` (one line naming what is wrong): never another exception, a hang or a panic.

The suite runs a few examples per property (profile `suite` of test_property.py);
scripts/fuzz.sh runs them with the `fuzz` profile (BEACONSWARM_FUZZ_EXAMPLES each).
"""

from __future__ import annotations

import io
import json
import math
import os
import shutil
import sqlite3
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

import beaconswarm as bs
import test_property  # noqa: F401 - registers and loads the Hypothesis profiles
from beaconswarm import cli
from beaconswarm.errors import UserError
from conftest import run_cli

# Examples per property: a few in the suite, BEACONSWARM_FUZZ_EXAMPLES under scripts/fuzz.sh.
FUZZ = int(os.environ.get("BEACONSWARM_FUZZ_EXAMPLES", "0"))
SOME = settings(max_examples=FUZZ or 20)
FEW = settings(max_examples=FUZZ // 10 or 8)  # a study report per example
MAP = "#######\n#B....#\n#.##..#\n#.....#\n#######\n"
NUMBERS = st.one_of(st.integers(-3, 12), st.floats(allow_nan=True, allow_infinity=True),
                    st.sampled_from([2**70, -(2**70), 1e300]))
JUNK = st.one_of(NUMBERS, st.text(max_size=4), st.binary(max_size=3), st.none(),
                 st.booleans(), st.just(np.float32(1.5)), st.just(np.int64(3)),
                 st.lists(st.integers(), max_size=2))


def sim_call(sim: bs.Sim, call: tuple) -> None:
    """One call on a Sim; a UserError is a fine answer, anything else is not."""
    name, a, b = call
    try:
        if name == "step":
            sim.step(a)
        elif name == "actions":
            sim.set_actions({a: (b, b)} if not isinstance(a, list) else {})
        elif name == "fail":
            sim.fail(a)
        elif name == "observe":
            sim.observations(a)
        elif name == "state":
            sim.state()
        elif name == "result":
            sim.result()
    except UserError:
        pass


CALLS = st.tuples(st.sampled_from(["step", "actions", "fail", "observe", "state", "result"]),
                  JUNK, JUNK)


@SOME
@given(st.lists(CALLS, max_size=12), st.sampled_from(["stirling2010",
                                                      "stirling2010_external"]))
@example(calls=[("step", 10**21, None), ("result", None, None), ("observe", 0, None),
                ("state", None, None)], algorithm="stirling2010")  # asked after its result
def test_any_sequence_of_sim_calls_ends_in_results_or_user_errors(calls, algorithm):
    sim = bs.Sim(bs.TrialConfig(map=MAP, robots=3, ilp_s=2.0, seed=1, time_cap_s=60.0,
                                algorithm=algorithm))
    for call in calls:
        if call[0] == "step" and isinstance(call[1], int) and call[1] > 300:
            call = ("step", 300, None)  # a long step is a fine answer, but a slow example
        sim_call(sim, call)
    sim.step(10**9)
    assert sim.done and sim.result().sim_time_s <= 60.0 + 1e-9


FIELDS = ["robots", "ilp_s", "seed", "beacon_mode", "time_cap_s", "replay_hz", "algorithm",
          "stop_at_complete"]


@SOME
@given(st.dictionaries(st.sampled_from(FIELDS), JUNK, max_size=3),
       st.dictionaries(st.sampled_from(["radio", "flight", "nope", 3]),
                       st.one_of(JUNK, st.dictionaries(st.sampled_from(
                           ["range_m", "max_xy_n", "x"]), JUNK, max_size=2)), max_size=2))
def test_any_trial_config_is_taken_or_refused_naming_a_key(fields, model):
    try:
        cfg = bs.TrialConfig(map=MAP, **{"time_cap_s": 30.0, **fields}, model=model)
    except UserError as exc:
        assert str(exc).split(":")[0].strip(), exc
        return
    try:
        cfg.check()
    except UserError as exc:
        assert "\n" not in str(exc)
        return
    assert cfg.run().robots == cfg.robots


@pytest.fixture(scope="module")
def env():
    """One environment, reset for each example."""
    from beaconswarm.envs import SearchEnv, env_config

    return SearchEnv(env_config(corridor_cells=8, robots=3, time_cap_s=40.0))


@SOME
@given(st.lists(st.tuples(st.sampled_from(["robot_1", "robot_2", "robot_3", "robot_9", "x"]),
                          st.tuples(NUMBERS, NUMBERS)), max_size=6), st.integers(0, 3))
def test_any_actions_step_the_environment_or_are_refused(env, actions, seed):
    obs, _ = env.reset(seed=seed)
    for _ in range(40):
        try:
            obs, rewards, term, trunc, _ = env.step(dict(actions))
        except UserError:
            return
        assert all(math.isfinite(r) for r in rewards.values())
        assert all(np.isfinite(v).all() for v in obs.values())
        if not env.agents:
            return


@pytest.fixture(scope="module")
def finished(tmp_path_factory) -> Path:
    """A finished small study database."""
    d = tmp_path_factory.mktemp("fuzzrows")
    (d / "s.toml").write_text('base_seed = 1\ntrials = 2\n[groups.a]\nkind = "corridor"\n'
                              'robots = 3\nilp_s = [4, 6]\nsize = {corridor_cells = 6}\n')
    run_cli("study", "run", str(d / "s.toml"), "--db", str(d / "s.sqlite"), "--quiet",
            check=True)
    return d / "s.sqlite"


JSON_VALUES = st.recursive(st.one_of(st.none(), st.booleans(), st.integers(-5, 5),
                                     st.floats(allow_nan=False, allow_infinity=False),
                                     st.text(max_size=3)),
                           lambda inner: st.lists(inner, max_size=2)
                           | st.dictionaries(st.text(max_size=3), inner, max_size=2),
                           max_leaves=4)
KEYS = ["coverage", "complete", "end_reason", "energy_j", "energy_j.total", "flight_parts_s",
        "faults", "faults.repair_times_s", "faults.failed", "collisions", "coverage_cells"]
COLUMNS = ["robots", "ilp_s", "seed", "group_name", "level", "condition", "status",
           "code_version", "wall_s"]


@FEW
@given(st.lists(st.tuples(st.sampled_from(KEYS), JSON_VALUES), max_size=3),
       st.lists(st.tuples(st.sampled_from(COLUMNS), JSON_VALUES), max_size=1),
       st.integers(0, 3))
@example(metrics=[("coverage", 1.340780793004015e+154)], columns=[], which=0)  # ANOVA's limit
def test_any_stored_row_reports_or_is_named_damaged(finished, tmp_path_factory, metrics,
                                                    columns, which):
    db = tmp_path_factory.mktemp("row") / "f.sqlite"
    shutil.copy(finished, db)
    with sqlite3.connect(db) as conn:
        for key, value in metrics:
            conn.execute(f"UPDATE trials SET metrics = json_set(metrics, '$.{key}', json(?)) "
                         "WHERE trial_index = ?", (json.dumps(value), which % 2))
        for column, value in columns:
            try:
                conn.execute(f"UPDATE trials SET {column} = ?",
                             (value if isinstance(value, (int, float, str, type(None)))
                              else json.dumps(value),))
            except sqlite3.IntegrityError:
                pass  # the schema's own constraints refuse it
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        code = cli.main(["study", "report", str(db), "--out", str(db.parent / "r")])
    assert code in (0, 2), err.getvalue()
    if code == 2:
        assert len(err.getvalue().strip().splitlines()) == 1 and "f.sqlite" in err.getvalue()
