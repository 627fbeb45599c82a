"""Why a trial ends: the core's `end_reason` values, listed once (with their plain words).

A new reason of the core is one line here, in `EndReason` and `END_REASONS` alike
(tests/test_docs_facts.py checks that they agree).
"""

from __future__ import annotations

from typing import Literal

EndReason = Literal["complete", "finished", "time_cap"]

# Each reason in plain words; `{t}` is the time the search ended (coverage_time_s).
END_REASONS: dict[str, str] = {
    "complete": "complete at {t:.1f} s: every part of the floor was seen",
    "finished": "swarm spent at {t:.1f} s: every robot was placed, landed or out of battery "
                "and nothing could change any more",
    "time_cap": "time cap at {t:.1f} s: the search was still going when the simulated-time "
                "cap stopped it",
}
