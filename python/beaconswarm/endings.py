"""Why a trial ends: the core's `end_reason` values, listed once (with their plain words).

A new reason of the core is one line here, in `EndReason` and `END_REASONS` alike
(tests/test_docs_facts.py checks that they agree).
"""

from __future__ import annotations

from typing import Literal

EndReason = Literal["complete", "finished", "exhausted", "time_cap"]

# Each reason in plain words; `{t}` is the time the search ended (coverage_time_s).
END_REASONS: dict[str, str] = {
    "complete": "complete at {t:.1f} s: every part of the floor was seen",
    "finished": "search over at {t:.1f} s: no frontier was left and the beacon network "
                "could change no more",
    "exhausted": "swarm spent at {t:.1f} s: frontiers still wanted beacons, but every robot "
                 "was placed or landed and no beacon could detach",
    "time_cap": "time cap at {t:.1f} s: the search was still going when the simulated-time "
                "cap stopped it",
}
