"""Grid A*: compiled kernel and a resumable Python driver.

8-connected (diagonal cost sqrt 2, no corner cutting: a diagonal move needs both orthogonal
neighbours free) with the octile heuristic, or 4-connected with the Manhattan one. The open list
is a 4-ary heap with decrease-key over flat arrays (shallower than a binary heap: fewer cache
misses a pop). The kernel runs in slices of a bounded number of expansions and keeps its state
in the workspace, so a caller (an OMPL planner) can check its termination condition between
slices.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from typing import Any

import numpy as np

from teastar_ompl.search._kernel_cache import njit
from teastar_ompl.search.driver import Cell, KernelSearch
from teastar_ompl.search.heaps import pop, sift_up
from teastar_ompl.search.octile import DCOL, DROW, SQRT2, TIE, U, grid_distance
from teastar_ompl.search.result import SearchResult, SearchStatus
from teastar_ompl.search.search_grid import (
    CLOSED,
    CTL_EXPANSIONS,
    CTL_GOAL,
    CTL_HEAP_SIZE,
    CTL_STAMP,
    CTL_START,
    CTL_STATUS,
    SearchGrid,
)
from teastar_ompl.search.settings import (
    CONNECTIVITY,
    PRECOMPUTE_HEURISTIC,
    SHORTEN,
    WEIGHT,
    kernel_settings,
)

NO_PARENT = np.uint8(0x0F)
PARENT_MASK = 0x0F
RUNNING, FOUND, NO_PATH, BOUNDED = (int(s) for s in SearchStatus)
#: No stop key: the search runs until it finds the goal or runs dry.
NO_STOP = np.inf


@njit(cache=True, nogil=True, _nrt=False)
def fill_heuristic(blocked, stride, goal, eight, weight, hfull):
    """Write the heuristic of every free cell (the paper's conventional A* does this first)."""
    gc = goal % stride
    gr = goal // stride
    for v in range(blocked.size):
        if not blocked[v]:
            hfull[v] = grid_distance(v % stride - gc, v // stride - gr, eight, weight)


@njit(cache=True, nogil=True, _nrt=False)
def astar_begin(stride, ws, start, goal, eight, weight, hfull):
    """Seed the open list with ``start``; the workspace's stamp must be fresh. ``ws`` is the
    workspace's arrays (`Workspace.arrays`)."""
    g, stamp, state, slot, heap_node, heap_key, ctl = ws  # link: heap slots
    cur = np.uint32(ctl[CTL_STAMP])
    stamp[start] = cur
    g[start] = 0.0
    state[start] = NO_PARENT
    if hfull.size > 0:
        h = hfull[start]
    else:
        h = grid_distance(
            start % stride - goal % stride, start // stride - goal // stride, eight, weight
        )
    heap_node[0] = start
    heap_key[0] = h
    slot[start] = 0
    ctl[CTL_HEAP_SIZE] = 1
    ctl[CTL_START] = start
    ctl[CTL_GOAL] = goal
    ctl[CTL_STATUS] = RUNNING
    ctl[CTL_EXPANSIONS] = 0


@njit(cache=True, nogil=True, _nrt=False)
def astar_run(moves, stride, ws, eight, weight, hfull, max_expansions, stop_key):
    """Expand up to ``max_expansions`` nodes; returns the status (also kept in ``ctl``).

    ``moves`` holds each cell's legal moves as bits (see `SearchGrid.moves`), so the corner
    rule costs one lookup an expansion rather than up to sixteen; ``ws`` is the workspace's
    arrays (`Workspace.arrays`). The search stops BOUNDED once the least key left is at least
    ``stop_key`` (`NO_STOP`: never): with weight 1 every path it has not found then costs at
    least that much.
    """
    g, stamp, state, slot, heap_node, heap_key, ctl = ws  # link: heap slots
    if ctl[CTL_STATUS] != RUNNING:
        return ctl[CTL_STATUS]
    cur = np.uint32(ctl[CTL_STAMP])
    size = ctl[CTL_HEAP_SIZE]
    goal = ctl[CTL_GOAL]
    gc = goal % stride
    gr = goal // stride
    ndirs = 8 if eight else 4
    use_table = hfull.size > 0
    done = 0
    status = RUNNING
    while done < max_expansions:
        if size == 0:
            status = NO_PATH
            break
        if heap_key[0] >= stop_key:
            status = BOUNDED
            break
        u = pop(heap_node, heap_key, slot, size)
        size -= 1
        state[U(u)] |= CLOSED
        if u == goal:
            status = FOUND
            break
        done += 1
        uc = u % stride
        ur = u // stride
        gu = g[U(u)]
        legal = moves[U(u)]
        for d in range(ndirs):
            if not (legal >> d) & 1:
                continue
            v = u + (DROW[d] * stride + DCOL[d])
            ng = gu + (SQRT2 if d >= 4 else 1.0)
            if stamp[U(v)] != cur:  # first seen in this search: a new heap entry
                stamp[U(v)] = cur
                i = size
                size += 1
            elif ng < g[U(v)] and not (state[U(v)] & CLOSED):  # a shorter way to an open node
                i = slot[U(v)]
            else:
                continue
            g[U(v)] = ng
            state[U(v)] = d
            if use_table:
                h = hfull[U(v)]
            else:
                h = grid_distance(uc + DCOL[d] - gc, ur + DROW[d] - gr, eight, weight)
            sift_up(heap_node, heap_key, slot, i, v, (1.0 - TIE) * ng + h)
    ctl[CTL_HEAP_SIZE] = size
    ctl[CTL_EXPANSIONS] += done
    ctl[CTL_STATUS] = status
    return status


@njit(cache=True, nogil=True)
def extract_path(state, stride, start, goal, turns_only):
    """The path from ``start`` to ``goal`` as an (n, 2) array of (col, row), following the
    parent moves back from the goal: every cell, or with ``turns_only`` only the start, the
    cells where the move changes and the goal."""
    off = DROW * stride + DCOL
    n = 1
    v = goal
    after = -1  # the move out of v (none for the goal)
    while v != start:
        d = state[v] & PARENT_MASK
        if after >= 0 and (not turns_only or d != after):
            n += 1
        after = d
        v -= off[d]
    if goal != start:
        n += 1
    out = np.empty((n, 2), dtype=np.int64)
    k = n - 1
    v = goal
    after = -1
    while True:
        d = state[v] & PARENT_MASK if v != start else -1
        if after < 0 or v == start or not turns_only or d != after:
            out[k, 0] = v % stride - 1
            out[k, 1] = v // stride - 1
            k -= 1
        if v == start:
            break
        after = d
        v -= off[d]
    return out


@njit(cache=True, nogil=True, _nrt=False)
def astar_turns_into(state, stride, start, goal, out, at):
    """`extract_path`'s turning points as flat indices, written into ``out`` from index
    ``at`` on without allocating; returns their count."""
    n = 1
    v = goal
    after = -1
    while v != start:
        d = state[U(v)] & PARENT_MASK
        if after >= 0 and d != after:
            n += 1
        after = d
        v -= DROW[d] * stride + DCOL[d]
    if goal != start:
        n += 1
    k = at + n - 1
    v = goal
    after = -1
    while True:
        d = state[U(v)] & PARENT_MASK if v != start else -1
        if after < 0 or v == start or d != after:
            out[U(k)] = v
            k -= 1
        if v == start:
            break
        after = d
        v -= DROW[d] * stride + DCOL[d]
    return n


_NO_TABLE = np.empty(0, dtype=np.float64)


class AstarSearch(KernelSearch):
    """A resumable A* search from ``start`` to ``goal`` (cells as (col, row)).

    Args:
        grid: the grid; its workspace serves one search at a time (starting another makes
            this one stale).
        connectivity, weight, precompute_heuristic, shorten: see
            `teastar_ompl.search.settings` (8 or 4 moves; heuristic weight >= 1; fill the
            heuristic of every free cell first, as the paper's conventional A* does: same
            path, more time; shorten the path found, `shortening`).

    Raises:
        QueryError: a start or goal outside the grid or blocked.
        SettingError: a bad setting.

    Call `step` until it returns something other than RUNNING, then `result`.
    """

    def __init__(
        self,
        grid: SearchGrid,
        start: tuple[int, int],
        goal: tuple[int, int],
        *,
        connectivity: int = CONNECTIVITY.default,
        weight: float = WEIGHT.default,
        precompute_heuristic: bool = PRECOMPUTE_HEURISTIC.default,
        shorten: bool = SHORTEN.default,
    ) -> None:
        # The clock covers the checks too, as TEA*'s does for its A* part, so the two compare.
        t0 = time.perf_counter()
        settings = kernel_settings(
            "astar",
            {
                "connectivity": connectivity,
                "weight": weight,
                "precompute_heuristic": precompute_heuristic,
                "shorten": shorten,
            },
        )
        self._start_search(grid, start, goal, settings, t0)

    def _start_search(
        self, grid: SearchGrid, start: Cell, goal: Cell, settings: Mapping, t0: float
    ) -> None:
        self._claim(grid, start, goal, settings["shorten"])
        self.eight = settings["connectivity"] == 8
        self.weight = settings["weight"]
        self.stop_key = NO_STOP  # bounded TEA* sets its own (see astar_run)
        ws = self._ws
        self._table = _NO_TABLE
        if settings["precompute_heuristic"]:
            self._table = np.zeros(grid.blocked.size, dtype=np.float64)
            fill_heuristic(
                grid.blocked, grid.stride, self._goal, self.eight, self.weight, self._table
            )
        astar_begin(
            grid.stride, ws.arrays, self._start, self._goal, self.eight, self.weight, self._table
        )
        self.time_s = time.perf_counter() - t0

    def _run(self, max_expansions: int) -> int:
        grid = self.grid
        return astar_run(
            grid.moves,
            grid.stride,
            self._ws.arrays,
            self.eight,
            self.weight,
            self._table,
            max_expansions,
            self.stop_key,
        )

    def _path(self, turns_only: bool) -> np.ndarray:
        return extract_path(self._ws.state, self.grid.stride, self._start, self._goal, turns_only)


def astar(
    grid: SearchGrid, start: tuple[int, int], goal: tuple[int, int], **settings: Any
) -> SearchResult:
    """Plan from ``start`` to ``goal`` with A*; ``settings`` as for `AstarSearch`
    (connectivity, weight, precompute_heuristic, shorten)."""
    search = AstarSearch(grid, start, goal, **settings)
    search.step()
    return search.result()


__all__ = [
    "BOUNDED",
    "FOUND",
    "NO_PARENT",
    "NO_PATH",
    "NO_STOP",
    "PARENT_MASK",
    "RUNNING",
    "AstarSearch",
    "astar",
    "astar_begin",
    "astar_run",
    "astar_turns_into",
    "extract_path",
    "fill_heuristic",
]
