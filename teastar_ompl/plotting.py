"""Pictures of maps and paths, labelled as the paper's figures are (processing time, length)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from teastar_ompl.files import write_atomically
from teastar_ompl.maps.grid_map import GridMap

# Figures are built without pyplot, so drawing files never changes the backend of a notebook
# or a program that imports us.


def draw_map(ax: Axes, grid_map: GridMap) -> None:
    """Draw the map in world coordinates: obstacles black, free space white."""
    x0, y0, x1, y1 = grid_map.extent
    ax.imshow(
        ~grid_map.occupied,
        cmap="gray",
        vmin=0,
        vmax=1,
        extent=(x0, x1, y0, y1),
        origin="upper",
        interpolation="nearest",
    )
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")


def draw_path(
    ax: Axes,
    path: np.ndarray,
    *,
    label: str | None = None,
    color: str = "tab:red",
    switch: tuple[float, float] | None = None,
    text: str | None = None,
) -> None:
    """Draw a world-coordinate path with its start (o), goal (*), switching point S and a text
    label next to the goal."""
    path = np.asarray(path, dtype=float).reshape(-1, 2)
    if len(path) == 0:
        return
    ax.plot(path[:, 0], path[:, 1], "-", color=color, lw=1.6, label=label)
    ax.plot(*path[0], "o", color=color, ms=5)
    ax.plot(*path[-1], "*", color=color, ms=9)
    if switch is not None:
        ax.plot(*switch, "s", mfc="none", mec=color, ms=7)
        ax.annotate("S", switch, textcoords="offset points", xytext=(4, 4), color=color, fontsize=8)
    if text:
        ax.annotate(
            text,
            path[-1],
            textcoords="offset points",
            xytext=(6, -10),
            fontsize=7,
            color=color,
            bbox={"boxstyle": "round", "fc": "white", "alpha": 0.8},
        )


def label_text(time_s: float, length: float) -> str:
    """The label the paper writes beside each path."""
    return f"Processing time = {time_s:.3e} s\nPath length = {length:.4f}"


def save_figure(fig: Figure, out: str | Path) -> Path:
    """Write ``fig`` to ``out`` as PNG (folders made as needed; written aside, then renamed)."""
    return write_atomically(
        out, lambda tmp: fig.savefig(tmp, dpi=110, bbox_inches="tight", format="png")
    )


def plot_paths(
    grid_map: GridMap,
    paths: Sequence[np.ndarray],
    out: str | Path,
    *,
    labels: Sequence[str | None] | None = None,
    texts: Sequence[str | None] | None = None,
    switches: Sequence[tuple[float, float] | None] | None = None,
    title: str | None = None,
) -> Path:
    """One picture of ``grid_map`` with each path over it, saved to ``out``."""
    n = len(paths)
    labels = labels or [None] * n
    texts = texts or [None] * n
    switches = switches or [None] * n
    fig = Figure(figsize=(6, 6))
    ax = fig.add_subplot()
    draw_map(ax, grid_map)
    colors = matplotlib.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, path in enumerate(paths):
        draw_path(
            ax,
            path,
            label=labels[i],
            color=colors[(i + 3) % len(colors)],
            switch=switches[i],
            text=texts[i],
        )
    if any(labels):
        ax.legend(loc="upper left", fontsize=7, framealpha=0.9)
    if title:
        ax.set_title(title, fontsize=9)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    return save_figure(fig, out)
