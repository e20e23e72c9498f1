"""Many queries on one grid in compiled loops: A*, JPS or TEA* (with either from S).

`solve_many` checks every query at once with numpy, then numba loops run them in chunks of
about 50 ms, on one thread or several (each with its own workspace), so a query costs no
Python: no driver objects, no result objects, no dispatch. Each query's time is taken inside
the loop by ``clock_gettime(CLOCK_MONOTONIC)``, called from nopython code through an LLVM
declaration (`_clock_ns`): numba has no ``time`` functions in nopython mode, and a ctypes
function pointer would stop the kernel from being cached, whereas a declared C symbol is
resolved again when the cached code is loaded. One call costs about 20 ns (vDSO).

This file's kernels hold compiled copies of the A*, JPS and line kernels of other files; the
package's cache locator (`_kernel_cache`) makes an edit to any of them recompile these too.
"""

from __future__ import annotations

import math
import os
import sys
import threading
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

from teastar_ompl.errors import QueryError
from teastar_ompl.search._kernel_cache import njit
from teastar_ompl.search.astar_search import (
    NO_STOP,
    astar_begin,
    astar_run,
    astar_turns_into,
    fill_heuristic,
)
from teastar_ompl.search.bitrows import packed
from teastar_ompl.search.jps_search import BOUNDED, FOUND, jps_begin, jps_path_into, jps_run
from teastar_ompl.search.line_of_sight import trace_centres
from teastar_ompl.search.octile import grid_distance
from teastar_ompl.search.search_grid import CTL_EXPANSIONS, CTL_STAMP, SearchGrid
from teastar_ompl.search.settings import kernel_settings
from teastar_ompl.search.shortening import flat_length, shorten_flat
from teastar_ompl.search.teastar_search import switch_index
from teastar_ompl.search.theta_search import chain_into, theta_begin, theta_run
from teastar_ompl.values import integer

#: TEA* modes by code, as `TeastarResult.mode` names them.
MODES = ("astar", "straight", "switched")
#: Bounded TEA*'s outcomes by code, as `TeastarResult.bound_outcome` names them ("" = none).
OUTCOMES = ("", "certified", "searched", "replaced")
#: The searches by code.
KIND_ASTAR, KIND_JPS, KIND_THETA = 0, 1, 2
_KINDS = {"astar": KIND_ASTAR, "jps": KIND_JPS, "theta": KIND_THETA}
_MONOTONIC = {"linux": 1, "darwin": 6}.get(sys.platform)  # CLOCK_MONOTONIC's number
_STAMP_WRAP = np.iinfo(np.uint32).max
_NO_TABLE = np.empty(0, dtype=np.float64)
_NO_BITS = np.zeros(1, dtype=np.uint64)


@intrinsic
def _clock_ns(typingctx):
    """Nanoseconds of the monotonic clock (0 where the platform has no clock_gettime)."""

    def codegen(context, builder, sig, args):
        i32, i64 = ir.IntType(32), ir.IntType(64)
        if _MONOTONIC is None:
            return ir.Constant(i64, 0)
        timespec = ir.LiteralStructType([i64, i64])
        fnty = ir.FunctionType(i32, [i32, timespec.as_pointer()])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "clock_gettime")
        ts = cgutils.alloca_once(builder, timespec)
        builder.call(fn, [ir.Constant(i32, _MONOTONIC), ts])
        sec = builder.load(cgutils.gep_inbounds(builder, ts, 0, 0))
        nsec = builder.load(cgutils.gep_inbounds(builder, ts, 0, 1))
        return builder.add(builder.mul(sec, ir.Constant(i64, 1_000_000_000)), nsec)

    return types.int64(), codegen


@njit(cache=True, nogil=True, _nrt=False, inline="always")
def _fresh_stamp(stamp, ctl):
    # as Workspace.next_stamp: a new stamp makes every cell's entries stale at once
    s = ctl[CTL_STAMP] + 1
    if s >= _STAMP_WRAP:
        stamp[:] = 0
        s = 1
    ctl[:] = 0
    ctl[CTL_STAMP] = s


@njit(cache=True, nogil=True, _nrt=False)
def _search(kind, grid, ws, start, goal, weight, hfull, stop, none):
    """One whole search from ``start`` to ``goal``: (status, length or inf, expansions).
    ``grid``: (blocked, moves, packed copies for JPS, stride, eight); ``ws``: the workspace's
    arrays; ``stop``: the stop key (`astar_search.astar_run`); ``none``: an empty int64
    array."""
    blocked, moves, bits, stride, eight = grid
    g, stamp, ctl = ws.g, ws.stamp, ws.ctl
    _fresh_stamp(stamp, ctl)
    big = np.int64(1) << 62
    if kind == KIND_JPS:
        jps_begin(stride, ws, start, goal, weight)
        status = jps_run(blocked, moves, bits, stride, ws, weight, big, stop)
    elif kind == KIND_THETA:
        theta_begin(stride, ws, start, goal, weight)
        status = theta_run(blocked, moves, stride, ws, weight, big, none)
    else:
        if hfull.size > 0:
            fill_heuristic(blocked, stride, goal, eight, weight, hfull)
        astar_begin(stride, ws, start, goal, eight, weight, hfull)
        status = astar_run(moves, stride, ws, eight, weight, hfull, big, stop)
    length = g[goal] if status == FOUND else np.inf
    return status, length, ctl[CTL_EXPANSIONS]


@njit(cache=True, nogil=True, _nrt=False)
def _path_into(kind, ws, stride, start, goal, out, at):
    """The found path's vertices (flat indices) into ``out`` from ``at`` on; their count."""
    if kind == KIND_JPS:
        return jps_path_into(ws.link, stride, start, goal, out, at)
    if kind == KIND_THETA:
        return chain_into(ws.link, start, goal, out, at)
    return astar_turns_into(ws.state, stride, start, goal, out, at)


@njit(cache=True, nogil=True, _nrt=False)
def solve_kernel(fixed, ws, queries, cells, path, out):
    """Solve every query (rows of start col, row, goal col, row); results into ``out``:
    (lengths, expansions, times, modes, switches, raw lengths, shortening times, bound
    outcomes).

    ``fixed``: (teastar, kind, proximity, bound, shorten, blocked, moves, bits, stride, eight,
    weight, hfull). Plain search unless ``teastar``; TEA* writes each query's mode code
    (`MODES`) and its switching point (-1, -1 in plain-search mode), and with ``bound`` >= 0
    its outcome code (`OUTCOMES`). ``cells`` has room for the longest line, ``path`` (with
    ``shorten``) for the longest path.
    """
    teastar, kind, proximity, bound, shorten, blocked, moves, bits, stride, eight, weight, hfull = (
        fixed
    )
    lengths, expansions, times, modes, switches, raw, shorten_times, outcomes = out
    grid = (blocked, moves, bits, stride, eight)
    none = cells[:0]
    t_prev = _clock_ns()
    for i in range(queries.shape[0]):
        c0 = queries[i, 0]
        r0 = queries[i, 1]
        c1 = queries[i, 2]
        r1 = queries[i, 3]
        start = (r0 + 1) * stride + c0 + 1
        goal = (r1 + 1) * stride + c1 + 1
        origin = start
        straight = 0.0
        steps = 0  # from the source to S: Manhattan
        mode = 0
        if teastar and math.sqrt((c1 - c0) ** 2 + (r1 - r0) ** 2) >= proximity:
            n, clear = trace_centres(blocked, stride, c0, r0, c1, r1, cells)
            if clear:
                mode = 1
                origin = goal
            else:
                mode = 2
                origin = cells[switch_index(blocked, stride, c0, r0, cells, n)]
            dc = origin % stride - 1 - c0
            dr = origin // stride - 1 - r0
            straight = math.sqrt(dc * dc + dr * dr)
            steps = abs(dc) + abs(dr)
        outcome = 0
        n = 0
        status = FOUND
        # bounded TEA* (see TeastarSearch): its path is certified ahead when S is near the
        # start; else the search from S stops once its path cannot pass the certificate below
        # (the margins cover the keys' tie-break)
        lower = grid_distance(c1 - c0, r1 - r0, eight, 1.0)
        limit = (1.0 + bound) * lower
        bounded = teastar and bound >= 0.0 and mode == 2
        ahead = bounded and straight + steps <= bound * lower
        stop = (limit - straight) * (1.0 + 1e-9) if bounded and not ahead else NO_STOP
        if mode == 1:
            found, length, expanded = True, straight, 0
            if shorten:
                path[0] = start
                path[1] = goal
                n = 2
        else:
            status, length, expanded = _search(
                kind, grid, ws, origin, goal, weight, hfull, stop, none
            )
            found = status == FOUND
            length += straight
            if found and shorten:
                at = 1 if origin != start else 0
                path[0] = start
                n = at + _path_into(kind, ws, stride, origin, goal, path, at)
        if teastar and bound >= 0.0 and (found or status == BOUNDED):
            outcome = 1
            if mode == 2 and not ahead and not (found and length <= limit):
                # the fallback from the start, weighted by 1 + bound; with TEA*'s path as
                # incumbent it stops once its least key (at most (1 + bound) C*) reaches it
                incumbent = length * (1.0 + 1e-9) if found else NO_STOP
                status, found_length, more = _search(
                    kind, grid, ws, start, goal, 1.0 + bound, hfull, incumbent, none
                )
                expanded += more
                outcome = 2
                if status == FOUND and found_length < length:
                    found = True
                    length = found_length
                    outcome = 3
                    if shorten:
                        n = _path_into(kind, ws, stride, start, goal, path, 0)
        raw[i] = length
        shorten_times[i] = 0.0
        if found and shorten:
            t = _clock_ns()
            n = shorten_flat(blocked, stride, path, n, none)
            length = flat_length(path, n, stride)
            shorten_times[i] = (_clock_ns() - t) * 1e-9
        lengths[i] = length
        expansions[i] = expanded
        modes[i] = mode
        outcomes[i] = outcome
        switches[i, 0] = origin % stride - 1 if mode else -1
        switches[i, 1] = origin // stride - 1 if mode else -1
        t = _clock_ns()
        times[i] = (t - t_prev) * 1e-9
        t_prev = t


@dataclass(frozen=True)
class BatchResult:
    """What `solve_many` returns, one entry a query.

    Attributes:
        lengths: path lengths in cells (``inf`` where the goal cannot be reached), after
            shortening with ``shorten``.
        expansions: nodes expanded (jump points for JPS; TEA*: by its searches, from S and
            bounded TEA*'s fallback).
        times_s: each query's wall time inside the compiled loop (monotonic clock; zeros on
            a platform without clock_gettime).
        wall_s, cpu_s: wall time of the whole call, checks included, and the CPU time of
            the threads that solved it.
        mode: TEA* only, each query's mode (``"astar"``, ``"straight"``, ``"switched"``);
            empty for A* and JPS.
        switch: TEA* only, (n, 2) switching points as (col, row); (-1, -1) in ``"astar"``
            mode, the goal in ``"straight"`` mode.
        raw_lengths: the lengths before shortening (equal to ``lengths`` without it).
        shorten_times_s: each query's shortening time (zeros without ``shorten``), part of
            ``times_s``.
        bound_outcome: TEA* with a bound only, each query's outcome (``"certified"``,
            ``"searched"``, ``"replaced"``, as `TeastarResult.bound_outcome`; ``""`` where no
            path was found); empty otherwise.
    """

    lengths: np.ndarray
    expansions: np.ndarray
    times_s: np.ndarray
    wall_s: float
    cpu_s: float
    mode: np.ndarray
    switch: np.ndarray
    raw_lengths: np.ndarray
    shorten_times_s: np.ndarray
    bound_outcome: np.ndarray

    @property
    def fell_back(self) -> np.ndarray:
        """Bounded TEA*: which queries ran the fallback search from the start."""
        return np.isin(self.bound_outcome, ("searched", "replaced"))

    @property
    def found(self) -> np.ndarray:
        """Which queries reached their goal."""
        return np.isfinite(self.lengths)


def batch_settings(planner: str, settings: dict[str, Any]) -> dict[str, Any]:
    """``settings`` checked for ``planner`` (`settings.kernel_settings`), with the keys the
    compiled loop reads filled in; SettingError if bad."""
    checked = kernel_settings(planner, settings)
    search = checked.get("search", "astar") if planner == "teastar" else planner
    bound = checked.get("bound")
    return {
        "search": search,
        "connectivity": checked["connectivity"],
        "weight": checked["weight"],
        "precompute_heuristic": checked.get("precompute_heuristic", False),
        "proximity": checked.get("proximity", 0.0),
        "bound": -1.0 if bound is None else float(bound),
        "shorten": checked["shorten"],
    }


def check_queries(grid: SearchGrid, queries: np.ndarray) -> np.ndarray:
    """``queries`` as an (n, 4) int64 array; QueryError naming the first row whose start or
    goal is outside the grid or blocked."""
    q = np.asarray(queries)
    if q.ndim != 2 or q.shape[1] != 4 or not (q.size == 0 or np.issubdtype(q.dtype, np.integer)):
        raise QueryError(f"queries must be an (n, 4) integer array, got {q.dtype} {q.shape}")
    q = q.astype(np.int64, copy=False)
    cols, rows = q[:, 0::2], q[:, 1::2]
    inside = (cols >= 0) & (cols < grid.width) & (rows >= 0) & (rows < grid.height)
    flat = np.where(inside, (rows + 1) * grid.stride + cols + 1, 0)  # 0: a border cell
    ok = inside & (grid.blocked[flat] == 0)
    bad = np.flatnonzero(~ok.all(axis=1))
    if bad.size:
        i = int(bad[0])
        end = 0 if not ok[i, 0] else 1
        name = ("start", "goal")[end]
        cell = (int(q[i, 2 * end]), int(q[i, 2 * end + 1]))
        where = "outside the grid" if not inside[i, end] else "on an obstacle"
        raise QueryError(f"query {i}: {name} cell {cell} is {where}")
    return np.ascontiguousarray(q)


#: Wall time a chunk of queries aims at: between two chunks the calling thread handles signals
#: (Ctrl-C, SIGTERM), and idle threads take the next chunk.
_CHUNK_S = 0.05
_FIRST_CHUNK = 8


def default_threads() -> int:
    """The cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return max(1, os.cpu_count() or 1)


class _Chunks:
    """Hands out consecutive ranges of the queries, sized to take about `_CHUNK_S` each."""

    def __init__(self, n: int) -> None:
        self._n, self._next, self._lock = n, 0, threading.Lock()
        self.stop = False

    def take(self, size: int) -> tuple[int, int] | None:
        with self._lock:
            if self.stop or self._next >= self._n:
                return None
            i = self._next
            self._next = min(self._n, i + max(1, size))
            return i, self._next


def solve_many(
    grid: SearchGrid,
    queries: np.ndarray,
    planner: str = "astar",
    *,
    threads: int = 1,
    **settings: Any,
) -> BatchResult:
    """Solve every query of ``queries`` ((n, 4) ints: start col, row, goal col, row) on
    ``grid`` in compiled code.

    Args:
        planner: ``"astar"``, ``"jps"``, ``"theta"`` or ``"teastar"``.
        threads: how many threads share the queries (each with its own workspace; the
            kernels release the GIL); `default_threads` gives the cores this process may use.
            The results do not depend on it and come in input order.
        settings: as the one-query drivers take them: ``connectivity``, ``weight``,
            ``precompute_heuristic`` (A*); ``weight`` (JPS, Theta*); ``shorten`` (all); and
            for TEA* ``proximity``, ``search`` (``"astar"`` or ``"jps"``, its search from the
            switching point) and ``bound``.

    The results equal those of `astar`, `jps_search.jps`, `theta_search.theta` and `teastar`
    one by one. The
    queries run in chunks of about 50 ms, so Ctrl-C and SIGTERM stop a long batch between two
    chunks. The calling thread's workspace is taken over (a search running on it goes stale).

    Raises:
        QueryError: a start or goal outside the grid or blocked (the first such row).
        TeastarError: a bad setting.
    """
    t0, c0 = time.perf_counter(), time.thread_time()
    s = batch_settings(planner, settings)
    threads = integer(threads, "threads", low=1, high=1024)
    q = check_queries(grid, queries)
    n = q.shape[0]
    kind = _KINDS[s["search"]]
    bits = packed(grid).bits if kind == KIND_JPS else (_NO_BITS, _NO_BITS, 0)
    teastar = planner == "teastar"
    lengths = np.empty(n, dtype=np.float64)
    expansions = np.empty(n, dtype=np.int64)
    times = np.empty(n, dtype=np.float64)
    modes = np.empty(n, dtype=np.int8)
    switches = np.empty((n, 2), dtype=np.int64)
    raw = np.empty(n, dtype=np.float64)
    shorten_times = np.empty(n, dtype=np.float64)
    outcomes = np.empty(n, dtype=np.int8)
    shorten = s["shorten"]

    def fixed(hfull: np.ndarray) -> tuple[Any, ...]:
        return (
            teastar,
            kind,
            float(s["proximity"]) if teastar else 0.0,
            s["bound"] if teastar else -1.0,
            shorten,
            grid.blocked,
            grid.moves,
            bits,
            grid.stride,
            s["connectivity"] == 8,
            float(s["weight"]),
            hfull,
        )

    chunks = _Chunks(n)
    helpers_cpu: list[float] = []

    def work() -> None:
        """Solve chunk after chunk on this thread's workspace until none is left."""
        cpu = time.thread_time()
        ws = grid.workspace
        ws.next_stamp(q)  # claims the workspace; the kernel stamps each query afresh
        hfull = np.zeros(grid.blocked.size) if s["precompute_heuristic"] else _NO_TABLE
        given = fixed(hfull)
        cells = np.empty(grid.width + grid.height + 1 if teastar else 0, dtype=np.int64)
        # a path visits a cell at most once, and TEA*'s adds its start
        path = np.empty(grid.blocked.size + 1 if shorten else 0, dtype=np.int64)
        size = _FIRST_CHUNK
        while (span := chunks.take(size)) is not None:
            i, j = span
            t = time.perf_counter()
            parts = (lengths, expansions, times, modes, switches, raw, shorten_times, outcomes)
            solve_kernel(given, ws.arrays, q[i:j], cells, path, tuple(a[i:j] for a in parts))
            took = time.perf_counter() - t
            # the next chunk sized to take about _CHUNK_S at this chunk's pace (at most 4x)
            size = int(min(4 * size, max(1, size * _CHUNK_S / max(took, 1e-6))))
        if threading.current_thread() is not caller:
            helpers_cpu.append(time.thread_time() - cpu)

    failures: list[BaseException] = []

    def helper() -> None:
        try:
            work()
        except BaseException as exc:  # handed to the caller: no query may be left unsolved
            chunks.stop = True
            failures.append(exc)

    caller = threading.current_thread()
    helpers = [threading.Thread(target=helper, daemon=True) for _ in range(min(threads, n) - 1)]
    for t in helpers:
        t.start()
    try:
        work()
    finally:
        chunks.stop = True  # after Ctrl-C the helpers end with their current chunk
        for t in helpers:
            t.join()
    if failures:
        raise failures[0]
    if _MONOTONIC is None:
        times[:] = 0.0
    mode = np.array(MODES)[modes] if teastar else np.empty(0, dtype="<U8")
    bounded = teastar and s["bound"] >= 0.0
    return BatchResult(
        lengths,
        expansions,
        times,
        time.perf_counter() - t0,
        time.thread_time() - c0 + sum(helpers_cpu),
        mode,
        switches if teastar else np.empty((0, 2), dtype=np.int64),
        raw,
        shorten_times,
        np.array(OUTCOMES)[outcomes] if bounded else np.empty(0, dtype="<U9"),
    )


__all__ = [
    "KIND_ASTAR",
    "KIND_JPS",
    "KIND_THETA",
    "MODES",
    "OUTCOMES",
    "BatchResult",
    "batch_settings",
    "check_queries",
    "default_threads",
    "solve_kernel",
    "solve_many",
]
