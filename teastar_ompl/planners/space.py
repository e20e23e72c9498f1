"""OMPL problem setup on a `GridMap`, and the grid behind any 2-D SpaceInformation.

`make_setup` builds a `SimpleSetup` whose state space is the map's world frame; the map stays
reachable from the SpaceInformation through the `PixelValidityChecker` installed on it (the
checker is a Python object the SpaceInformation keeps alive), so no side table is needed.
For any other bounded 2-D `RealVectorStateSpace`, `discretise` samples the SpaceInformation's
own validity checker at cell centres.
"""

from __future__ import annotations

import math

import numpy as np
import ompl.base as ob
import ompl.geometric as og

from teastar_ompl.errors import QueryError, TeastarError
from teastar_ompl.maps.grid import GridMap
from teastar_ompl.planners.validity import PixelMotionValidator, PixelValidityChecker

#: Motion validators `make_setup` can install.
MOTION_VALIDATORS = ("pixel", "discrete")


def make_setup(
    grid_map: GridMap,
    *,
    motion_validator: str = "pixel",
    check_resolution: float | None = None,
) -> og.SimpleSetup:
    """A `SimpleSetup` for planning on ``grid_map`` in its world frame.

    The state space is a `RealVectorStateSpace(2)` bounded by the map's extent, with the
    `PixelValidityChecker` installed, and the `PixelMotionValidator` (``motion_validator=
    "pixel"``) or OMPL's sampling `DiscreteMotionValidator` (``"discrete"``, for comparisons).

    Args:
        grid_map: the map.
        motion_validator: ``"pixel"`` or ``"discrete"``.
        check_resolution: for ``"discrete"``, the world distance between the states it checks
            along a motion; None keeps OMPL's default (1 % of the map's diagonal).
    """
    if motion_validator not in MOTION_VALIDATORS:
        raise TeastarError(
            f"unknown motion validator {motion_validator!r}; "
            f"choose from {', '.join(MOTION_VALIDATORS)}"
        )
    space = ob.RealVectorStateSpace(2)
    x0, y0, x1, y1 = grid_map.extent
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0, x0)
    bounds.setLow(1, y0)
    bounds.setHigh(0, x1)
    bounds.setHigh(1, y1)
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)
    si = ss.getSpaceInformation()
    si.setStateValidityChecker(PixelValidityChecker(si, grid_map))
    if motion_validator == "pixel":
        si.setMotionValidator(PixelMotionValidator(si, grid_map))
    elif check_resolution is not None:
        if not (math.isfinite(check_resolution) and check_resolution > 0):
            raise TeastarError(
                f"check resolution must be a positive number, not {check_resolution}"
            )
        fraction = min(1.0, check_resolution / math.hypot(x1 - x0, y1 - y0))
        si.setStateValidityCheckingResolution(fraction)
    return ss


def set_query(
    ss: og.SimpleSetup, start_xy: tuple[float, float], goal_xy: tuple[float, float]
) -> None:
    """Set the start and goal of ``ss`` from world coordinates (a `GoalState` goal).

    The points are not checked here: a start or goal off the map or on an obstacle is the
    planner's INVALID_START or INVALID_GOAL, as OMPL reports it.
    """
    points = []
    for name, xy in (("start", start_xy), ("goal", goal_xy)):
        try:
            x, y = (float(v) for v in xy)
        except (TypeError, ValueError):
            raise QueryError(f"{name} must be two numbers (x, y), got {xy!r}") from None
        points.append((x, y))
    si = ss.getSpaceInformation()
    start, goal = si.allocState(), si.allocState()
    (start[0], start[1]), (goal[0], goal[1]) = points
    ss.setStartAndGoalStates(start, goal)  # copies both states


def grid_map_of(si: ob.SpaceInformation) -> GridMap | None:
    """The map behind ``si`` when `make_setup` built it, else None."""
    checker = si.getStateValidityChecker()
    return checker.grid_map if isinstance(checker, PixelValidityChecker) else None


def space_bounds(si: ob.SpaceInformation) -> tuple[float, float, float, float]:
    """``(xmin, ymin, xmax, ymax)`` of a bounded 2-D `RealVectorStateSpace`.

    Raises:
        TeastarError: for any other state space.
    """
    space = si.getStateSpace()
    if not isinstance(space, ob.RealVectorStateSpace) or space.getDimension() != 2:
        raise TeastarError(
            f"grid planners need a 2-D RealVectorStateSpace, not {type(space).__name__} "
            f"{space.getName()!r}"
        )
    bounds = space.getBounds()
    (x0, y0), (x1, y1) = bounds.low, bounds.high
    if not all(math.isfinite(v) for v in (x0, y0, x1, y1)) or not (x1 > x0 and y1 > y0):
        raise TeastarError(
            f"grid planners need finite bounds, got low {bounds.low} high {bounds.high}"
        )
    return x0, y0, x1, y1


def default_resolution(si: ob.SpaceInformation) -> float:
    """The cell size for discretising ``si``: the length of the longest motion segment its
    validity checking resolution leaves unchecked (OMPL's default: 1 % of the diagonal)."""
    x0, y0, x1, y1 = space_bounds(si)
    return si.getStateValidityCheckingResolution() * math.hypot(x1 - x0, y1 - y0)


def discretise(si: ob.SpaceInformation, resolution: float) -> GridMap:
    """A grid over the bounds of ``si`` with cells ``resolution`` wide; a cell is blocked when
    the state at its centre is out of bounds or invalid by ``si``'s own validity checker.

    The grid's lower-left corner is the bounds' low corner; when the extent is not a whole
    number of cells, the last row and column reach past the bounds (their centres may be out
    of bounds, and then blocked).
    """
    if not (math.isfinite(resolution) and resolution > 0):
        raise TeastarError(f"resolution must be a positive number, got {resolution}")
    x0, y0, x1, y1 = space_bounds(si)
    width = max(1, math.ceil((x1 - x0) / resolution - 1e-9))
    height = max(1, math.ceil((y1 - y0) / resolution - 1e-9))
    state = si.allocState()
    occupied = np.ones((height, width), dtype=bool)
    for row in range(height):
        state[1] = y0 + resolution * (height - row - 0.5)
        for col in range(width):
            state[0] = x0 + resolution * (col + 0.5)
            occupied[row, col] = not (si.satisfiesBounds(state) and si.isValid(state))
    return GridMap(occupied, resolution, (x0, y0), name="discretised")
