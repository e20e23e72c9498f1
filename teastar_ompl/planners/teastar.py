"""`TEAstar`: the paper's time-efficient A* as an OMPL geometric planner."""

from __future__ import annotations

from typing import ClassVar

from teastar_ompl.maps.grid import GridMap
from teastar_ompl.planners.grid_planner import COMMON_SETTINGS, GridPlanner, Setting, _real
from teastar_ompl.search import DEFAULT_PROXIMITY, SearchGrid, TeastarResult, TeastarSearch

TEASTAR_SETTINGS = (
    Setting(
        "proximity",
        DEFAULT_PROXIMITY,
        _real(0.0),
        "start-goal distance (cells) below which TEA* plans with plain A*",
    ),
    *COMMON_SETTINGS,
)


class TEAstar(GridPlanner):
    """TEA*: a straight segment from the start to the switching point S, where the start-goal
    line first meets an obstacle, then A* from S to the goal (plain A* when start and goal are
    closer than ``proximity`` cells).

    Settings (keyword arguments and attributes): ``proximity`` (10 cells), and as `GridAstar`:
    ``connectivity`` (8), ``weight`` (1.0), ``precompute_heuristic`` (False),
    ``slice_expansions`` (20000), ``resolution`` (0 = auto). Per-run extras: the mode
    (``astar``, ``straight``, ``switched``), the straight segment's length and S in world
    units, and the time of each phase.
    """

    NAME: ClassVar[str] = "TEAstar"
    SETTINGS: ClassVar[tuple[Setting, ...]] = TEASTAR_SETTINGS

    def _search(
        self, grid: SearchGrid, start: tuple[int, int], goal: tuple[int, int]
    ) -> TeastarSearch:
        return TeastarSearch(grid, start, goal, proximity=self.proximity, **self.kernel_settings())

    def _record(self, result: TeastarResult, grid_map: GridMap, slices: int) -> None:
        super()._record(result, grid_map, slices)
        run = self.last_run
        run["teastar mode VARCHAR(16)"] = result.mode
        run["teastar straight length REAL"] = repr(result.straight_length * grid_map.resolution)
        if result.switch is not None:
            sx, sy = grid_map.cell_centers([result.switch])[0]
            run["teastar switch x REAL"] = repr(float(sx))
            run["teastar switch y REAL"] = repr(float(sy))
        for phase, seconds in result.phase_times.items():
            run[f"teastar {phase} time REAL"] = repr(seconds)
