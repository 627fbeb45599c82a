"""`beaconswarm audit` as a user calls it, and its Python function, on real trials."""

from __future__ import annotations

import json

from beaconswarm import core
from beaconswarm.audit import CLASSES, audit_trial


def test_one_trial_in_words(cli):
    out = cli("audit", "corridor", "--complexity", "low", "--seed", "4", check=True).stdout
    assert "the rules' ideal" in out and "reach bound" in out
    assert "classes:" in out


def test_the_python_function_gives_what_the_command_prints(cli):
    text = core.generate_map("open", 5, obstacles="high")
    a = audit_trial({"map": text, "robots": 20, "ilp_s": 6.0, "seed": 5})
    assert {"reach_bound", "ideal", "gap", "classes", "trial"} <= a.keys()
    assert set(a["classes"]) <= set(CLASSES)
    assert 0.0 < a["ideal"]["coverage"] <= a["reach_bound"] + 1e-9
    got = json.loads(cli("audit", "open", "--obstacles", "high", "--seed", "5", "--json",
                         check=True).stdout)
    (trial,) = got["trials"]
    assert trial["coverage"] == a["trial"]["coverage"]
    assert trial["ideal_coverage"] == a["ideal"]["coverage"]
    assert trial["classes"] == a["classes"]


def test_samples_give_a_summary_per_building(cli):
    got = json.loads(
        cli("audit", "corridor", "--complexity", "high", "--samples", "4", "--seed", "30",
            "--json", check=True).stdout
    )
    assert [t["seed"] for t in got["trials"]] == [30, 31, 32, 33]
    s = got["summary"]["corridor high"]
    assert s["trials"] == 4
    assert sum(s["classes"].values()) >= 4, "every trial has at least one class"
    assert 0.0 <= s["within_slack_share"] <= 1.0
    table = cli("audit", "corridor", "--samples", "2", check=True).stdout
    assert table.splitlines()[0].split()[:2] == ["condition", "n"]


def test_a_map_file_is_audited(cli, tmp_path):
    m = tmp_path / "u.txt"
    m.write_text("########\n#B.....#\n######.#\n#......#\n########\n")
    out = cli("audit", "--map", str(m), "--robots", "12", check=True).stdout
    assert "classes: at_ideal" in out


def test_bad_flags_give_one_line_and_status_2(cli, tmp_path):
    for args in (
        ["--samples", "0"],
        ["--paper"],
        ["--ilp", "0"],
        ["--map", str(tmp_path / "missing.txt")],
    ):
        proc = cli("audit", *args)
        assert proc.returncode == 2, args
        assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr, args
