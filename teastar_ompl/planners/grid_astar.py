"""`GridAstar`: plain grid A* as an OMPL geometric planner (the paper's baseline)."""

from __future__ import annotations

from dataclasses import replace
from typing import ClassVar

from teastar_ompl.planners.grid_planner import COMMON_SETTINGS, GridPlanner, Setting
from teastar_ompl.search import AstarSearch, SearchGrid

# The paper's conventional A* computes the heuristic of every cell before it searches.
GRID_ASTAR_SETTINGS = tuple(
    replace(s, default=True) if s.name == "precompute_heuristic" else s for s in COMMON_SETTINGS
)


class GridAstar(GridPlanner):
    """A* over the grid of the map behind the SpaceInformation (or of the space discretised).

    Settings (keyword arguments and attributes): ``connectivity`` (8), ``weight`` (1.0),
    ``precompute_heuristic`` (True: the paper's conventional A* fills the heuristic of every
    free cell first; False is the same search without that up-front cost),
    ``slice_expansions`` (20000), ``resolution`` (0 = auto, for spaces `make_setup` did not
    build). With weight 1 the path is optimal on the 8-connected grid without corner cutting,
    so its length is the Moving AI optimal length.
    """

    NAME: ClassVar[str] = "GridAstar"
    SETTINGS: ClassVar[tuple[Setting, ...]] = GRID_ASTAR_SETTINGS

    def _search(
        self, grid: SearchGrid, start: tuple[int, int], goal: tuple[int, int]
    ) -> AstarSearch:
        return AstarSearch(grid, start, goal, **self.kernel_settings())
