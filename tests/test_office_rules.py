"""The office plan's doors (issue 23, docs/model.md "What does not work yet"): real scanner
trials with and without the measured departures: an explorer flying by way of its guide
(`scanner.via_guide`), places whose way there a body fits (`scanner.path_fits`) and a
search-over signal an explorer keeps (`scanner.keep_search_over`)."""

from __future__ import annotations

import math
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


WAYS = {"scanner": {"via_guide": True, "path_fits": True, "keep_search_over": True}}
# Trials of experiments/floorplans.toml's mixed `-scanner-ways` groups over 50 collisions
# (plan, base, seed): trial indices 34 of mixed-r00, 46 of mixed-r30, 15 of mixed-r45.
STACKED = (("mixed-r00", (16.5, -31.5), 7675297496646158507),
           ("mixed-r30", (30.039, -19.03), 7235301871883869776),
           ("mixed-r45", (33.941, -10.607), 8088717977806886813))


def stacked_runs(**switch: bool):
    """Each stacked trial with the way rules, and again with `switch` on as well."""
    for name, base, seed in STACKED:
        cfg = TrialConfig.from_map_file(MAPS / f"{name}.yaml", base=base,
                                        algorithm="stirling2010_scanner", seed=seed,
                                        model=WAYS)
        yield name, cfg.run(), cfg.set(**switch).run()


def test_a_guide_that_is_no_frontier_offers_no_place_to_bridge():
    # With the three way rules, explorers attach 0.1-0.5 m from a beacon that hangs at their
    # guide's place: the guide, no frontier, points on to that beacon (its deeper link, or
    # redeployment's neighbour), whose own link is another, so its hop-count is two more
    # or less than the guide's, and the radio-gap bridge (`scanner.bridge_gaps`) calls the
    # place free. Up to five beacons stack there and touch (84-104 collisions, nearly all
    # robot pairs). With the bridge for frontier guides alone (`scanner.bridge_frontiers_only`)
    # the beacon there takes the place: under 10 collisions in each.
    for name, stacked, bridged in stacked_runs(scanner__bridge_frontiers_only=True):
        assert stacked.collisions > 50, (name, stacked.collisions)
        assert bridged.collisions < 10 and bridged.spent_landings == 0, (
            name, bridged.collisions, bridged.spent_landings)


def test_bridge_frontiers_only_is_off_by_default_and_changes_nothing_when_off():
    name, base, seed = STACKED[0]
    cfg = TrialConfig.from_map_file(MAPS / f"{name}.yaml", base=base,
                                    algorithm="stirling2010_scanner", seed=seed, model=WAYS)
    a, b = cfg.run(), cfg.set(scanner__bridge_frontiers_only=False).run()
    assert (a.coverage, a.collisions, a.flight_time_s) == (b.coverage, b.collisions,
                                                           b.flight_time_s)


def closest_beacons_m(result) -> float:
    """The least distance between two beacons hanging at the trial's end (m)."""
    xy = [(b.x, b.y) for b in result.beacons]
    return min((math.dist(a, b) for i, a in enumerate(xy) for b in xy[i + 1:]),
               default=math.inf)


def test_an_explorer_does_not_attach_under_a_beacon():
    # The same three stacks: the explorers attach 0.2-0.3 m (horizontally) from a beacon
    # already hanging there (mixed-r30 trial 46: five of them in 53 s). With the attach
    # refused while a beacon is heard within a body diameter (`scanner.attach_clear`) none of
    # the three passes 50 collisions (2, 0 and 28; 94, 84 and 104 without).
    for name, stacked, clear in stacked_runs(scanner__attach_clear=True):
        assert stacked.collisions > 50, (name, stacked.collisions)
        assert clear.collisions <= 50 and clear.spent_landings == 0, (
            name, clear.collisions, clear.spent_landings)
        # At the end the beacons hang at least 2.5 m apart (stacked, 0.5 m in two of them).
        assert closest_beacons_m(clear) > 1.0, (name, closest_beacons_m(clear))


# Office trial index 9 of experiments/floorplans.toml (base seed 22).
OFFICE_9 = 3205684712602588314


def test_with_no_frontier_heard_the_search_is_over():
    # Office trial index 9, the three way rules on: with the last frontier gone (every
    # reverse hop-count 0) no beacon near the base enters redeployment (each has a deeper
    # branch, whose beacons cannot detach without a frontier), so none says the search is
    # over; the base points explorers at its neighbour 3 m west and that one points them back
    # at the base. Redeploying explorers fly between the two for 700 s: 337 collisions,
    # 5 batteries spent. Taking a network with no frontier heard as the signal
    # (`scanner.over_without_frontier`) sends them home: none spent, the search ends at 684 s
    # instead of 1,412 s.
    cfg = TrialConfig.from_map_file(MAPS / "office.yaml", base=(18.0, 7.2),
                                    algorithm="stirling2010_scanner", seed=OFFICE_9, model=WAYS)
    kept = cfg.run()
    over = cfg.set(scanner__over_without_frontier=True).run()
    assert kept.spent_landings >= 3 and kept.collisions > 300, (kept.spent_landings,
                                                                 kept.collisions)
    assert over.spent_landings == 0 and over.collisions < 100, (over.spent_landings,
                                                                 over.collisions)
    assert over.sim_time_s < 0.6 * kept.sim_time_s
    assert over.coverage >= kept.coverage - 1e-9


def test_the_switches_are_off_by_default_and_change_nothing_when_off():
    cfg = TrialConfig.from_map_file(MAPS / "office.yaml", base=(18.0, 7.2),
                                    algorithm="stirling2010_scanner", seed=OFFICE_9, model=WAYS)
    off = cfg.set(scanner__over_without_frontier=False, scanner__attach_clear=False,
                  scanner__path_between_rays=False, scanner__over_still_land_s=math.inf)
    a, b = cfg.run(), off.run()
    assert (a.coverage, a.collisions, a.flight_time_s) == (b.coverage, b.collisions,
                                                           b.flight_time_s)


# Office trial indices 6, 37 and 42 of experiments/floorplans.toml (base seed 22).
DOORS = (1359489594697058695, 3531997814371721697, 7405314075668537658)


def test_a_way_through_a_door_clears_a_jamb_that_ends_between_two_rays():
    # With the way rules, `over_without_frontier` and `attach_clear`, these three trials pass
    # 50 collisions (148, 57, 65), nearly all redeploying explorers touching door frames: the
    # way to a place through a door clears the wall points the scan's 32 rays met by a body
    # radius, but the jamb's corner lies between two rays, and explorers flying that way
    # touch it (office trial 22: 16 explorers one after another in 82 s at the west jamb of the
    # door at (9, 6), 0.27 m off its middle). Counting a wall as reaching half-way to the
    # next ray (`scanner.path_between_rays`) takes each below 50, covering as much or more.
    model = {"scanner": dict(WAYS["scanner"], over_without_frontier=True, attach_clear=True)}
    for seed in DOORS:
        cfg = TrialConfig.from_map_file(MAPS / "office.yaml", base=(18.0, 7.2),
                                        algorithm="stirling2010_scanner", seed=seed,
                                        model=model)
        hits = cfg.run()
        halves = cfg.set(scanner__path_between_rays=True).run()
        assert hits.collisions > 50, (seed, hits.collisions)
        assert halves.collisions <= 50 and halves.spent_landings == 0, (
            seed, halves.collisions, halves.spent_landings)
        assert halves.coverage > 0.8, (seed, halves.coverage)


def test_an_explorer_held_still_when_the_search_is_over_lands():
    # open-r30 trial index 35 (base seed 22) with the way rules and the three switches above:
    # the search is over (every reverse hop-count 0) and an explorer told so hovers under its
    # guide, a redeploying beacon whose way home (N + D) the walls' push cancels, for 900 s
    # until its battery is spent; the search ends at 1,024 s. Landing where it is once held
    # within a body diameter for 10 s (`scanner.over_still_land_s`, as `explorer.lost_land_s`)
    # spends none and ends the search sooner, with the same coverage.
    model = {"scanner": dict(WAYS["scanner"], over_without_frontier=True, attach_clear=True,
                             path_between_rays=True)}
    cfg = TrialConfig.from_map_file(MAPS / "open-r30.yaml", base=(14.745, -10.539),
                                    algorithm="stirling2010_scanner", seed=5170921443608039576,
                                    model=model)
    hovers = cfg.run()
    lands = cfg.set(scanner__over_still_land_s=10.0).run()
    assert hovers.spent_landings >= 1 and hovers.sim_time_s > 900, (hovers.spent_landings,
                                                                     hovers.sim_time_s)
    assert lands.spent_landings == 0 and lands.sim_time_s < 0.5 * hovers.sim_time_s, (
        lands.spent_landings, lands.sim_time_s)
    assert lands.coverage == hovers.coverage


def test_the_contact_script_measures_where_a_track_crosses_a_door():
    # scripts/office-contacts.py's door crossings (the diagnosis of docs/model.md's fourth
    # office round rests on them): a track through the door at (27, 6) (a horizontal wall),
    # crossing 0.2 m east of its middle between two ticks; one beside the door, through the
    # wall's line beyond the opening, and one with a gap in time are no crossings.
    import importlib.util

    path = Path(__file__).resolve().parents[1] / "scripts" / "office-contacts.py"
    spec = importlib.util.spec_from_file_location("office_contacts", path)
    assert spec is not None and spec.loader is not None
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    through = [(0.0, 27.1, 5.8, "travel", 0.0, None), (0.1, 27.3, 6.2, "travel", 0.1, None)]
    beside = [(0.0, 28.0, 5.8, "travel", 0.0, None), (0.1, 28.0, 6.2, "travel", 0.1, None)]
    late = [(0.0, 27.1, 5.8, "travel", 0.0, None), (0.5, 27.3, 6.2, "travel", 0.5, None)]
    offsets = script.passages({1: through, 2: beside, 3: late})
    assert len(offsets) == 1
    assert math.isclose(offsets[0], 0.2, abs_tol=1e-9)
    # The touch rates by offset: robot 1's crossing, 0.2 m off, touched the frame of that door
    # 0.5 s later; a touch by another robot, one 2 s later and one at another door do not count.
    found = script.crossings({1: through})
    jamb = (27.5, 6.0)  # the door's east jamb, in the frame `door_of` recognises
    touches = [dict(kind="wall", robot=1, t=0.5, at=jamb),
               dict(kind="wall", robot=2, t=0.1, at=jamb),
               dict(kind="wall", robot=1, t=2.5, at=jamb),
               dict(kind="wall", robot=1, t=0.2, at=(21.5, 6.0))]
    def counted(touched: list) -> list:
        return [(n, hit) for _, _, n, hit in script.touch_rates(found, touched) if n]

    assert counted(touches) == [(1, 1)]
    assert counted(touches[1:]) == [(1, 0)]
