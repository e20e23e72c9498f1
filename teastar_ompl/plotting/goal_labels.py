"""The text beside each goal: made in the paper's words (processing time, length), then put
where it covers the least of the obstacles, the paths, the markers and the other texts, and
always inside the axes.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.text import Annotation, Text
from matplotlib.transforms import Bbox

from teastar_ompl.maps.grid_map import GridMap
from teastar_ompl.plotting.map_layers import blocked_share, points_per_unit
from teastar_ompl.plotting.polylines import densify

#: Where a goal's text may go: the direction of its offset from the goal (points) and the
#: text's alignment, in the order preferred; each also at `_LABEL_REACH` times the distance.
LABEL_SPOTS = (
    (7.0, -5.0, "left", "top"),
    (7.0, 5.0, "left", "bottom"),
    (-7.0, -5.0, "right", "top"),
    (-7.0, 5.0, "right", "bottom"),
    (0.0, 9.0, "center", "bottom"),
    (0.0, -9.0, "center", "top"),
    (8.0, 0.0, "left", "center"),
    (-8.0, 0.0, "right", "center"),
)
_LABEL_REACH = (1.0, 2.5, 4.5)
_LEADER_FROM = 12.0  # a text further from its goal than this (points) gets a line to it
LABEL_FONTSIZE = 7
LABEL_PAD = 0.3  # the text box's padding, in font sizes


def label_text(time_s: float, length: float, runs: int | None = None) -> str:
    """The label the paper writes beside each path; with ``runs``, the time is said to be
    the median of that many warm runs."""
    what = ""
    if runs is not None:
        what = " (one warm run)" if runs == 1 else f" (median of {runs} warm runs)"
    return f"Processing time{what} = {time_s:.3e} s\nPath length = {length:.4f}"


def _renderer(ax: Axes) -> Any:
    fig = ax.figure
    while not isinstance(fig, Figure):
        fig = fig.figure
    if not hasattr(fig.canvas, "get_renderer"):  # a bare Figure: measure as Agg would draw
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        FigureCanvasAgg(fig)
    return fig.canvas.get_renderer()


def place_labels(
    ax: Axes,
    labels: Sequence[Annotation],
    grid_map: GridMap | None = None,
    *,
    paths: Sequence[Any] = (),
    markers: Any = None,
) -> None:
    """Move each goal text (made by `draw_path`) to the spot near its goal where it covers
    the least: other texts, ``markers`` ((n, 2) world points), ``paths`` and the map's
    obstacles, in that order of weight, preferring spots close to the goal (a text set
    further off gets a thin line to it); a spot that would leave the axes is shifted inside.
    Call it once the view and the figure's size are set."""
    if not labels:
        return
    renderer = _renderer(ax)
    ax.apply_aspect()
    frame = ax.bbox
    px = ax.figure.dpi / 72.0
    to_data = ax.transData.inverted()
    step = 3.0 / (points_per_unit(ax) * px)  # a path point every 3 pixels
    dense = [densify(p, step)[0] for p in paths if len(np.asarray(p).reshape(-1, 2))]
    path_px = ax.transData.transform(np.vstack(dense)) if dense else np.empty((0, 2))
    marks = np.asarray(markers if markers is not None else [], dtype=float).reshape(-1, 2)
    marks_px = ax.transData.transform(marks) if len(marks) else np.empty((0, 2))
    pad = (LABEL_PAD * LABEL_FONTSIZE + 1.0) * px
    inset = 2.0
    placed: list[Bbox] = []
    spots = [
        (reach, rank, dx * reach, dy * reach, ha, va)
        for reach in _LABEL_REACH
        for rank, (dx, dy, ha, va) in enumerate(LABEL_SPOTS)
    ]
    for ann in labels:
        # The text's size, measured once; where it lies at each spot follows from it.
        size = _text_box(ann, renderer, LABEL_SPOTS[0][:2], "left", "bottom")
        goal = ax.transData.transform(ann.xy)
        best: tuple[float, float, float, str, str] | None = None
        for reach, rank, dx, dy, ha, va in spots:
            x = goal[0] + dx * px - {"left": 0.0, "center": 0.5, "right": 1.0}[ha] * size.width
            y = goal[1] + dy * px - {"bottom": 0.0, "center": 0.5, "top": 1.0}[va] * size.height
            box = Bbox.from_bounds(x, y, size.width, size.height).padded(pad)
            if box.width <= frame.width - 2 * inset:
                sx = max(0.0, frame.x0 + inset - box.x0) + min(0.0, frame.x1 - inset - box.x1)
            else:
                sx = frame.x0 + inset - box.x0
            if box.height <= frame.height - 2 * inset:
                sy = max(0.0, frame.y0 + inset - box.y0) + min(0.0, frame.y1 - inset - box.y1)
            else:
                sy = frame.y1 - inset - box.y1
            box = box.translated(sx, sy)
            far = (reach - 1.0) * math.hypot(dx, dy) / reach + math.hypot(sx, sy) / px
            score = 0.5 * rank + 0.4 * far
            area = max(box.width * box.height, 1.0)
            for other in placed:
                w = min(box.x1, other.x1) - max(box.x0, other.x0)
                h = min(box.y1, other.y1) - max(box.y0, other.y0)
                if w > 0 and h > 0:
                    score += 300.0 * w * h / area
            score += 40.0 * _inside(marks_px, box) + 2.0 * _inside(path_px, box)
            if grid_map is not None:
                gx, gy = np.meshgrid(np.linspace(box.x0, box.x1, 9), np.linspace(box.y0, box.y1, 5))
                world = to_data.transform(np.stack([gx.ravel(), gy.ravel()], axis=1))
                blocked, free = blocked_share(grid_map, world)
                score += 30.0 * blocked + 3.0 * free
            if best is None or score < best[0]:
                best = (score, dx + sx / px, dy + sy / px, ha, va)
        assert best is not None
        _, dx, dy, ha, va = best
        placed.append(_text_box(ann, renderer, (dx, dy), ha, va).padded(pad))
        if ann.arrow_patch is not None:
            ann.arrow_patch.set_visible(math.hypot(dx, dy) > _LEADER_FROM)


def _text_box(
    ann: Annotation, renderer: Any, offset: tuple[float, float], ha: str, va: str
) -> Bbox:
    """Where ``ann``'s text (without its box's padding, or a line to its point) lies in
    display units once set at ``offset`` points with alignment ``ha``, ``va``."""
    ann.set_horizontalalignment(ha)
    ann.set_verticalalignment(va)
    ann.xyann = offset
    ann.update_positions(renderer)
    return Text.get_window_extent(ann, renderer)


def _inside(points: np.ndarray, box: Bbox) -> int:
    if not len(points):
        return 0
    x, y = points[:, 0], points[:, 1]
    return int(np.count_nonzero((x >= box.x0) & (x <= box.x1) & (y >= box.y0) & (y <= box.y1)))


__all__ = [
    "LABEL_FONTSIZE",
    "LABEL_PAD",
    "LABEL_SPOTS",
    "label_text",
    "place_labels",
]
