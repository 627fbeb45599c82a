"""docs/examples/learn_es.py, a short run: an evolution strategy over a linear explorer
policy (NumPy only) whose return rises over its iterations, above a random policy's."""

from __future__ import annotations

import importlib.util
import sys

import numpy as np
import pytest

from conftest import ROOT

pytest.importorskip("gymnasium", reason="the envs extra is part of the test extra")


def example():
    """The example as a module (it lives in docs/, not in the package)."""
    spec = importlib.util.spec_from_file_location("learn_es", ROOT / "docs/examples/learn_es.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["learn_es"] = module  # its dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def test_the_policys_return_rises_above_a_random_policys():
    es = example()
    setup = es.Setup(iterations=8, population=8, corridor_cells=12, robots=4, time_cap_s=60.0,
                     seed=2)
    learned, random_ = es.learn(setup, report=False)
    assert len(learned) == len(random_) == 8
    late = np.mean(learned[-3:])
    assert late > learned[0] + 10.0, learned
    assert late > np.mean(random_) + 5.0, (learned, random_)


def test_scaled_observations_lie_in_minus_one_to_one():
    es = example()
    low, high = np.zeros(3), np.array([1.0, 2.0, 4.0])
    x = es.scaled(np.array([[0.0, 2.0, 1.0]]), low, high)
    assert np.allclose(x, [[-1.0, 1.0, -0.5, 1.0]])
    assert list(es.centred_ranks(np.array([3.0, 1.0, 2.0]))) == [0.5, -0.5, 0.0]
