"""Makes the floor plans of experiments/maps/ and the study that searches them.

    python scripts/make-floorplans.py [--out experiments/maps] [--study experiments/floorplans.toml]
                                      [--image png|pgm]

Each plan is drawn once as walls and solids in metres (the map's frame: x east, y north),
written as polygons (NAME.json, beaconswarm's polygon format) and as a ROS map_server map
(NAME.yaml with NAME.png, or NAME.pgm with --image pgm) rasterised from those polygons at
0.05 m, so both files give the same raster. The plans:

  office          rooms and doors round a corridor loop (axis-aligned)
  mixed-rNN       the paper's generated mixed building (seed 1) turned by NN = 0, 15, 30, 45 deg
  corridor-rNN    the paper's generated corridor building (seed 1) turned by NN = 0, 30 deg
  open-r30        the paper's generated open space (seed 1) turned by 30 deg
  corridor-l15/30 an L of two 2.4 m corridors, turned by 15 / 30 deg
  hall-pillars    a 30 m x 20 m hall with 12 pillars at random angles (seed 22)

PNG by default: the same 0.05 m rasters as PGM would take about 4 MB in all.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image

from beaconswarm import core
from beaconswarm.plans import Shapes, rasterise

RESOLUTION_M = 0.05
WALL_M = 0.15  # drawn walls (office, L, hall)
DOOR_M = 1.0
FREE, UNKNOWN, OCCUPIED = 254, 205, 0  # map_saver's shades
Point = tuple[float, float]


@dataclass(frozen=True)
class Plan:
    """One plan: its shapes, base point (map frame, m) and a line about it."""

    name: str
    shapes: Shapes
    base: Point
    about: str


def wall_with_doors(a: Point, b: Point, doors: tuple[float, ...] = ()) -> list[list[Point]]:
    """The straight wall from a to b as polylines, with a door DOOR_M wide in the clear
    centred at each of `doors` (distances from a along the wall, m)."""
    length = math.dist(a, b)
    ux, uy = (b[0] - a[0]) / length, (b[1] - a[1]) / length
    at = lambda s: (a[0] + ux * s, a[1] + uy * s)  # noqa: E731
    # A drawn wall's square end reaches WALL_M / 2 past its polyline's end into the gap.
    gap = DOOR_M + WALL_M
    cuts = [0.0]
    for d in sorted(doors):
        cuts += [d - gap / 2, d + gap / 2]
    cuts.append(length)
    return [[at(cuts[i]), at(cuts[i + 1])] for i in range(0, len(cuts), 2)
            if cuts[i + 1] > cuts[i]]


def walls_shapes(lines: list[list[Point]], solids: list[list[Point]] = ()) -> Shapes:
    """Shapes of WALL_M walls and solid polygons."""
    walls = tuple(tuple(line) for line in lines)
    return Shapes(walls=walls, thickness=(WALL_M,) * len(walls),
                  solids=tuple((tuple(s),) for s in solids))


def office() -> Plan:
    """A 36 m x 24 m floor: a 2.4 m corridor loop between a band of 6 m rooms along the
    outer walls and three rooms in the middle; every room has a 1 m door."""
    lines = [[(0, 0), (36, 0), (36, 24), (0, 24), (0, 0)]]
    # the loop's outer side, a door to each room of the band
    lines += wall_with_doors((6, 6), (30, 6), (3, 9, 15, 21))
    lines += wall_with_doors((6, 18), (30, 18), (3, 9, 15, 21))
    lines += wall_with_doors((6, 6), (6, 18), (3, 9))
    lines += wall_with_doors((30, 6), (30, 18), (3, 9))
    # the loop's inner side: three middle rooms with a door each on the south side
    lines += wall_with_doors((8.4, 8.4), (27.6, 8.4), (3.2, 9.6, 16.0))
    lines += [[(27.6, 8.4), (27.6, 15.6), (8.4, 15.6), (8.4, 8.4)]]
    lines += [[(14.8, 8.4), (14.8, 15.6)], [(21.2, 8.4), (21.2, 15.6)]]
    # the band's rooms; the corner rooms open into their neighbours
    for x in (12, 18, 24):
        lines += [[(x, 0), (x, 6)], [(x, 18), (x, 24)]]
    for x in (6, 30):
        lines += wall_with_doors((x, 0), (x, 6), (3,)) + wall_with_doors((x, 18), (x, 24), (3,))
    for y in (6, 12, 18):
        lines += [[(0, y), (6, y)], [(30, y), (36, y)]]
    return Plan("office", walls_shapes(lines), (18.0, 7.2),
                "an office floor: 19 rooms and their doors round a 2.4 m corridor loop, "
                "36 m x 24 m")


def turned(p: Point, degrees: float) -> Point:
    """A point turned anticlockwise about the origin."""
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    return (p[0] * c - p[1] * s, p[0] * s + p[1] * c)


def generated(kind: str, seed: int, degrees: float) -> Plan:
    """A generated building of the paper's (3 m cells) turned by `degrees`: its wall cells
    next to floor as solid blocks (runs of a row merged), the base cell's centre the base."""
    text = core.generate_map(kind, seed)
    rows = text.splitlines()
    width = max(len(r) for r in rows)
    grid = [r.ljust(width, "#") for r in rows]
    is_wall = lambda c, r: not (0 <= r < len(grid) and 0 <= c < width) or grid[r][c] == "#"  # noqa: E731
    near = lambda c, r: any(not is_wall(c + i, r + j) for i in (-1, 0, 1) for j in (-1, 0, 1))  # noqa: E731
    cell = 3.0
    solids = []
    for r in range(-1, len(grid) + 1):
        c = -1
        while c <= width:
            if is_wall(c, r) and near(c, r):
                start = c
                while c + 1 <= width and is_wall(c + 1, r) and near(c + 1, r):
                    c += 1
                x0, x1, y0, y1 = start * cell, (c + 1) * cell, -(r + 1) * cell, -r * cell
                solids.append([turned(q, degrees) for q in ((x0, y0), (x1, y0), (x1, y1),
                                                            (x0, y1))])
            c += 1
    base_row = next(i for i, row in enumerate(grid) if "B" in row)
    base = ((grid[base_row].index("B") + 0.5) * cell, -(base_row + 0.5) * cell)
    shapes = Shapes(solids=tuple((tuple(s),) for s in solids))
    name = f"{kind}-r{round(degrees):02d}"
    return Plan(name, shapes, turned(base, degrees),
                f"the paper's generated {kind} building (seed {seed}) turned by {degrees:g} deg")


def l_corridor(degrees: float) -> Plan:
    """An L of two 2.4 m corridors, 30 m then 20 m after a right turn, turned by `degrees`."""
    w = 2.4
    outline = [(0, -w / 2), (30 + w / 2, -w / 2), (30 + w / 2, 20), (30 - w / 2, 20),
               (30 - w / 2, w / 2), (0, w / 2), (0, -w / 2)]
    outline = [(x, -y) for x, y in outline]  # the second leg runs south
    lines = [[turned(p, degrees) for p in outline]]
    return Plan(f"corridor-l{round(degrees):02d}", walls_shapes(lines),
                turned((1.5, 0.0), degrees),
                f"an L of two 2.4 m corridors (30 m, a right turn, 20 m) turned by {degrees:g} deg")


def pillar_hall(seed: int = 22, pillars: int = 12) -> Plan:
    """A 30 m x 20 m hall with `pillars` 0.6 m x 1.5 m pillars at random places and angles,
    at least 2 m from the walls, 2.5 m from the base and 2 m from one another."""
    rng = np.random.default_rng(seed)
    base = (2.5, 10.0)
    centres: list[Point] = []
    solids = []
    while len(centres) < pillars:
        c = (float(rng.uniform(2.0, 28.0)), float(rng.uniform(2.0, 18.0)))
        if math.dist(c, base) < 2.5 or any(math.dist(c, o) < 2.0 for o in centres):
            continue
        centres.append(c)
        angle = float(rng.uniform(0.0, 180.0))
        corners = [turned(q, angle) for q in ((-0.3, -0.75), (0.3, -0.75), (0.3, 0.75),
                                               (-0.3, 0.75))]
        solids.append([(c[0] + x, c[1] + y) for x, y in corners])
    lines = [[(0, 0), (30, 0), (30, 20), (0, 20), (0, 0)]]
    return Plan("hall-pillars", walls_shapes(lines, solids), base,
                f"a 30 m x 20 m hall with {pillars} pillars at random angles (seed {seed})")


def all_plans() -> list[Plan]:
    """Every plan of experiments/maps/."""
    return [office(), *(generated("mixed", 1, d) for d in (0, 15, 30, 45)),
            generated("corridor", 1, 0), generated("corridor", 1, 30), generated("open", 1, 30),
            l_corridor(15), l_corridor(30), pillar_hall()]


def polygon_json(plan: Plan) -> dict:
    """The plan in beaconswarm's polygon format (coordinates to the millimetre)."""
    mm = lambda pts: [[round(x, 3), round(y, 3)] for x, y in pts]  # noqa: E731
    out: dict = {"description": plan.about, "resolution_m": RESOLUTION_M}
    if plan.shapes.walls:
        out["wall_thickness_m"] = WALL_M
        out["walls"] = [mm(w) for w in plan.shapes.walls]
    if plan.shapes.solids:
        out["solids"] = [mm(s[0]) for s in plan.shapes.solids]
    return out


def rounded(plan: Plan) -> Shapes:
    """The plan's shapes as the JSON holds them (to the millimetre): what both files draw."""
    mm = lambda pts: tuple((round(x, 3), round(y, 3)) for x, y in pts)  # noqa: E731
    s = plan.shapes
    return Shapes(walls=tuple(mm(w) for w in s.walls), thickness=s.thickness,
                  solids=tuple((mm(r[0]),) for r in s.solids))


def write(plan: Plan, out: Path, image: str) -> tuple[Point, tuple[float, float]]:
    """Writes NAME.json, NAME.yaml and its image; the base and the free area (m^2)."""
    import json

    (out / f"{plan.name}.json").write_text(json.dumps(polygon_json(plan), separators=(",", ":"))
                                           + "\n", encoding="utf-8")
    occupancy = rasterise(rounded(plan), RESOLUTION_M, plan.name)
    placed = occupancy.place(plan.base)
    floor = placed.free()
    shade = np.where(floor, FREE, np.where(occupancy.free, UNKNOWN, OCCUPIED)).astype(np.uint8)
    Image.fromarray(shade, mode="L").save(out / f"{plan.name}.{image}", optimize=True)
    ox, oy = occupancy.origin
    (out / f"{plan.name}.yaml").write_text(
        f"# {plan.about}; made by scripts/make-floorplans.py\n"
        f"image: {plan.name}.{image}\nresolution: {RESOLUTION_M}\n"
        f"origin: [{ox:.3f}, {oy:.3f}, 0.0]\nnegate: 0\noccupied_thresh: 0.65\n"
        "free_thresh: 0.196\nmode: trinary\n", encoding="utf-8")
    return plan.base, float(floor.sum()) * RESOLUTION_M**2


SCANNER = "stirling2010_scanner"

STUDY_HEAD = """\
# The paper's algorithm, as it is (cardinal directions in the robots' own frame), on
# floor plans (experiments/maps/, made by scripts/make-floorplans.py): the baseline
# that an algorithm for walls at any angle must beat; beside each plan's group, the
# same plan searched by the scanner generalisation (`stirling2010_scanner`, K = 16:
# docs/model.md, "Scanner beacons"), and the scanner again with frontier patience
# (model.beacon.frontier_patience_ilps = 10, issue 9's departure) and with the rules
# for the way to a place (scanner.via_guide, path_fits, keep_search_over: issue 23's
# office round, off by default), and those with the office's third round's four switches
# (scanner.over_without_frontier, attach_clear, path_between_rays, over_still_land_s = 10;
# off by default), all on the same seeds (neither the algorithm nor model
# values are part of a trial's seed: the groups are paired). Results:
# docs/results/floorplans/.
# Run:    beaconswarm study run experiments/floorplans.toml --db floorplans.sqlite
# Report: beaconswarm study report floorplans.sqlite --out floorplans-report
# Made by scripts/make-floorplans.py: edit the plans there.
name = "floorplans"
description = "The paper's algorithm and the scanner beacons on floor plans: walls at any angle"
base_seed = 22
trials = 50
"""


def study(plans: list[Plan], maps: Path, study_path: Path) -> str:
    """The study file: five groups per plan (the paper's algorithm, the scanner, the
    scanner with frontier patience, the scanner with the rules for the way to a place,
    and those with the office's four switches), 20 robots, ILP 6 s, 50 seeds."""
    rel = Path("maps") if maps.resolve().parent == study_path.resolve().parent else maps
    parts = [STUDY_HEAD]
    for plan in plans:
        x, y = plan.base
        where = (f"map = \"{rel / plan.name}.yaml\"\nbase = [{x:.3f}, {y:.3f}]\n"
                 "robots = 20\nilp_s = [6]\n")
        parts.append(f"\n[groups.{plan.name}]\n# {plan.about}\n{where}")
        parts.append(f"\n[groups.{plan.name}-scanner]\n# the same, searched by the scanner "
                     f"beacons\n{where}algorithm = \"{SCANNER}\"\n")
        parts.append(f"\n[groups.{plan.name}-scanner-patience]\n# the scanner beacons with "
                     "frontier patience (docs/model.md, issue 9's departure)\n"
                     f"{where}algorithm = \"{SCANNER}\"\n"
                     "model.beacon.frontier_patience_ilps = 10\n")
        parts.append(f"\n[groups.{plan.name}-scanner-ways]\n# the scanner beacons with the "
                     "office round's rules for the way to a place (docs/model.md; off by "
                     f"default)\n{where}algorithm = \"{SCANNER}\"\n"
                     "model.scanner.via_guide = true\nmodel.scanner.path_fits = true\n"
                     "model.scanner.keep_search_over = true\n")
        parts.append(f"\n[groups.{plan.name}-scanner-office]\n# the way rules and the office's "
                     "four switches (docs/model.md; off by default)\n"
                     f"{where}algorithm = \"{SCANNER}\"\n"
                     "model.scanner.via_guide = true\nmodel.scanner.path_fits = true\n"
                     "model.scanner.keep_search_over = true\n"
                     "model.scanner.over_without_frontier = true\n"
                     "model.scanner.attach_clear = true\n"
                     "model.scanner.path_between_rays = true\n"
                     "model.scanner.over_still_land_s = 10\n")
    return "".join(parts)


def main() -> None:
    """The command line above."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="experiments/maps")
    p.add_argument("--study", default="experiments/floorplans.toml")
    p.add_argument("--image", choices=("png", "pgm"), default="png")
    args = p.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    plans = all_plans()
    for plan in plans:
        base, area = write(plan, out, args.image)
        print(f"{plan.name:>14}: base ({base[0]:.3f}, {base[1]:.3f}) m, floor {area:.1f} m^2")
    Path(args.study).write_text(study(plans, out, Path(args.study)), encoding="utf-8")
    print(f"study: {args.study}")


if __name__ == "__main__":
    main()
