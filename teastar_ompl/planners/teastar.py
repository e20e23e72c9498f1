"""`TEAstar`: the paper's time-efficient A* as an OMPL geometric planner."""

from __future__ import annotations

from typing import Any, ClassVar

from teastar_ompl.maps.grid_map import GridMap
from teastar_ompl.planners.grid_planner import GridPlanner
from teastar_ompl.search import TeastarSearch
from teastar_ompl.search.teastar_search import PHASES


class TEAstar(GridPlanner):
    """TEA*: a straight segment from the start to the switching point S, where the start-goal
    line first meets an obstacle, then A* from S to the goal (plain A* when start and goal are
    closer than ``proximity`` cells).

    Settings (keyword arguments and attributes): ``proximity`` (10 cells), ``search``
    ("astar"), ``bound`` (None: the paper's TEA*; EPS: every path at most (1 + EPS) times the
    grid's shortest, see `TeastarSearch`), and as `GridAstar`: ``connectivity`` (8),
    ``weight`` (1.0), ``precompute_heuristic`` (False), ``shorten`` (False),
    ``slice_expansions`` (20000), ``resolution`` (0 = auto). Per-run extras: the mode
    (``astar``, ``straight``, ``switched``), the straight segment's length and S in world
    units, the time of each phase, and with a bound its outcome and whether it fell back.
    """

    NAME: ClassVar[str] = "TEAstar"
    KERNEL: ClassVar[str] = "teastar"
    SEARCH: ClassVar[type] = TeastarSearch

    def _record(self, run: dict[str, Any], search: TeastarSearch, grid_map: GridMap) -> None:
        run["teastar mode VARCHAR(16)"] = search.mode
        run["teastar straight length REAL"] = search.straight_length * grid_map.resolution
        if search.switch is not None:
            run["teastar switch x REAL"], run["teastar switch y REAL"] = grid_map.cell_center(
                *search.switch
            )
        for phase, seconds in search.phase_times.items():
            run[_PHASE_COLUMNS[phase]] = seconds
        if search.bound is not None:
            run["teastar bound outcome VARCHAR(16)"] = search.bound_outcome or "none"
            run["teastar fell back INTEGER"] = int(search.fell_back)


_PHASE_COLUMNS = {phase: f"teastar {phase} time REAL" for phase in PHASES}


__all__ = [
    "TEAstar",
]
