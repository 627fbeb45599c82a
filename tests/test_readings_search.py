"""The readings search (issue 36, scripts/readings-search.py): its design is the one its
README describes, and every reading it writes is a study file the CLI accepts, with every
switch at the value the reading gives."""

from __future__ import annotations

import importlib.util
import itertools
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def search():
    """The script as a module."""
    spec = importlib.util.spec_from_file_location("readings_search",
                                                  ROOT / "scripts" / "readings-search.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["readings_search"] = module
    spec.loader.exec_module(module)
    return module


def signs(search, reading):
    """+1 where a switch is at its other value, -1 at the paper's."""
    return [1 if reading[f.key] == f.other else -1 for f in search.FACTORS]


def test_the_screening_is_a_resolution_iv_fraction_of_64_readings(search):
    runs = [signs(search, r) for r in search.design()]
    assert len(runs) == 64 and len({tuple(r) for r in runs}) == 64
    k = len(search.FACTORS)
    for a, b in itertools.combinations(range(k), 2):  # balanced and orthogonal
        assert sum(r[a] * r[b] for r in runs) == 0
    for a in range(k):
        assert sum(r[a] for r in runs) == 0
    # Resolution IV: no main effect aliased with a two-switch interaction.
    for a, (b, c) in itertools.product(range(k), itertools.combinations(range(k), 2)):
        if a not in (b, c):
            assert abs(sum(r[a] * r[b] * r[c] for r in runs)) < 64, (a, b, c)


def test_the_default_and_the_literal_reading_count_their_departures(search):
    assert search.departures(search.LITERAL) == 0
    assert search.departures(search.DEFAULT) == 15
    assert set(search.DEFAULT) == set(search.KEYS)


def test_a_reading_is_a_study_the_cli_accepts_with_its_switches(search, tmp_path):
    from beaconswarm.study.config import load_study
    from beaconswarm.study.runner import plan, trial_config

    reading = search.design()[37]
    path = tmp_path / "r.toml"
    path.write_text(search.study_text("r", reading, 1, 3601))
    configs = [trial_config(s) for s in plan(load_study(str(path)))]
    assert len(configs) == 46  # the paper's 40 conditions and 6 hover ones
    assert {c["beacon_mode"] for c in configs} == {"ceiling", "hover"}
    for config in configs:
        for key, value in reading.items():
            section, name = key.split(".")
            got = config["model"][section][name]
            want = float("inf") if value == "inf" else value
            assert got == want or (isinstance(got, str) and got.lower() == "inf"
                                   and want == float("inf")), (key, got, value)
