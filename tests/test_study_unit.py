"""Study layer without the Rust core: config, seeds, store, runner, report, optimum, CLI."""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import types
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import scipy.stats

import beaconswarm
from beaconswarm.errors import UserError
from beaconswarm.study import frame as study_frame
from beaconswarm.study import optimal, report, runner, tables
from beaconswarm.study.cli import add_study_parser
from beaconswarm.study.config import load_study, parse_study
from beaconswarm.study.seeds import trial_seed
from beaconswarm.study.store import Store, TrialRecord

REPO = Path(__file__).resolve().parents[1]
SMALL = """
name = "tiny"
base_seed = 11
trials = 4

[groups.corridor-low]
kind = "corridor"
complexity = "low"
robots = 5
ilp_s = [2, 4, 8]

[groups.corridor-high]
kind = "corridor"
complexity = "high"
robots = 5
ilp_s = [2, 4, 8]

[groups.mixed-hover]
kind = "mixed"
robots = 5
ilp_s = [2]
beacon_mode = "hover"
"""


# ---------------------------------------------------------------- helpers


def fake_core() -> types.ModuleType:
    """A stand-in for beaconswarm.core: deterministic metrics from the config; robots=13 fails."""
    fake = types.ModuleType("beaconswarm.core")
    fake.calls = []

    def generate_map(kind, seed, complexity="medium", obstacles="medium", **size):
        return f"{kind}/{complexity}/{obstacles}/{seed}/{sorted(size.items())}"

    def run_trial(config):
        fake.calls.append(config)
        if config["robots"] == 13:
            raise RuntimeError("the swarm fell over")
        rng = np.random.default_rng(config["seed"])
        ilp = config["ilp_s"]
        hover = 3.0 if config["beacon_mode"] == "hover" else 1.0
        parts = {"flight": 900 - 20 * ilp + rng.normal(0, 5), "beacon": hover * 30 * ilp,
                 "ground": 5 * ilp}
        return {"coverage": float(rng.uniform(0.6, 1.0)), "complete": bool(rng.random() < 0.5),
                "coverage_time_s": 60 + 6 * ilp + rng.normal(0, 3),
                "flight_time_s": 400 - 9 * ilp + rng.normal(0, 4),
                "collisions": int(rng.integers(0, 4)) + int(30 / ilp),
                "energy_j": {**parts, "total": sum(parts.values())}, "end_reason": "finished",
                "robots": config["robots"], "ilp_s": ilp, "seed": config["seed"],
                "beacon_mode": config["beacon_mode"], "sim_time_s": 100.0,
                "core_version": "fake", "map_seen": config["map"]}

    fake.generate_map = generate_map
    fake.run_trial = run_trial
    fake.load_map = lambda path: Path(path).read_text()
    return fake


@pytest.fixture
def core(monkeypatch):
    """Install the fake core."""
    fake = fake_core()
    monkeypatch.setitem(sys.modules, "beaconswarm.core", fake)
    monkeypatch.setattr(beaconswarm, "core", fake, raising=False)
    return fake


def write(tmp_path: Path, text: str, name: str = "study.toml") -> Path:
    """Write a study file."""
    path = tmp_path / name
    path.write_text(text)
    return path


def cli(*argv: str) -> int:
    """Run `beaconswarm study ...` in-process through add_study_parser, as the main CLI does."""
    parser = argparse.ArgumentParser(prog="beaconswarm")
    add_study_parser(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(list(argv))
    return args.func(args)


def stored(db: Path) -> dict[tuple[str, int], tuple]:
    """The stored trials' keys and outcomes (timing columns left out)."""
    with Store(db) as store:
        return {(r["condition"], r["seed"]): (r["status"], r["error"], json.dumps(r["metrics"]))
                for r in store.rows()}


def run_tiny(tmp_path: Path, db: str = "tiny.sqlite", *extra: str) -> tuple[int, Path]:
    """Run the tiny study quietly on two threads."""
    path = tmp_path / db
    code = cli("study", "run", str(write(tmp_path, SMALL)), "--db", str(path), "--workers", "2",
               "--quiet", *extra)
    return code, path


# ---------------------------------------------------------------- study files


def test_small_study_expands_groups_into_conditions():
    study = parse_study(SMALL, "tiny.toml")
    assert study.name == "tiny" and study.base_seed == 11
    assert study.groups() == ["corridor-low", "corridor-high", "mixed-hover"]
    assert len(study.conditions) == 7
    hover = study.conditions[-1]
    assert (hover.kind, hover.level, hover.beacon_mode, hover.ilp_s) == ("mixed", "medium",
                                                                          "hover", 2.0)
    assert [c.level for c in study.conditions[:4]] == ["low", "low", "low", "high"]
    assert all(c.trials == 4 for c in study.conditions)


def test_trials_override_beats_file_and_group():
    text = SMALL.replace('ilp_s = [2]\n', 'ilp_s = [2]\ntrials = 9\n')
    assert parse_study(text, "t").conditions[-1].trials == 9
    assert {c.trials for c in parse_study(text, "t", trials_override=2).conditions} == {2}


def test_repo_study_files_are_the_papers_design():
    paper = load_study(REPO / "experiments" / "paper.toml")
    assert paper.conditions[0].trials == 100
    by_group = {}
    for c in paper.conditions:
        by_group.setdefault(c.group, []).append(c)
    for level in ("low", "medium", "high"):
        corridor = by_group[f"corridor-{level}"]
        assert [c.ilp_s for c in corridor] == [6, 8, 10, 12, 18, 24]
        assert {(c.kind, c.complexity, c.robots) for c in corridor} == {("corridor", level, 20)}
    for level, robots in (("low", 15), ("medium", 18), ("high", 20)):
        open_ = by_group[f"open-{level}"]
        assert [c.ilp_s for c in open_] == [3, 4, 5, 6, 12]
        assert {(c.kind, c.obstacles, c.robots) for c in open_} == {("open", level, robots)}
    assert [c.ilp_s for c in by_group["mixed"]] == [6, 8, 10, 12, 18, 24]
    hover = by_group["mixed-hover"]
    assert [(c.kind, c.ilp_s, c.beacon_mode, c.robots) for c in hover] == [
        ("mixed", 6, "hover", 20)]
    assert len(paper.conditions) == 40
    assert len(load_study(REPO / "experiments" / "small.toml").conditions) > 2


@pytest.mark.parametrize(("edit", "key", "message"), [
    (("kind = \"corridor\"", "kind = \"maze\""), "groups.corridor-low.kind", "expected one of"),
    (("ilp_s = [2, 4, 8]", "ilp_s = [2, -4]"), "groups.corridor-low.ilp_s[1]", "positive"),
    (("ilp_s = [2, 4, 8]", "ilp_s = [2, 2]"), "groups.corridor-low.ilp_s", "repeat"),
    (("ilp_s = [2, 4, 8]", "ilp_s = []"), "groups.corridor-low.ilp_s", "non-empty"),
    (("robots = 5", "robots = 2.5"), "groups.corridor-low.robots", "positive integer"),
    (("robots = 5", "robot = 5"), "groups.corridor-low.robot", "unknown key"),
    (("base_seed = 11", "base_seed = \"x\""), "base_seed", "non-negative integer"),
    (("base_seed = 11", ""), "base_seed", "non-negative integer"),
    (("trials = 4", "trials = 0"), "trials", "positive integer"),
    (("beacon_mode = \"hover\"", "beacon_mode = \"glue\""), "groups.mixed-hover.beacon_mode",
     "expected one of"),
    (("complexity = \"low\"", "complexity = \"low\"\nsize = {corridors = 3}"),
     "groups.corridor-low.size.corridors", "unknown size"),
    (("complexity = \"low\"", "map = \"x.txt\""), "groups.corridor-low.kind",
     "not allowed together with 'map'"),
])
def test_bad_study_files_name_file_key_and_problem(tmp_path, edit, key, message):
    path = write(tmp_path, SMALL.replace(*edit, 1))
    with pytest.raises(UserError) as err:
        load_study(path)
    assert str(err.value).startswith(f"{path}: {key}: ")
    assert message in str(err.value)


def test_unreadable_and_invalid_toml_are_user_errors(tmp_path):
    with pytest.raises(UserError, match="no such study file"):
        load_study(tmp_path / "nope.toml")
    with pytest.raises(UserError, match=r"bad\.toml: invalid TOML"):
        load_study(write(tmp_path, "name = [", "bad.toml"))
    with pytest.raises(UserError, match="groups: expected at least one"):
        load_study(write(tmp_path, "base_seed = 1", "empty.toml"))


def test_map_file_groups_read_the_map_relative_to_the_study(tmp_path, core):
    (tmp_path / "maps").mkdir()
    (tmp_path / "maps" / "office.txt").write_text("#####\n#B..#\n#####\n")
    text = 'base_seed = 1\n[groups.office]\nmap = "maps/office.txt"\nrobots = 3\nilp_s = [1, 2]\n'
    study = load_study(write(tmp_path, text))
    cond = study.conditions[0]
    assert cond.map_text == "#####\n#B..#\n#####\n"
    assert (cond.kind, cond.family, cond.level) == ("map", "map-office", "")
    spec = next(runner.plan(study))
    assert runner.trial_config(spec)["map"] == cond.map_text
    missing = text.replace("office.txt", "gone.txt")
    with pytest.raises(UserError, match=r"groups\.office\.map: .*gone.txt: no such map file"):
        load_study(write(tmp_path, missing))


# ---------------------------------------------------------------- seeds and plan


def test_trial_seeds_are_stable_distinct_and_fit_63_bits():
    seeds = {trial_seed(11, f"spec{c}", i) for c in range(20) for i in range(50)}
    assert len(seeds) == 1000
    assert all(0 <= s < 2**63 for s in seeds)
    assert trial_seed(11, "a", 0) != trial_seed(12, "a", 0)
    code = ("from beaconswarm.study.seeds import trial_seed; "
            "print(trial_seed(11, 'kind=corridor', 3))")
    outs = {subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           env={**os.environ, "PYTHONPATH": str(REPO / "python"),
                                "PYTHONHASHSEED": str(h)}, check=True).stdout
            for h in (1, 2)}
    assert outs == {f"{trial_seed(11, 'kind=corridor', 3)}\n"}


def test_seeds_depend_on_what_is_simulated_not_on_group_names():
    renamed = SMALL.replace("corridor-low", "c-low")
    a = list(runner.plan(parse_study(SMALL, "a")))
    b = list(runner.plan(parse_study(renamed, "b")))
    assert [s.seed for s in a] == [s.seed for s in b]
    assert a[0].key != b[0].key


def test_beacon_modes_compare_paired_on_the_same_buildings(core):
    text = SMALL + '[groups.mixed-ceiling]\nkind = "mixed"\nrobots = 5\nilp_s = [2]\n'
    specs = list(runner.plan(parse_study(text, "t")))
    hover = [s for s in specs if s.condition.group == "mixed-hover"]
    ceiling = [s for s in specs if s.condition.group == "mixed-ceiling"]
    assert [s.seed for s in hover] == [s.seed for s in ceiling]
    configs = [runner.trial_config(s) for s in (hover[0], ceiling[0])]
    assert configs[0]["map"] == configs[1]["map"]
    assert (configs[0]["beacon_mode"], configs[1]["beacon_mode"]) == ("hover", "ceiling")
    corridor = {s.seed for s in specs if s.condition.kind == "corridor"}
    assert len(corridor) == 24


def test_plan_runs_trial_index_first_so_partial_studies_are_balanced():
    specs = list(runner.plan(parse_study(SMALL, "t")))
    assert len(specs) == 28
    assert [s.index for s in specs[:7]] == [0] * 7
    assert len({s.condition.key for s in specs[:7]}) == 7


def test_trial_config_generates_the_map_from_the_trial_seed(core):
    text = SMALL.replace('complexity = "low"', 'complexity = "low"\nsize = {corridor_cells = 8}'
                         '\ntime_cap_s = 30')
    spec = next(runner.plan(parse_study(text, "t")))
    config = runner.trial_config(spec)
    assert config == {"map": f"corridor/low/medium/{spec.seed}/[('corridor_cells', 8)]",
                      "robots": 5, "ilp_s": 2.0, "seed": spec.seed, "beacon_mode": "ceiling",
                      "time_cap_s": 30.0}


# ---------------------------------------------------------------- store and runner


def test_run_stores_every_trial_once_and_a_rerun_runs_nothing(tmp_path, core):
    code, db = run_tiny(tmp_path)
    assert code == 0
    first = stored(db)
    assert len(first) == 28 and {v[0] for v in first.values()} == {"ok"}
    calls = len(core.calls)
    assert cli("study", "run", str(tmp_path / "study.toml"), "--db", str(db), "--quiet") == 0
    assert len(core.calls) == calls
    assert stored(db) == first


def test_more_trials_later_extends_the_study_without_rerunning(tmp_path, core):
    _, db = run_tiny(tmp_path, "x.sqlite", "--trials", "2")
    two = stored(db)
    _, db = run_tiny(tmp_path, "x.sqlite")
    four = stored(db)
    assert len(two) == 14 and len(four) == 28 and two.items() <= four.items()
    assert len(core.calls) == 28


def test_threads_do_not_change_results(tmp_path, core):
    _, one = run_tiny(tmp_path, "one.sqlite", "--workers", "1")
    _, many = run_tiny(tmp_path, "many.sqlite", "--workers", "4")
    assert stored(one) == stored(many)


def test_a_failing_trial_is_recorded_and_the_study_goes_on(tmp_path, core, capsys):
    text = SMALL.replace("robots = 5\nilp_s = [2]", "robots = 13\nilp_s = [2]")
    db = tmp_path / "f.sqlite"
    code = cli("study", "run", str(write(tmp_path, text)), "--db", str(db), "--quiet")
    assert code == 1
    rows = stored(db)
    failed = {k: v for k, v in rows.items() if v[0] == "failed"}
    assert len(rows) == 28 and len(failed) == 4
    assert {v[1] for v in failed.values()} == {"RuntimeError: the swarm fell over"}
    assert "4 failed" in capsys.readouterr().out
    assert cli("study", "report", str(db), "--out", str(tmp_path / "r"), "--json") == 0
    conditions = json.loads(capsys.readouterr().out)["conditions"]
    hover = [c for c in conditions if c["robots"] == 13][0]
    assert (hover["n_ok"], hover["n_failed"], hover["energy_total_j_mean"]) == (0, 4, None)
    calls = len(core.calls)
    cli("study", "run", str(tmp_path / "study.toml"), "--db", str(db), "--quiet")
    assert len(core.calls) == calls
    cli("study", "run", str(tmp_path / "study.toml"), "--db", str(db), "--quiet",
        "--retry-failed")
    assert len(core.calls) == calls + 4


def test_an_interrupted_run_resumes_to_the_uninterrupted_result(tmp_path, core):
    _, full = run_tiny(tmp_path, "full.sqlite")
    study = load_study(tmp_path / "study.toml")

    def dies_after(n):
        def execute(specs, count):
            for i, record in enumerate(runner.run_local(specs, count, 2)):
                if i == n:
                    raise KeyboardInterrupt
                yield record
        return execute

    db = tmp_path / "cut.sqlite"
    for n in (5, 9):
        with Store(db, writer=True) as store, pytest.raises(KeyboardInterrupt):
            runner.run_study(study, store, dies_after(n), quiet=True)
    assert len(stored(db)) == 14
    with Store(db, writer=True) as store:
        summary = runner.run_study(study, store, runner.local_executor(2), quiet=True)
    assert (summary.already, summary.ran, summary.lost) == (14, 14, 0)
    assert stored(db) == stored(full)


def test_store_refuses_a_second_writer_and_another_study(tmp_path, core):
    _, db = run_tiny(tmp_path)
    with Store(db, writer=True), pytest.raises(UserError, match="another study run"):
        Store(db, writer=True)
    other = write(tmp_path, SMALL.replace("base_seed = 11", "base_seed = 12"), "other.toml")
    with pytest.raises(UserError, match="use --force .* or another --db"):
        cli("study", "run", str(other), "--db", str(db), "--quiet")


def test_an_updated_study_file_runs_only_its_changed_conditions(tmp_path, core):
    # A user who changes one group of a study file and runs it with --update waits for that
    # group's trials only: the others are kept, and the store equals a fresh run's.
    _, db = run_tiny(tmp_path)
    before, calls = stored(db), len(core.calls)
    hover = 'robots = 5\nilp_s = [2]\nbeacon_mode = "hover"'
    assert hover in SMALL
    changed = write(tmp_path, SMALL.replace(hover, hover.replace("robots = 5", "robots = 6")))
    with pytest.raises(UserError, match="use --update to keep .*--force"):
        cli("study", "run", str(changed), "--db", str(db), "--quiet")
    assert stored(db) == before  # a refusal deletes nothing
    assert cli("study", "run", str(changed), "--db", str(db), "--quiet", "--update") == 0
    assert len(core.calls) == calls + 4  # the changed group's 4 trials, no other
    after = stored(db)
    unchanged = {k: v for k, v in before.items() if not k[0].startswith("mixed-hover|")}
    assert {k: v for k, v in after.items() if not k[0].startswith("mixed-hover|")} == unchanged
    assert len(after) == len(before)
    fresh = tmp_path / "fresh.sqlite"
    assert cli("study", "run", str(changed), "--db", str(fresh), "--quiet") == 0
    assert stored(fresh) == after
    # Another study (its base seed changed) is no update: --update refuses it still.
    other = write(tmp_path, SMALL.replace("base_seed = 11", "base_seed = 12"), "other.toml")
    with pytest.raises(UserError, match="use --force to discard"):
        cli("study", "run", str(other), "--db", str(db), "--quiet", "--update")


def test_the_unique_key_keeps_one_row_per_trial(tmp_path, core):
    spec = next(runner.plan(parse_study(SMALL, "t")))
    record = runner.run_one(spec)
    with Store(tmp_path / "u.sqlite", writer=True) as store:
        assert store.add(record) is True
        assert store.add(record) is False
        assert len(store.rows()) == 1
        assert "; core fake build " in store.rows()[0]["code_version"]


def test_a_study_run_warns_when_code_versions_mix(tmp_path, core, monkeypatch, capsys):
    _, db = run_tiny(tmp_path, "v.sqlite", "--trials", "1")
    monkeypatch.setattr(runner, "core_build", lambda: "rebuilt")
    run_tiny(tmp_path, "v.sqlite")
    assert "mixes trials of 2 code versions" in capsys.readouterr().err


def test_missing_or_foreign_databases_are_user_errors(tmp_path):
    with pytest.raises(UserError, match="no such study database"):
        cli("study", "report", str(tmp_path / "none.sqlite"))
    junk = tmp_path / "junk.sqlite"
    junk.write_bytes(b"this is not sqlite" * 100)
    with pytest.raises(UserError, match="not a study database"):
        cli("study", "optimal-ilp", str(junk), "--env", "x")


# ---------------------------------------------------------------- report (synthetic data)


def record(group: str, kind: str, level: str, ilp: float, index: int, metrics: dict,
           mode: str = "ceiling", robots: int = 10) -> TrialRecord:
    """A stored trial with the given metrics."""
    return TrialRecord(condition=f"{group}|{ilp}|{mode}", seed=index, trial_index=index,
                       group_name=group, family=kind, kind=kind, level=level, map_path=None,
                       robots=robots, ilp_s=ilp, beacon_mode=mode, status="ok", error=None,
                       metrics=metrics, code_version="test", wall_s=0.0)


def metrics(time: float, flight: float, collisions: float, energy: float,
            complete: bool = True) -> dict:
    """Trial metrics with an energy split 70/20/10."""
    parts = {"flight": 0.7 * energy, "beacon": 0.2 * energy, "ground": 0.1 * energy}
    return {"coverage": 0.9, "complete": complete, "coverage_time_s": time,
            "flight_time_s": flight, "collisions": collisions,
            "energy_j": {**parts, "total": energy}, "end_reason": "complete"}


def synthetic_store(path: Path, ilps=(6, 12, 24), levels=("low", "high"), n: int = 5,
                    hover: bool = True) -> Path:
    """A store whose means are known: time 10*ilp, flight 1000/ilp, energy 2000 - 10*ilp."""
    rng = np.random.default_rng(0)
    with Store(path, writer=True) as store:
        store.set_meta("study_name", "synthetic")
        for level in levels:
            for ilp in ilps:
                for i in range(n):
                    noise = float(rng.normal(0, 1))
                    bump = 50 if level == "high" else 0
                    store.add(record(f"corridor-{level}", "corridor", level, ilp, i, metrics(
                        10 * ilp + noise + bump, 1000 / ilp + noise, 40 / ilp + i % 2,
                        2000 - 10 * ilp + 3 * noise, complete=i % 2 == 0)))
        if hover:
            for i in range(n):
                store.add(record("corridor-hover", "corridor", "low", 6, i,
                                 metrics(60, 166, 7, 5820.0), mode="hover"))
    return path


def test_condition_summary_gives_means_standard_errors_and_complete_share(tmp_path):
    db = synthetic_store(tmp_path / "s.sqlite")
    with Store(db) as store:
        frame = study_frame.trials_frame(store)
    summary = tables.condition_summary(frame)
    row = summary[(summary.group_name == "corridor-low") & (summary.ilp_s == 12)].iloc[0]
    times = frame[(frame.group_name == "corridor-low") & (frame.ilp_s == 12)].coverage_time_s
    assert row.n_ok == 5 and row.complete_share == pytest.approx(0.6)
    assert row.coverage_time_s_mean == pytest.approx(times.mean())
    assert row.coverage_time_s_se == pytest.approx(scipy.stats.sem(times))
    assert row.energy_beacon_j_mean == pytest.approx(0.2 * row.energy_total_j_mean)
    assert row.collisions_per_robot_mean == pytest.approx(row.collisions_mean / 10)
    assert row.time_cap_share == 0


def test_report_statistics_match_independent_computations(tmp_path):
    db = synthetic_store(tmp_path / "s.sqlite")
    with Store(db) as store:
        rep = report.build_report(store, tmp_path / "out")
        frame = study_frame.trials_frame(store)
    corridor = [a for a in rep.anova if a["family"] == "corridor" and a["beacon_mode"] ==
                "ceiling" and a["metric"] == "coverage_time_s"][0]
    assert corridor["design"] == "two-way"
    terms = {t["term"]: t for t in corridor["terms"]}
    assert set(terms) == {"ilp", "level", "ilp x level"}
    assert (terms["ilp"]["df"], terms["level"]["df"], terms["ilp"]["df_resid"]) == (2, 1, 24)
    assert terms["level"]["p"] < 1e-6
    low = frame[frame.group_name == "corridor-low"]
    change = [c for c in rep.relative_changes if c["group"] == "corridor-low"][0]
    means = low.groupby("ilp_s").mean(numeric_only=True)
    assert (change["from_ilp_s"], change["to_ilp_s"]) == (6, 24)
    assert change["energy_total_j"] == pytest.approx(
        means.energy_total_j[24] / means.energy_total_j[6] - 1)
    summary = tables.condition_summary(frame)
    ceiling = summary[summary.beacon_mode == "ceiling"]
    r = [c for c in rep.correlations if c["scope"] == "corridor"][0]
    assert r["n_conditions"] == 6
    assert r["r"] == pytest.approx(np.corrcoef(ceiling.flight_time_s_mean,
                                               ceiling.energy_total_j_mean)[0, 1])
    groups = {g["group_name"]: g for g in rep.groups}
    assert groups["corridor-low"]["n_ok"] == 15
    assert groups["corridor-low"]["complete_share"] == pytest.approx(9 / 15)
    ratio = rep.beacon_mode_energy[0]
    assert ratio["ratio"] == pytest.approx(5820 / means.energy_total_j[6])


def test_one_way_anova_for_a_single_level_equals_scipy(tmp_path):
    db = synthetic_store(tmp_path / "s.sqlite", levels=("low",), hover=False)
    with Store(db) as store:
        rep = report.build_report(store, tmp_path / "out")
        frame = study_frame.trials_frame(store)
    result = [a for a in rep.anova if a["metric"] == "flight_time_s"][0]
    assert result["design"] == "one-way"
    f, p = scipy.stats.f_oneway(*[g.flight_time_s for _, g in frame.groupby("ilp_s")])
    assert result["terms"][0]["F"] == pytest.approx(f)
    assert result["terms"][0]["p"] == pytest.approx(p)


def test_report_writes_figures_tables_and_summary(tmp_path):
    db = synthetic_store(tmp_path / "s.sqlite")
    out = tmp_path / "out"
    assert cli("study", "report", str(db), "--out", str(out)) == 0
    names = {p.name for p in out.iterdir()}
    for metric in ("coverage_time_s", "flight_time_s", "collisions", "energy"):
        assert f"fig_corridor_{metric}.png" in names
        assert (out / f"fig_corridor_{metric}.png").read_bytes()[:4] == b"\x89PNG"
    assert {"trials.csv", "trials.parquet", "conditions.csv", "summary.md"} <= names
    assert len(pd.read_parquet(out / "trials.parquet")) == 35
    assert len(pd.read_csv(out / "trials.csv")) == 35
    md = (out / "summary.md").read_text()
    assert "# Study report: synthetic" in md and "| corridor-low | 6 |" in md
    assert "## ANOVA" in md and "ilp x level" in md


def test_report_on_a_partial_study_skips_what_lacks_data_and_says_so(tmp_path, capsys):
    db = synthetic_store(tmp_path / "p.sqlite", ilps=(6, 12), levels=("low",), n=1, hover=False)
    assert cli("study", "report", str(db), "--out", str(tmp_path / "o"), "--json") == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["anova"] == [] and rep["correlations"] == []
    assert len(rep["conditions"]) == 2 and rep["conditions"][0]["coverage_time_s_se"] is None
    skipped = "\n".join(rep["skipped"])
    assert "no residual degrees of freedom" in skipped
    assert "relative change 6 -> 24 s for corridor-low: a condition is missing" in skipped
    assert "Pearson's r" in skipped and "no hover or land conditions" in skipped
    assert "no residual degrees of freedom" in (tmp_path / "o" / "summary.md").read_text()


def test_report_on_a_single_condition_notes_each_gap_once(tmp_path, capsys):
    db = synthetic_store(tmp_path / "p.sqlite", ilps=(6,), levels=("low",), n=3, hover=False)
    assert cli("study", "report", str(db), "--out", str(tmp_path / "o"), "--json") == 0
    skipped = json.loads(capsys.readouterr().out)["skipped"]
    assert "ANOVAs for corridor: fewer than two inter-launch periods" in skipped
    assert "relative changes for corridor-low: only one inter-launch period" in skipped
    assert len(skipped) == 5


def test_report_on_an_empty_study_still_works(tmp_path):
    db = tmp_path / "e.sqlite"
    Store(db, writer=True).close()
    assert cli("study", "report", str(db), "--out", str(tmp_path / "o")) == 0
    assert "the database holds no trials" in (tmp_path / "o" / "summary.md").read_text()


# ---------------------------------------------------------------- optimal ILP


def means_frame(ilps, **columns) -> pd.DataFrame:
    """A condition summary of one group with the given per-ILP means."""
    data = {"group_name": "env", "condition": [f"c{i}" for i in ilps], "ilp_s": list(ilps),
            "n_ok": 10}
    for name in ("coverage_time_s", "energy_total_j", "collisions"):
        data[f"{name}_mean"] = columns.get(name, [1.0] * len(ilps))
    return pd.DataFrame(data)


def test_optimum_of_an_exact_cubic_case_is_where_the_calculus_says():
    ilps = np.array([6, 8, 10, 12, 18, 24], dtype=float)
    frame = means_frame(ilps, coverage_time_s=list(ilps), energy_total_j=list((ilps - 10) ** 2))
    only_energy = optimal.optimise(frame, "env", optimal.parse_weights("energy=1"))
    assert only_energy.ilp_s == pytest.approx(10, abs=0.02)
    # d/dx [0.1 (x - 6) / 18 + (x - 10)^2 / 196] = 0  at  x = 10 - 0.1 * 196 / 36
    mixed = optimal.optimise(frame, "env", optimal.parse_weights("time=0.1,energy=1"))
    assert mixed.ilp_s == pytest.approx(10 - 0.1 * 196 / 36, abs=0.02)
    assert mixed.note is None
    edge = optimal.optimise(frame, "env", optimal.parse_weights("time=1"))
    assert edge.ilp_s == 6 and "edge" in edge.note
    assert only_energy.normalised["collisions"].max() == 0
    assert mixed.to_json()["points"]["energy"] == list((ilps - 10) ** 2)


def test_pchip_does_not_overshoot_where_the_spline_does():
    ilps = [3, 4, 5, 6, 12]
    frame = means_frame(ilps, coverage_time_s=[60, 280, 90, 100, 190])
    weights = optimal.parse_weights("time=1")
    spline = optimal.optimise(frame, "env", weights, "spline")
    pchip = optimal.optimise(frame, "env", weights, "pchip")
    assert spline.curves["time"].max() > 280 * 1.05
    assert pchip.curves["time"].max() == pytest.approx(280)
    assert pchip.curves["time"].min() == pytest.approx(60)
    with pytest.raises(UserError, match="--interp"):
        optimal.optimise(frame, "env", weights, "linear")


def test_weights_parse_and_reject_nonsense():
    assert optimal.parse_weights("time=2, energy=0.5") == {"time": 2.0, "energy": 0.5,
                                                           "collisions": 0.0}
    for bad in ("speed=1", "time", "time=x", "time=-1", "time=0"):
        with pytest.raises(UserError, match="--weights"):
            optimal.parse_weights(bad)


def test_optimum_needs_a_known_group_with_two_ilps():
    with pytest.raises(UserError, match="no finished trials of that group"):
        optimal.optimise(means_frame([6, 8]), "nope", optimal.parse_weights("time=1"))
    with pytest.raises(UserError, match="at least two inter-launch periods"):
        optimal.optimise(means_frame([6]), "env", optimal.parse_weights("time=1"))


def test_optimal_ilp_command_prints_json_and_saves_the_curves(tmp_path, capsys):
    db = synthetic_store(tmp_path / "s.sqlite")
    png = tmp_path / "curves.png"
    assert cli("study", "optimal-ilp", str(db), "--env", "corridor-low", "--weights",
               "time=1,energy=1,collisions=1", "--json", "--out", str(png)) == 0
    result = json.loads(capsys.readouterr().out)
    assert 6 <= result["optimal_ilp_s"] <= 24
    assert result["points"]["ilp_s"] == [6, 12, 24]
    assert "3 ILPs" in result["note"]
    assert png.read_bytes()[:4] == b"\x89PNG"
    assert not math.isnan(result["weighted_sum"])


# ---------------------------------------------------------------- Dask


def test_dask_batches_cover_every_trial_once():
    from beaconswarm.study.dask_runner import batch_size, batches

    specs = list(runner.plan(parse_study(SMALL, "t")))
    parts = list(batches(specs, batch_size(len(specs), threads=2)))
    assert batch_size(len(specs), 2) == 4 and batch_size(10_000, 2) == 50
    assert [s for p in parts for s in p] == specs


def test_dask_path_stores_what_the_local_path_stores(tmp_path, core):
    from dask.distributed import LocalCluster

    _, local = run_tiny(tmp_path, "local.sqlite")
    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                      dashboard_address=None) as cluster:
        code, remote = run_tiny(tmp_path, "dask.sqlite", "--scheduler",
                                cluster.scheduler_address, "--batch-size", "3")
    assert code == 0
    assert stored(remote) == stored(local)


def test_an_unreachable_scheduler_is_a_user_error(tmp_path, core, monkeypatch):
    from beaconswarm.study import dask_runner

    monkeypatch.setattr(dask_runner, "CONNECT_TIMEOUT", "1s")
    with pytest.raises(UserError, match="cannot reach the Dask scheduler"):
        run_tiny(tmp_path, "x.sqlite", "--scheduler", "tcp://127.0.0.1:9")


def test_progress_bar_with_eta_goes_to_stderr(tmp_path, core, capsys):
    cli("study", "run", str(write(tmp_path, SMALL)), "--db", str(tmp_path / "p.sqlite"))
    captured = capsys.readouterr()
    assert "28/28" in captured.err and "<00:00" in captured.err
    assert "28/28" not in captured.out and "28 trials planned" in captured.out
