"""Facts of the README and docs that can be checked without timing (issue 28, points 1-9):
they agree with the code and with each other, and no command copied from the README
overwrites a tracked file."""

from __future__ import annotations

import re
from pathlib import Path

from beaconswarm.endings import END_REASONS, EndReason
from beaconswarm.params import reference
from beaconswarm.study.config import load_study

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
NUMBER_WORDS = ("No", "One", "Two", "Three", "Four", "Five", "Six", "Seven", "Eight", "Nine",
                "Ten", "Eleven", "Twelve")


def test_the_readme_counts_the_parameters_params_lists():
    (count,) = re.findall(r"`beaconswarm params` lists all (\d+)", README)
    assert int(count) == len(reference())


def test_every_image_of_the_readme_is_a_file_of_the_checkout():
    images = re.findall(r"!\[[^]]*\]\(([^)]+)\)", README)
    assert images and all(not i.startswith("http") and (ROOT / i).is_file() for i in images)


def test_no_readme_command_writes_into_the_tracked_docs():
    commands = re.findall(r"^beaconswarm .*$", README, flags=re.M)
    assert commands and not [c for c in commands if re.search(r"--out\s+docs", c)]


def test_the_extras_are_named_as_a_checkout_installs_them():
    assert "pip install 'beaconswarm[" not in README
    assert "pip install -e '.[cluster]'" in README


def test_study_md_lists_every_study_file_with_its_trials():
    text = (ROOT / "docs" / "study.md").read_text()
    files = sorted((ROOT / "experiments").glob("*.toml"))
    assert f"{NUMBER_WORDS[len(files)]} study files" in text
    for path in files:
        study = load_study(path)
        trials = sum(c.trials for c in study.conditions)
        row = next(line for line in text.splitlines() if f"`experiments/{path.name}`" in line
                   and line.startswith("|"))
        assert f"{len(study.conditions)} conditions" in row and f"= {trials}" in row, row


def test_no_doc_cites_a_file_the_repository_does_not_have():
    for page in [ROOT / "README.md", *(ROOT / "docs").glob("*.md")]:
        assert "DESIGN.md" not in page.read_text(), page


def test_the_end_reasons_are_listed_once_and_agree():
    from typing import get_args

    assert set(get_args(EndReason)) == set(END_REASONS)


def test_every_trial_flag_sets_a_field_of_the_typed_config_and_none_is_left_out():
    import dataclasses

    from beaconswarm.api import TrialConfig
    from beaconswarm.flags import TRIAL_FLAGS

    fields = {f.name for f in dataclasses.fields(TrialConfig)}
    assert {f.field for f in TRIAL_FLAGS} <= fields
    cfg = TrialConfig(map="#####\n#B..#\n#####\n")
    object.__setattr__(cfg, "replay_hz", None)  # a field not given: the core's default
    assert "replay_hz" not in cfg.to_dict()
