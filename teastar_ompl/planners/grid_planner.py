"""`GridPlanner`: what `GridAstar` and `TEAstar` share as OMPL geometric planners.

A solve reads the start and goal from the ProblemDefinition, connects each to a free cell
centre with the SpaceInformation's motion validator, runs the compiled kernel in slices of
``slice_expansions`` expansions (checking the termination condition between slices), and adds
a `PathGeometric` through the turning points in world coordinates.

Status codes: EXACT_SOLUTION; TIMEOUT (the search can resume: a later `solve` with the same
query continues it); INVALID_START / INVALID_GOAL (blocked, out of bounds, or joined to no free
cell centre); UNRECOGNIZED_GOAL_TYPE (a goal that cannot be sampled); INFEASIBLE (the grid holds
no path: exact on a map from `make_setup`, at the planner's resolution on a discretised space);
CRASH (an unexpected exception, logged; nothing escapes to OMPL's C++, which would abort).

Notes on the OMPL 2.0.1 bindings: ``ProblemDefinition.getStartState`` hands Python ownership of
the state (it is freed twice later), so start states come from ``getPlannerInputStates()``;
a Python planner must not define ``getPlannerData`` (C++ calling it aborts).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
import ompl.base as ob
import ompl.geometric as og
import ompl.util as ou

from teastar_ompl.errors import TeastarError
from teastar_ompl.maps.grid import GridMap
from teastar_ompl.planners.space import default_resolution, discretise, grid_map_of, space_bounds
from teastar_ompl.planning import search_grid
from teastar_ompl.search import SearchGrid, SearchResult, SearchStatus, warm_up

Status = ob.PlannerStatus
# Goal samples to try before INVALID_GOAL (a GoalState has one, a region many).
_GOAL_ATTEMPTS = 100
# Candidate cells for joining a point to the grid: its own cell, then the 8 around it.
_AROUND = [(0, 0)] + [(dc, dr) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if dc or dr]


@dataclass(frozen=True)
class Setting:
    """A planner setting: its name, default, a parser that normalises a value or raises
    ValueError with the reason, and a one-line description."""

    name: str
    default: Any
    parse: Callable[[Any], Any]
    doc: str


def _real(low: float, inclusive: bool = True) -> Callable[[Any], float]:
    def parse(value: Any) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float, np.number)):
            raise ValueError(f"expected a number, got {value!r}")
        value = float(value)
        if not math.isfinite(value) or value < low or (not inclusive and value == low):
            raise ValueError(f"expected a finite number {'>=' if inclusive else '>'} {low:g}")
        return value

    return parse


def _integer(choices: tuple[int, ...] | None = None, low: int = 1) -> Callable[[Any], int]:
    def parse(value: Any) -> int:
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
            raise ValueError(f"expected an integer, got {value!r}")
        value = int(value)
        if choices is not None and value not in choices:
            raise ValueError(f"expected one of {', '.join(map(str, choices))}")
        if value < low:
            raise ValueError(f"expected an integer >= {low}")
        return value

    return parse


def _boolean(value: Any) -> bool:
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, str) and value.lower() in ("true", "false", "1", "0"):
        return value.lower() in ("true", "1")
    if isinstance(value, int) and value in (0, 1):
        return bool(value)
    raise ValueError(f"expected true or false, got {value!r}")


COMMON_SETTINGS = (
    Setting("connectivity", 8, _integer((4, 8)), "8 (diagonal moves, no corner cutting) or 4"),
    Setting("weight", 1.0, _real(1.0), "heuristic weight; 1 = optimal, above 1 = weighted A*"),
    Setting(
        "precompute_heuristic",
        False,
        _boolean,
        "fill the heuristic of every free cell before searching (the paper's conventional A*)",
    ),
    Setting(
        "slice_expansions",
        20000,
        _integer(),
        "expansions between two checks of the termination condition",
    ),
    Setting(
        "resolution",
        0.0,
        _real(0.0),
        "cell size for a space make_setup did not build; 0 = the space's validity checking "
        "resolution (1 % of its diagonal by default); ignored on a make_setup map",
    ),
)


_warmed: list[bool] = []


def warm_kernels() -> None:
    """Load the compiled kernels once per process (half a second the first time), so no
    benchmarked solve pays for it."""
    if not _warmed:
        warm_up()
        _warmed.append(True)


class _Query:
    """A start or goal point joined to its grid cell."""

    __slots__ = ("cell", "xy")

    def __init__(self, xy: tuple[float, float], cell: tuple[int, int]) -> None:
        self.xy = xy
        self.cell = cell


class GridPlanner(ob.Planner):
    """Base class of the grid planners; subclasses set `NAME`, `SETTINGS` and `_search`.

    Args:
        si: a SpaceInformation from `make_setup` (plans on its map), or of any bounded 2-D
            `RealVectorStateSpace` (discretised at ``resolution`` with its own checker).
        **settings: see `SETTINGS`; also attributes, checked when set.

    Raises:
        TeastarError: for an unknown or bad setting, or an unsupported state space.

    After each `solve`, `last_run` holds that run's extras as OMPL Benchmark run properties
    (``"name TYPE" -> value``), also appended to `run_records`; `experiment.record_extras`
    writes them into a Benchmark's results.
    """

    NAME: ClassVar[str] = "GridPlanner"
    SETTINGS: ClassVar[tuple[Setting, ...]] = COMMON_SETTINGS

    def __init__(self, si: ob.SpaceInformation, **settings: Any) -> None:
        super().__init__(si, self.NAME)
        object.__setattr__(self, "_by_name", {s.name: s for s in self.SETTINGS})
        for s in self.SETTINGS:
            setattr(self, s.name, settings.pop(s.name, s.default))
        if settings:
            unknown = ", ".join(sorted(settings))
            raise TeastarError(
                f"{self.NAME}: unknown setting {unknown}; settings are "
                f"{', '.join(s.name for s in self.SETTINGS)}"
            )
        space_bounds(si)  # fail now, not inside a benchmark, on a space we cannot grid
        warm_kernels()
        self._si = si
        self._grid_map: GridMap | None = grid_map_of(si)
        self._exact_map = self._grid_map is not None
        self._grid_time = 0.0
        self._pending: tuple[tuple[Any, ...], Any, object] | None = None
        self.last_run: dict[str, str] = {}
        self.run_records: list[dict[str, str]] = []

    def __setattr__(self, name: str, value: Any) -> None:
        setting = self.__dict__.get("_by_name", {}).get(name)
        if setting is not None:
            try:
                value = setting.parse(value)
            except ValueError as exc:
                raise TeastarError(f"{self.NAME}: bad setting {name}={value!r}: {exc}") from None
            if name == "resolution" and not self.__dict__.get("_exact_map", True):
                self.__dict__["_grid_map"] = None  # rebuilt at the new resolution on next use
        super().__setattr__(name, value)

    # -- settings --------------------------------------------------------------------------------
    def settings(self) -> dict[str, Any]:
        """The current settings, by name."""
        return {s.name: getattr(self, s.name) for s in self.SETTINGS}

    def kernel_settings(self) -> dict[str, Any]:
        """The settings the search kernel takes."""
        return {
            "connectivity": self.connectivity,
            "weight": self.weight,
            "precompute_heuristic": self.precompute_heuristic,
        }

    # -- OMPL's planner interface ----------------------------------------------------------------
    def setup(self) -> None:
        """OMPL's setup; also builds the grid of a discretised space (once)."""
        try:
            super().setup()
            self.grid_map()
        except Exception as exc:  # raising into C++ would abort the process
            ou.OMPL_ERROR(f"{self.NAME}: setup failed: {type(exc).__name__}: {exc}")

    def clear(self) -> None:
        """Forget the pending search (OMPL's clear); the grid stays, it depends on si only."""
        super().clear()  # also re-binds the planner input states to the problem definition
        self._pending = None

    def solve(self, ptc: ob.PlannerTerminationCondition) -> ob.PlannerStatus:
        """Plan until a path is found, the grid holds none, or ``ptc`` says stop."""
        t0 = time.perf_counter()
        self.last_run = {}
        try:
            status = self._solve(ptc)
        except KeyboardInterrupt:
            ou.OMPL_ERROR(f"{self.NAME}: interrupted")
            status = Status.ABORT
        except Exception as exc:
            ou.OMPL_ERROR(f"{self.NAME}: unexpected {type(exc).__name__}: {exc}")
            self._pending = None
            status = Status.CRASH
        self.last_run["grid solve time REAL"] = repr(time.perf_counter() - t0)
        self.run_records.append(dict(self.last_run))
        return ob.PlannerStatus(status)

    # -- the grid --------------------------------------------------------------------------------
    def grid_map(self) -> GridMap:
        """The grid this planner searches: the map of a `make_setup` space, or the space
        discretised at `resolution` (built on first use and kept)."""
        if self._grid_map is None:
            t0 = time.perf_counter()
            res = self.resolution or default_resolution(self._si)
            self._grid_map = discretise(self._si, res)
            self._grid_time = time.perf_counter() - t0
        return self._grid_map

    # -- the solve, step by step -----------------------------------------------------------------
    def _solve(self, ptc: ob.PlannerTerminationCondition) -> ob.PlannerStatus.PlannerStatusType:
        pdef = self.getProblemDefinition()
        if pdef is None:
            ou.OMPL_ERROR(f"{self.NAME}: no problem definition")
            return Status.CRASH
        grid_map = self.grid_map()
        grid = search_grid(grid_map)
        si = self._si
        self.last_run["grid cells INTEGER"] = str(grid_map.width * grid_map.height)
        self.last_run["grid build time REAL"] = repr(self._grid_time)

        pis = self.getPlannerInputStates()
        pis.restart()
        if pdef.getStartStateCount() == 0:
            ou.OMPL_ERROR(f"{self.NAME}: the problem has no start state")
            return Status.INVALID_START
        start_state = pis.nextStart()  # the first valid, in-bounds start (OMPL logs the rest)
        if start_state is None:
            return Status.INVALID_START
        start_xy = (float(start_state[0]), float(start_state[1]))

        goal = pdef.getGoal()
        if goal is None:
            ou.OMPL_ERROR(f"{self.NAME}: the problem has no goal")
            return Status.INVALID_GOAL
        if not goal.hasType(ob.GOAL_SAMPLEABLE_REGION):
            ou.OMPL_ERROR(f"{self.NAME}: needs a goal it can sample (a GoalState, GoalStates...)")
            return Status.UNRECOGNIZED_GOAL_TYPE
        goal_state = self._next_goal(pis, ptc)
        if goal_state is None:
            return Status.INVALID_GOAL
        goal_xy = (float(goal_state[0]), float(goal_state[1]))

        start = self._join(grid, grid_map, start_xy, to_cell=True)
        if start is None:
            ou.OMPL_ERROR(f"{self.NAME}: start {start_xy} reaches no free cell centre")
            return Status.INVALID_START
        goal_q = self._join(grid, grid_map, goal_xy, to_cell=False)
        if goal_q is None:
            ou.OMPL_ERROR(f"{self.NAME}: goal {goal_xy} is reached from no free cell centre")
            return Status.INVALID_GOAL

        search = self._resume_or_start(grid, start.cell, goal_q.cell)
        slices = 0
        while True:
            status = search.step(self.slice_expansions)
            slices += 1
            if status != SearchStatus.RUNNING:
                break
            if ptc():
                self.last_run["grid expansions INTEGER"] = str(search.expansions)
                self.last_run["grid slices INTEGER"] = str(slices)
                return Status.TIMEOUT
        self._pending = None
        result = search.result()
        self._record(result, grid_map, slices)
        if not result.found:
            ou.OMPL_INFORM(f"{self.NAME}: the grid holds no path")
            return Status.INFEASIBLE

        waypoints = [start.xy, *map(tuple, grid_map.cell_centers(result.waypoints)), goal_q.xy]
        return self._add_solution(pdef, si, goal, waypoints)

    @staticmethod
    def _next_goal(pis: ob.PlannerInputStates, ptc: ob.PlannerTerminationCondition) -> Any:
        """A valid goal state, or None. ``nextGoal(ptc)`` would wait for the whole budget on
        an invalid GoalState (it could sample again); the no-argument form samples once, so
        ask a bounded number of times (a region's samples may be invalid)."""
        for _ in range(_GOAL_ATTEMPTS):
            state = pis.nextGoal()
            if state is not None or ptc():
                return state
        return None

    def _join(
        self, grid: SearchGrid, grid_map: GridMap, xy: tuple[float, float], to_cell: bool
    ) -> _Query | None:
        """The free cell whose centre a valid motion joins to point ``xy`` (from ``xy`` to the
        centre for a start, ``to_cell``; the other way for a goal): the point's own cell, else
        the nearest of the 8 around it."""
        col, row = grid_map.world_to_cell(*xy)
        candidates = []
        for dc, dr in _AROUND:
            c, r = col + dc, row + dr
            if grid.is_free(c, r):
                centre = grid_map.cell_center(c, r)
                candidates.append((dc != 0 or dr != 0, math.dist(centre, xy), (c, r), centre))
        candidates.sort()
        si = self._si
        point, other = si.allocState(), si.allocState()
        point[0], point[1] = xy
        for _, _, cell, centre in candidates:
            other[0], other[1] = centre
            ok = si.checkMotion(point, other) if to_cell else si.checkMotion(other, point)
            if ok:
                return _Query(xy, cell)
        return None

    def _resume_or_start(
        self, grid: SearchGrid, start: tuple[int, int], goal: tuple[int, int]
    ) -> Any:
        """The search a timed-out solve left for the same query, if no other search has taken
        the grid's workspace since; else a new one."""
        key = (id(grid), start, goal, tuple(sorted(self.settings().items())))
        if self._pending is not None:
            pkey, search, owner = self._pending
            if pkey == key and grid.workspace.owner is owner:
                return search
        search = self._search(grid, start, goal)
        self._pending = (key, search, grid.workspace.owner)
        return search

    def _search(self, grid: SearchGrid, start: tuple[int, int], goal: tuple[int, int]) -> Any:
        """A resumable kernel search (`AstarSearch` or `TeastarSearch`)."""
        raise NotImplementedError

    def _record(self, result: SearchResult, grid_map: GridMap, slices: int) -> None:
        """Put the finished search's extras into `last_run` (subclasses add their own)."""
        self.last_run["grid expansions INTEGER"] = str(result.expansions)
        self.last_run["grid slices INTEGER"] = str(slices)
        self.last_run["grid search time REAL"] = repr(result.time_s)
        if result.found:
            self.last_run["grid path length REAL"] = repr(result.length * grid_map.resolution)

    def _add_solution(
        self,
        pdef: ob.ProblemDefinition,
        si: ob.SpaceInformation,
        goal: ob.Goal,
        waypoints: list[tuple[float, float]],
    ) -> ob.PlannerStatus.PlannerStatusType:
        """Add the path through ``waypoints`` (repeats dropped). Every segment is checked with
        the space's motion validator; on a discretised space a segment can cross an obstacle
        finer than a cell, and then the valid part is added as an approximate solution."""
        points = [waypoints[0]]
        for p in waypoints[1:]:
            if p != points[-1]:
                points.append(p)
        path = og.PathGeometric(si)
        prev, cur = si.allocState(), si.allocState()
        prev[0], prev[1] = points[0]
        path.append(prev)  # append copies the state
        exact = True
        for p in points[1:]:
            cur[0], cur[1] = p
            if not si.checkMotion(prev, cur):
                exact = False
                break
            path.append(cur)
            prev, cur = cur, prev
        if exact:
            pdef.addSolutionPath(path, False, 0.0, self.getName())
            return Status.EXACT_SOLUTION
        ou.OMPL_WARN(
            f"{self.NAME}: the grid path crosses an obstacle finer than a cell "
            f"(resolution {self.grid_map().resolution:g}); returning the valid part"
        )
        gap = goal.distanceGoal(prev) if hasattr(goal, "distanceGoal") else math.inf
        pdef.addSolutionPath(path, True, float(gap), self.getName())
        return Status.APPROXIMATE_SOLUTION
