"""The parameter tree from the user's side: `--set`, `beaconswarm params`, the
generated docs, and the typed Python API."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import beaconswarm as bs
from beaconswarm import _core, params
from beaconswarm.errors import UserError

ROOT = Path(__file__).resolve().parents[1]
SMALL = ("corridor", "--corridor-cells", "12", "--robots", "8", "--seed", "7")


def one_line(proc, *words: str) -> str:
    """A user error: status 2, one line naming `words`, no traceback."""
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    for w in words:
        assert w in lines[0], (w, lines[0])
    return lines[0]


def test_set_changes_the_trial_and_a_stated_default_does_not(cli):
    run = lambda *extra: json.loads(cli("run", *SMALL, "--json", *extra, check=True).stdout)  # noqa: E731
    default = run()
    stated = run("--set", "model.radio.range_m=4.0")
    longer = run("--set", "model.radio.range_m=5", "--set", "model.flight.max_xy_n=1.0")
    for r in (default, stated):
        r.pop("core_version")
    longer.pop("core_version")
    assert default == stated
    assert longer["flight_time_s"] != default["flight_time_s"]


def test_set_errors_name_the_key_path(cli):
    one_line(cli("run", *SMALL, "--set", "model.radio.range_mm=5"),
             "model.radio.range_mm", "range_m")
    one_line(cli("run", *SMALL, "--set", "model.radio.range_m=-1"), "model.radio.range_m", "> 0")
    one_line(cli("run", *SMALL, "--set", "model.launch.policy=sometimes"),
             "model.launch.policy", "staggered")
    one_line(cli("audit", *SMALL, "--set", "radio.range_m=5"), "radio.range_m", "sections")
    one_line(cli("demo", "--set", "model.radio.range_m"), "model.SECTION.NAME=VALUE")


def test_params_lists_every_parameter_in_each_format(cli):
    listed = json.loads(cli("params", "--json", check=True).stdout)
    reference = json.loads(_core.model_reference())
    assert [p["key"] for p in listed] == [p["key"] for p in reference]
    assert len(listed) > 50 and all(p["meaning"] and p["source"] for p in listed)
    text = cli("params", check=True).stdout
    assert "model.radio.range_m" in text and "paper 3.1" in text
    assert cli("params", "--markdown", check=True).stdout.strip() == params.markdown()


def test_docs_model_md_carries_the_current_reference():
    text = (ROOT / "docs" / "model.md").read_text(encoding="utf-8")
    start, end = text.index(params.DOCS_BEGIN), text.index(params.DOCS_END)
    assert text[start:end + len(params.DOCS_END)] == params.markdown(), (
        "docs/model.md's parameter reference is stale: run scripts/gen-docs-params.py")


def test_the_stub_names_what_the_native_module_has():
    stub = (ROOT / "python" / "beaconswarm" / "_core.pyi").read_text(encoding="utf-8")
    declared = {line.split("(")[0][4:] for line in stub.splitlines() if line.startswith("def ")}
    declared |= {line[6:].split("(")[0].split(":")[0] for line in stub.splitlines()
                 if line.startswith("class ")}
    native = {n for n in dir(_core) if not n.startswith("_") and callable(getattr(_core, n))}
    assert declared == native


@pytest.fixture(scope="module")
def trial() -> bs.TrialConfig:
    return bs.TrialConfig.generated("corridor", 7, corridor_cells=12, robots=8, replay_hz=2.0)


def test_typed_config_runs_and_its_result_is_typed(trial):
    r = trial.run()
    assert isinstance(r, bs.TrialResult) and isinstance(r.energy_j, bs.Energy)
    assert r.algorithm == "stirling2010" and r.robots == 8
    assert r.beacons[0].id == 0 and len(r.beacons) == r.beacons_final
    e = r.energy_j
    assert abs(e.total - (e.flight + e.beacon + e.ground)) < 1e-6
    same = bs.TrialConfig(**{**trial.__dict__}).run()
    assert same.flight_time_s == r.flight_time_s, "a pure function of config and seed"


def test_set_returns_a_changed_copy_and_bad_keys_are_named(trial):
    changed = trial.set(radio__range_m=5.0, beacon__strict_dfs=False)
    assert changed.model == {"radio": {"range_m": 5.0}, "beacon": {"strict_dfs": False}}
    assert trial.model == {}
    with pytest.raises(UserError, match="model.radio.range_mm"):
        trial.set(radio__range_mm=5.0)
    with pytest.raises(UserError, match=r"model.radio.range_m = 0.0: must be > 0"):
        bs.TrialConfig(map=trial.map, model={"radio": {"range_m": 0}}).check()
    with pytest.raises(UserError, match="robots"):
        bs.TrialConfig(map=trial.map, robots="many").check()  # type: ignore[arg-type]


def test_replay_frames_come_as_arrays(trial):
    r = trial.run()
    a = r.frames()
    n_frames, robots = a.pos.shape[:2]
    assert robots == 9 and a.pos.shape[2] == 3 and len(a.t) == n_frames
    assert a.state.dtype == np.uint8 and a.state.shape == (n_frames, robots)
    assert np.all(np.diff(a.t) > 0) and a.t[-1] == pytest.approx(r.sim_time_s)
    assert a.state[0, 0] == 2 and np.all(a.state[0, 1:] == 0), "base beacon, the rest waiting"
    assert a.coverage[-1] == pytest.approx(r.coverage, abs=1e-9)
    assert np.all(np.diff(a.coverage) >= 0)
    beacons_end = int(np.sum(a.state[-1] >= 2))
    assert beacons_end == r.beacons_final


def test_results_frame_has_one_row_per_trial(trial):
    results = bs.run_trials([trial, trial.set(flight__max_xy_n=1.0)])
    df = bs.results_frame(results)
    assert len(df) == 2 and {"coverage", "flight_time_s", "energy_total_j"} <= set(df.columns)
    assert df["energy_total_j"].iloc[0] == results[0].energy_j.total
    from_dicts = bs.results_frame([bs.core.run_trial(trial.to_dict())])
    assert from_dicts["flight_time_s"].iloc[0] == results[0].flight_time_s
