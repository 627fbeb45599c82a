"""Regenerates docs/model.md's parameter reference (tests/test_params.py checks it)."""

from pathlib import Path

from beaconswarm.params import DOCS_BEGIN, DOCS_END, markdown

path = Path(__file__).resolve().parent.parent / "docs" / "model.md"
text = path.read_text(encoding="utf-8")
start, end = text.index(DOCS_BEGIN), text.index(DOCS_END) + len(DOCS_END)
path.write_text(text[:start] + markdown() + text[end:], encoding="utf-8")
print(f"{path}: parameter reference regenerated")
