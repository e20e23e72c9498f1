"""Derived maps: coarser cells, obstacles inflated for a disc robot, and distance fields."""

from __future__ import annotations

import math
from numbers import Real

import cv2
import numpy as np

from teastar_ompl.errors import MapError
from teastar_ompl.maps.grid import GridMap


def coarsen(grid: GridMap, cell_size: float) -> GridMap:
    """A map with cells ``cell_size`` world units wide, each covering k x k cells of ``grid``
    (``cell_size = k * grid.resolution``, k a whole number to within 1e-9 relative).

    A coarse cell is blocked if any cell it covers is blocked. The lower-left origin stays
    fixed, so when the height or width is not a multiple of k the last coarse row at the top
    and column at the right reach past the map; the part beyond the map counts as free, and
    the coarse map's extent grows by less than one coarse cell.
    """
    if not (_is_number(cell_size) and cell_size > 0):
        raise MapError(f"cell size must be a positive number, got {cell_size!r}")
    ratio = cell_size / grid.resolution
    k = round(ratio)
    if k < 1 or abs(ratio - k) > 1e-9 * ratio:
        raise MapError(
            f"cell size {cell_size} is not a whole multiple of the resolution {grid.resolution}"
        )
    rows, cols = -(-grid.height // k), -(-grid.width // k)
    padded = np.zeros((rows * k, cols * k), dtype=bool)
    # Bottom-aligned: the map's last row is the padded array's last row.
    padded[rows * k - grid.height :, : grid.width] = grid.occupied
    blocked = padded.reshape(rows, k, cols, k).any(axis=(1, 3))
    return GridMap(blocked, grid.resolution * k, grid.origin, grid.name)


def inflate(grid: GridMap, radius: float) -> GridMap:
    """A map whose obstacles grow by ``radius`` world units: a cell is blocked when its
    centre lies within ``radius`` (inclusive) of the centre of an obstacle cell.

    Radii that are a whole number of cells, or the distance to any cell (such as
    ``sqrt(2) * resolution``), are matched to within 1e-9 relative, so float rounding does
    not decide whether a ring of cells is in or out.
    """
    if not (_is_number(radius) and radius >= 0):
        raise MapError(f"inflation radius must be a non-negative number, got {radius!r}")
    reach = (radius / grid.resolution) ** 2 * (1 + 1e-9)
    blocked = grid.occupied | (_squared_cell_distance(grid.occupied) <= reach)
    return GridMap(blocked, grid.resolution, grid.origin, grid.name)


def distance_field(grid: GridMap) -> np.ndarray:
    """H x W float64: the world distance from each cell centre to the nearest obstacle cell
    centre; 0 on obstacles, ``+inf`` everywhere when the map has no obstacles. The map's
    border is not an obstacle."""
    return np.sqrt(_squared_cell_distance(grid.occupied)) * grid.resolution


def _is_number(value: object) -> bool:
    return isinstance(value, Real) and not isinstance(value, bool) and math.isfinite(value)


def _squared_cell_distance(occupied: np.ndarray) -> np.ndarray:
    """Squared Euclidean distance, in cells, from each cell to the nearest occupied cell.

    OpenCV's exact (``DIST_MASK_PRECISE``) transform returns float32 distances; the true
    squared distances are whole numbers, so rounding the squares recovers them exactly for
    any distance below about 2000 cells (and to float32 precision beyond).
    """
    if not occupied.any():
        return np.full(occupied.shape, np.inf)
    free = (~occupied).astype(np.uint8)
    dist = cv2.distanceTransform(free, cv2.DIST_L2, cv2.DIST_MASK_PRECISE).astype(np.float64)
    return np.rint(dist * dist)
