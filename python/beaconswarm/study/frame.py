"""The report's data: a study's stored trials as one pandas DataFrame, a row per trial.

The first stage of the report (data -> tables -> figures -> Markdown): it reads the store,
checks every row's types (a damaged row is one line naming the trial and the key), and
names the columns the later stages use.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import pandas as pd

from beaconswarm.api import FAULT_COLUMNS, fault_row
from beaconswarm.errors import UserError
from beaconswarm.study import model as study_model
from beaconswarm.study.store import Store

METRICS = {
    "coverage": "coverage (share of floor area)",
    "coverage_cells": "coverage (share of 3 m cells partly seen)",
    "coverage_time_s": "coverage time (s)",
    "coverage_time_complete_s": "coverage time of complete trials (s)",
    "flight_time_s": "total flight time (s)",
    "flight_time_per_robot_s": "flight time per robot (s)",
    "collisions": "collisions",
    "collisions_per_robot": "collisions per robot",
    "energy_flight_j": "flight energy (J)",
    "energy_beacon_j": "beacon energy (J)",
    "energy_ground_j": "ground energy (J)",
    "energy_total_j": "total energy (J)",
}
# Where the flight time goes (issue 16): the parts of `flight_parts_s`, summing to it.
FLIGHT_PARTS = ("take_off", "travel", "hold", "lost", "attach", "redeploy", "landing")
METRICS.update({f"flight_{p}_s": f"flight time: {p.replace('_', ' ')} (s)"
                for p in FLIGHT_PARTS})
ENERGY_PARTS = ("flight", "beacon", "ground", "total")
# Trial metrics read as they are stored; the cell measures exist in newer databases only.
NUMBER_METRICS = ("coverage", "coverage_cells", "coverage_time_s", "flight_time_s",
                  "collisions", "sim_time_s")
FLAG_METRICS = ("complete", "complete_cells")
STORED_METRICS = (*NUMBER_METRICS, *FLAG_METRICS, "end_reason")
CONDITION = ["condition", "group_name", "family", "kind", "level", "map_path", "robots",
             "ilp_s", "beacon_mode"]
LINE = ["group_name", "family", "kind", "level", "robots", "beacon_mode"]
# A condition's model values (a label) and algorithm: columns only where a study has them, so
# the reports of studies without them keep their columns.
EXTRAS = ("model", "algorithm")
# Robot failures, detection and repair per trial (issue 15; NaN in trials of older cores).
TRIAL_COLUMNS = CONDITION + ["trial_index", "seed", "status", "error", "end_reason",
                             *METRICS, *FAULT_COLUMNS, "complete", "complete_cells",
                             "sim_time_s", "wall_s", "code_version"]
# The stored columns of a trial and the Python types each may hold (None: SQL NULL).
ROW_TYPES: dict[str, tuple[type, ...]] = {
    "condition": (str,), "seed": (int,), "trial_index": (int,), "group_name": (str,),
    "family": (str,), "kind": (str,), "level": (str, type(None)),
    "map_path": (str, type(None)), "robots": (int,), "ilp_s": (int, float),
    "beacon_mode": (str,), "status": (str,), "error": (str, type(None)),
    "code_version": (str,), "wall_s": (int, float),
}


class BadRow(ValueError):
    """A stored trial whose value at `key` has the wrong type."""

    def __init__(self, key: str, value: Any, expected: str) -> None:
        super().__init__(f"{key}: expected {expected}, got {_short(value)}")


def _short(value: Any) -> str:
    """A value as the error shows it: its repr, cut to a readable length."""
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _number(value: Any, key: str) -> float | None:
    """A stored number (None where it is missing); BadRow for anything else."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise BadRow(key, value, "a number")
    return value


def _table(value: Any, key: str) -> Mapping[str, Any]:
    """A stored JSON object (empty where it is missing); BadRow for anything else."""
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise BadRow(key, value, "an object")
    return value


def check_row(row: Mapping[str, Any]) -> None:
    """Raise BadRow naming the first column of a stored trial whose type is wrong."""
    for key, types in ROW_TYPES.items():
        value = row.get(key)
        if isinstance(value, bool) or not isinstance(value, types):
            raise BadRow(key, value, " or ".join(t.__name__ for t in types))
    if row["robots"] < 1:
        raise BadRow("robots", row["robots"], "a positive integer")


def flatten(row: dict[str, Any]) -> dict[str, Any]:
    """A stored trial as one flat record (energy split into its parts, per-robot measures).

    Raises BadRow naming the column or metric whose stored type is wrong.
    """
    check_row(row)
    metrics = _table(row.get("metrics"), "metrics")
    energy = _table(metrics.get("energy_j"), "metrics.energy_j")
    parts = _table(metrics.get("flight_parts_s"), "metrics.flight_parts_s")  # older: none
    flat = {k: v for k, v in row.items() if k != "metrics"}
    for key in NUMBER_METRICS:
        flat[key] = _number(metrics.get(key), f"metrics.{key}")
    for key in FLAG_METRICS:
        flat[key] = _flag(metrics.get(key), f"metrics.{key}")
    flat["end_reason"] = _text(metrics.get("end_reason"), "metrics.end_reason")
    for part in ENERGY_PARTS:
        flat[f"energy_{part}_j"] = _number(energy.get(part), f"metrics.energy_j.{part}")
    for part in FLIGHT_PARTS:
        flat[f"flight_{part}_s"] = _number(parts.get(part), f"metrics.flight_parts_s.{part}")
    flat["collisions_per_robot"] = _per_robot(flat["collisions"], row["robots"])
    flat["flight_time_per_robot_s"] = _per_robot(flat["flight_time_s"], row["robots"])
    flat["coverage_time_complete_s"] = flat["coverage_time_s"] if flat["complete"] else None
    if row.get("metrics") is not None:  # a failed trial has no metrics, hence no faults
        flat.update(_faults(metrics.get("faults"), row["robots"]))
    return flat


def _flag(value: Any, key: str) -> bool | None:
    """A stored true/false (None where it is missing)."""
    if value is not None and not isinstance(value, bool):
        raise BadRow(key, value, "true or false")
    return value


def _text(value: Any, key: str) -> str | None:
    """A stored string (None where it is missing)."""
    if value is not None and not isinstance(value, str):
        raise BadRow(key, value, "a string")
    return value


def _faults(faults: Any, robots: int) -> dict[str, float | int]:
    """A trial's faults as flat columns (NaN where an older core reported none)."""
    _table(faults, "metrics.faults")
    try:
        return fault_row(faults, robots)
    except (KeyError, TypeError, ValueError) as exc:
        raise BadRow("metrics.faults", faults, f"the core's faults object ({exc})") from None


def _per_robot(value: float | None, robots: int) -> float | None:
    """A swarm total divided by the swarm size (None stays None)."""
    return None if value is None else value / robots


def trials_frame(store: Store) -> pd.DataFrame:
    """All stored trials, one row each, metrics as columns (UserError naming a bad row)."""
    rows = []
    for row in store.rows():
        try:
            rows.append(flatten(row))
        except BadRow as exc:
            where = f"group {row.get('group_name')!r}, seed {row.get('seed')!r}"
            raise UserError(f"{store.path}: damaged study database (trial of {where}: "
                            f"{exc})") from None
    frame = pd.DataFrame(rows, columns=TRIAL_COLUMNS)
    for metric in (*METRICS, *FAULT_COLUMNS):
        frame[metric] = pd.to_numeric(frame[metric], errors="coerce").astype(float)
    for flag in FLAG_METRICS:
        frame[flag] = frame[flag].astype("boolean")
    frame["level"] = frame["level"].fillna("")
    return with_extras(frame, store)


def with_extras(frame: pd.DataFrame, store: Store | None = None) -> pd.DataFrame:
    """The frame with each trial's model label and algorithm, read from its condition key."""
    default = study_model.trial_defaults()["algorithm"]
    parsed = {}
    for key in frame["condition"].unique():
        try:
            parsed[key] = study_model.parse_spec(key)
        except ValueError as exc:
            where = "" if store is None else f"{store.path}: "
            raise UserError(f"{where}damaged study database (condition {_short(key)}: "
                            f"{exc})") from None
    frame["model"] = frame["condition"].map(lambda k: study_model.label(parsed[k][0]))
    frame["algorithm"] = frame["condition"].map(lambda k: parsed[k][1] or default)
    return frame


def extras(frame: pd.DataFrame) -> list[str]:
    """The extra condition columns this study needs: model and algorithm, where they vary."""
    if frame.empty:
        return []
    default = study_model.trial_defaults()["algorithm"]
    unset = {"model": "", "algorithm": default}
    return [c for c in EXTRAS if c in frame and bool((frame[c] != unset[c]).any())]


def line_columns(frame: pd.DataFrame) -> list[str]:
    """What tells lines of conditions apart: the group and its settings but the ILP."""
    return LINE + extras(frame)


def line_name(row: Any) -> str:
    """A line's name: its group, with its model values and algorithm where it has them."""
    notes = [str(row[c]) for c in EXTRAS if c in row and row[c] and not (
        c == "algorithm" and row[c] == study_model.trial_defaults()["algorithm"])]
    return str(row["group_name"]) + (f" [{'; '.join(notes)}]" if notes else "")


def recorded(frame: pd.DataFrame, metric: str) -> bool:
    """Whether any trial of the frame has a value of `metric` (old databases lack some)."""
    return metric in frame and bool(frame[metric].notna().any())


def finite(value: Any) -> float | None:
    """A finite float, or None (JSON has no NaN)."""
    value = float(value)
    return value if math.isfinite(value) else None
