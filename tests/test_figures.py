"""The study figures, drawn from a real (tiny) study: what each one plots and says."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest

from beaconswarm.cli import main
from beaconswarm.study import figures, tables
from beaconswarm.study import frame as study_frame
from beaconswarm.study.store import Store

TRIALS = 3
# Open spaces with different swarm sizes (stored high before low), and one corridor group.
TINY = f"""
name = "tiny-figures"
base_seed = 11
trials = {TRIALS}

[groups.open-high]
kind = "open"
obstacles = "high"
robots = 20
ilp_s = [3, 6]

[groups.open-low]
kind = "open"
obstacles = "low"
robots = 15
ilp_s = [3, 6]

[groups.corridor-low]
kind = "corridor"
complexity = "low"
robots = 20
ilp_s = [6, 12]
"""


@pytest.fixture(scope="module")
def study(tmp_path_factory) -> tuple[Path, pd.DataFrame, pd.DataFrame]:
    """The tiny study run on the real core and reported: (report folder, trials, summary)."""
    folder = tmp_path_factory.mktemp("figures")
    (folder / "tiny.toml").write_text(TINY)
    db = folder / "tiny.sqlite"
    assert main(["study", "run", str(folder / "tiny.toml"), "--db", str(db), "--quiet"]) == 0
    assert main(["study", "report", str(db), "--out", str(folder / "report")]) == 0
    with Store(db) as store:
        frame = study_frame.trials_frame(store)
    return folder / "report", frame, tables.condition_summary(frame)


@pytest.fixture(scope="module")
def drawn(study):
    """Every family's figures, drawn (not saved), by family and name."""
    _, frame, summary = study
    out = {family: figures.draw_family(part, frame[frame.family == family])
           for family, part in summary.groupby("family")}
    yield out
    plt.close("all")


def caption(fig) -> str:
    """The figure's caption (the text under its axes)."""
    return "\n".join(t.get_text() for t in fig.texts)


def lines_of(ax) -> list[np.ndarray]:
    """The y values of each error-bar line of an axis, in drawing order."""
    return [np.asarray(c.lines[0].get_ydata(), dtype=float) for c in ax.containers
            if hasattr(c, "has_xerr")]


def series(ax) -> dict[str, np.ndarray]:
    """The y values of each error-bar line of an axis, by legend label."""
    labels = [c.get_label() for c in ax.containers if hasattr(c, "has_xerr")]
    return dict(zip(labels, lines_of(ax), strict=True))


def test_report_writes_every_figure_of_every_family(study):
    folder, _, _ = study
    for family in ("open", "corridor"):
        for name in ("coverage_time_s", "completion", "flight_time_s", "collisions",
                     "coverage", "energy"):
            assert (folder / f"fig_{family}_{name}.png").read_bytes()[:4] == b"\x89PNG"


def test_every_figure_says_its_n_and_its_error_bars(drawn):
    for family, figs in drawn.items():
        for name, fig in figs.items():
            text = caption(fig)
            assert f"n = {TRIALS}" in text, (family, name, text)
            if name != "completion":
                assert "error" in text or "interval" in text, (family, name, text)


def test_x_ticks_are_the_measured_ilps(drawn):
    for family, ilps in (("open", [3, 6]), ("corridor", [6, 12])):
        for name in ("coverage_time_s", "flight_time_s", "collisions", "coverage"):
            ax = drawn[family][name].axes[-1]
            assert list(ax.get_xticks()) == ilps, (family, name)
        assert [t.get_text() for t in drawn[family]["energy"].axes[0].get_xticklabels()] == [
            f"{v:g}" for v in ilps]


def test_groups_come_low_before_high_and_name_their_swarm_size(drawn):
    labels = list(series(drawn["open"]["flight_time_s"].axes[0]))
    assert labels == ["open-low (15 robots)", "open-high (20 robots)"]
    titles = [ax.get_title() for ax in drawn["open"]["energy"].axes]
    assert titles == ["open-low (15 robots)", "open-high (20 robots)"]


def test_flight_time_and_collisions_are_per_robot_where_swarm_sizes_differ(drawn, study):
    _, frame, _ = study
    open_flight = drawn["open"]["flight_time_s"].axes[0]
    assert "per robot" in open_flight.get_ylabel()
    low = frame[(frame.group_name == "open-low")].groupby("ilp_s")
    expected = (low.flight_time_s.mean() / 15).to_numpy()
    assert series(open_flight)["open-low (15 robots)"] == pytest.approx(expected)
    assert "per robot" in drawn["open"]["collisions"].axes[0].get_ylabel()
    assert "per robot" not in drawn["corridor"]["flight_time_s"].axes[0].get_ylabel()


def test_collisions_are_medians_with_quartile_bars(drawn, study):
    _, frame, _ = study
    ax = drawn["corridor"]["collisions"].axes[0]
    assert ax.get_ylabel() == "Median collisions"
    medians = frame[frame.group_name == "corridor-low"].groupby("ilp_s").collisions.median()
    assert series(ax)["corridor-low"] == pytest.approx(medians.to_numpy())
    assert "interquartile range" in caption(drawn["corridor"]["collisions"])


def test_coverage_time_is_over_complete_trials_beside_the_share_complete(drawn, study):
    _, frame, _ = study
    fig = drawn["open"]["coverage_time_s"]
    top, bottom = fig.axes
    group = frame[frame.group_name == "open-high"]
    complete = group[group.complete.astype(bool)]
    expected = complete.groupby("ilp_s").coverage_time_s.mean().reindex([3.0, 6.0])
    plotted = series(top)["open-high (20 robots)"]
    assert np.allclose(plotted, expected.to_numpy(), equal_nan=True)
    shares = group.groupby("ilp_s").complete.mean().to_numpy(dtype=float)
    assert lines_of(bottom)[1] == pytest.approx(shares)  # open-low first, then open-high
    assert "complete trials only" in caption(fig)


def test_completion_curves_end_at_the_share_of_complete_trials(drawn, study):
    _, frame, _ = study
    fig = drawn["open"]["completion"]
    for ax, group in zip(fig.axes, ("open-low", "open-high"), strict=True):
        trials = frame[frame.group_name == group]
        for line, (_, part) in zip(ax.lines, trials.groupby("ilp_s"), strict=True):
            assert line.get_ydata()[-1] == pytest.approx(part.complete.astype(float).mean())


def test_energy_is_stacked_in_kilojoules(drawn, study):
    _, _, summary = study
    fig = drawn["corridor"]["energy"]
    ax = fig.axes[0]
    assert "kJ" in ax.get_ylabel()
    tops = {}
    for bar in ax.patches:
        x = round(bar.get_x() + bar.get_width() / 2)
        tops[x] = max(tops.get(x, 0.0), bar.get_y() + bar.get_height())
    rows = summary[summary.group_name == "corridor-low"].sort_values("ilp_s")
    parts = sum(rows[f"energy_{p}_j_mean"] for p in ("flight", "beacon", "ground")) / 1000
    assert [tops[i] for i in sorted(tops)] == pytest.approx(parts.to_list())
    assert [t.get_text() for t in fig.legends[0].get_texts()] == ["ground", "beacon", "flight"]
