"""`GridJPS`: jump point search as an OMPL geometric planner."""

from __future__ import annotations

from typing import ClassVar

from teastar_ompl.planners.grid_planner import GridPlanner
from teastar_ompl.search import JpsSearch


class GridJPS(GridPlanner):
    """Jump point search over the grid of the map behind the SpaceInformation (or of the
    space discretised): the same optimal 8-connected paths as `GridAstar` (no corner cutting),
    found by expanding jump points only, often tens of times faster on open maps.

    Settings (keyword arguments and attributes): ``weight`` (1.0), ``connectivity`` (8 only),
    ``slice_expansions`` (20000 jump points between two checks of the termination condition),
    ``resolution`` (0 = auto, for spaces `make_setup` did not build).
    """

    NAME: ClassVar[str] = "GridJPS"
    KERNEL: ClassVar[str] = "jps"
    SEARCH: ClassVar[type] = JpsSearch


__all__ = [
    "GridJPS",
]
