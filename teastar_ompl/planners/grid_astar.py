"""`GridAstar`: plain grid A* as an OMPL geometric planner (the paper's baseline)."""

from __future__ import annotations

from typing import ClassVar

from teastar_ompl.planners.grid_planner import GridPlanner
from teastar_ompl.search import AstarSearch


class GridAstar(GridPlanner):
    """A* over the grid of the map behind the SpaceInformation (or of the space discretised).

    Settings (keyword arguments and attributes): ``connectivity`` (8), ``weight`` (1.0),
    ``precompute_heuristic`` (False; True is the paper's conventional A*, which fills the
    heuristic of every free cell before it searches: the same path, more time),
    ``slice_expansions`` (20000), ``resolution`` (0 = auto, for spaces `make_setup` did not
    build). With weight 1 the path is optimal on the 8-connected grid without corner cutting,
    so its length is the Moving AI optimal length.
    """

    NAME: ClassVar[str] = "GridAstar"
    KERNEL: ClassVar[str] = "astar"
    SEARCH: ClassVar[type] = AstarSearch


__all__ = [
    "GridAstar",
]
