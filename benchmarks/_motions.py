"""Random motions on a grid map, of the kinds planners ask a motion validator about, and
their exact validity (shapely: does the segment touch a blocked cell?).

A sibling module, not a package (benchmarks/ is none): a script puts its own folder on
``sys.path`` before importing it.
"""

from __future__ import annotations

import math

import numpy as np
import shapely

from teastar_ompl.maps import GridMap


def _free(grid_map: GridMap, points: np.ndarray) -> np.ndarray:
    x0, y0, _, _ = grid_map.extent
    cols = ((points[:, 0] - x0) / grid_map.resolution).astype(int)
    rows = grid_map.height - 1 - ((points[:, 1] - y0) / grid_map.resolution).astype(int)
    return ~grid_map.occupied[rows, cols]


#: Motion sets: which motions a planner asks about.
MOTION_KINDS = {
    "valid": "valid motions (the validator must walk the whole segment)",
    "free ends": "both ends on free cells (what PRM and path simplification ask)",
    "any end": "the end anywhere (what RRT-style extensions toward uniform samples ask)",
}


def random_motions(grid_map: GridMap, n: int, rng: np.random.Generator, kind: str) -> np.ndarray:
    """(n, 4) world x0, y0, x1, y1 of one of the `MOTION_KINDS`: the start on a free cell,
    the end in bounds (on a free cell for "free ends"; the whole segment clear for "valid"),
    the length uniform in [0, 20 % of the diagonal] (RRTConnect's default range)."""
    x0, y0, x1, y1 = grid_map.extent
    reach = 0.2 * math.hypot(x1 - x0, y1 - y0)
    out = np.empty((0, 4))
    while len(out) < n:
        m = 4 * n
        start = rng.uniform((x0, y0), (x1, y1), size=(m, 2))
        angle = rng.uniform(0, 2 * math.pi, m)
        length = rng.uniform(0, reach, m)
        end = start + length[:, None] * np.stack([np.cos(angle), np.sin(angle)], axis=1)
        keep = (end[:, 0] > x0) & (end[:, 0] < x1) & (end[:, 1] > y0) & (end[:, 1] < y1)
        keep &= _free(grid_map, start)
        if kind != "any end":
            keep[keep] &= _free(grid_map, end[keep])
        batch = np.concatenate([start, end], axis=1)[keep]
        if kind == "valid":
            batch = _shorten_to_clear(grid_map, batch, rng)
            batch = batch[exact_validity(grid_map, batch)]
        out = np.concatenate([out, batch])
    return out[:n]


def _shorten_to_clear(
    grid_map: GridMap, motions: np.ndarray, rng: np.random.Generator
) -> np.ndarray:
    """Each motion cut to a length uniform in [0, its distance to the first blocked cell],
    so valid motions come in all lengths (drawn whole, they would nearly all be short)."""
    tree = _blocked_tree(grid_map)
    starts = shapely.points(motions[:, :2])
    lines = shapely.linestrings(motions.reshape(-1, 2, 2))
    line_idx, box_idx = tree.query(lines, predicate="intersects")
    entry = shapely.distance(
        starts[line_idx], shapely.intersection(lines[line_idx], tree.geometries[box_idx])
    )
    length = np.hypot(*(motions[:, 2:] - motions[:, :2]).T)
    first = length.copy()
    np.minimum.at(first, line_idx, entry)
    scale = rng.uniform(0, 1, len(motions)) * np.divide(
        first, length, out=np.zeros_like(first), where=length > 0
    )
    cut = motions.copy()
    cut[:, 2:] = motions[:, :2] + scale[:, None] * (motions[:, 2:] - motions[:, :2])
    return cut


def exact_validity(grid_map: GridMap, motions: np.ndarray) -> np.ndarray:
    """Whether each segment touches no blocked cell (closed squares), by shapely."""
    tree = _blocked_tree(grid_map)
    lines = shapely.linestrings(motions.reshape(-1, 2, 2))
    hit = tree.query(lines, predicate="intersects")[0]
    valid = np.ones(len(motions), dtype=bool)
    valid[hit] = False
    return valid


def _blocked_tree(grid_map: GridMap) -> shapely.STRtree:
    cached = _TREES.get(id(grid_map))
    if cached is None:
        rows, cols = np.nonzero(grid_map.occupied)
        res, (ox, oy), h = grid_map.resolution, grid_map.origin, grid_map.height
        boxes = shapely.box(
            ox + res * cols, oy + res * (h - rows - 1), ox + res * (cols + 1), oy + res * (h - rows)
        )
        cached = _TREES[id(grid_map)] = shapely.STRtree(boxes)
    return cached


_TREES: dict[int, shapely.STRtree] = {}
