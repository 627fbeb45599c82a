"""Pictures of buildings for people: a PNG of a map."""

from __future__ import annotations

import os

import numpy as np

CELL_M = 3.0


def map_rows(text: str) -> list[str]:
    """The rows of a canonical map text, padded to the same width with walls."""
    rows = [r for r in text.splitlines()]
    width = max((len(r) for r in rows), default=0)
    return [r.ljust(width, "#") for r in rows]


def render_png(text: str, path: str | os.PathLike[str], title: str = "") -> None:
    """Draws a map from above (walls dark, floor light, base marked) into a PNG file."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = map_rows(text)
    grid = np.array([[0.0 if ch == "#" else 1.0 for ch in row] for row in rows])
    h, w = grid.shape
    fig, ax = plt.subplots(figsize=(max(3.0, w * 0.35), max(3.0, h * 0.35)))
    ax.imshow(grid, cmap="gray", vmin=-0.3, vmax=1.0, extent=(0, w * CELL_M, h * CELL_M, 0))
    for r, row in enumerate(rows):
        c = row.find("B")
        if c >= 0:
            ax.plot((c + 0.5) * CELL_M, (r + 0.5) * CELL_M, marker="*", color="tab:red", ms=14)
    ax.set_xlabel("x (m, east)")
    ax.set_ylabel("y (m, south)")
    if title:
        ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
