"""Controller pairs in Python (docs/controllers.md): the protocol on real trials, the
paper's pair in NumPy against the Rust one on the same batched path, the names a
config and a study take, and a controller that goes wrong failing its trial in one
line naming the algorithm and the tick."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import beaconswarm as bs
from beaconswarm import controllers, core
from beaconswarm.errors import UserError
from beaconswarm.study import runner
from beaconswarm.study.config import parse_study
from beaconswarm.study.store import Store
from pairs_for_tests import AT_TICK, Counting, wrong

PAPER = "python:beaconswarm.examples.paper:PaperPair"


def small(kind: str, seed: int, **fields) -> bs.TrialConfig:
    """A small building of `kind`: seconds to simulate in Python."""
    size = {"corridor": {"corridor_cells": 16}, "open": {"open_width": 4, "open_height": 4},
            "mixed": {"corridor_cells": 10, "rooms": 1, "room_side": 3}}[kind]
    fields = {"robots": 7, "ilp_s": 4.0, "time_cap_s": 500.0, **fields}
    return bs.TrialConfig.generated(kind, seed, **size, **fields)


def without_algorithm(result: dict) -> dict:
    """A result's fields but the algorithm's name and the core's source hash."""
    return {k: v for k, v in result.items() if k not in ("algorithm", "core_version")}


@pytest.mark.parametrize(("kind", "seed", "model"), [
    ("corridor", 1, {}), ("open", 2, {}), ("mixed", 3, {}),
    ("corridor", 4, {"radio": {"packet_loss": 0.2}, "faults": {"beacon_per_h": 30.0}}),
])
def test_the_papers_pair_in_numpy_decides_as_the_rust_pair_does(kind, seed, model):
    config = small(kind, seed, replay_hz=10.0, model=model).to_dict()
    rust = core.run_trial({**config, "algorithm": "stirling2010_batched"})
    python = core.run_trial({**config, "algorithm": PAPER})
    assert python["algorithm"] == PAPER
    assert python["beacons_final"] > 1 and python["coverage"] > 0.3, python
    # Every replay frame (where each robot was, 10 times a second) and every metric.
    assert python["replay"] == rust["replay"]
    assert without_algorithm(python) == without_algorithm(rust)


def test_a_registered_pair_runs_its_robots_with_their_memory_slots():
    controllers.register_algorithm("counting", Counting)
    config = small("corridor", 5, algorithm="counting")
    result = config.run()
    assert result.algorithm == "counting"
    assert result.end_reason == "finished" and result.landed == 7, result
    # 8 s of flight at 10 Hz, counted in each explorer's own slot: a robot lands on the
    # tick after its gauge passes 8 s, so each robot's explorer ran 81 ticks.
    assert result.flight_time_s > 7 * 8.0
    assert core.run_trial(config.to_dict()) == core.run_trial(config.to_dict())


def test_memory_slots_are_each_robots_own_and_persist():
    seen: list[np.ndarray] = []

    class Watch(Counting):
        def explore(self, obs):
            seen.append(np.column_stack([obs.source, obs.memory[:, 0]]))
            return super().explore(obs)

    controllers.register_algorithm("watch", Watch)
    small("corridor", 6, algorithm="watch").run()
    ticks: dict[int, list[float]] = {}
    for rows in seen:
        for source, count in rows:
            ticks.setdefault(int(source), []).append(count)
    assert sorted(ticks) == list(range(1, 8))
    for counts in ticks.values():
        assert counts == list(range(len(counts))), "each robot counts its own ticks from 0"


def test_observations_hold_only_the_robots_own_senses():
    got: dict[str, object] = {}

    class Look(Counting):
        def explore(self, obs):
            got["explorers"] = obs
            return super().explore(obs)

        def relay(self, obs):
            got["beacons"] = obs
            return super().relay(obs)

    controllers.register_algorithm("look", Look)
    small("open", 7, algorithm="look", time_cap_s=20.0).run()
    e, b = got["explorers"], got["beacons"]
    assert isinstance(e, controllers.ExplorerObs) and isinstance(b, controllers.BeaconObs)
    n, k = e.heard.source.shape
    assert e.ir.shape == (n, 8) and e.heard.rel.shape == (n, k, 2) and k >= 1
    assert np.all(e.heard.count == e.heard.mask.sum(axis=1))
    assert set(vars(e)) == {"tick", "dt", "source", "ir", "flown_s", "heard", "memory"}
    assert b.attached.dtype == bool and b.attached[0], "the base hangs at its perch"
    with pytest.raises(ValueError):
        e.ir[0, 0] = 0.0  # what the robot sensed is read-only; its memory is its own copy
    e.memory[0, 0] = 1.0


@pytest.mark.parametrize(("how", "says"), [
    ("raise", "explore: raised ZeroDivisionError: east is not a direction"),
    ("shape", "explore: returned t of shape (1, 3), expected (1, 2)"),
    ("nan", "explore: returned a non-finite t for robot 1: nan"),
    ("inf", "explore: returned a non-finite t for robot 1: inf"),
    ("type", "explore: returned dict, expected ExplorerActions"),
    ("act", "explore: returned act = 7 for robot 1, expected a whole number from 0 to 3"),
    ("message", "explore: returned msg.goal_cm = 300 for robot 1, expected a whole number "
                "from 0 to 127"),
    ("memory", "explore: returned a non-finite memory for robot 1: nan"),
    ("relay-raise", "relay: raised KeyError: 'no such neighbour'"),
    ("relay-inf", "relay: returned a non-finite t for robot 0: inf"),
])
def test_a_controller_that_goes_wrong_fails_its_trial_in_one_line(how, says):
    name = f"wrong-{how}"
    controllers.register_algorithm(name, wrong(how))
    with pytest.raises(UserError) as e:
        small("corridor", 8, algorithm=name).run()
    text = str(e.value)
    assert "\n" not in text
    assert text.startswith(f'algorithm "{name}" failed at tick {AT_TICK} (t = 6.0 s): '), text
    assert text.endswith(says), text


@pytest.mark.parametrize("policy", ["demand", "gated"])
def test_a_launch_policy_on_the_request_bit_is_refused_for_a_python_pair(policy):
    # The bridge's messages carry no request bit: such a trial would never launch.
    config = small("corridor", 1, algorithm=PAPER, model={"launch": {"policy": policy}})
    with pytest.raises(UserError, match=f"policy = {policy} launches on the beacons' "
                       "request bit") as e:
        config.run()
    assert "\n" not in str(e.value)


def test_the_crowd_hold_is_refused_for_a_python_pair():
    config = small("corridor", 1, algorithm=PAPER,
                   model={"launch": {"policy": "density", "crowd_k": 4}})
    with pytest.raises(UserError, match="crowd_k holds the launches on the beacons' crowd bit"):
        config.run()


@pytest.mark.parametrize(("key", "value"), [("detach_cue", "quiet"),
                                          ("searched_rule", "points_back")])
def test_the_numpy_paper_pair_refuses_a_switch_it_does_not_have(key, value):
    config = small("corridor", 1, algorithm=PAPER, model={"beacon": {key: value}})
    with pytest.raises(UserError, match=f"beacon.{key} = {value} is not written in this "
                       "pair") as e:
        config.run()
    assert "\n" not in str(e.value) and "before its first tick" in str(e.value)


def test_a_python_pair_launches_on_the_density_cue_as_the_rust_pair_does():
    config = small("corridor", 2, model={"launch": {"policy": "density"}}).to_dict()
    rust = core.run_trial({**config, "algorithm": "stirling2010_batched"})
    python = core.run_trial({**config, "algorithm": PAPER})
    assert len(rust["launches"]) > 2 and python["launches"] == rust["launches"]


def test_names_are_checked_where_they_are_given():
    with pytest.raises(UserError, match="cannot import no_such_module"):
        small("corridor", 1, algorithm="python:no_such_module:Pair")
    with pytest.raises(UserError, match="beaconswarm.examples.paper has no Nope"):
        small("corridor", 1, algorithm="python:beaconswarm.examples.paper:Nope")
    with pytest.raises(UserError, match="is not a controller pair"):
        small("corridor", 1, algorithm="python:beaconswarm.examples.paper:Params")
    with pytest.raises(UserError, match="python:package.module:Class"):
        small("corridor", 1, algorithm="no_such_algorithm")
    with pytest.raises(UserError, match="one of the core's algorithms"):
        controllers.register_algorithm("stirling2010", Counting)
    with pytest.raises(UserError, match="is no name"):
        controllers.register_algorithm("a;b", Counting)


STUDY = """
name = "python-pairs"
base_seed = 3
trials = 2
[groups.rust]
kind = "corridor"
robots = 5
ilp_s = [4]
time_cap_s = 200
size = {{ corridor_cells = 12 }}
[groups.python]
kind = "corridor"
robots = 5
ilp_s = [4]
time_cap_s = 200
size = {{ corridor_cells = 12 }}
algorithm = "{python}"
"""


def test_a_study_runs_a_python_pair_and_records_one_that_fails(tmp_path):
    study = parse_study(STUDY.format(python="python:pairs_for_tests:Raises"), "s.toml")
    with Store(tmp_path / "s.sqlite", writer=True) as store:
        summary = runner.run_study(study, store, runner.local_executor(2), quiet=True)
        rows = {r["group_name"]: r for r in store.rows()}
    assert summary.ran == 4 and summary.failed_now == 2
    assert rows["rust"]["status"] == "ok"
    failed = rows["python"]
    assert failed["status"] == "failed" and "\n" not in failed["error"]
    assert 'algorithm "python:pairs_for_tests:Raises" failed at tick' in failed["error"]


def test_a_study_file_refuses_a_pair_it_cannot_import():
    with pytest.raises(UserError, match="groups.python.algorithm: cannot import nowhere"):
        parse_study(STUDY.format(python="python:nowhere:Pair"), "s.toml")


def test_run_trials_runs_python_pairs_on_threads_as_one_by_one():
    configs = [dataclasses.replace(small("corridor", s), algorithm=PAPER) for s in (9, 10)]
    together = bs.run_trials(configs, threads=2)
    assert [r.flight_time_s for r in together] == [c.run().flight_time_s for c in configs]


def test_a_dask_cluster_runs_a_python_pair_as_the_local_workers_do(tmp_path):
    from dask.distributed import LocalCluster

    from beaconswarm.study.dask_runner import run_dask

    study = parse_study(STUDY.format(python=PAPER), "s.toml")
    stored = []
    for name in ("local", "dask"):
        with Store(tmp_path / f"{name}.sqlite", writer=True) as store:
            if name == "local":
                runner.run_study(study, store, runner.local_executor(2), quiet=True)
            else:
                # A worker process, as on a real cluster: it imports the pair itself.
                with LocalCluster(n_workers=1, threads_per_worker=2, processes=True,
                                  dashboard_address=None) as cluster:
                    runner.run_study(study, store, run_dask(cluster.scheduler_address),
                                     quiet=True)
            stored.append({(r["condition"], r["seed"]): (r["status"], r["metrics"])
                           for r in store.rows()})
    assert stored[0] == stored[1]
    assert {status for status, _ in stored[0].values()} == {"ok"}
