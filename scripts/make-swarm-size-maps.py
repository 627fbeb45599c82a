#!/usr/bin/env python3
"""Write the two hand-made buildings of experiments/swarm-size.toml (issue 36, item 5).

- experiments/maps/corridor-straight-200.txt: one straight corridor of 200 cells (600 m),
  1 cell wide, no junction, the base beacon at its west end: the paper's worst case ("long
  corridors without any junctions"). 200 cells is 2.5 times the largest swarm (80 robots),
  so no swarm of the study can reach its far end.
- experiments/maps/corridor-lattice-201.txt: a square lattice of corridors 1 cell wide with
  a junction every 3 cells (2 x 2 wall blocks between them), 201 x 201 cells, the base on
  a junction near the centre: "corridors with numerous junctions" taken to the limit. From
  the base every free cell within 99 steps lies inside the lattice, more than the 80 steps
  a chain of the largest swarm can span, so the building is never the limit.

Run: python3 scripts/make-swarm-size-maps.py (deterministic; the files are committed).
"""

from __future__ import annotations

from pathlib import Path

MAPS = Path(__file__).resolve().parent.parent / "experiments" / "maps"
STRAIGHT_CELLS = 200
LATTICE_SIDE = 201  # cells; odd, so that the lattice is symmetric about its centre line
PITCH = 3  # a junction every 3 cells


def straight(cells: int = STRAIGHT_CELLS) -> str:
    """A straight corridor of `cells` cells, the base at its west end."""
    wall = "#" * (cells + 2)
    return (f"; a straight corridor of {cells} cells (1 x {cells}, {3 * cells} m), no "
            "junction; the base at its west end\n"
            f"; scripts/make-swarm-size-maps.py wrote it\n{wall}\n#B{'.' * (cells - 1)}#\n"
            f"{wall}\n")


def lattice(side: int = LATTICE_SIDE, pitch: int = PITCH) -> str:
    """A lattice of 1-cell corridors, a junction every `pitch` cells, the base near the centre."""
    rows = [["." if (r % pitch == 0 or c % pitch == 0) else "#" for c in range(side)]
            for r in range(side)]
    centre = (side // 2) // pitch * pitch  # the junction nearest the centre (99 of 0..200)
    rows[centre][centre] = "B"
    wall = "#" * (side + 2)
    body = "\n".join("#" + "".join(row) + "#" for row in rows)
    return (f"; a lattice of corridors 1 cell wide, a junction every {pitch} cells, "
            f"{side} x {side} cells; the base on the junction at row {centre}, column "
            f"{centre}\n; scripts/make-swarm-size-maps.py wrote it\n{wall}\n{body}\n{wall}\n")


def main() -> None:
    """Write both maps."""
    for name, text in (("corridor-straight-200.txt", straight()),
                       ("corridor-lattice-201.txt", lattice())):
        path = MAPS / name
        path.write_text(text)
        free = text.count(".") + text.count("B") - sum(
            line.count(".") for line in text.splitlines() if line.startswith(";"))
        print(f"{path}: {free} free cells")


if __name__ == "__main__":
    main()
