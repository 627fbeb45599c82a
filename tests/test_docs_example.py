"""docs/python-api.md's code blocks, run in order in one namespace as a notebook would."""

from __future__ import annotations

import re
from pathlib import Path

PAGE = Path(__file__).resolve().parents[1] / "docs" / "python-api.md"


def test_the_worked_example_runs(capsys):
    blocks = re.findall(r"```python\n(.*?)```", PAGE.read_text(encoding="utf-8"), re.S)
    assert len(blocks) >= 4
    namespace: dict = {}
    for block in blocks:
        exec(compile(block, str(PAGE), "exec"), namespace)  # noqa: S102
    out = capsys.readouterr().out
    assert "model.radio.range_mm" in out, "the misspelt key is named"
    assert "range_m" in out and "coverage" in out, "the table printed"
    assert len(namespace["results"]) == 15
