"""The corridor generators and the coverage measures from the command line (issue 10)."""

from __future__ import annotations

import json

import pytest


def stats(cli, *args: str) -> dict:
    """`env stats ... --json` as a dict."""
    return json.loads(cli("env", "stats", *args, "--json", check=True).stdout)


PAPER = [("low", 3.56, 1.23, 0.40), ("medium", 5.82, 1.07, 0.65), ("high", 9.5, 1.63, 0.75)]


@pytest.mark.parametrize("level,mean,std,reach", PAPER)
def test_default_corridors_match_the_paper_and_are_within_reach(cli, level, mean, std, reach):
    s = stats(cli, "corridor", "--complexity", level, "--samples", "1000")
    assert s["generator"] == "compact" and s["robots"] == 20
    assert abs(s["branches_mean"] - mean) / mean < 0.05
    assert abs(s["branches_std"] - std) / std < 0.25
    assert s["reach_share"] >= reach
    assert 0.4 < s["loops_mean"] < 0.6
    assert sum(s["base_depth_hist"]) == 1000
    assert len(s["base_depth_hist"]) == s["base_depth_max"] + 1


def test_the_tree_generator_stays_available(cli):
    s = stats(cli, "corridor", "--generator", "tree", "--samples", "300")
    assert s["generator"] == "tree" and s["loops_mean"] == 0
    a = cli("env", "generate", "corridor", "--generator", "tree", "--seed", "4", check=True)
    b = cli("env", "generate", "corridor", "--seed", "4", check=True)
    assert a.stdout != b.stdout


def test_robots_sets_the_reach(cli):
    short = stats(cli, "corridor", "--samples", "300", "--robots", "10")
    long = stats(cli, "corridor", "--samples", "300", "--robots", "39")
    assert (short["robots"], long["robots"]) == (10, 39)
    assert short["reach_share"] < long["reach_share"] == 1.0


def test_mixed_stats_give_the_base_in_a_room(cli):
    s = stats(cli, "mixed", "--samples", "300")
    assert 0.3 < s["base_in_room_share"] < 0.6
    assert "base_in_room_share" not in stats(cli, "open", "--samples", "50")


BAD_SIZES = [["--grid", "0"], ["--grid", "1"], ["--grid", "2"], ["--cells", "0"]]


@pytest.mark.parametrize("flags", BAD_SIZES)
def test_impossible_sizes_are_one_line_errors(cli, flags):
    proc = cli("env", "generate", "corridor", *flags)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and "panicked" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1


def test_trials_report_coverage_per_cell(cli):
    proc = cli("run", "open", "--obstacles", "low", "--seed", "2", "--json", check=True)
    m = json.loads(proc.stdout)
    assert m["coverage_cells"] >= m["coverage"]
    assert isinstance(m["complete_cells"], bool)
    assert m["complete_cells"] == (m["coverage_cells"] == 1.0)
