"""The time-efficient A* (TEA*) of the paper, phase by phase.

1. Proximity check: source and goal closer than ``proximity`` cells -> plain A*.
2. Slope and pixel projection: walk the cells along the source-goal line (supercover rule).
3. Collision: the line reaches the goal (a straight path), or it strikes an obstacle; then the
   switching point S is the last cell on the line whose segment from the source is still clear.
4. Switching: A* from S to the goal. Path = straight segment source-S + the A* path.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from teastar_ompl.search._kernel_cache import njit
from teastar_ompl.search.astar_search import AstarSearch
from teastar_ompl.search.jps_search import JpsSearch
from teastar_ompl.search.line_of_sight import centres_clear, trace_centres
from teastar_ompl.search.result import SearchStatus, TeastarResult
from teastar_ompl.search.search_grid import SearchGrid
from teastar_ompl.search.settings import (
    CONNECTIVITY,
    PRECOMPUTE_HEURISTIC,
    PROXIMITY,
    SEARCH,
    WEIGHT,
    kernel_settings,
)


@njit(cache=True, nogil=True)
def switch_index(blocked, stride, c0, r0, cells, n):
    """The switching point: the last of the line's cells ``cells[:n]`` (flat indices, source
    first) whose centre the segment from the source's centre still clears.

    The cells before the obstacle are free, but the segment from the source to a cell's centre
    is not the source-goal line itself, so it is checked again, walking back from the obstacle.
    """
    for k in range(n - 1, 0, -1):
        v = cells[k]
        if centres_clear(blocked, stride, c0, r0, v % stride - 1, v // stride - 1):
            return k
    return 0


def switch_search(
    grid: SearchGrid,
    switch: tuple[int, int],
    goal: tuple[int, int],
    *,
    search: str = "astar",
    precompute_heuristic: bool = False,
    **settings: Any,
) -> AstarSearch | JpsSearch:
    """The search TEA* runs from its switching point: ``search="astar"`` (the paper's) or
    ``"jps"``; ``settings`` (connectivity, weight) as those searches take them (TEA*'s
    settings are checked together, `settings.kernel_settings`)."""
    if search == "jps":
        return JpsSearch(grid, switch, goal, **settings)
    return AstarSearch(grid, switch, goal, precompute_heuristic=precompute_heuristic, **settings)


class TeastarSearch:
    """A resumable TEA* search from ``start`` to ``goal`` (cells as (col, row)).

    Args:
        grid: the grid (its workspace serves one search at a time).
        proximity: below this start-goal distance (cells), plan with plain A*.
        search: the search from S (and for close queries): ``"astar"`` (the paper's) or
            ``"jps"`` (jump point search: 8-connected, the same optimal lengths, far faster
            on open maps).
        connectivity, weight, precompute_heuristic: settings of the A* parts (`AstarSearch`).

    The projection and collision phases run in the constructor (they are one line walk);
    `step` drives the A* part in slices, as `AstarSearch.step` does.

    Raises:
        QueryError: a start or goal outside the grid or blocked.
        SettingError: a bad setting.
    """

    def __init__(
        self,
        grid: SearchGrid,
        start: tuple[int, int],
        goal: tuple[int, int],
        *,
        proximity: float = PROXIMITY.default,
        search: str = SEARCH.default,
        connectivity: int = CONNECTIVITY.default,
        weight: float = WEIGHT.default,
        precompute_heuristic: bool = PRECOMPUTE_HEURISTIC.default,
    ) -> None:
        # The clock covers the checks too, as AstarSearch's does, so the two compare.
        t0 = time.perf_counter()
        checked = kernel_settings(
            "teastar",
            {
                "proximity": proximity,
                "search": search,
                "connectivity": connectivity,
                "weight": weight,
                "precompute_heuristic": precompute_heuristic,
            },
        )
        proximity = checked.pop("proximity")
        search = checked.pop("search")
        start, goal = (int(start[0]), int(start[1])), (int(goal[0]), int(goal[1]))
        grid.require_free("start", start)
        grid.require_free("goal", goal)
        self.grid, self.start, self.goal = grid, start, goal
        self.phase_times = {"proximity": 0.0, "projection": 0.0, "collision": 0.0, "astar": 0.0}
        self.switch: tuple[int, int] | None = None
        self.straight_length = 0.0  # from the source to S, in cells
        self.mode = "astar"
        self._astar: AstarSearch | JpsSearch | None = None  # the search (A* or JPS)
        self._turns: np.ndarray | None = None  # the path's turning points, once found
        settings = checked

        near = math.dist(start, goal) < proximity
        t1 = time.perf_counter()
        self.phase_times["proximity"] = t1 - t0
        if near:
            self._astar = switch_search(grid, start, goal, search=search, **settings)
            self.phase_times["astar"] = time.perf_counter() - t1
            return

        cells = np.empty(abs(goal[0] - start[0]) + abs(goal[1] - start[1]) + 1, dtype=np.int64)
        n, clear = trace_centres(grid.blocked, grid.stride, *start, *goal, cells)
        t2 = time.perf_counter()
        self.phase_times["projection"] = t2 - t1
        if clear:
            self.mode, self.switch = "straight", goal
            self.straight_length = math.dist(start, goal)
            return

        s = int(cells[switch_index(grid.blocked, grid.stride, *start, cells, n)])
        self.mode, self.switch = "switched", grid.cell(s)
        self.straight_length = math.dist(start, self.switch)
        t3 = time.perf_counter()
        self.phase_times["collision"] = t3 - t2
        self._astar = switch_search(grid, self.switch, goal, search=search, **settings)
        self.phase_times["astar"] = time.perf_counter() - t3

    @property
    def status(self) -> SearchStatus:
        """RUNNING while the A* part runs, then FOUND or NO_PATH."""
        return SearchStatus.FOUND if self._astar is None else self._astar.status

    @property
    def expansions(self) -> int:
        """Nodes expanded by the A* part so far."""
        return 0 if self._astar is None else self._astar.expansions

    def step(self, max_expansions: int = 1 << 62) -> SearchStatus:
        """Run up to ``max_expansions`` expansions of the A* part; returns the status."""
        if self._astar is None:
            return SearchStatus.FOUND
        t0 = time.perf_counter()
        status = self._astar.step(max_expansions)
        if status == SearchStatus.FOUND and self._turns is None:
            self._turns = self._joined(self._astar.path(turns_only=True))
        self.phase_times["astar"] += time.perf_counter() - t0
        return status

    @property
    def time_s(self) -> float:
        """The search's own time so far, seconds: the sum of its phases'."""
        return sum(self.phase_times.values())

    @property
    def length(self) -> float:
        """The found path's length in cells (``inf`` until the goal is reached)."""
        if self._astar is None:
            return self.straight_length
        return self.straight_length + self._astar.length

    def found_path(self) -> tuple[np.ndarray, float]:
        """The found path's turning points and its length in cells, as
        `AstarSearch.found_path`."""
        if self._astar is None:
            return self.path(True), self.straight_length
        turns, length = self._astar.found_path()
        return (self._turns if self._turns is not None else self._joined(turns)), (
            self.straight_length + length
        )

    def path(self, turns_only: bool = False) -> np.ndarray:
        """The found path, as `AstarSearch.path`: the straight segment's ends, then the A*
        part's cells (with ``turns_only``, its turning points, made once: do not write to
        them)."""
        if self._astar is None:
            return np.array([self.start, self.goal], dtype=np.int64)
        if turns_only and self._turns is not None:
            return self._turns
        return self._joined(self._astar.path(turns_only))

    def _joined(self, part: np.ndarray) -> np.ndarray:
        """The source, then the A* part from S (the A* part alone when S is the source)."""
        if self.mode != "switched" or self.switch == self.start:
            return part
        path = np.empty((len(part) + 1, 2), dtype=np.int64)
        path[0] = self.start
        path[1:] = part
        return path

    def result(self, turns_only: bool = False) -> TeastarResult:
        """The outcome, once `step` has returned FOUND or NO_PATH; ``turns_only`` as for
        `AstarSearch.result`."""
        status = self.status
        if status == SearchStatus.RUNNING:
            raise RuntimeError("the search has not finished; call step() until it does")
        record = {
            "mode": self.mode,
            "switch": self.switch,
            "straight_length": self.straight_length,
            "phase_times": dict(self.phase_times),
        }
        if status == SearchStatus.NO_PATH:
            path = np.empty((0, 2), dtype=np.int64)
            return TeastarResult(False, path, math.inf, self.expansions, self.time_s, **record)
        return TeastarResult(
            True, self.path(turns_only), self.length, self.expansions, self.time_s, **record
        )


def teastar(
    grid: SearchGrid, start: tuple[int, int], goal: tuple[int, int], **settings: Any
) -> TeastarResult:
    """Plan from ``start`` to ``goal`` with TEA*; ``settings`` as for `TeastarSearch`
    (proximity, connectivity, weight, precompute_heuristic)."""
    search = TeastarSearch(grid, start, goal, **settings)
    search.step()
    return search.result()
