"""The office plan's doors (issue 23, docs/model.md "What does not work yet"): real scanner
trials with and without the measured departures: an explorer flying by way of its guide
(`scanner.via_guide`), places whose way there a body fits (`scanner.path_fits`) and a
search-over signal an explorer keeps (`scanner.keep_search_over`)."""

from __future__ import annotations

from pathlib import Path

from beaconswarm.api import TrialConfig, run_trials

MAPS = Path(__file__).resolve().parents[1] / "experiments" / "maps"
# The first eight seeds of experiments/floorplans.toml's office groups (base seed 22).
SEEDS = (2920142351030361100, 2157132806956193059, 2284314519860488506, 4563823250844084801,
         3254959281920985487, 5480726246363446176, 8021114634803002595, 7327715770498996551)
BOTH = {"scanner": {"via_guide": True, "path_fits": True}}


def office(model: dict) -> list:
    """The eight trials on the office, scanner beacons, 20 robots, ILP 6 s."""
    configs = [TrialConfig.from_map_file(MAPS / "office.yaml", base=(18.0, 7.2),
                                         algorithm="stirling2010_scanner", seed=s, model=model)
               for s in SEEDS]
    return run_trials(configs, threads=1)


def test_through_the_guide_and_a_way_a_body_fits_the_search_goes_on_into_the_rooms():
    # Without the rules, explorers leaving a room head straight for a place along the corridor
    # and meet the door's frame, or sit against a wall with their place behind it; the search
    # ends exhausted at about 0.39, with batteries spent in six of the first eight seeds (13
    # robots). With both, they cover 0.58 on average and none is spent.
    plain, both = office({}), office(BOTH)
    cov = lambda rs: sum(r.coverage for r in rs) / len(rs)  # noqa: E731
    assert cov(plain) < 0.45, [round(r.coverage, 3) for r in plain]
    assert sum(r.spent_landings for r in plain) > 0
    assert cov(both) > cov(plain) + 0.15, [round(r.coverage, 3) for r in both]
    assert all(r.spent_landings == 0 for r in both), [r.spent_landings for r in both]


def test_the_rules_are_off_by_default_and_change_nothing_when_off():
    # The defaults keep every committed figure: the scanner's own defaults leave both off.
    cfg = TrialConfig.from_map_file(MAPS / "office.yaml", base=(18.0, 7.2),
                                    algorithm="stirling2010_scanner", seed=SEEDS[0])
    off = cfg.set(scanner__via_guide=False, scanner__path_fits=False,
                  scanner__keep_search_over=False, explorer__via_guide=False,
                  explorer__keep_search_over=False)
    a, b = cfg.run(), off.run()
    assert (a.coverage, a.collisions, a.flight_time_s) == (b.coverage, b.collisions,
                                                           b.flight_time_s)


def test_an_explorer_told_the_search_is_over_does_not_fly_back_out():
    # Office seed index 13 with both rules: with the last frontiers gone, explorers told the
    # search is over fly back out to a redeploying guide, which waits for them to leave
    # (`beacon.detach_clearance_m`) while they wait for it: a standoff in which 3 batteries
    # are spent and the search ends at 1,945 s (`scripts/office-contacts.py --trials 13`).
    # Keeping the signal (`scanner.keep_search_over`) lands them at the base: none is
    # spent and the search ends at about 1,000 s. (On the plan as first drawn, with 0.85 m
    # doors, seed index 8 showed it: 14 spent, 1,673 collisions.)
    cfg = TrialConfig.from_map_file(MAPS / "office.yaml", base=(18.0, 7.2),
                                    algorithm="stirling2010_scanner", seed=7151502895785870296,
                                    model=BOTH)
    without = cfg.run()
    kept = cfg.set(scanner__keep_search_over=True).run()
    assert without.spent_landings >= 3 and without.sim_time_s > 1800, (
        without.spent_landings, without.sim_time_s)
    assert kept.spent_landings == 0 and kept.collisions < 150, (kept.spent_landings,
                                                                kept.collisions)
    assert kept.sim_time_s < 0.6 * without.sim_time_s
