"""Where and why explorers touch the office plan's walls, and what spent robots were doing
(issue 23; docs/model.md, "What does not work yet"). Global state, for the analysis only.

    python scripts/office-contacts.py --trials 0-11 [--algorithm stirling2010_scanner]
                                      [--set scanner.via_guide=true ...]

Each trial (the seeds of experiments/floorplans.toml's office groups, by trial index) is
stepped with `Sim`, one control tick at a time. The collisions a tick adds are given to the
robots whose bodies then touch a wall (within 0.04 m) and to pairs that began touching; a
robot-robot contact counts 2, as in the core. Printed: contacts by kind, by explorer activity
(redeploy: a robot that has been a beacon; lost: no beacon heard; hold: its place L = N + D
within 1 m, the nearest beacon its guide; else travel), at door frames or plain walls, how
often the straight line from the explorer to L passes within a body radius of the frame it
touched, onsets per contact episode (one robot, one spot, under 1 s apart), contact episodes
per door passage, how far from a door's middle explorers cross its line, how often a crossing
that far off the middle touched the door's frame (within 1 s), and for each robot whose
battery was spent what its last 300 s show.
"""

from __future__ import annotations

import argparse
import math
from collections import Counter
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

import beaconswarm as bs
from beaconswarm.sim import LIFE_STATES
from beaconswarm.study.config import load_study
from beaconswarm.study.runner import plan as study_plan

REPO = Path(__file__).resolve().parents[1]
R = 0.25  # body radius (m)
FLYING, ATTACHING, BEACON, DETACHING = (LIFE_STATES.index(n) for n in
                                        ("flying", "attaching", "beacon", "detaching"))
AIRBORNE = {LIFE_STATES.index(n) for n in ("taking_off", "flying", "attaching", "detaching",
                                           "landing")}
# The office's doors (scripts/make-floorplans.py): centre and the wall's direction.
DOORS = ([(x, y, "h") for y in (6, 18) for x in (9, 15, 21, 27)]
         + [(x, y, "v") for x in (6, 30) for y in (3, 9, 15, 21)]
         + [(x, 8.4, "h") for x in (11.6, 18.0, 24.4)])


def in_door_frame(p: tuple[float, float], door: tuple) -> tuple[float, float]:
    """Point p (x, y) relative to a door's middle: (along its wall, across it)."""
    cx, cy, o = door
    return (p[0] - cx, p[1] - cy) if o == "h" else (p[1] - cy, p[0] - cx)


def door_of(p: tuple[float, float]) -> str | None:
    """The door whose frame the wall point p belongs to, if any."""
    for door in DOORS:
        along, across = in_door_frame(p, door)
        if abs(across) <= 0.2 and 0.3 <= abs(along) <= 0.8:
            return door_name(door)
    return None


def seg_dist(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """Distance from p to the segment a-b."""
    ab = b - a
    t = np.clip(np.dot(p - a, ab) / max(float(np.dot(ab, ab)), 1e-12), 0.0, 1.0)
    return float(np.linalg.norm(p - (a + t * ab)))


class Office:
    """The plan's walls as pixel squares, and the map frame (x east, y north)."""

    def __init__(self, cfg: bs.TrialConfig) -> None:
        fp = cfg.map
        self.fp, self.res = fp, fp.resolution_m
        rows, cols = np.nonzero(~fp.free())
        self.walls = np.column_stack([(cols + 0.5) * self.res, (rows + 0.5) * self.res])
        self.tree = cKDTree(self.walls)

    def to_map(self, p: np.ndarray) -> np.ndarray:
        """A core position (y south) in the map's frame."""
        return np.array([p[0] + self.fp.origin[0],
                         self.fp.height * self.res - p[1] + self.fp.origin[1]])

    def nearest_wall(self, p: np.ndarray) -> tuple[float, np.ndarray | None]:
        """Distance from p to the nearest wall pixel's square, and the nearest point of it."""
        idx = self.tree.query_ball_point(p, 0.6)
        if not idx:
            return math.inf, None
        c = self.walls[idx]
        d = np.hypot(np.maximum(np.abs(p[0] - c[:, 0]) - self.res / 2, 0),
                     np.maximum(np.abs(p[1] - c[:, 1]) - self.res / 2, 0))
        k = int(np.argmin(d))
        return float(d[k]), np.clip(p, c[k] - self.res / 2, c[k] + self.res / 2)


def unit_dir(d: int, k: int) -> np.ndarray:
    """Direction d of k, clockwise from North, in the core's frame (y south)."""
    a = 2 * math.pi * d / k
    return np.array([math.sin(a), -math.cos(a)])


def trace(cfg: bs.TrialConfig, k: int) -> dict:
    """One trial stepped to its end, its contacts and robots' tracks recorded."""
    office = Office(cfg)
    sim = bs.Sim(cfg)
    n = sim.robots
    was_beacon = np.zeros(n, bool)
    before, pairs_before = 0, set()
    contacts, tracks = [], {}
    while not sim.done:
        sim.step(1)
        s = sim.state()
        added, before = s.collisions - before, s.collisions
        acts, places = {}, {}
        for i in range(1, n):
            was_beacon[i] |= s.life[i] in (BEACON, DETACHING)
            if s.life[i] == ATTACHING:
                acts[i] = "attach"
            if s.life[i] != FLYING or (o := sim.observation_dict(i)) is None:
                continue
            beacons = [h for h in o["heard"] if h[4][0]]
            guide = min(beacons, key=lambda h: math.hypot(h[1], h[2])) if beacons else None
            if guide is None:
                acts[i] = "lost"
            else:
                places[i] = np.array(guide[1:3]) + unit_dir(guide[4][2], k) * 3.0
                acts[i] = ("redeploy" if was_beacon[i] else
                           "hold" if np.linalg.norm(places[i]) < 1.0 else "travel")
            tracks.setdefault(i, []).append(
                (s.t, *office.to_map(s.pos[i]), acts[i], s.flown_s[i],
                 None if guide is None else (guide[0], guide[4][3], guide[4][1])))
        touching = {}
        for i in range(n):
            if s.life[i] in AIRBORNE:
                d, q = office.nearest_wall(s.pos[i, :2])
                if d < R + 0.04:
                    touching[i] = q
        air = [i for i in range(n) if s.life[i] in AIRBORNE or s.life[i] == BEACON]
        pairs = {(i, j) for a, i in enumerate(air) for j in air[a + 1:]
                 if abs(s.pos[i, 2] - s.pos[j, 2]) < 0.566
                 and np.hypot(*(s.pos[i, :2] - s.pos[j, :2])) < 2 * R + 0.03}
        if added > 0:
            new = [p for p in pairs if p not in pairs_before]
            for p in new:
                contacts.append(dict(t=s.t, kind="pair", act=acts.get(p[0], "beacon"), w=2.0))
            rest = added - min(2 * len(new), added)
            for i in touching if rest > 0 else ():
                cut = None
                if i in places:
                    pos = s.pos[i, :2]
                    cut = seg_dist(touching[i], pos, pos + places[i]) < R
                contacts.append(dict(t=s.t, kind="wall", robot=i, act=acts.get(i, "?"),
                                     at=office.to_map(touching[i]), cut=cut,
                                     w=rest / len(touching)))
        pairs_before = pairs
    return dict(result=sim.result(), contacts=contacts, tracks=tracks)


def door_name(door: tuple) -> str:
    """A door as `door_of` names it."""
    return f"({door[0]:g}, {door[1]:g})"


def crossings(tracks: dict) -> list[tuple]:
    """Each time a robot crossed a door's line within its opening: the robot, the time, the
    door, and how far from the door's middle it crossed (m)."""
    found = []
    for robot, rows in tracks.items():
        for a, b in zip(rows, rows[1:], strict=False):
            if b[0] - a[0] > 0.15:
                continue
            for door in DOORS:
                (a0, a1), (b0, b1) = in_door_frame(a[1:3], door), in_door_frame(b[1:3], door)
                if a1 * b1 < 0 and abs(a0) < 0.6:
                    found.append((robot, a[0], door_name(door),
                                  abs(a0 + (b0 - a0) * a1 / (a1 - b1))))
    return found


def passages(tracks: dict) -> list[float]:
    """How far from a door's middle (m) each crossing of `crossings` was."""
    return [c[3] for c in crossings(tracks)]


# Bands of a crossing's distance from the door's middle (m) for `touch_rates`.
OFFSET_BANDS = (0.0, 0.1, 0.15, 0.2, 0.25, math.inf)


def touch_rates(found: list, contacts: list) -> list[tuple[float, float, int, int]]:
    """Per band of OFFSET_BANDS: (from, to, crossings, of them how many the robot touched
    that door's frame within 1 s of); `found` as `crossings` gives, `contacts` as `trace`."""
    touches = [(c["robot"], c["t"], door_of(tuple(c["at"]))) for c in contacts
               if c["kind"] == "wall"]
    rows = []
    for lo, hi in zip(OFFSET_BANDS, OFFSET_BANDS[1:], strict=False):
        band = [c for c in found if lo <= c[3] < hi]
        hit = sum(any(r == c[0] and abs(t - c[1]) <= 1.0 and d == c[2] for r, t, d in touches)
                  for c in band)
        rows.append((lo, hi, len(band), hit))
    return rows


def spent_class(rows: list) -> str:
    """What a robot whose battery was spent did in its last 300 s of flight."""
    last = [r for r in rows if r[0] > rows[-1][0] - 300]
    span = np.ptp(np.array([(r[1], r[2]) for r in last]), axis=0)
    share = lambda f: np.mean([f(r) for r in last])  # noqa: E731
    if share(lambda r: r[5] is not None and r[5][1] == 0) > 0.5:
        return "island (its guide's hop-count unknown)"
    if share(lambda r: r[5] is not None and r[5][2]) > 0.5:
        return "standoff with a redeploying guide"
    if share(lambda r: r[3] == "lost") > 0.5:
        return "lost, the clock reset by a beacon heard now and then"
    return "held in one spot (< 1.5 m)" if max(span) < 1.5 else "flying about"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--trials", default="0-11", help="trial indices: 0-11 or 4,15,17")
    ap.add_argument("--algorithm", default="stirling2010_scanner")
    ap.add_argument("--set", action="append", default=[], metavar="SECTION.NAME=VALUE")
    args = ap.parse_args()
    picks = sorted({i for part in args.trials.split(",") for i in
                    (range(int(part.split("-")[0]), int(part.split("-")[1]) + 1)
                     if "-" in part else [int(part)])})
    study = load_study(REPO / "experiments" / "floorplans.toml")
    seeds = {t.index: t.seed for t in study_plan(study) if t.condition.group == "office"}
    model: dict = {}
    for item in args.set:
        key, value = item.split("=", 1)
        section, name = key.removeprefix("model.").split(".")
        model.setdefault(section, {})[name] = {"true": True, "false": False}.get(
            value, int(value) if value.isdigit() else
            float(value) if value.replace(".", "", 1).isdigit() else value)
    k = 16 if args.algorithm == "stirling2010_scanner" else 4
    kinds, acts, where, cut, spent = Counter(), Counter(), Counter(), Counter(), Counter()
    episodes = onsets = door_eps = 0
    found: list = []
    contacts: list = []
    for i in picks:
        cfg = bs.TrialConfig.from_map_file(REPO / "experiments" / "maps" / "office.yaml",
                                           base=(18.0, 7.2), algorithm=args.algorithm,
                                           seed=seeds[i], model=model)
        out = trace(cfg, k)
        r = out["result"]
        print(f"trial {i}: {r.collisions} collisions, {r.spent_landings} spent, "
              f"coverage {r.coverage:.3f}, flight {r.flight_time_s:.0f} s")
        last: dict = {}
        for c in out["contacts"]:
            kinds[c["kind"]] += c["w"]
            acts[(c["kind"], c["act"])] += c["w"]
            if c["kind"] != "wall":
                continue
            door = door_of(tuple(c["at"]))
            where[f"door {door}" if door else "wall"] += c["w"]
            if door and c["cut"] is not None:
                cut[c["cut"]] += 1
            onsets += c["w"]
            prev = last.get(c["robot"])
            if not (prev and c["t"] - prev[0] <= 1.0 and math.dist(c["at"], prev[1]) < 0.5):
                episodes += 1
                door_eps += door is not None
            last[c["robot"]] = (c["t"], c["at"])
        # Robots keyed by trial and robot, so that trials' robots are told apart.
        found += [((i, r), t, d, o) for r, t, d, o in crossings(out["tracks"])]
        contacts += [dict(c, robot=(i, c["robot"])) for c in out["contacts"]
                     if c["kind"] == "wall"]
        for rows in out["tracks"].values():
            if rows[-1][4] >= cfg_endurance(cfg) - 1:
                spent[spent_class(rows)] += 1
    print("contacts (onsets) by kind:", {k_: round(v) for k_, v in kinds.items()})
    print("by kind and activity:", {f"{a} {b}": round(v) for (a, b), v in acts.most_common()})
    print("wall contacts by place:", {k_: round(v) for k_, v in where.most_common(12)})
    if cut:
        print(f"door-contact ticks whose straight line to L passes within a body radius of the "
              f"frame: {cut[True]} of {cut[True] + cut[False]}")
    if episodes:
        print(f"wall onsets {onsets:.0f} in {episodes} episodes ({onsets / episodes:.2f} each); "
              f"door episodes {door_eps} in {len(found)} door passages "
              f"({door_eps / max(len(found), 1):.3f} a passage)")
    if found:
        off = np.array([c[3] for c in found])
        print(f"where doors are crossed, from the middle: median {np.median(off):.3f} m, "
              f"90th percentile {np.percentile(off, 90):.3f} m, "
              f"beyond 0.2 m {np.mean(off > 0.2):.1%}")
        print("door frame touched within 1 s of a crossing, by its distance from the middle:",
              "; ".join(f"{lo:.2f}-{hi:.2f} m {hit} of {n}" for lo, hi, n, hit in
                        touch_rates(found, contacts)))
    print("spent robots:", dict(spent.most_common()))


def cfg_endurance(cfg: bs.TrialConfig) -> float:
    """The battery's flight endurance (s) in this trial's model."""
    return float(cfg.model.get("energy", {}).get("endurance_s", 900.0))


if __name__ == "__main__":
    main()
