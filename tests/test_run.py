"""`beaconswarm run` and `demo` as a user calls them: the JSON contract, determinism, errors."""

from __future__ import annotations

import json

REQUIRED = {
    "coverage",
    "complete",
    "coverage_time_s",
    "end_reason",
    "flight_time_s",
    "collisions",
    "energy_j",
    "robots",
    "ilp_s",
    "seed",
}


def run_json(cli, *args: str) -> dict:
    proc = cli("run", *args, "--json", check=True)
    return json.loads(proc.stdout)


def test_run_json_has_the_contract_fields(cli):
    m = run_json(cli, "mixed", "--seed", "3")
    assert REQUIRED <= m.keys()
    assert set(m["energy_j"]) >= {"flight", "beacon", "ground", "total"}
    assert 0.0 < m["coverage"] <= 1.0
    assert m["end_reason"] in {"complete", "finished", "exhausted", "time_cap"}
    assert m["robots"] == 20 and m["ilp_s"] == 6.0 and m["seed"] == 3
    assert m["complete"] == (m["coverage"] == 1.0)


def test_open_space_defaults_follow_the_paper(cli):
    for level, robots in [("low", 15), ("medium", 18), ("high", 20)]:
        assert run_json(cli, "open", "--obstacles", level)["robots"] == robots


def test_same_command_same_bits(cli):
    a = cli("run", "corridor", "--seed", "9", "--json", check=True).stdout
    b = cli("run", "corridor", "--seed", "9", "--json", check=True).stdout
    c = cli("run", "corridor", "--seed", "10", "--json", check=True).stdout
    assert a == b
    assert a != c


def test_hover_beacons_cost_more_than_ceiling_beacons(cli):
    ceiling = run_json(cli, "mixed", "--seed", "4")
    hover = run_json(cli, "mixed", "--seed", "4", "--beacon-mode", "hover")
    land = run_json(cli, "mixed", "--seed", "4", "--beacon-mode", "land")
    assert hover["energy_j"]["total"] > ceiling["energy_j"]["total"]
    assert land["energy_j"]["beacon"] < hover["energy_j"]["beacon"]


def test_a_map_file_runs(cli, tmp_path):
    path = tmp_path / "corridor.txt"
    path.write_text("; an L-shaped corridor\n#######\n#B....#\n#####.#\n#####.#\n#######\n")
    m = run_json(cli, "--map", str(path), "--robots", "10")
    assert m["coverage"] == 1.0 and m["end_reason"] == "complete"


def test_bad_flags_are_one_line_errors(cli):
    for args in (["--robots", "0"], ["--ilp", "0"], ["--time-cap", "-5"]):
        proc = cli("run", *args)
        assert proc.returncode == 2, args
        assert "Traceback" not in proc.stderr
        assert len(proc.stderr.strip().splitlines()) == 1


def test_demo_writes_replay_and_metrics(cli, tmp_path):
    proc = cli("demo", "--out", str(tmp_path), check=True)
    assert "coverage" in proc.stdout
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert REQUIRED <= metrics.keys()
    html = (tmp_path / "replay.html").read_text()
    assert html.startswith("<!DOCTYPE html>") or html.lower().startswith("<!doctype html>")
    assert (tmp_path / "map.txt").read_text().count("B") == 1
