"""What a search returns: the path, its length, the work done, and TEA*'s phase record."""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

import numpy as np

from teastar_ompl.search._kernel_cache import njit


class SearchStatus(enum.IntEnum):
    """Where a resumable search stands after a slice of work."""

    RUNNING = 0
    FOUND = 1
    NO_PATH = 2


@njit(cache=True, nogil=True)
def _turning_points(path):
    n = path.shape[0]
    keep = np.zeros(n, dtype=np.bool_)
    keep[0] = keep[n - 1] = True
    count = 2
    pu = 0
    pv = 0
    for i in range(1, n):
        du = path[i, 0] - path[i - 1, 0]
        dv = path[i, 1] - path[i - 1, 1]
        # the step's direction, reduced so collinear steps of any length compare equal
        a, b = abs(du), abs(dv)
        while b:
            a, b = b, a % b
        if a > 1:
            du //= a
            dv //= a
        if i > 1 and (du != pu or dv != pv) and not keep[i - 1]:
            keep[i - 1] = True
            count += 1
        pu, pv = du, dv
    out = np.empty((count, 2), dtype=np.int64)
    k = 0
    for i in range(n):
        if keep[i]:
            out[k, 0] = path[i, 0]
            out[k, 1] = path[i, 1]
            k += 1
    return out


def turning_points(path: np.ndarray) -> np.ndarray:
    """The vertices of a polyline where it changes direction (first and last kept), as an
    (m, 2) int64 array. Compiled: the OMPL planners call it in every solve."""
    path = np.ascontiguousarray(path, dtype=np.int64).reshape(-1, 2)
    if len(path) <= 2:
        return path.copy()
    return _turning_points(path)


def polyline_length(path: np.ndarray) -> float:
    """Euclidean length of a polyline of (col, row) vertices, in cells."""
    if len(path) < 2:
        return 0.0
    return float(np.hypot(*np.diff(path.astype(np.float64), axis=0).T).sum())


@dataclass(frozen=True)
class SearchResult:
    """The outcome of a grid search.

    Attributes:
        found: whether a path joins start and goal.
        path: (n, 2) int array of (col, row) vertices from start to goal, consecutive vertices
            joined by straight clear segments (adjacent cells for A*); empty when not found.
        length: the path's length in cells (``inf`` when not found).
        expansions: nodes expanded by the A* search (TEA*: by its A* part only).
        time_s: wall time of the search itself, in seconds.
    """

    found: bool
    path: np.ndarray
    length: float
    expansions: int
    time_s: float

    @property
    def waypoints(self) -> np.ndarray:
        """The path's turning points: start, each vertex where it turns, goal."""
        return turning_points(self.path)


@dataclass(frozen=True)
class TeastarResult(SearchResult):
    """A TEA* outcome, with the record of its phases.

    Attributes:
        mode: ``"astar"`` (proximity check sent the query to plain A*), ``"straight"`` (the
            source-goal line is clear), or ``"switched"`` (straight segment to S, then A*).
        switch: the switching point S as (col, row), or None in ``"astar"`` mode; the goal in
            ``"straight"`` mode.
        straight_length: length of the straight segment from the start to S, in cells.
        phase_times: seconds spent in each phase: ``proximity`` (with the input checks),
            ``projection``, ``collision``, ``astar``.
    """

    mode: str = "astar"
    switch: tuple[int, int] | None = None
    straight_length: float = 0.0
    phase_times: dict[str, float] = field(default_factory=dict)


def not_found(expansions: int, time_s: float) -> SearchResult:
    """A result for a goal the search cannot reach."""
    return SearchResult(False, np.empty((0, 2), dtype=np.int64), math.inf, expansions, time_s)
