"""The analysis scripts of issue 36, item 5: scripts/swarm-size.py and scripts/hover-study.py.

A tiny real study (2 swarm sizes x 2 trials, in a straight corridor map and in generated
high-branching buildings) through the swarm-size fit and page; the hover ratio's pairing
by trial, on made-up trials and on a tiny real hover study.
"""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
import pandas as pd

from beaconswarm.study import runner
from beaconswarm.study.config import load_study
from beaconswarm.study.store import Store

SCRIPTS = Path(__file__).resolve().parents[1] / "scripts"


def _script(name: str):
    """A script of scripts/ as a module (their file names have hyphens)."""
    spec = importlib.util.spec_from_file_location(name.replace("-", "_"), SCRIPTS / name)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _run(tmp_path: Path, text: str, name: str) -> Path:
    """Write a study file, run it on one worker, return its store."""
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    db = tmp_path / f"{name}.sqlite"
    with Store(db, writer=True) as store:
        summary = runner.run_study(load_study(path), store, runner.local_executor(1),
                                   quiet=True)
    assert summary.failed_now == 0 and summary.lost == 0
    return db


def test_swarm_size_fit_and_page_on_a_tiny_study(tmp_path):
    swarm = _script("swarm-size.py")
    (tmp_path / "line.txt").write_text("#" * 22 + "\n#B" + "." * 19 + "#\n" + "#" * 22 + "\n")
    groups = []
    for n in (3, 6):
        groups.append(f'[groups.straight-n{n}]\nmap = "line.txt"\nrobots = {n}\nilp_s = [6]\n')
        groups.append(f'[groups.high-n{n}]\nkind = "corridor"\ncomplexity = "high"\n'
                      f'size = {{corridor_cells = {6 * n}}}\nrobots = {n}\nilp_s = [6]\n')
    db = _run(tmp_path, 'name = "tiny"\nbase_seed = 1\ntrials = 2\n\n' + "\n".join(groups),
              "tiny")
    areas = swarm.trial_areas(db)
    assert len(areas) == 8
    assert list(areas["building"].unique()) == ["straight", "high"]  # the file's order
    straight = areas[areas["building"] == "straight"]
    assert (straight["free_m2"] == 20 * 9.0).all()
    assert (straight["reach_m2"] == (straight["n"] + 1) * 9.0).all()  # cells 0 ... n
    high = areas[areas["building"] == "high"]
    assert (high["free_m2"] == high["n"] * 6 * 9.0).all()  # a corridor building of 6 n cells
    assert np.allclose(areas["area_m2"], areas["coverage"] * areas["free_m2"])
    fits = swarm.fit_exponent(areas)
    for building in ("straight", "high"):
        fit = fits[building]
        assert math.isfinite(fit["slope_means"]) and math.isfinite(fit["slope_trials"])
        assert fit["sizes"] == 2 and fit["trials"] == 4
        assert 0.2 < fit["slope_means"] < 2.0
    page = swarm.page(areas, fits, tmp_path / "page", wall="Took no time.", command="cmd")
    text = page.read_text()
    assert "| straight |" in text and "| high | 3 |" in text and "Took no time." in text
    assert (tmp_path / "page" / "fig_swarm_size.png").stat().st_size > 1000
    assert len(pd.read_csv(tmp_path / "page" / "swarm_size.csv")) == 4


def _made_up(seeds: list[int], energies: list[float], mode: str) -> pd.DataFrame:
    """Trials of one environment and mode with the given seeds and total energies."""
    return pd.DataFrame({
        "kind": "open", "level": "low", "robots": 15, "ilp_s": 3.0, "beacon_mode": mode,
        "trial_index": range(len(seeds)), "seed": seeds, "energy_total_j": energies,
        **{m: 1.0 for m in ("energy_flight_j", "energy_beacon_j", "coverage", "sim_time_s",
                            "flight_time_s", "collisions")},
    })


def test_hover_ratio_pairs_by_trial():
    hover = _script("hover-study.py")
    ceiling = _made_up([11, 22, 33, 44], [1.0, 10.0, 100.0, 1000.0], "ceiling")
    # each hover trial costs twice its own ceiling trial; rows shuffled, one without a pair
    flown = _made_up([44, 22, 11, 33], [2000.0, 20.0, 2.0, 200.0], "hover")
    flown["trial_index"] = [3, 1, 0, 2]
    lone = _made_up([55], [5.0], "hover").assign(trial_index=4)
    pairs = hover.pair_modes(pd.concat([ceiling, flown, lone], ignore_index=True))
    assert len(pairs) == 4
    assert (pairs["energy_total_j_hover"] == 2 * pairs["energy_total_j_ceiling"]).all()
    table, spread = hover.ratios(pairs, resamples=500)
    row = table.iloc[0]
    # paired draws keep every trial's 2: the interval has no width; unpaired it would
    assert row["ratio"] == row["lo"] == row["hi"] == row["median_trial_ratio"] == 2.0
    assert math.isnan(spread["max_min"])  # one environment: no spread


def test_hover_pairs_of_a_real_study_fly_the_same_trials(tmp_path):
    hover = _script("hover-study.py")
    groups = "".join(f'[groups.open-low-{m}]\nkind = "open"\nobstacles = "low"\nrobots = 15\n'
                     f'ilp_s = [3]\nbeacon_mode = "{m}"\n\n' for m in ("ceiling", "hover"))
    db = _run(tmp_path, f'name = "h"\nbase_seed = 5\ntrials = 3\n\n{groups}', "hover")
    frame = hover.study_trials(db)
    pairs = hover.pair_modes(frame)
    assert len(pairs) == 3
    by_mode = {m: sorted(frame.loc[frame["beacon_mode"] == m, "seed"]) for m in
               ("ceiling", "hover")}
    assert by_mode["ceiling"] == by_mode["hover"] == sorted(pairs["seed"])
    table, _ = hover.ratios(pairs, resamples=200)
    assert table.iloc[0]["ratio"] > 1.0  # hovering beacons cost more energy
    page = hover.page(db, tmp_path / "page")
    assert "open-low" in page.read_text()


def test_the_committed_swarm_size_maps_are_what_the_script_makes():
    maps = _script("make-swarm-size-maps.py")
    committed = SCRIPTS.parent / "experiments" / "maps"
    assert (committed / "corridor-straight-200.txt").read_text() == maps.straight()
    assert (committed / "corridor-lattice-201.txt").read_text() == maps.lattice()
