"""Pictures of maps and paths, labelled as the paper's figures are (processing time, length).

A map is drawn by layer: free space white, obstacles black, cells the map file leaves unknown
grey (so is the world off the map), and the band a robot radius blocks (``GridMap.inflation``)
light orange. The view is the known part of the map plus a margin, grown to hold every point
drawn. A map with a yaw is drawn rotated in the world frame, where the paths are.

Paths that run along the same cells are drawn side by side, shifted perpendicular to their
direction by a few points each; the text beside each goal goes where it covers the least of
the obstacles, the paths, the markers and the other texts, and always inside the axes.

Figures are built without pyplot, so drawing files never changes the backend of a notebook or
a program that imports us.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
from matplotlib.axes import Axes
from matplotlib.backend_bases import FigureCanvasBase
from matplotlib.colors import to_rgb
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.text import Annotation, Text
from matplotlib.transforms import Affine2D, Bbox

from teastar_ompl.files import write_atomically
from teastar_ompl.maps.grid_map import GridMap

#: The colours of the map's layers.
FREE_COLOR = "#ffffff"
OBSTACLE_COLOR = "#000000"
UNKNOWN_COLOR = "#a0a0a0"
INFLATION_COLOR = "#fdd49e"

#: Line width of a path (points) and the distance between paths drawn side by side.
PATH_WIDTH = 1.6
PATH_SPACING = PATH_WIDTH + 0.8
_RAMP = 2.5 * PATH_SPACING  # how far along its path a line drawn aside rejoins it

#: The view's margin around the known part of a map: this share of its larger side, and at
#: least this many cells.
VIEW_MARGIN = 0.05
VIEW_MARGIN_CELLS = 3

#: Where a goal's text may go: the direction of its offset from the goal (points) and the
#: text's alignment, in the order preferred; each also at `_LABEL_REACH` times the distance.
_LABEL_SPOTS = (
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
_LABEL_FONTSIZE = 7
_LABEL_PAD = 0.3  # the text box's padding, in font sizes


# -- the map ----------------------------------------------------------------------------------
def map_image(grid_map: GridMap) -> np.ndarray:
    """H x W x 3 uint8 picture of the map's layers: free white, obstacles black, unknown grey,
    the robot radius's band light orange (over unknown, when unknown cells are free)."""
    image = np.empty((grid_map.height, grid_map.width, 3), dtype=np.uint8)
    image[:] = _rgb8(FREE_COLOR)
    image[grid_map.occupied] = _rgb8(OBSTACLE_COLOR)
    if grid_map.unknown is not None:
        image[grid_map.unknown] = _rgb8(UNKNOWN_COLOR)
    if grid_map.inflation is not None:
        image[grid_map.inflation] = _rgb8(INFLATION_COLOR)
    return image


def map_legend_handles(grid_map: GridMap) -> list[Patch]:
    """Legend entries for the map's layers; none for a map of only free and obstacle cells."""
    unknown = grid_map.unknown is not None and bool(grid_map.unknown.any())
    inflation = grid_map.inflation is not None and bool(grid_map.inflation.any())
    if not (unknown or inflation):
        return []

    def patch(color: str, label: str) -> Patch:
        return Patch(facecolor=color, edgecolor="0.4", linewidth=0.5, label=label)

    handles = [patch(FREE_COLOR, "free"), patch(OBSTACLE_COLOR, "obstacle")]
    if unknown:
        assert grid_map.unknown is not None
        free = bool((grid_map.unknown & ~grid_map.occupied).any())
        handles.append(patch(UNKNOWN_COLOR, f"unknown ({'free' if free else 'blocked'})"))
    if inflation:
        handles.append(patch(INFLATION_COLOR, f"robot radius {grid_map.robot_radius:g}"))
    return handles


def view_bounds(
    grid_map: GridMap,
    points: Any = None,
    *,
    margin: float = VIEW_MARGIN,
    margin_cells: int = VIEW_MARGIN_CELLS,
) -> tuple[float, float, float, float]:
    """World ``(xmin, ymin, xmax, ymax)`` to show: the known cells (`GridMap.known_cells`)
    with a margin of ``margin`` of their larger side (at least ``margin_cells`` cells), within
    the map, grown to hold each of ``points`` ((n, 2) world points) with a little room."""
    rows, cols = grid_map.known_cells()
    res, h = grid_map.resolution, grid_map.height
    x0, x1 = cols.start * res, cols.stop * res
    y0, y1 = (h - rows.stop) * res, (h - rows.start) * res
    m = max(margin_cells * res, margin * max(x1 - x0, y1 - y0))
    width, height = grid_map.size
    x0, y0, x1, y1 = max(0.0, x0 - m), max(0.0, y0 - m), min(width, x1 + m), min(height, y1 + m)
    corners = grid_map.to_world([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
    lo, hi = corners.min(axis=0), corners.max(axis=0)
    if points is not None:
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        pts = pts[np.isfinite(pts).all(axis=1)]
        if len(pts):
            room = max(res, 0.5 * margin * float(np.max(hi - lo)))
            lo = np.minimum(lo, pts.min(axis=0) - room)
            hi = np.maximum(hi, pts.max(axis=0) + room)
    return float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])


def draw_map(
    ax: Axes, grid_map: GridMap, *, view: tuple[float, float, float, float] | None = None
) -> tuple[float, float, float, float]:
    """Draw the map in world coordinates (rotated by its yaw) and show ``view`` (default:
    `view_bounds` of the map alone); returns the view."""
    image = map_image(grid_map)
    width, height = grid_map.size
    x0, y0 = grid_map.origin
    if grid_map.yaw == 0.0:
        ax.imshow(
            image,
            extent=(x0, x0 + width, y0, y0 + height),
            origin="upper",
            interpolation="nearest",
        )
    else:  # drawn in the map frame, placed in the world as the map is
        place = Affine2D().rotate(grid_map.yaw).translate(x0, y0)
        ax.imshow(
            image,
            extent=(0.0, width, 0.0, height),
            origin="upper",
            interpolation="nearest",
            transform=place + ax.transData,
        )
    ax.set_facecolor(UNKNOWN_COLOR)  # the world off the map
    view = view or view_bounds(grid_map)
    ax.set_xlim(view[0], view[2])
    ax.set_ylim(view[1], view[3])
    ax.set_aspect("equal")
    return view


# -- paths ------------------------------------------------------------------------------------
def path_colors(n: int) -> list[str]:
    """``n`` line colours from matplotlib's colour cycle (from its fourth colour on, red in
    the default cycle), leaving out greys, which vanish on unknown space and obstacles."""
    cycle = matplotlib.rcParams["axes.prop_cycle"].by_key().get("color") or ["tab:red"]
    cycle = cycle[3:] + cycle[:3]
    colored = [c for c in cycle if np.ptp(to_rgb(c)) > 0.15] or cycle
    return [colored[i % len(colored)] for i in range(n)]


def offset_polyline(points: Any, distance: Any) -> np.ndarray:
    """The polyline shifted to its left by ``distance`` (negative: right; one number, or one
    per point), each segment parallel to its own where the distance is the same at both
    ends; corners are mitred, those sharper than a right angle bevelled (so a path that
    doubles back makes no spike). Repeated points are dropped."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    dist = np.array(np.broadcast_to(np.asarray(distance, dtype=float), (len(p),)))
    if len(p) < 2 or not dist.any():
        return p.copy()
    keep = np.r_[True, np.any(np.diff(p, axis=0) != 0.0, axis=1)]
    q, dist = p[keep], dist[keep]
    if len(q) < 2:
        return q
    d = np.diff(q, axis=0)
    t = d / np.hypot(d[:, 0], d[:, 1])[:, None]
    normal = np.stack([-t[:, 1], t[:, 0]], axis=1)
    out = [q[0] + dist[0] * normal[0]]
    for k in range(1, len(q) - 1):
        before, after = normal[k - 1], normal[k]
        mid = before + after
        norm = math.hypot(mid[0], mid[1])
        cos_half = float(mid @ after) / norm if norm > 1e-9 else 0.0
        if cos_half >= 0.7:  # up to a right angle: the mitre
            out.append(q[k] + dist[k] * mid / (norm * cos_half))
        else:
            out += [q[k] + dist[k] * before, q[k] + dist[k] * after]
    out.append(q[-1] + dist[-1] * normal[-1])
    return np.array(out)


def _ramped(
    points: np.ndarray, distance: np.ndarray, reach: float
) -> tuple[np.ndarray, np.ndarray]:
    """The polyline with a point added on each segment between a moved and an unmoved point,
    ``reach`` (at most half the segment) from the moved one and unmoved: a line drawn
    aside rejoins its path there, not along the whole segment."""
    out_p, out_d = [points[0]], [distance[0]]
    for k in range(1, len(points)):
        a, b = points[k - 1], points[k]
        da, db = distance[k - 1], distance[k]
        length = math.hypot(*(b - a))
        if (da == 0.0) != (db == 0.0) and length > 0.0:
            r = min(reach, length / 2)
            out_p.append(a + (b - a) * (r / length if da else 1.0 - r / length))
            out_d.append(0.0)
        out_p.append(b)
        out_d.append(db)
    return np.array(out_p), np.array(out_d)


def _densify(points: Any, step: float, limit: int = 100_000) -> tuple[np.ndarray, np.ndarray]:
    """The polyline's points at most ``step`` apart (at most about ``limit`` of them), and
    the segment each lies on (the last point: on the last segment)."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    if len(p) < 2:
        return p, np.zeros(len(p), dtype=np.int64)
    d = np.diff(p, axis=0)
    lengths = np.hypot(d[:, 0], d[:, 1])
    step = max(step, float(lengths.sum()) / limit, 1e-300)
    n = np.maximum(1, np.ceil(lengths / step).astype(np.int64))
    seg = np.repeat(np.arange(len(d)), n)
    frac = (np.arange(int(n.sum())) - np.repeat(np.cumsum(n) - n, n)) / np.repeat(n, n)
    points = np.vstack([p[seg] + d[seg] * frac[:, None], p[-1:]])
    return points, np.r_[seg, len(d) - 1]


def overlap_offsets(
    paths: Sequence[Any],
    tolerance: float,
    min_shared: int = 5,
    grid_map: GridMap | None = None,
) -> list[np.ndarray]:
    """Per path, per point, its side-by-side slot (0, 1, -1, 2, ...; the line is drawn that
    many ``tolerance`` to its left) so that paths running within ``tolerance`` of each other
    are drawn apart.

    Two paths overlap when they pass through ``min_shared`` or more of the same squares of
    side ``tolerance``; overlapping paths get different slots, the nearest to 0 free (of
    +k and -k, the side whose line falls on fewer obstacle cells of ``grid_map``). A path
    is moved only along its segments that mostly run through squares of the paths it
    overlaps (its first and last points stay where they are), so a path that shares
    nothing is drawn exactly where it is.
    """
    arrays = [np.asarray(p, dtype=float).reshape(-1, 2) for p in paths]
    samples, keys = [], []
    for p in arrays:
        pts, seg = _densify(p, tolerance / 2)
        cells = np.floor(pts / tolerance).astype(np.int64)
        sample_keys = cells[:, 0] * (1 << 31) + cells[:, 1]
        samples.append((sample_keys, seg))
        keys.append(np.unique(sample_keys))
    n = len(arrays)
    overlaps = [[False] * n for _ in range(n)]
    for i in range(n):
        for j in range(i):
            shared = len(np.intersect1d(keys[i], keys[j], assume_unique=True)) >= min_shared
            overlaps[i][j] = overlaps[j][i] = shared
    moved = []  # per path, per point: whether it is moved by the path's slot
    for i, p in enumerate(arrays):
        mask = np.zeros(len(p))
        others = [keys[j] for j in range(n) if overlaps[i][j]]
        if others and len(p) > 2:
            sample_keys, seg = samples[i]
            near = np.isin(sample_keys, np.concatenate(others))
            count = np.bincount(seg, minlength=len(p) - 1)
            hits = np.bincount(seg, weights=near, minlength=len(p) - 1)
            shared_seg = hits >= 0.5 * count
            mask[1:-1] = shared_seg[:-1] | shared_seg[1:]
        moved.append(mask)
    slots: list[int] = []
    for i in range(n):
        taken = {slots[j] for j in range(i) if overlaps[i][j]}
        k = 0
        while k in taken:
            k = -k if k > 0 else 1 - k  # 0, 1, -1, 2, -2, ...
        if k and -k not in taken and grid_map is not None and moved[i].any():

            def blocked(slot: int, i: int = i) -> float:
                line = offset_polyline(arrays[i], moved[i] * slot * tolerance)
                return _blocked_share(grid_map, _densify(line, tolerance / 2)[0])[0]

            if blocked(-k) < blocked(k):
                k = -k
        slots.append(k)
    return [slot * mask for slot, mask in zip(slots, moved, strict=True)]


def _points_per_unit(ax: Axes) -> float:
    """Points per world unit on ``ax`` once its aspect is applied (equal in x and y)."""
    ax.apply_aspect()
    x0, x1 = ax.get_xlim()
    return ax.bbox.width * 72.0 / ax.figure.dpi / abs(x1 - x0)


def draw_path(
    ax: Axes,
    path: np.ndarray,
    *,
    label: str | None = None,
    color: str = "tab:red",
    switch: tuple[float, float] | None = None,
    text: str | None = None,
    offset: Any = 0.0,
) -> Annotation | None:
    """Draw a world-coordinate path with its start (o), goal (*), switching point S and a text
    label next to the goal (returned, for `place_labels`); the line is drawn ``offset``
    points (one number, or one per point; see `overlap_offsets`) to the left of the path
    (negative: right), the markers where they are. Set the view first: the offset depends
    on it."""
    path = np.asarray(path, dtype=float).reshape(-1, 2)
    if len(path) == 0:
        return None
    offset = np.broadcast_to(np.asarray(offset, dtype=float), (len(path),))
    line = path
    if offset.any():
        per_point = _points_per_unit(ax)
        line = offset_polyline(*_ramped(path, offset / per_point, _RAMP / per_point))
    ax.plot(line[:, 0], line[:, 1], "-", color=color, lw=PATH_WIDTH, label=label, zorder=3)
    ax.plot(*path[0], "o", color=color, ms=5, zorder=4)
    ax.plot(*path[-1], "*", color=color, ms=9, zorder=4)
    if switch is not None:
        ax.plot(*switch, "s", mfc="none", mec=color, ms=7, zorder=4)
        ax.annotate("S", switch, textcoords="offset points", xytext=(4, 4), color=color, fontsize=8)
    if not text:
        return None
    dx, dy, ha, va = _LABEL_SPOTS[0]
    note = ax.annotate(
        text,
        tuple(path[-1]),
        textcoords="offset points",
        xytext=(dx, dy),
        ha=ha,
        va=va,
        multialignment="left",
        fontsize=_LABEL_FONTSIZE,
        color=color,
        zorder=5,
        bbox={"boxstyle": f"round,pad={_LABEL_PAD}", "fc": "white", "ec": color, "lw": 0.8},
        arrowprops={"arrowstyle": "-", "color": color, "lw": 0.7, "shrinkA": 0, "shrinkB": 5},
    )
    assert note.arrow_patch is not None
    note.arrow_patch.set_visible(False)  # shown by place_labels for a text set far off
    return note


def label_text(time_s: float, length: float, runs: int | None = None) -> str:
    """The label the paper writes beside each path; with ``runs``, the time is said to be
    the median of that many warm runs."""
    what = ""
    if runs is not None:
        what = " (one warm run)" if runs == 1 else f" (median of {runs} warm runs)"
    return f"Processing time{what} = {time_s:.3e} s\nPath length = {length:.4f}"


# -- texts beside the goals -------------------------------------------------------------------
def _renderer(ax: Axes) -> Any:
    fig = ax.figure
    while not isinstance(fig, Figure):
        fig = fig.figure
    if not hasattr(fig.canvas, "get_renderer"):  # a bare Figure: measure as Agg would draw
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        FigureCanvasAgg(fig)
    return fig.canvas.get_renderer()


def _blocked_share(grid_map: GridMap, points: np.ndarray) -> tuple[float, float]:
    """Of world ``points``: the share on obstacle cells (inflation included) and on free
    cells (unknown cells and points off the map count in neither)."""
    local = points - np.asarray(grid_map.origin)
    if grid_map.yaw != 0.0:
        c, s = math.cos(grid_map.yaw), math.sin(grid_map.yaw)
        local = local @ np.array([[c, -s], [s, c]])
    col = np.floor(local[:, 0] / grid_map.resolution).astype(np.int64)
    row = grid_map.height - 1 - np.floor(local[:, 1] / grid_map.resolution).astype(np.int64)
    on = (col >= 0) & (col < grid_map.width) & (row >= 0) & (row < grid_map.height)
    col, row = col[on], row[on]
    known = np.ones(len(col), dtype=bool)
    if grid_map.unknown is not None:
        known &= ~grid_map.unknown[row, col]
    blocked = grid_map.occupied[row, col] & known
    n = max(1, len(points))
    return float(blocked.sum()) / n, float((known & ~blocked).sum()) / n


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
    step = 3.0 / (_points_per_unit(ax) * px)  # a path point every 3 pixels
    dense = [_densify(p, step)[0] for p in paths if len(np.asarray(p).reshape(-1, 2))]
    path_px = ax.transData.transform(np.vstack(dense)) if dense else np.empty((0, 2))
    marks = np.asarray(markers if markers is not None else [], dtype=float).reshape(-1, 2)
    marks_px = ax.transData.transform(marks) if len(marks) else np.empty((0, 2))
    pad = (_LABEL_PAD * _LABEL_FONTSIZE + 1.0) * px
    inset = 2.0
    placed: list[Bbox] = []
    spots = [
        (reach, rank, dx * reach, dy * reach, ha, va)
        for reach in _LABEL_REACH
        for rank, (dx, dy, ha, va) in enumerate(_LABEL_SPOTS)
    ]
    for ann in labels:
        # The text's size, measured once; where it lies at each spot follows from it.
        size = _text_box(ann, renderer, _LABEL_SPOTS[0][:2], "left", "bottom")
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
                blocked, free = _blocked_share(grid_map, world)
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


# -- files ------------------------------------------------------------------------------------
def figure_format(path: str | Path) -> str:
    """The picture format of ``path`` by its extension (``png`` when it has none).

    Raises:
        ValueError: an extension matplotlib writes no format for.
    """
    ext = Path(path).suffix.lower().lstrip(".")
    if not ext:
        return "png"
    formats = FigureCanvasBase.get_supported_filetypes()
    if ext not in formats:
        raise ValueError(
            f"{path}: no picture format for {Path(path).suffix!r}; use one of "
            + ", ".join("." + f for f in sorted(formats))
        )
    return ext


def save_figure(fig: Figure, out: str | Path, *, dpi: float = 110) -> Path:
    """Write ``fig`` to ``out`` in the format of its extension (`figure_format`) on a white
    background (JPEG has no transparency); folders are made as needed, and the file is
    written aside, then renamed over ``out``."""
    fmt = figure_format(out)
    extra: dict[str, Any] = {"pil_kwargs": {"quality": 90}} if fmt in ("jpg", "jpeg") else {}

    def write(tmp: Path) -> None:
        fig.savefig(
            tmp,
            format=fmt,
            dpi=dpi,
            bbox_inches="tight",
            facecolor="white",
            edgecolor="white",
            transparent=False,
            **extra,
        )

    return write_atomically(out, write)


# -- whole pictures ---------------------------------------------------------------------------
def paths_figure(
    grid_map: GridMap,
    paths: Sequence[np.ndarray],
    *,
    labels: Sequence[str | None] | None = None,
    texts: Sequence[str | None] | None = None,
    switches: Sequence[tuple[float, float] | None] | None = None,
    ends: Sequence[tuple[tuple[float, float], tuple[float, float]] | None] | None = None,
    title: str | None = None,
    separate: bool = True,
) -> Figure:
    """A figure of ``grid_map`` with each path over it (see `plot_paths`)."""
    n = len(paths)
    labels = list(labels or [None] * n)
    texts = list(texts or [None] * n)
    switches = list(switches or [None] * n)
    ends = list(ends or [None] * n)
    arrays = [np.asarray(p, dtype=float).reshape(-1, 2) for p in paths]
    marks = [np.asarray(s, dtype=float).reshape(-1, 2) for s in switches if s is not None]
    marks += [np.asarray(e, dtype=float).reshape(-1, 2) for e in ends if e is not None]
    marks += [p[[0, -1]] for p in arrays if len(p)]
    marks_all = np.vstack(marks) if marks else np.empty((0, 2))
    drawn = [*arrays, marks_all]
    view = view_bounds(grid_map, np.vstack(drawn) if drawn else None)
    aspect = (view[3] - view[1]) / max(view[2] - view[0], 1e-12)
    fig = Figure(figsize=(6.0, min(9.0, max(2.5, 6.0 * aspect + 0.4))))
    ax = fig.add_subplot()
    draw_map(ax, grid_map, view=view)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    if title:
        ax.set_title(title, fontsize=9)
    colors = path_colors(n)
    offsets = [np.zeros(len(p)) for p in arrays]
    if separate and n > 1:
        offsets = overlap_offsets(arrays, PATH_SPACING / _points_per_unit(ax), grid_map=grid_map)
    notes, messages, handles = [], [], []
    for i, path in enumerate(arrays):
        color = colors[i]
        if ends[i] is not None:
            (sx, sy), (gx, gy) = ends[i]
            ax.plot(sx, sy, "o", color=color, ms=5, zorder=4)
            ax.plot(gx, gy, "*", color=color, ms=9, zorder=4)
        note = draw_path(
            ax,
            path,
            label=labels[i],
            color=color,
            switch=switches[i],
            text=texts[i] if len(path) else None,
            offset=offsets[i] * PATH_SPACING,
        )
        if note is not None:
            notes.append(note)
        elif texts[i] and not len(path):
            messages.append((texts[i], color))
        if labels[i]:
            handles.append(Line2D([], [], color=color, lw=PATH_WIDTH, label=labels[i]))
    for k, (text, color) in enumerate(messages):  # no path to put them beside: a corner
        ax.text(
            0.02,
            0.98 - 0.07 * k,
            text,
            transform=ax.transAxes,
            ha="left",
            va="top",
            fontsize=_LABEL_FONTSIZE,
            color=color,
            zorder=5,
            bbox={"boxstyle": f"round,pad={_LABEL_PAD}", "fc": "white", "ec": color, "lw": 0.8},
        )
    handles += map_legend_handles(grid_map)
    if handles:
        ax.legend(
            handles=handles,
            loc="upper left",
            bbox_to_anchor=(1.02, 1.0),
            borderaxespad=0.0,
            fontsize=7,
            framealpha=1.0,
        )
    place_labels(ax, notes, grid_map, paths=arrays, markers=marks_all)
    return fig


def plot_paths(
    grid_map: GridMap,
    paths: Sequence[np.ndarray],
    out: str | Path,
    *,
    labels: Sequence[str | None] | None = None,
    texts: Sequence[str | None] | None = None,
    switches: Sequence[tuple[float, float] | None] | None = None,
    title: str | None = None,
    ends: Sequence[tuple[tuple[float, float], tuple[float, float]] | None] | None = None,
    separate: bool = True,
) -> Path:
    """One picture of ``grid_map`` with each path over it, saved to ``out`` in the format
    of its extension.

    ``labels`` name the paths in the legend (beside the map's layers), ``texts`` go beside
    their goals (in a corner for an empty path), ``switches`` mark TEA*'s switching points
    and ``ends`` (start, goal) marks a query's ends even when its path is empty. Paths
    sharing stretches are drawn side by side unless ``separate`` is false. The view holds
    the known part of the map and everything drawn.
    """
    fig = paths_figure(
        grid_map,
        paths,
        labels=labels,
        texts=texts,
        switches=switches,
        ends=ends,
        title=title,
        separate=separate,
    )
    return save_figure(fig, out)


def _rgb8(color: str) -> tuple[int, int, int]:
    r, g, b = to_rgb(color)
    return round(r * 255), round(g * 255), round(b * 255)
