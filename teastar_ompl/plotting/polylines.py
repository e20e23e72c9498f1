"""Polylines for drawing: a path shifted sideways, points along it, and the side-by-side slots
that keep paths running along the same cells apart (a few points each, perpendicular to their
direction).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from teastar_ompl.maps.grid_map import GridMap
from teastar_ompl.plotting.map_layers import blocked_share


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


def ramped(points: np.ndarray, distance: np.ndarray, reach: float) -> tuple[np.ndarray, np.ndarray]:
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


def densify(points: Any, step: float, limit: int = 100_000) -> tuple[np.ndarray, np.ndarray]:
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
        pts, seg = densify(p, tolerance / 2)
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
                return blocked_share(grid_map, densify(line, tolerance / 2)[0])[0]

            if blocked(-k) < blocked(k):
                k = -k
        slots.append(k)
    return [slot * mask for slot, mask in zip(slots, moved, strict=True)]


__all__ = [
    "densify",
    "offset_polyline",
    "overlap_offsets",
    "ramped",
]
