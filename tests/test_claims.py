"""The claims ledger (issue 36): verdicts that follow the data, `not measured` where a study
lacks the conditions, and the files the report writes. On a synthetic study whose trends are
set by hand: every claim holds on it, and each test flips one trend."""

from __future__ import annotations

import csv
import zlib

import numpy as np
import pandas as pd
import pytest

from beaconswarm.study import claims, report
from beaconswarm.study import frame as study_frame
from beaconswarm.study.store import Store, TrialRecord

# (kind, level, robots, ILPs, how much a longer ILP saves: the complexity `c`)
ENVS = (("corridor", "low", 20, (6, 12, 24), 1.0), ("corridor", "medium", 20, (6, 12, 24), 2.0),
        ("corridor", "high", 20, (6, 12, 24), 3.0), ("open", "low", 15, (3, 6, 12), 0.5),
        ("open", "medium", 18, (3, 6, 12), 0.5), ("open", "high", 20, (3, 6, 12), 0.5),
        ("mixed", "medium", 20, (6, 12, 24), 2.5))
N = 8  # trials per condition


def seed_of(kind: str, level: str, ilp: float, index: int) -> int:
    """A trial's seed: shared by the beacon modes of one condition, as the runner's are."""
    return zlib.crc32(f"{kind}/{level}/{ilp}/{index}".encode())


def trial_metrics(c: float, ilp: float, short: float, rng: np.random.Generator,
                  hover: float = 1.0) -> dict:
    """Metrics with the paper's trends: flight A(1 + c short/ilp), longer where c is low,
    beacons 3x the flight's seconds (at 5 W, or `hover` times that), coverage time growing
    by half from the shortest to the longest ILP."""
    flight = 300 * (4 - c) * (1 + c * short / ilp) + rng.normal(0, 3)
    beacon_s = 3 * flight
    parts = {"flight": 120 * flight, "beacon": 5 * beacon_s * hover, "ground": 100.0}
    return {"coverage": 0.7 + 0.05 * c + rng.normal(0, 0.01), "complete": False,
            "coverage_time_s": 300 + 40 * (3 - c) + 10 * ilp + rng.normal(0, 2),
            "flight_time_s": flight,
            "collisions": round(10 * c * short / ilp) + int(rng.integers(2)),
            "energy_j": {**parts, "total": sum(parts.values())}, "end_reason": "finished",
            "spent_landings": 0}


def records() -> list[TrialRecord]:
    """The synthetic study: the paper's seven environments, and hover in mixed buildings."""
    rng = np.random.default_rng(36)
    out = []
    for kind, level, robots, ilps, c in ENVS:
        runs = [(ilp, "ceiling") for ilp in ilps]
        runs += [(ilps[0], "hover")] if kind == "mixed" else []
        for ilp, mode in runs:
            group = f"{kind}-{level}" + ("-hover" if mode == "hover" else "")
            for i in range(N):
                out.append(TrialRecord(
                    condition=f"{group}|kind={kind};ilp_s={ilp};beacon_mode={mode}",
                    seed=seed_of(kind, level, ilp, i), trial_index=i, group_name=group,
                    family=kind, kind=kind, level=level, map_path=None, robots=robots,
                    ilp_s=float(ilp), beacon_mode=mode, status="ok", error=None,
                    metrics=trial_metrics(c, ilp, ilps[0], rng, 23.0 if mode == "hover" else 1),
                    code_version="test", wall_s=0.0))
    return out


@pytest.fixture(scope="module")
def db(tmp_path_factory) -> str:
    """The synthetic study's database."""
    path = tmp_path_factory.mktemp("claims") / "s.sqlite"
    with Store(path, writer=True) as store:
        store.set_meta("study_name", "claims")
        store.add_many(records())
    return str(path)


@pytest.fixture(scope="module")
def base_frame(db) -> pd.DataFrame:
    """The synthetic study's trial frame."""
    with Store(db) as store:
        return study_frame.trials_frame(store)


@pytest.fixture
def frame(base_frame) -> pd.DataFrame:
    """A copy a test may flip."""
    return base_frame.copy()


def verdicts(frame: pd.DataFrame) -> dict[str, str]:
    """Claim id -> verdict."""
    return {c.id: c.verdict for c in claims.ledger(frame, "test").claims}


def where(frame: pd.DataFrame, kind: str, level: str | None = None,
          mode: str = "ceiling") -> pd.Series:
    """The rows of an environment."""
    rows = (frame["kind"] == kind) & (frame["beacon_mode"] == mode)
    return rows & (frame["level"] == level) if level else rows


def test_every_claim_holds_on_data_with_the_papers_trends(frame):
    got = verdicts(frame)
    expected_unmeasured = {"C6-similar"}  # hover in one kind only
    assert {k for k, v in got.items() if v == claims.UNMEASURED} == expected_unmeasured
    assert {k for k, v in got.items() if v == claims.FAILS} == {"C5-energy-medium"}
    assert len([k for k in got if k.startswith("D-")]) == 28


def test_energy_rising_with_the_ilp_fails_the_direction_row(frame):
    rows = where(frame, "corridor", "high")
    frame.loc[rows, "energy_total_j"] = 200_000 + 1000 * frame.loc[rows, "ilp_s"]  # +8.7 %
    book = {c.id: c for c in claims.ledger(frame, "test").claims}
    row = book["D-corridor-high-energy_total_j"]
    assert row.verdict == claims.FAILS and row.value == pytest.approx(18 / 206)
    assert row.excludes_zero is True and row.low > 0
    assert book["D-corridor-medium-energy_total_j"].verdict == claims.HOLDS


def test_a_direction_whose_interval_straddles_zero_holds_but_says_so(frame):
    rows = where(frame, "mixed") & (frame["ilp_s"] == 24)
    frame.loc[rows, "collisions"] = frame.loc[where(frame, "mixed") & (frame["ilp_s"] == 6),
                                              "collisions"].to_numpy() * 0.995
    row = {c.id: c for c in claims.ledger(frame, "test").claims}["D-mixed-collisions"]
    assert row.verdict == claims.HOLDS and row.excludes_zero is False


def test_missing_environments_are_not_measured_and_no_error(frame):
    corridors = frame[frame["kind"] == "corridor"]
    got = verdicts(corridors)
    for cid in ("D-open-low-flight_time_s", "D-mixed-energy_total_j", "C1-flight-kinds",
                "C3-open", "C3-mixed", "C5-flight-high", "C5-energy-medium", "C6-ratio",
                "C6-similar", "C7", "C8", "L-mixed"):
        assert got[cid] == claims.UNMEASURED, cid
    assert got["C1-flight-corridors"] == claims.HOLDS and got["C4"] == claims.HOLDS
    one_ilp = frame[frame["ilp_s"].isin([6.0, 3.0])]
    got = verdicts(one_ilp)
    assert got["D-corridor-low-flight_time_s"] == claims.UNMEASURED
    assert got["C2-coverage"] == claims.UNMEASURED  # the ANOVA needs two ILPs
    assert got["C6-mixed-6s"] == claims.HOLDS


def test_an_empty_study_measures_nothing(frame):
    book = claims.ledger(frame.iloc[:0], "empty")
    assert {c.verdict for c in book.claims} == {claims.UNMEASURED}
    assert book.counts() == (0, 0, len(book.claims))


def test_environments_are_found_by_kind_and_level_not_group_names(frame):
    frame["group_name"] = "anything"
    assert verdicts(frame)["D-corridor-high-flight_time_s"] == claims.HOLDS


def test_the_complexity_ordering_follows_the_savings(frame):
    assert verdicts(frame)["C1-flight-kinds"] == claims.HOLDS
    rows = where(frame, "open", "high")
    frame.loc[rows, "flight_time_s"] = 5000 / frame.loc[rows, "ilp_s"]  # saves 75 %
    assert verdicts(frame)["C1-flight-kinds"] == claims.HOLDS  # the mean of three densities
    for level in ("low", "medium"):
        rows = where(frame, "open", level)
        frame.loc[rows, "flight_time_s"] = 5000 / frame.loc[rows, "ilp_s"]
    got = verdicts(frame)
    assert got["C1-flight-kinds"] == claims.FAILS and got["C1-energy-kinds"] == claims.HOLDS


def test_complexity_claims_need_significance_and_the_stated_sign(frame):
    assert verdicts(frame)["C2-coverage_time_s"] == claims.HOLDS
    low, high = where(frame, "corridor", "low"), where(frame, "corridor", "high")
    frame.loc[low, "coverage_time_s"] += 200  # low was 80 s slower; now 280 s
    assert verdicts(frame)["C2-coverage_time_s"] == claims.HOLDS
    frame.loc[low, "coverage_time_s"] -= 400  # now 120 s faster than high
    frame.loc[high, "collisions"] = 0.0
    got = verdicts(frame)
    assert got["C2-coverage_time_s"] == claims.FAILS and got["C2-collisions"] == claims.FAILS


def test_coverage_that_grows_with_the_ilp_fails_c3(frame):
    assert verdicts(frame)["C3-open"] == claims.HOLDS
    rows = frame["kind"] == "open"
    frame.loc[rows, "coverage"] += 0.01 * frame.loc[rows, "ilp_s"]
    got = verdicts(frame)
    assert got["C3-open"] == claims.FAILS and got["C3-corridor"] == claims.HOLDS


def test_energy_unrelated_to_flight_fails_c4(frame):
    rows = frame["kind"] == "corridor"
    rng = np.random.default_rng(1)
    frame.loc[rows, "energy_total_j"] = rng.uniform(1e5, 2e5, rows.sum())
    row = {c.id: c for c in claims.ledger(frame, "test").claims}["C4"]
    assert row.verdict == claims.FAILS and row.low < row.value < row.high


def test_fisher_interval_is_the_textbook_one():
    low, high = claims.fisher_interval(0.9, 18)
    z = np.arctanh(0.9)
    assert (low, high) == pytest.approx(np.tanh([z - 1.959964 / np.sqrt(15),
                                                 z + 1.959964 / np.sqrt(15)]))


def test_open_flight_that_falls_steadily_fails_c5_and_a_dip_in_energy_holds(frame):
    rows = where(frame, "open", "medium")
    frame.loc[rows, "flight_time_s"] = 1000 - 50 * frame.loc[rows, "ilp_s"]
    ilp = frame.loc[rows, "ilp_s"]
    frame.loc[rows, "energy_total_j"] = 50_000 + 1000 * (ilp - 6) ** 2
    got = verdicts(frame)
    assert got["C5-flight-medium"] == claims.FAILS and got["C5-flight-low"] == claims.HOLDS
    assert got["C5-energy-medium"] == claims.HOLDS


def test_hover_ratio_pairs_by_seed_and_follows_the_data(frame):
    row = {c.id: c for c in claims.ledger(frame, "test").claims}["C6-mixed-6s"]
    assert row.verdict == claims.HOLDS and "paired by seed" in row.scope
    hover = where(frame, "mixed", mode="hover")
    ceiling = where(frame, "mixed") & (frame["ilp_s"] == 6)
    frame.loc[hover, "energy_total_j"] = 1.5 * frame.loc[ceiling, "energy_total_j"].to_numpy()
    row = {c.id: c for c in claims.ledger(frame, "test").claims}["C6-mixed-6s"]
    assert row.verdict == claims.FAILS and row.value == pytest.approx(1.5)
    assert row.low == pytest.approx(1.5) and row.high == pytest.approx(1.5)  # paired: exact


def test_hover_gains_must_be_similar_across_kinds(frame):
    def with_hover(ratio: float) -> dict[str, str]:
        ceiling = frame[where(frame, "corridor", "high") & (frame["ilp_s"] == 6)]
        hover = ceiling.assign(beacon_mode="hover",
                               energy_total_j=ratio * ceiling["energy_total_j"])
        return verdicts(pd.concat([frame, hover], ignore_index=True))

    mixed = {c.id: c for c in claims.ledger(frame, "test").claims}["C6-mixed-6s"].value
    got = with_hover(1.1 * mixed)
    assert got["C6-similar"] == claims.HOLDS and got["C6-corridor-high-6s"] == claims.HOLDS
    assert with_hover(5.0)["C6-similar"] == claims.FAILS


def test_mixed_coverage_time_and_energy_budget_follow_the_data(frame):
    got = verdicts(frame)
    assert got["C7"] == claims.HOLDS and got["C8"] == claims.HOLDS
    rows = where(frame, "mixed")
    frame.loc[rows, "coverage_time_s"] = 50 + 20 * frame.loc[rows, "ilp_s"]  # +212 %
    frame.loc[rows, "energy_beacon_j"] *= 0.5  # 1.5 beacon seconds per flight second
    book = {c.id: c for c in claims.ledger(frame, "test").claims}
    assert book["C7"].verdict == claims.FAILS and book["C7"].value == pytest.approx(360 / 170)
    assert book["C8"].verdict == claims.FAILS and book["C8"].value == pytest.approx(1.5)


def test_beacon_seconds_use_the_conditions_beacon_power(frame):
    rows = where(frame, "mixed") & (frame["ilp_s"] == 6)
    frame.loc[rows, "condition"] += ";model.energy.beacon_electronics_w=2.0"
    frame.loc[rows, "model"] = "energy.beacon_electronics_w=2"
    frame = frame[frame["model"] == "energy.beacon_electronics_w=2"]
    book = claims.ledger(frame, "test")
    assert {c.id: c for c in book.claims}["C8"].value == pytest.approx(7.5)
    assert "one model setting" in book.notes[0]


def test_livelocks_count_collision_storms_time_caps_and_spent_batteries(db, frame):
    assert verdicts(frame)["L-corridor-low"] == claims.HOLDS
    first = frame.index[where(frame, "corridor", "low")][0]
    frame.loc[first, "collisions"] = 51
    capped = frame.index[where(frame, "open", "high")][0]
    frame.loc[capped, "end_reason"] = "time_cap"
    got = verdicts(frame)
    assert got["L-corridor-low"] == claims.FAILS and got["L-open-high"] == claims.FAILS
    assert got["L-mixed"] == claims.HOLDS
    with Store(db) as store:
        rows = store.rows()
    spent = next(r for r in rows if r["kind"] == "mixed" and r["beacon_mode"] == "hover")
    spent["metrics"]["spent_landings"] = 2
    book = {c.id: c for c in claims.ledger(claims.with_spent(frame, rows), "t").claims}
    assert book["L-mixed-hover"].verdict == claims.FAILS
    assert book["L-mixed-hover"].shown == "1 / 0 / 0" and not book["L-mixed-hover"].note
    without = {c.id: c for c in claims.ledger(frame, "t").claims}["L-mixed-hover"]
    assert without.verdict == claims.HOLDS and "not recorded" in without.note


def test_samples_pair_only_conditions_that_fly_the_same_buildings(frame):
    mixed = frame[where(frame, "mixed")]
    hover = frame[where(frame, "mixed", mode="hover")]
    values, paired = claims.samples([hover, claims.at_ilp(mixed, 6)], "energy_total_j")
    assert paired and len(values[0]) == len(values[1]) == N
    _, paired = claims.samples([claims.at_ilp(mixed, 6), claims.at_ilp(mixed, 24)],
                               "energy_total_j")
    assert not paired


def test_report_writes_the_ledger_and_lists_it(db, tmp_path):
    out = tmp_path / "out"
    with Store(db) as store:
        rep = report.build_report(store, out)
    text = (out / "claims.md").read_text()
    lines = text.splitlines()
    held = sum(c["verdict"] == "holds" for c in rep.claims)
    measured = sum(c["verdict"] != "not measured" for c in rep.claims)
    assert lines[2].startswith(f"**{held} of {measured} claims hold**")
    assert "| `D-corridor-high-energy_total_j` |" in text
    assert "r >= 0.95" in text and "p < 0.05" in text
    with open(out / "claims.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(rep.claims) and rows[0]["id"] == "D-corridor-low-flight_time_s"
    assert {r["verdict"] for r in rows} <= {"holds", "fails", "not measured"}
    summary = (out / "summary.md").read_text()
    assert "- `claims.md`" in summary and "- `claims.csv`" in summary


def test_the_ledger_from_trials_csv_agrees_with_the_database(db, tmp_path):
    with Store(db) as store:
        rep = report.build_report(store, tmp_path / "out")
    from_db = {c["id"]: c for c in rep.claims}
    from_csv = {c.id: c for c in claims.ledger_from_csv(tmp_path / "out" / "trials.csv").claims}
    assert from_db.keys() == from_csv.keys()
    for cid, row in from_db.items():
        assert from_csv[cid].verdict == row["verdict"], cid
        if not cid.startswith("L-") and row["value"] is not None:
            assert from_csv[cid].value == pytest.approx(row["value"]), cid


def test_docs_state_the_thresholds_the_code_uses():
    from pathlib import Path

    text = (Path(__file__).resolve().parents[1] / "docs" / "study.md").read_text()
    section = text[text.index("### The claims ledger"):]
    for rule in (f"p < {claims.ALPHA:g}", f"r >= {claims.R_MIN:g}",
                 f"ratio >= {claims.HOVER_RATIO_MIN:g}", f"<= {claims.HOVER_SPREAD_MAX:g}",
                 f"below +{100 * claims.MIXED_RISE_MAX:.0f} %", f"ratio >= {claims.BUDGET_MIN:g}",
                 f"more than {claims.COLLISIONS_LIVELOCK} collisions",
                 f"{claims.BOOTSTRAP:,} resamples", f"seed {claims.LEDGER_SEED}"):
        assert rule in section, rule
