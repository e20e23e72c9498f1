"""Pixel-exact validity checking for OMPL on a `GridMap`.

`PixelValidityChecker` says a state is valid when it lies inside the map and in a free cell,
exactly as `GridMap.world_to_cell` assigns points to cells. `PixelMotionValidator` checks a
whole segment at once in the compiled supercover kernel: a motion is valid only if every cell
the segment touches is free, corners included, so it never slips through a one-pixel diagonal
wall, which OMPL's sampling `DiscreteMotionValidator` does.
"""

from __future__ import annotations

import math
from time import perf_counter
from typing import Any

import numpy as np
import ompl.base as ob

from teastar_ompl.maps.grid_map import GridMap
from teastar_ompl.planning import search_grid
from teastar_ompl.search.entry_points import compiled_entry
from teastar_ompl.search.line_of_sight import segment_clear


class CheckClock:
    """When a planning run's first state validity check and its last motion check happened
    (``time.perf_counter`` seconds; negative before any). A benchmark reads the span of each
    run of OMPL's planners from it: the planner's own work, without the time OMPL's runner
    spends around the solve (`watch_checks`). Only motion checks read the clock each time
    (they cost a microsecond or more; state checks a few tenths).

    OMPL's Benchmark (run from Python, it solves in the calling thread) measures a solved
    run's path after the solve, and the first thing it asks of our checker then is the path's
    clearance: that call stops the clock, so the path's own checks are not stamped.
    """

    __slots__ = ("first", "last", "running")

    def __init__(self) -> None:
        self.first = self.last = -1.0
        self.running = True

    def reset(self) -> None:
        """Forget the last run's checks and stamp again."""
        self.first = self.last = -1.0
        self.running = True

    def span(self) -> float | None:
        """Seconds from the first to the last check since `reset`; None without checks."""
        return self.last - self.first if self.first >= 0.0 else None


def watch_checks(si: ob.SpaceInformation, clock: CheckClock | None) -> None:
    """Have the pixel validators of ``si`` (from `make_setup`) stamp ``clock`` (None stops
    it): the first state check of a run, and every motion check (a clock read each)."""
    for validator in (si.getStateValidityChecker(), si.getMotionValidator()):
        if isinstance(validator, PixelValidityChecker | PixelMotionValidator):
            validator.watch(clock)


def _frame_of(si: ob.SpaceInformation, grid_map: GridMap) -> tuple[Any, ...]:
    """What the checkers read a state's cell with, in one tuple (an attribute lookup costs
    about as much as the rest of a check): whether states are SE2 poses, the map's rotation
    (None without one), the origin and the map's size in world units."""
    se2 = isinstance(si.getStateSpace(), ob.SE2StateSpace)
    yaw = grid_map.yaw
    rotation = (math.cos(yaw), math.sin(yaw)) if yaw else None
    w, h = grid_map.size
    return se2, rotation, grid_map.origin[0], grid_map.origin[1], w, h


class PixelValidityChecker(ob.StateValidityChecker):
    """Valid = on the map (edges included) and in a free cell, by the state's (x, y).

    Args:
        si: the SpaceInformation of a 2-D RealVectorStateSpace or an SE2StateSpace in the
            map's world frame.
        grid_map: the map.

    ``clearance`` is the distance to the nearest obstacle in world units, approximated from
    the map's distance transform (see `clearance`), so OMPL's Benchmark fills its clearance
    columns.
    """

    def __init__(self, si: ob.SpaceInformation, grid_map: GridMap) -> None:
        super().__init__(si)
        self.grid_map = grid_map
        x0, y0, x1, y1 = grid_map.extent
        se2, rotation, ox, oy, w, h = _frame_of(si, grid_map)
        # isValid runs millions of times from C++: one tuple holds what it needs, and the
        # cells are a bytes object (indexing bytes is several times faster than numpy), its
        # rows bottom-up so that the row index is the count of cells up from the origin.
        # On a rotated map, points are first turned into the map frame, whose extent is
        # (0, 0, w, h).
        if rotation is not None:
            x0, y0, x1, y1 = 0.0, 0.0, w, h
        self._frame = (
            x0,
            y0,
            x1,
            y1,
            grid_map.resolution,
            grid_map.width,
            grid_map.height,
            grid_map.occupied[::-1].tobytes(),
            se2,
            rotation,
            ox,
            oy,
            None,  # the CheckClock to stamp, see watch_checks
        )
        self._distance: np.ndarray | None = None  # the distance field, made on first use

    def watch(self, clock: CheckClock | None) -> None:
        """Stamp ``clock`` on every check from now on (None: stop)."""
        self._frame = (*self._frame[:-1], clock)

    def cell_of(self, x: float, y: float) -> tuple[int, int] | None:
        """The (col, row) holding world point (x, y), or None outside the map (or NaN);
        the same cell as `GridMap.world_to_cell`."""
        if not self.grid_map.contains_point(x, y):
            return None
        return self.grid_map.world_to_cell(x, y)

    def isValid(self, state: ob.State) -> bool:
        """Whether ``state``'s (x, y) is on the map and in a free cell."""
        x0, y0, x1, y1, res, w, h, blocked, se2, rotation, ox, oy, clock = self._frame
        if clock is not None and clock.first < 0.0 and clock.running:
            clock.first = clock.last = perf_counter()  # a run starts by checking its start
        if se2:
            x = state.getX()
            y = state.getY()
        else:
            x = state[0]
            y = state[1]
        if rotation is not None:
            c, s = rotation
            dx = x - ox
            dy = y - oy
            x = c * dx + s * dy
            y = c * dy - s * dx
        if not (x0 <= x <= x1 and y0 <= y <= y1):
            return False
        # int() is floor here (never negative). The top and right edges belong to the last
        # cell, as in GridMap.world_to_cell.
        col = int((x - x0) / res)
        up = int((y - y0) / res)
        if col >= w:
            col = w - 1
        if up >= h:
            up = h - 1
        return not blocked[up * w + col]

    def clearance(self, state: ob.State) -> float:
        """Approximate distance (world units) from ``state`` to the nearest invalid state.

        The distance transform gives the distance between the centres of the state's cell and
        of the nearest obstacle cell; half a cell less is the distance to that cell's edge.
        The map's border also bounds the clearance (beyond it states are invalid). 0 for an
        invalid state.
        """
        se2, clock = self._frame[8], self._frame[-1]
        if clock is not None:  # the solve is over: what follows checks its path
            clock.running = False
        x, y = (state.getX(), state.getY()) if se2 else (state[0], state[1])
        cell = self.cell_of(x, y)
        if cell is None or self.grid_map.occupied[cell[1], cell[0]]:
            return 0.0
        if self._distance is None:
            self._distance = self.grid_map.distance_field()
        res = self.grid_map.resolution
        to_obstacle = float(self._distance[cell[1], cell[0]]) - 0.5 * res
        mx, my = self.grid_map.to_map_frame(x, y)
        w, h = self.grid_map.size
        to_border = min(mx, w - mx, my, h - my)
        return max(0.0, min(to_obstacle, to_border))


class PixelMotionValidator(ob.MotionValidator):
    """A segment is valid when every cell it touches is free (the conservative supercover
    rule, checked in one compiled call), and both ends lie on the map. On an SE2 space the
    segment is the motion's (x, y) path, a straight line (OMPL interpolates x and y linearly).

    Args:
        si: the SpaceInformation of a 2-D RealVectorStateSpace or an SE2StateSpace in the
            map's world frame.
        grid_map: the map.

    Only the two-argument ``checkMotion`` can be overridden from Python in the OMPL 2.0.1
    bindings; planners calling the three-argument form (last valid state) reach OMPL's base.
    """

    def __init__(self, si: ob.SpaceInformation, grid_map: GridMap) -> None:
        super().__init__(si)
        self.grid_map = grid_map
        grid = search_grid(grid_map)
        # Loaded now, not inside the first (timed) planning run, and always called with these
        # argument types (uint8 array, three ints, four floats).
        kernel = compiled_entry(
            segment_clear, grid.blocked, grid.stride, grid.width, grid.height, 0.0, 0.0, 0.0, 0.0
        )
        se2, rotation, ox, oy, _, _ = _frame_of(si, grid_map)
        # checkMotion reads everything from one tuple: an attribute lookup costs about as much
        # as a short segment's walk.
        self._call = (
            kernel,
            grid.blocked,
            grid.stride,
            grid.width,
            grid.height,
            ox,
            oy,
            grid_map.resolution,
            float(grid.height),
            se2,
            rotation,
            None,  # the CheckClock to stamp, see watch_checks
        )

    def watch(self, clock: CheckClock | None) -> None:
        """Stamp ``clock`` on every check from now on (None: stop)."""
        self._call = (*self._call[:-1], clock)

    def to_cells(self, x: float, y: float) -> tuple[float, float]:
        """World (x, y) in cell units of the kernel: x along columns, y down the rows."""
        mx, my = self.grid_map.to_map_frame(x, y)
        res, top = self._call[7], self._call[8]
        return mx / res, top - my / res

    def checkMotion(self, s1: ob.State, s2: ob.State) -> bool:
        """Whether the straight segment from ``s1`` to ``s2`` touches only free cells."""
        kernel, blocked, stride, w, h, ox, oy, res, top, se2, rotation, clock = self._call
        if clock is not None and clock.running:
            t = perf_counter()
            if clock.first < 0.0:
                clock.first = t
            clock.last = t
        if se2:
            x1, y1, x2, y2 = s1.getX(), s1.getY(), s2.getX(), s2.getY()
        else:
            x1, y1, x2, y2 = s1[0], s1[1], s2[0], s2[1]
        if rotation is not None:
            return self.segment_clear(x1, y1, x2, y2)
        # Divide (not multiply by 1 / res): the same rounding as GridMap.world_to_cell, so
        # the walk starts in the state checker's cell. (One exception: a point exactly on a
        # horizontal cell edge is in the cell above for the checker and below for the walk;
        # under the supercover rule such a point touches both.)
        return kernel(
            blocked,
            stride,
            w,
            h,
            (x1 - ox) / res,
            top - (y1 - oy) / res,
            (x2 - ox) / res,
            top - (y2 - oy) / res,
        )

    def segment_clear(self, x0: float, y0: float, x1: float, y1: float) -> bool:
        """The same check for world coordinates, without OMPL states."""
        kernel, blocked, stride, w, h, *_ = self._call
        a = self.to_cells(float(x0), float(y0))
        b = self.to_cells(float(x1), float(y1))
        return bool(kernel(blocked, stride, w, h, *a, *b))


__all__ = [
    "CheckClock",
    "PixelMotionValidator",
    "PixelValidityChecker",
    "watch_checks",
]
