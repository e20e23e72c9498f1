"""`GridPlanner`: what `GridAstar` and `TEAstar` share as OMPL geometric planners.

A solve reads the start and goal from the ProblemDefinition, joins each to a free cell centre
(the point's own cell, else the nearest of the 8 around it that a valid motion reaches), runs
the compiled kernel in slices of ``slice_expansions`` expansions (checking the termination
condition between slices), and adds a `PathGeometric` through the turning points in world
coordinates. On an SE2 space the headings follow the path: the robot turns on the spot at the
start, at each turning point and at the goal (start and goal keep their own yaw).

Everything that depends only on the SpaceInformation and the settings (the grid, its search
grid, the frame) is prepared in `setup`, which OMPL's Benchmark calls outside the timed solve;
a solve does only the per-query work.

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

import collections
import itertools
import math
import time
from dataclasses import dataclass
from typing import Any, ClassVar, NamedTuple

import numpy as np
import ompl.base as ob
import ompl.geometric as og
import ompl.util as ou

from teastar_ompl.errors import SettingError
from teastar_ompl.maps.grid_map import GridMap
from teastar_ompl.planners.planner_settings import (
    MAX_RUN_RECORDS,
    PLANNER_SETTINGS,
    PUBLIC_ATTRIBUTES,
    RESOLUTION,
    SLICE_EXPANSIONS,
    SettingAttribute,
)
from teastar_ompl.planners.space import (
    Plane,
    default_resolution,
    discretise,
    grid_map_of,
    space_bounds,
)
from teastar_ompl.planners.state_buffer import StateBuffer
from teastar_ompl.planning import Point, join_cell, path_points, search_grid
from teastar_ompl.search import SearchGrid, SearchStatus, warm_up
from teastar_ompl.search.polyline import frame_points_writer
from teastar_ompl.search.settings import KERNEL_SETTINGS, kernel_settings
from teastar_ompl.values import Setting, parse_settings

Status = ob.PlannerStatus
_SAMPLEABLE = ob.GOAL_SAMPLEABLE_REGION
_RUNNING = SearchStatus.RUNNING
_FOUND = SearchStatus.FOUND
# Goal samples to try before INVALID_GOAL (a GoalState has one, a region many).
_GOAL_ATTEMPTS = 100
# States `setup` allocates for the paths (a solve adds more for a longer path): allocating one
# costs about a microsecond, and the paper's and most Moving AI paths have fewer points.
_POOLED_STATES = 128


@dataclass(frozen=True)
class Prepared:
    """What a solve needs that depends only on the SpaceInformation and the settings."""

    grid_map: GridMap
    grid: SearchGrid
    plane: Plane
    exact: bool  # the map behind a make_setup space, checked by our pixel validators
    kernel_settings: dict[str, Any]  # checked together once: searches start from them as they are
    extras: dict[str, Any]  # the run extras that are the same for every solve
    checker: Any  # the validity checker the grid was read from: another one makes it stale
    # the exact start and goal cut straight to the next waypoint in sight: on an SE2 space (no
    # turn on the spot for a move shorter than a cell) and for shortened paths
    straight_joins: bool


@dataclass(frozen=True)
class PendingSearch:
    """A search a timed-out solve left, to resume when the same query comes again on the same
    prepared grid and settings."""

    prepared: Prepared
    cells: tuple[tuple[int, int], tuple[int, int]]
    search: Any


class Query(NamedTuple):
    """A solve's start and goal as (x, y, yaw) poses (yaw 0 in the plane) and the free cells
    they join."""

    start: tuple[float, float, float]
    goal: tuple[float, float, float]
    start_cell: tuple[int, int]
    goal_cell: tuple[int, int]


class GridPlanner(ob.Planner):
    """Base class of the grid planners; subclasses set `NAME`, `KERNEL` and `SEARCH`.

    Args:
        si: a SpaceInformation from `make_setup` (plans on its map), or of any bounded 2-D
            `RealVectorStateSpace` or `SE2StateSpace` (its (x, y) discretised at
            ``resolution`` with its own checker).
        **settings: see `SETTINGS`; also attributes, checked when set.

    Raises:
        TeastarError: for an unknown or bad setting, or an unsupported state space.

    After each `solve`, `last_run` holds that run's extras as OMPL Benchmark run properties
    (``"name TYPE" -> value``), also appended to `run_records`;
    `benchmark_extras.record_extras` writes them into a Benchmark's results.
    """

    NAME: ClassVar[str] = "GridPlanner"
    KERNEL: ClassVar[str] = "astar"
    #: The kernel's resumable search class, started as ``SEARCH.checked(grid, start, goal,
    #: settings)`` from the prepared, checked settings.
    SEARCH: ClassVar[type] = object
    SETTINGS: ClassVar[tuple[Setting, ...]] = (*KERNEL_SETTINGS["astar"], *PLANNER_SETTINGS)

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        cls.SETTINGS = (*KERNEL_SETTINGS[cls.KERNEL], *PLANNER_SETTINGS)
        for setting in cls.SETTINGS:
            setattr(cls, setting.name, SettingAttribute(setting))

    def __init__(self, si: ob.SpaceInformation, **settings: Any) -> None:
        super().__init__(si, self.NAME)
        values = parse_settings(self.SETTINGS, settings, self.NAME, error=SettingError)
        for name, value in values.items():
            getattr(type(self), name).store(self, value)
        space_bounds(si)  # fail now, not inside a benchmark, on a space we cannot grid
        warm_up()  # once per process: no benchmarked solve pays for loading the kernels
        self._write_points = frame_points_writer()  # the path's points into the states' rows
        self._si = si
        self._prepared: Prepared | None = None
        self._pending: PendingSearch | None = None
        self._buffer: StateBuffer | None = None  # the states of every exact path, reused
        self.last_run: dict[str, Any] = {}
        #: Each solve's extras, the latest `MAX_RUN_RECORDS` (a Benchmark's runs at most).
        self.run_records: collections.deque[dict[str, Any]] = collections.deque(
            maxlen=MAX_RUN_RECORDS
        )

    def __setattr__(self, name: str, value: Any) -> None:
        # A misspelt setting (planner.wieght = 2) would otherwise be a new attribute, silently.
        # The planner's own attributes go straight into its __dict__: a solve sets some, and
        # the generic path through the binding costs microseconds each.
        if name[0] == "_" or name in PUBLIC_ATTRIBUTES:
            self.__dict__[name] = value
        elif hasattr(type(self), name):
            super().__setattr__(name, value)  # a setting's descriptor checks the value
        else:
            settings = ", ".join(s.name for s in self.SETTINGS)
            raise SettingError(f"{self.NAME}: unknown setting {name!r}; settings are {settings}")

    # -- settings --------------------------------------------------------------------------------
    def settings(self) -> dict[str, Any]:
        """The current settings, by name."""
        return {s.name: getattr(self, s.name) for s in self.SETTINGS}

    def kernel_settings(self) -> dict[str, Any]:
        """The settings the search kernel takes."""
        return {s.name: getattr(self, s.name) for s in KERNEL_SETTINGS[self.KERNEL]}

    # -- OMPL's planner interface ----------------------------------------------------------------
    def setup(self) -> None:
        """OMPL's setup; also prepares the grid (discretising a foreign space once)."""
        try:
            super().setup()
            self._prepare()
        except Exception as exc:  # raising into C++ would abort the process
            ou.OMPL_ERROR(f"{self.NAME}: setup failed: {type(exc).__name__}: {exc}")

    def clear(self) -> None:
        """Forget the pending search (OMPL's clear), and the grid when the space's validity
        checker is no longer the one it was read from: OMPL's own planners ask the checker
        on every solve. The grid is made again here, not in the next (timed) solve."""
        super().clear()  # also re-binds the planner input states to the problem definition
        self._pending = None
        try:
            self._prepare()
        except Exception as exc:  # raising into C++ would abort the process
            ou.OMPL_ERROR(f"{self.NAME}: clear failed: {type(exc).__name__}: {exc}")

    def _prepare(self) -> None:
        """The grid and the path states made now, outside any timed solve; a grid read from
        another validity checker than the space's is made again."""
        prep = self._prepared
        if prep is not None and self._si.getStateValidityChecker() is not prep.checker:
            self._prepared = None
        self.prepared()
        self.state_buffer()

    def solve(self, ptc: ob.PlannerTerminationCondition) -> ob.PlannerStatus:
        """Plan until a path is found, the grid holds none, or ``ptc`` says stop."""
        t0 = time.perf_counter()
        self.last_run = run = {}
        try:
            status = self._solve(ptc, run)
        except KeyboardInterrupt:
            ou.OMPL_ERROR(f"{self.NAME}: interrupted")
            status = Status.ABORT
        except Exception as exc:
            ou.OMPL_ERROR(f"{self.NAME}: unexpected {type(exc).__name__}: {exc}")
            self._pending = None
            status = Status.CRASH
        run["grid solve time REAL"] = time.perf_counter() - t0
        self.run_records.append(run)
        return ob.PlannerStatus(status)

    # -- the grid --------------------------------------------------------------------------------
    def prepared(self) -> Prepared:
        """The grid and frame for the current settings (made on first use and kept)."""
        if self._prepared is None:
            t0 = time.perf_counter()
            si = self._si
            grid_map = grid_map_of(si)
            exact = grid_map is not None
            if grid_map is None:
                grid_map = discretise(si, self.resolution or default_resolution(si))
            build_time = 0.0 if exact else time.perf_counter() - t0
            settings = kernel_settings(self.KERNEL, self.kernel_settings())
            plane = Plane.of(si.getStateSpace())
            self._prepared = Prepared(
                grid_map=grid_map,
                grid=search_grid(grid_map),
                plane=plane,
                exact=exact,
                kernel_settings=settings,
                extras={
                    "grid cells INTEGER": grid_map.width * grid_map.height,
                    "grid build time REAL": build_time,
                },
                checker=si.getStateValidityChecker(),
                straight_joins=plane.se2 or bool(settings.get("shorten")),
            )
        return self._prepared

    def state_buffer(self) -> StateBuffer | None:
        """The states exact paths in the plane are built from (None on an SE2 space)."""
        if self._buffer is None and not self.prepared().plane.se2:
            self._buffer = StateBuffer(self._si, _POOLED_STATES)
        return self._buffer

    def grid_map(self) -> GridMap:
        """The grid this planner searches: the map of a `make_setup` space, or the space
        discretised at `resolution`."""
        return self.prepared().grid_map

    # -- the solve, step by step -----------------------------------------------------------------
    def _solve(
        self, ptc: ob.PlannerTerminationCondition, run: dict[str, Any]
    ) -> ob.PlannerStatus.PlannerStatusType:
        pdef = self.getProblemDefinition()
        if pdef is None:
            ou.OMPL_ERROR(f"{self.NAME}: no problem definition")
            return Status.CRASH
        prep = self.prepared()
        run.update(prep.extras)
        query = self._query(pdef, prep, ptc)
        if not isinstance(query, Query):
            return query  # the status saying what is wrong with the start or goal
        search = self._search(prep, query)
        status = self._run(search, ptc, run)
        if status is _RUNNING:  # kept: a later solve of the same query resumes it
            self._pending = PendingSearch(prep, (query.start_cell, query.goal_cell), search)
            return Status.TIMEOUT
        run["grid search time REAL"] = search.time_s
        self._record(run, search, prep.grid_map)
        if status is not _FOUND:
            ou.OMPL_INFORM(f"{self.NAME}: the grid holds no path")
            return Status.INFEASIBLE
        turns, length = search.found_path()
        run["grid path length REAL"] = length * prep.grid_map.resolution
        if search.raw_length is not None:
            run["grid raw path length REAL"] = search.raw_length * prep.grid_map.resolution
            run["grid shorten time REAL"] = search.shorten_time_s
        return self._add_path(pdef, prep, query, turns)

    def _query(
        self, pdef: ob.ProblemDefinition, prep: Prepared, ptc: ob.PlannerTerminationCondition
    ) -> Query | ob.PlannerStatus.PlannerStatusType:
        """The start and goal poses and the cells they join, or the status saying why not."""
        pis = self.getPlannerInputStates()
        pis.restart()
        start_state = pis.nextStart()  # the first valid, in-bounds start (OMPL logs the rest)
        if start_state is None:
            if pdef.getStartStateCount() == 0:
                ou.OMPL_ERROR(f"{self.NAME}: the problem has no start state")
            return Status.INVALID_START
        start = prep.plane.pose(start_state)
        goal = self._goal_pose(pdef, pis, prep, ptc)
        if not isinstance(goal, tuple):
            return goal
        # the start is joined (and reported) first, as OMPL's planners report it first
        start_cell = self._join(prep, start[:2], to_cell=True)
        if start_cell is None:
            ou.OMPL_ERROR(f"{self.NAME}: start {start[:2]} reaches no free cell centre")
            return Status.INVALID_START
        goal_cell = self._join(prep, goal[:2], to_cell=False)
        if goal_cell is None:
            ou.OMPL_ERROR(f"{self.NAME}: goal {goal[:2]} is reached from no free cell centre")
            return Status.INVALID_GOAL
        return Query(start, goal, start_cell, goal_cell)

    def _goal_pose(
        self,
        pdef: ob.ProblemDefinition,
        pis: ob.PlannerInputStates,
        prep: Prepared,
        ptc: ob.PlannerTerminationCondition,
    ) -> tuple[float, float, float] | ob.PlannerStatus.PlannerStatusType:
        """The goal's pose: a `GoalState`'s own state (read directly: OMPL's ``nextGoal``
        would sample a copy and call our Python checker on it first), else a valid sample."""
        goal = pdef.getGoal()
        if goal is None:
            ou.OMPL_ERROR(f"{self.NAME}: the problem has no goal")
            return Status.INVALID_GOAL
        if isinstance(goal, ob.GoalState):
            pose = prep.plane.pose(goal.getState())
            if not prep.exact or prep.grid_map.free_cell_at(*pose[:2]) is not None:
                return pose
        if not goal.hasType(_SAMPLEABLE):
            ou.OMPL_ERROR(f"{self.NAME}: needs a goal it can sample (a GoalState, GoalStates...)")
            return Status.UNRECOGNIZED_GOAL_TYPE
        state = self._next_goal(pis, ptc)
        return Status.INVALID_GOAL if state is None else prep.plane.pose(state)

    def _search(self, prep: Prepared, query: Query) -> Any:
        """The search a timed-out solve left for this query, if nothing has changed since (the
        prepared grid and settings, which a setting change or `clear` replaces, and no other
        search on the workspace) and this is its thread; else a new one."""
        pending, self._pending = self._pending, None
        if (
            pending is not None
            and pending.prepared is prep
            and pending.cells == (query.start_cell, query.goal_cell)
            and pending.search.resumable()
        ):
            return pending.search
        return self.SEARCH.checked(
            prep.grid, query.start_cell, query.goal_cell, prep.kernel_settings
        )

    def _run(
        self, search: Any, ptc: ob.PlannerTerminationCondition, run: dict[str, Any]
    ) -> SearchStatus:
        """Step ``search`` in slices until it ends or ``ptc`` says stop (then RUNNING)."""
        budget, slices = self.slice_expansions, 0
        while True:
            status = search.step(budget)
            slices += 1
            if status is not _RUNNING or ptc():
                break
        run["grid expansions INTEGER"] = search.expansions
        run["grid slices INTEGER"] = slices
        return status

    def _add_path(
        self, pdef: ob.ProblemDefinition, prep: Prepared, query: Query, turns: np.ndarray
    ) -> ob.PlannerStatus.PlannerStatusType:
        """Add the path start, turning points, goal (world points) as the solution."""
        (sx, sy, start_yaw), (gx, gy, goal_yaw) = query.start, query.goal
        buffer = self.state_buffer()
        if buffer is not None and prep.exact and not prep.straight_joins:
            # in the plane on our own map: the points go straight into the states' values
            buffer.reserve(len(turns) + 2)  # the start, the turning points, the goal
            n = self._write_points(turns, prep.grid_map.cell_frame, sx, sy, gx, gy, buffer.rows)
            path = og.PathGeometric(self._si, buffer.states(n))  # copies them
            pdef.addSolutionPath(path, False, 0.0, self.getName())
            return Status.EXACT_SOLUTION
        points = path_points(prep.grid_map, (sx, sy), turns, (gx, gy))
        if prep.straight_joins:
            points = self._joined_straight(prep, points)
        return self._add_solution(pdef, prep, pdef.getGoal(), points.tolist(), start_yaw, goal_yaw)

    def _joined_straight(self, prep: Prepared, points: np.ndarray) -> np.ndarray:
        """``points`` without the first (last) cell centre where the exact start (goal) sees
        the waypoint after it (before it) by the motion validator's rule."""
        si, plane = self._si, prep.plane
        a, b = si.allocState(), si.allocState()

        def clear(p: np.ndarray, q: np.ndarray) -> bool:
            plane.set(a, float(p[0]), float(p[1]))
            plane.set(b, float(q[0]), float(q[1]))
            return bool(si.checkMotion(a, b))

        kept = list(points)
        if len(kept) >= 3 and clear(kept[0], kept[2]):
            del kept[1]
        if len(kept) >= 3 and clear(kept[-3], kept[-1]):
            del kept[-2]
        return np.array(kept)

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

    def _join(self, prep: Prepared, xy: Point, to_cell: bool) -> tuple[int, int] | None:
        """The free cell whose centre a valid motion joins to point ``xy`` (from ``xy`` to the
        centre for a start, ``to_cell``; the other way for a goal)."""
        grid_map = prep.grid_map
        if prep.exact:
            # A motion inside one free cell touches that cell only: valid by our checkers,
            # so the usual case needs no motion check at all.
            cell = grid_map.free_cell_at(*xy)
            if cell is not None:
                return cell
        si, plane = self._si, prep.plane
        point, other = si.allocState(), si.allocState()
        plane.set(point, *xy)

        def clear(a: Point, centre: Point) -> bool:
            plane.set(other, *centre)
            return si.checkMotion(point, other) if to_cell else si.checkMotion(other, point)

        return join_cell(grid_map, prep.grid, xy, clear)

    def _record(self, run: dict[str, Any], search: Any, grid_map: GridMap) -> None:
        """Put a finished search's own extras into ``run`` (the solve has recorded its
        expansions, slices, time and path length); subclasses add theirs."""

    def _add_solution(
        self,
        pdef: ob.ProblemDefinition,
        prep: Prepared,
        goal: ob.Goal,
        points: list[list[float]],
        start_yaw: float,
        goal_yaw: float,
    ) -> ob.PlannerStatus.PlannerStatusType:
        """Add the path through world ``points`` on an SE2 space (headings along the path) or
        a discretised one. On a make_setup map the kernel's path and the joins are valid by
        construction; on a discretised space every segment is checked with the space's motion
        validator (a segment can cross an obstacle finer than a cell), and then the valid
        part is added as an approximate solution."""
        si, plane = self._si, prep.plane
        path = og.PathGeometric(si)
        poses = _poses(points, start_yaw, goal_yaw) if plane.se2 else [(*p, 0.0) for p in points]
        prev, cur = si.allocState(), si.allocState()
        plane.set(prev, *poses[0])
        path.append(prev)
        for pose in poses[1:]:
            plane.set(cur, *pose)
            if not prep.exact and not si.checkMotion(prev, cur):
                return self._add_approximate(pdef, goal, path, prev)
            path.append(cur)
            prev, cur = cur, prev
        pdef.addSolutionPath(path, False, 0.0, self.getName())
        return Status.EXACT_SOLUTION

    def _add_approximate(
        self, pdef: ob.ProblemDefinition, goal: ob.Goal, path: og.PathGeometric, last: Any
    ) -> ob.PlannerStatus.PlannerStatusType:
        ou.OMPL_WARN(
            f"{self.NAME}: the grid path crosses an obstacle finer than a cell "
            f"(resolution {self.grid_map().resolution:g}); returning the valid part"
        )
        gap = goal.distanceGoal(last) if hasattr(goal, "distanceGoal") else math.inf
        pdef.addSolutionPath(path, True, float(gap), self.getName())
        return Status.APPROXIMATE_SOLUTION


def _poses(points: list[list[float]], start_yaw: float, goal_yaw: float) -> list[tuple[float, ...]]:
    """SE2 poses along ``points``: at each point the robot turns on the spot to the next
    segment's heading, so every segment is driven straight ahead; the start and the goal keep
    their own yaw."""
    poses = [(*points[0], start_yaw)]
    for a, b in itertools.pairwise(points):
        heading = math.atan2(b[1] - a[1], b[0] - a[0])
        if heading != poses[-1][2]:
            poses.append((*a, heading))
        poses.append((*b, heading))
    if goal_yaw != poses[-1][2]:
        poses.append((*points[-1], goal_yaw))
    return poses


__all__ = ["PLANNER_SETTINGS", "RESOLUTION", "SLICE_EXPANSIONS", "GridPlanner", "Prepared"]
