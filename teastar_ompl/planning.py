"""Planning on a `GridMap` in world coordinates with the search kernels (no OMPL).

Start and goal snap to the cells that hold them; the path runs through cell centres, so its
length is the grid path's length times the map's resolution.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from teastar_ompl.errors import QueryError
from teastar_ompl.maps.grid import GridMap
from teastar_ompl.search import SearchGrid, SearchResult, TeastarResult, astar, teastar

PLANNERS = ("astar", "teastar")


def query_cell(grid_map: GridMap, xy: tuple[float, float], name: str = "start") -> tuple[int, int]:
    """The free cell holding world point ``xy``; QueryError when it is off the map or blocked."""
    x, y = (float(v) for v in xy)
    if not (math.isfinite(x) and math.isfinite(y)) or not grid_map.contains_point(x, y):
        x0, y0, x1, y1 = grid_map.extent
        raise QueryError(
            f"{name} ({x:g}, {y:g}) is outside the map "
            f"(x in [{x0:g}, {x1:g}], y in [{y0:g}, {y1:g}])"
        )
    cell = grid_map.world_to_cell(x, y)
    if not grid_map.is_free(*cell):
        raise QueryError(
            f"{name} ({x:g}, {y:g}) is on an obstacle (cell col {cell[0]}, row {cell[1]})"
        )
    return cell


def search_grid(grid_map: GridMap) -> SearchGrid:
    """The map's `SearchGrid`, built once per map and kept with it."""
    cached = getattr(grid_map, "_search_grid", None)
    if cached is None:
        cached = SearchGrid(grid_map.occupied)
        object.__setattr__(grid_map, "_search_grid", cached)
    return cached


def run_search(
    grid: SearchGrid, planner: str, start: tuple[int, int], goal: tuple[int, int], **settings: Any
) -> SearchResult:
    """Run ``planner`` ("astar" or "teastar") between two cells."""
    if planner == "astar":
        return astar(grid, start, goal, **settings)
    if planner == "teastar":
        return teastar(grid, start, goal, **settings)
    raise QueryError(f"unknown planner {planner!r}; choose from {', '.join(PLANNERS)}")


@dataclass(frozen=True)
class MapPlan:
    """A plan on a map.

    Attributes:
        planner: "astar" or "teastar".
        result: the kernel's result (cells; lengths in cells).
        path: (n, 2) world coordinates of the path's turning points (cell centres).
        length: the path's length in world units.
        time_s: the search's own time (no loading, no compiling).
        switch: TEA*'s switching point S in world coordinates, if any.
    """

    planner: str
    result: SearchResult
    path: np.ndarray
    length: float
    time_s: float
    switch: tuple[float, float] | None

    @property
    def solved(self) -> bool:
        """Whether a path was found."""
        return self.result.found


def plan(
    grid_map: GridMap,
    start_xy: tuple[float, float],
    goal_xy: tuple[float, float],
    planner: str = "teastar",
    **settings: Any,
) -> MapPlan:
    """Plan from ``start_xy`` to ``goal_xy`` (world units) on ``grid_map``.

    ``settings`` go to the kernel (connectivity, weight, precompute_heuristic; TEA*: proximity,
    in cells). Raises QueryError for a start or goal off the map or on an obstacle.
    """
    start = query_cell(grid_map, start_xy, "start")
    goal = query_cell(grid_map, goal_xy, "goal")
    grid = search_grid(grid_map)
    t0 = time.perf_counter()
    result = run_search(grid, planner, start, goal, **settings)
    elapsed = time.perf_counter() - t0
    switch = None
    if isinstance(result, TeastarResult) and result.switch is not None:
        sx, sy = grid_map.cell_centers([result.switch])[0]
        switch = (float(sx), float(sy))
    return MapPlan(
        planner=planner,
        result=result,
        path=grid_map.cell_centers(result.waypoints),
        length=result.length * grid_map.resolution,
        time_s=elapsed,
        switch=switch,
    )
