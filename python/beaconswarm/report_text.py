"""Metrics of one trial, printed for people: why it ended and how far the search got."""

from __future__ import annotations

from typing import Any

from beaconswarm.api import Faults
from beaconswarm.endings import END_REASONS


def end_text(m: dict[str, Any]) -> str:
    """Why the trial ended, in plain words."""
    template = END_REASONS.get(m["end_reason"], m["end_reason"] + " at {t:.1f} s")
    text = template.format(t=m["coverage_time_s"])
    if m["end_reason"] != "complete":
        text += ", with complete coverage" if m["complete"] else ", short of complete coverage"
    return text


def coverage_text(m: dict[str, Any]) -> str:
    """How far the search got: the floor seen and left unseen (and the cells, if measured)."""
    seen = 100 * m["coverage"]
    text = f"{seen:.1f} % of the floor seen" + (
        " (complete)" if m["complete"] else f", {100 - seen:.1f} % left unseen")
    if m.get("coverage_cells") is not None:
        text += f"; {100 * m['coverage_cells']:.1f} % of the free 3 m cells partly seen"
    return text


def swarm_text(m: dict[str, Any]) -> str:
    """The swarm: size, launch period, seed, and what became of the robots."""
    text = f"{m['robots']} (+ the base beacon), ILP {m['ilp_s']:g} s, seed {m['seed']}"
    if "beacons_final" in m:
        text += (f"; at the end {m['beacons_final']} beacons (with the base), "
                 f"{m.get('landed', 0)} landed, {m.get('redeployments', 0)} redeployments")
    return text


def launches_text(m: dict[str, Any]) -> str | None:
    """The take-offs: how many, by which policy, when the first and the last."""
    launches = m.get("launches")
    if not launches:
        return None
    policy, times = launches[0]["policy"], [x["t_s"] for x in launches]
    k = launches[0].get("k")
    rule = policy.replace("_", " ") + ("" if k is None else f" (k = {k})")
    text = f"{len(launches)} take-offs by {rule}, at {times[0]:.1f} to {times[-1]:.1f} s"
    if len(times) > 1:
        text += f", {(times[-1] - times[0]) / (len(times) - 1):.1f} s apart on average"
    return text


def faults_text(m: dict[str, Any]) -> str | None:
    """The failures and their repair, if any robot failed or a link was declared lost."""
    f = m.get("faults")
    if not f or not (f["beacon_failures"] or f["explorer_failures"] or f["detections"]):
        return None
    repair = Faults.from_dict(f).repair_s_median
    median = f", median {repair:.1f} s after the failure" if f["repair_times_s"] else ""
    return (f"{f['beacon_failures']} beacons and {f['explorer_failures']} explorers failed; "
            f"{f['detections']} silences declared ({f['false_detections']} false); "
            f"{f['repairs']} places refilled{median}; network cut off from the base for "
            f"{f['disconnected_s']:.0f} s")


def print_metrics(m: dict[str, Any]) -> None:
    """Prints a trial's metrics as an aligned table."""
    e = m["energy_j"]
    rows = [
        ("coverage", coverage_text(m)),
        ("end", end_text(m)),
        ("robots", swarm_text(m)),
        ("flight time", f"{m['flight_time_s']:.0f} robot-s"),
        ("collisions", f"{m['collisions']}"),
        (
            "energy",
            f"{e['total'] / 1000:.2f} kJ (flight {e['flight'] / 1000:.2f}, "
            f"beacon {e['beacon'] / 1000:.2f}, ground {e['ground'] / 1000:.2f})",
        ),
    ]
    launches = launches_text(m)
    if launches:
        rows.insert(3, ("launches", launches))
    faults = faults_text(m)
    if faults:
        rows.append(("failures", faults))
    for key, value in rows:
        print(f"{key:>12}: {value}")


SIGNIFICANT = 12  # digits of the floats the command line prints: no float-sum noise


def tidy(value: Any) -> Any:
    """A result with its floats to 12 significant digits (502.8, not 502.80000000000234).

    Only what the command line prints; the Python API keeps the core's exact values."""
    if isinstance(value, float):
        return float(f"{value:.{SIGNIFICANT}g}")
    if isinstance(value, dict):
        return {k: tidy(v) for k, v in value.items()}
    if isinstance(value, list):
        return [tidy(v) for v in value]
    return value
