"""docs/controllers.md's walk-through, run as the page runs it: its pair file written out
into an empty directory, the trial it quotes (from Python and from the `beaconswarm`
script), the one-line failures it quotes, its study file run and reported with the
tables it quotes, and the study results it quotes from docs/results/python-paper/."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import beaconswarm as bs
from beaconswarm import controllers
from beaconswarm.errors import UserError
from conftest import ROOT
from pairs_for_tests import wrong

PAGE = (ROOT / "docs" / "controllers.md").read_text(encoding="utf-8")
FLAT = " ".join(PAGE.split())
SCRIPT = Path(sys.executable).with_name("beaconswarm")  # the console script a user runs


def blocks() -> list[tuple[str, str]]:
    """The page's code blocks: (language, text), in order."""
    out, lang, lines = [], None, []
    for line in PAGE.splitlines():
        if line.startswith("```"):
            if lang is None:
                lang, lines = line[3:].strip(), []
            else:
                out.append((lang, "".join(f"{x}\n" for x in lines)))
                lang = None
        elif lang is not None:
            lines.append(line)
    return out


def block(lang: str, k: int = 0) -> str:
    """The page's k-th code block in `lang` (`""` for the untagged ones)."""
    return [text for tag, text in blocks() if tag == lang][k]


@pytest.fixture
def mypairs(tmp_path, monkeypatch):
    """An empty directory with the page's mypairs.py in it, importable."""
    (tmp_path / "mypairs.py").write_text(block("python"), encoding="utf-8")
    monkeypatch.syspath_prepend(str(tmp_path))
    yield tmp_path
    sys.modules.pop("mypairs", None)


def script(cwd: Path, *args: str) -> subprocess.CompletedProcess:
    """`beaconswarm ARGS` run in `cwd`, as the page runs it."""
    assert SCRIPT.exists(), f"the beaconswarm script is not beside {sys.executable}"
    return subprocess.run([str(SCRIPT), *args], cwd=cwd, capture_output=True, text=True,
                          timeout=600, check=False)


def test_the_pages_pair_runs_the_trial_it_quotes(mypairs):
    namespace: dict = {}
    exec(compile(block("python", 1), "controllers.md", "exec"), namespace)  # noqa: S102
    r = namespace["result"]
    quoted = (f"`{r.end_reason}`, {r.coverage:.1%} covered, {r.beacons_final} beacons, "
              f"{r.flight_time_s:,.0f} robot-seconds")
    assert quoted.replace("%", " %") in FLAT, quoted
    paper = bs.TrialConfig.generated("corridor", 1, time_cap_s=300).run()
    quoted = (f"covers {paper.coverage:.1%} with {paper.beacons_final} beacons and "
              f"{paper.flight_time_s:,.0f} s")
    assert quoted.replace("%", " %") in FLAT, quoted
    # The same trial from the command line, the pair found in the working directory.
    command = next(line for line in block("").splitlines() if "mypairs:Spread" in line)
    proc = script(mypairs, *command.removeprefix("$ beaconswarm ").split())
    assert proc.returncode == 0, proc.stderr
    assert f"coverage: {r.coverage:.1%}".replace("%", " %") in proc.stdout, proc.stdout


def test_the_pages_failures_are_what_the_wrong_pairs_say():
    from test_controllers import small

    quoted = [line for line in block("", 1).splitlines() if line.startswith("algorithm ")]
    assert len(quoted) == 2
    for line in quoted:
        name = line.split('"')[1]
        controllers.register_algorithm(name, wrong(name.removeprefix("wrong-")))
        with pytest.raises(UserError) as e:
            small("corridor", 8, algorithm=name).run()
        assert str(e.value) == line


def test_the_pages_study_runs_and_reports_the_tables_it_quotes(mypairs):
    (mypairs / "spread.toml").write_text(block("toml"), encoding="utf-8")
    commands = [line.removeprefix("$ beaconswarm ").split()
                for line in block("", 3).splitlines() if line.startswith("$ beaconswarm study")]
    assert [c[:2] for c in commands] == [["study", "run"], ["study", "report"]]
    assert "--trials" in commands[0]
    for command in commands:
        proc = script(mypairs, *command, *(["--quiet", "--workers", "1"]
                                           if command[1] == "run" else []))
        assert proc.returncode == 0, proc.stderr
    summary = (mypairs / "spread-report" / "summary.md").read_text(encoding="utf-8")
    section = PAGE.split("## 5. ", 1)[1].split("\n## ", 1)[0]
    rows = [line for line in section.splitlines() if line.startswith("| corridor-")]
    assert len(rows) == 3, rows
    for row in rows:
        assert row in summary.splitlines(), row


def test_the_pages_study_results_are_the_reports():
    """The Python pair against the Rust one: the page's table is the stored report's."""
    summary = (ROOT / "docs" / "results" / "python-paper" / "summary.md").read_text(
        encoding="utf-8").splitlines()
    section = PAGE.split("## The paper's pair in Python", 1)[1].split("\n## ", 1)[0]
    rows = [line for line in section.splitlines() if line.startswith("| ")
            and not line.startswith("| group")]
    assert len(rows) == 6, rows  # batched and python, against rust, in three kinds
    for row in rows:
        assert row in summary, row
