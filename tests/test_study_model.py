"""Model parameters in study files (issue 11): fixed values, sweeps, paired seeds, the report."""

from __future__ import annotations

import csv
import json

import pytest

from beaconswarm.errors import UserError
from beaconswarm.study import frame as study_frame
from beaconswarm.study import report
from beaconswarm.study.config import load_study, parse_study
from beaconswarm.study.runner import (
    conditions_digest,
    local_executor,
    plan,
    run_study,
    trial_config,
)
from beaconswarm.study.store import Store
from conftest import ROOT, run_cli

GROUP = """[groups.a]
kind = "corridor"
complexity = "low"
robots = 4
ilp_s = {ilps}
size = {{corridor_cells = 8}}
"""


def study(model: str = "", ilps: str = "[4, 8]", trials: int = 2) -> str:
    """A study text of one small corridor group, with `model` lines appended to the group."""
    return f"base_seed = 3\ntrials = {trials}\n" + GROUP.format(ilps=ilps) + model


def test_a_list_sweeps_a_parameter_and_a_scalar_fixes_one():
    s = parse_study(study("[groups.a.model.flight]\nmax_xy_n = [0.5, 4.5]\n"
                          "[groups.a.model.radio]\nrange_m = 5\n"))
    got = [(c.ilp_s, c.model) for c in s.conditions]
    assert got == [(ilp, (("flight.max_xy_n", f), ("radio.range_m", 5.0)))
                   for f in (0.5, 4.5) for ilp in (4.0, 8.0)]
    config = trial_config(next(plan(s)))
    assert config["model"] == {"flight": {"max_xy_n": 0.5}, "radio": {"range_m": 5.0}}
    assert "algorithm" not in config


def test_dotted_keys_and_nested_tables_are_the_same_conditions():
    nested = parse_study(study("[groups.a.model.radio]\nrange_m = [3.5, 5]\n"))
    dotted = parse_study(study('model = { "radio.range_m" = [3.5, 5.0] }\n'))
    bare = parse_study(study("model.radio.range_m = [3.5, 5.0]\n"))
    assert [c.key for c in nested.conditions] == [c.key for c in dotted.conditions] == [
        c.key for c in bare.conditions]
    assert len(nested.conditions) == 4


def test_keys_without_model_values_are_those_of_earlier_versions():
    plain = parse_study(study(ilps="[6]"))
    default = parse_study(study('algorithm = "stirling2010"\n', ilps="[6]"))
    key = ("a|kind=corridor;complexity=low;obstacles=medium;size=corridor_cells:8;robots=4;"
           "ilp_s=6.0;beacon_mode=ceiling")
    assert [c.key for c in plain.conditions] == [c.key for c in default.conditions] == [key]
    # The paper study's conditions digest and seeds, as computed before model values existed
    # (commit 537d667): its stores keep their keys.
    paper = load_study(ROOT / "experiments" / "paper.toml")
    assert conditions_digest(paper) == "235f27438eaf98bee2c78a52ce65d0f9"
    trials = list(plan(paper))
    assert (trials[0].seed, trials[-1].seed) == (1523757384689867725, 3409759681579490998)


def test_seeds_are_the_same_for_every_value_of_a_swept_parameter():
    s = parse_study(study("model.flight.max_xy_n = [0.5, 2.0, 4.5]\n", trials=3))
    seeds: dict[tuple, list[int]] = {}
    for t in plan(s):
        seeds.setdefault((t.condition.model, t.condition.ilp_s), []).append(t.seed)
    by_ilp = {ilp: {tuple(v) for (_, i), v in seeds.items() if i == ilp} for ilp in (4.0, 8.0)}
    assert all(len(v) == 1 for v in by_ilp.values())  # one seed list per ILP, all values
    assert by_ilp[4.0] != by_ilp[8.0]
    assert len({c.key for c in s.conditions}) == 6  # yet six conditions in the store


@pytest.mark.parametrize(("model", "words"), [
    ("[groups.a.model.radio]\nrange_mm = 5\n",
     ["groups.a.model.radio.range_mm", "unknown parameter", "range_m"]),
    ("[groups.a.model.radio]\nrange_m = [4, -1]\n",
     ["groups.a.model.radio.range_m[1]", "must be > 0"]),
    ("model.radio.range_m = [4, 4.0]\n", ["groups.a.model.radio.range_m", "repeat"]),
    ("model.radio.range_m = nan\n", ["groups.a.model.radio.range_m", "finite"]),
    ('model.coverage.cameras = "some"\n', ["groups.a.model.coverage.cameras", "beacons"]),
    ("model.sim.physics_substeps = 2.5\n", ["groups.a.model.sim.physics_substeps"]),
    ("model.radio = 4\n", ["groups.a.model.radio", "a section"]),
    ("model.warp.factor = 9\n", ["groups.a.model.warp.factor", "unknown parameter"]),
    ('algorithm = "greedy"\n', ["groups.a.algorithm", "stirling2010"]),
    ("model.scanner.sector_keep_deg = 7.5\n",
     ["groups.a.model.scanner.sector_keep_deg", "at least sector_half_width_deg (11.25)"]),
    ("model.scanner = {sector_half_width_deg = 5.625, sector_keep_deg = [7.5, 5]}\n",
     ["groups.a", "sector_keep_deg", "at least sector_half_width_deg (5.625)"]),
])
def test_bad_model_keys_and_values_name_the_file_and_key_path(tmp_path, model, words):
    path = tmp_path / "bad.toml"
    path.write_text(study(model))
    with pytest.raises(UserError, match="bad.toml: groups.a."):
        load_study(path)
    proc = run_cli("study", "run", str(path), "--db", str(tmp_path / "bad.sqlite"))
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    for word in [str(path), *words]:
        assert word in lines[0], (word, lines[0])


def test_values_that_bound_each_other_are_checked_together():
    # A sector kept at least as wide as it is given: both set in one file pass, though the
    # kept width alone is below the given one's default (11.25 degrees).
    s = parse_study(study("model.scanner = {sector_half_width_deg = 5.625, "
                          "sector_keep_deg = 7.5}\n"))
    assert {c.model for c in s.conditions} == {(("scanner.sector_half_width_deg", 5.625),
                                                ("scanner.sector_keep_deg", 7.5))}


@pytest.fixture(scope="module")
def tiny(tmp_path_factory) -> dict:
    """A tiny study, run and reported: 2 values x 1 ILP x 2 trials; the default unset; two
    parameters crossed (one of them not a number)."""
    d = tmp_path_factory.mktemp("tiny")
    text = (study("model.flight.max_xy_n = [0.5, 2.0]\n", ilps="[4]")
            + GROUP.replace("groups.a", "groups.plain").format(ilps="[4]")
            + GROUP.replace("groups.a", "groups.both").format(ilps="[4]")
            + 'model = {flight.max_xy_n = [0.5, 2.0], coverage.cameras = ["beacons", "all"]}\n')
    (d / "tiny.toml").write_text(text)
    db, out = d / "tiny.sqlite", d / "report"
    run_cli("study", "run", str(d / "tiny.toml"), "--db", str(db), "--quiet", check=True)
    proc = run_cli("study", "report", str(db), "--out", str(out), "--json", check=True)
    with Store(db) as store:
        frame = study_frame.trials_frame(store)
    return {"out": out, "frame": frame, "json": json.loads(proc.stdout)}


def test_a_swept_value_reaches_the_core_on_the_same_buildings(tiny):
    frame = tiny["frame"]
    slow = frame[frame["model"] == "flight.max_xy_n=0.5"].sort_values("seed")
    default = frame[frame["model"] == "flight.max_xy_n=2"].sort_values("seed")
    plain = frame[frame["group_name"] == "plain"].sort_values("seed")
    assert list(slow["seed"]) == list(default["seed"]) == list(plain["seed"])
    assert (slow["flight_time_s"].to_numpy() > default["flight_time_s"].to_numpy()).all()
    # the default value given explicitly is the default: the very same trials
    for metric in ("coverage", "flight_time_s", "energy_total_j", "collisions"):
        assert list(default[metric]) == list(plain[metric])


def test_the_report_has_a_table_and_a_figure_per_swept_parameter(tiny):
    out = tiny["out"]
    md = (out / "summary.md").read_text()
    assert "## Swept model parameters" in md
    assert "### a: `flight.max_xy_n` (N)" in md
    assert "| flight.max_xy_n (N) | ILP (s) | n |" in md
    assert "| 0.5 | 4 | 2 |" in md and "| 2 | 4 | 2 |" in md
    assert (out / "fig_factor_a_flight.max_xy_n.png").stat().st_size > 10_000
    assert not list(out.glob("fig_factor_plain_*"))  # nothing swept there
    with open(out / "factors.csv", newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["group_name"] == "a"]
    assert [(r["parameter"], r["unit"], float(r["value"]), r["n_ok"]) for r in rows] == [
        ("flight.max_xy_n", "N", 0.5, "2"), ("flight.max_xy_n", "N", 2.0, "2")]
    factors = tiny["json"]["factors"]
    assert [(f["group"], f["parameter"], len(f["rows"])) for f in factors] == [
        ("a", "flight.max_xy_n", 2), ("both", "coverage.cameras", 2),
        ("both", "flight.max_xy_n", 2)]


def test_crossed_parameters_each_get_a_table_pooled_over_the_other(tiny):
    out, factors = tiny["out"], tiny["json"]["factors"]
    cameras = next(f for f in factors if f["parameter"] == "coverage.cameras")
    assert cameras["pooled_over"] == ["flight.max_xy_n"]
    assert [(r["value"], r["n_ok"]) for r in cameras["rows"]] == [("all", 4), ("beacons", 4)]
    md = (out / "summary.md").read_text()
    assert "### both: `coverage.cameras`" in md and "| all | 4 | 4 |" in md
    assert "Pooled over the group's other swept parameter(s): `flight.max_xy_n`." in md
    for name in ("both_coverage.cameras", "both_flight.max_xy_n"):
        assert (out / f"fig_factor_{name}.png").stat().st_size > 10_000


def test_values_are_compared_paired_against_the_default(tiny):
    md = (tiny["out"] / "summary.md").read_text()
    assert "Paired against `flight.max_xy_n` = 2 N" in md
    (paired,) = tiny["json"]["factors"][0]["paired"]
    frame = tiny["frame"]
    slow = frame[frame["model"] == "flight.max_xy_n=0.5"].set_index("seed")["flight_time_s"]
    base = frame[frame["model"] == "flight.max_xy_n=2"].set_index("seed")["flight_time_s"]
    assert (paired["value"], paired["n_pairs"]) == (0.5, 2)
    assert paired["flight_time_s_diff_median"] == pytest.approx((slow - base).median())
    assert paired["flight_time_s_diff_median"] > 0


def test_a_study_without_model_values_reports_as_before(tmp_path):
    out = tmp_path / "out"
    with Store(tmp_path / "s.sqlite", writer=True) as store:
        run_study(parse_study(study(ilps="[4]")), store, local_executor(2), quiet=True)
        report.build_report(store, out)
    header = (out / "trials.csv").read_text().splitlines()[0].split(",")
    assert header == study_frame.TRIAL_COLUMNS
    assert "model" not in (out / "conditions.csv").read_text().splitlines()[0].split(",")
    assert not (out / "factors.csv").exists() and not list(out.glob("fig_factor_*"))
    assert "Swept model parameters" not in (out / "summary.md").read_text()
