"""Metrics of one trial, printed for people."""

from __future__ import annotations

from typing import Any


def print_metrics(m: dict[str, Any]) -> None:
    """Prints a trial's metrics as an aligned table."""
    e = m["energy_j"]
    rows = [
        ("coverage", f"{m['coverage'] * 100:.1f} %" + (" (complete)" if m["complete"] else "")),
        ("end", f"{m['end_reason']} at {m['coverage_time_s']:.1f} s"),
        ("robots", f"{m['robots']} (+ the base beacon), ILP {m['ilp_s']:g} s, seed {m['seed']}"),
        ("flight time", f"{m['flight_time_s']:.0f} robot-s"),
        ("collisions", f"{m['collisions']}"),
        (
            "energy",
            f"{e['total'] / 1000:.2f} kJ (flight {e['flight'] / 1000:.2f}, "
            f"beacon {e['beacon'] / 1000:.2f}, ground {e['ground'] / 1000:.2f})",
        ),
    ]
    for key, value in rows:
        print(f"{key:>12}: {value}")
