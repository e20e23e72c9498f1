"""`GridThetaStar`: Lazy Theta* as an OMPL geometric planner, the any-angle grid peer."""

from __future__ import annotations

from typing import ClassVar

from teastar_ompl.planners.grid_planner import GridPlanner
from teastar_ompl.search import ThetaSearch


class GridThetaStar(GridPlanner):
    """Lazy Theta* over the grid of the map behind the SpaceInformation (or of the space
    discretised): paths through cell centres that turn only where they must, each segment
    clear by the pixel motion validator's rule (`teastar_ompl.search.theta_search`).

    Settings (keyword arguments and attributes): ``weight`` (1.0), ``connectivity`` (8 only),
    ``shorten`` (False), ``slice_expansions`` (20000), ``resolution`` (0 = auto).
    """

    NAME: ClassVar[str] = "GridThetaStar"
    KERNEL: ClassVar[str] = "theta"
    SEARCH: ClassVar[type] = ThetaSearch


__all__ = ["GridThetaStar"]
