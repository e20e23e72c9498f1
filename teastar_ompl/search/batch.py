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
from teastar_ompl.search.astar_search import astar_begin, astar_run, fill_heuristic
from teastar_ompl.search.bitrows import packed
from teastar_ompl.search.jps_search import FOUND, jps_begin, jps_run
from teastar_ompl.search.line_of_sight import trace_centres
from teastar_ompl.search.search_grid import CTL_EXPANSIONS, CTL_STAMP, SearchGrid
from teastar_ompl.search.settings import kernel_settings
from teastar_ompl.search.teastar_search import switch_index
from teastar_ompl.values import integer

#: TEA* modes by code, as `TeastarResult.mode` names them.
MODES = ("astar", "straight", "switched")
_MONOTONIC = {"linux": 1, "darwin": 6}.get(sys.platform)  # CLOCK_MONOTONIC's number
_STAMP_WRAP = np.iinfo(np.uint32).max
_NO_TABLE = np.empty(0, dtype=np.float64)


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
def _search(use_jps, blocked, moves, bits, stride, ws, start, goal, eight, weight, hfull):
    """One whole search from ``start`` to ``goal``: (length or inf, expansions). ``bits``:
    the packed copies (JPS); ``ws``: the workspace's arrays."""
    g, stamp, ctl = ws.g, ws.stamp, ws.ctl
    _fresh_stamp(stamp, ctl)
    big = np.int64(1) << 62
    if use_jps:
        jps_begin(stride, ws, start, goal, weight)
        status = jps_run(blocked, moves, bits, stride, ws, weight, big)
    else:
        if hfull.size > 0:
            fill_heuristic(blocked, stride, goal, eight, weight, hfull)
        astar_begin(stride, ws, start, goal, eight, weight, hfull)
        status = astar_run(moves, stride, ws, eight, weight, hfull, big)
    length = g[goal] if status == FOUND else np.inf
    return length, ctl[CTL_EXPANSIONS]


@njit(cache=True, nogil=True, _nrt=False)
def solve_kernel(
    teastar,
    use_jps,
    proximity,
    blocked,
    moves,
    bits,
    stride,
    ws,
    queries,
    eight,
    weight,
    hfull,
    cells,
    out,
):
    """Solve every query (rows of start col, row, goal col, row); results into ``out``:
    (lengths, expansions, times, modes, switches).

    Plain search unless ``teastar``; TEA* writes each query's mode code (`MODES`) and its
    switching point (-1, -1 in plain-search mode). ``cells`` has room for the longest line.
    """
    lengths, expansions, times, modes, switches = out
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
        mode = 0
        if teastar and math.sqrt((c1 - c0) ** 2 + (r1 - r0) ** 2) >= proximity:
            n, clear = trace_centres(blocked, stride, c0, r0, c1, r1, cells)
            if clear:
                mode = 1
                origin = goal
            else:
                mode = 2
                origin = cells[switch_index(blocked, stride, c0, r0, cells, n)]
            straight = math.sqrt((origin % stride - 1 - c0) ** 2 + (origin // stride - 1 - r0) ** 2)
        if mode == 1:
            length, expanded = straight, 0
        else:
            length, expanded = _search(
                use_jps, blocked, moves, bits, stride, ws, origin, goal, eight, weight, hfull
            )
            length += straight
        lengths[i] = length
        expansions[i] = expanded
        modes[i] = mode
        switches[i, 0] = origin % stride - 1 if mode else -1
        switches[i, 1] = origin // stride - 1 if mode else -1
        t = _clock_ns()
        times[i] = (t - t_prev) * 1e-9
        t_prev = t


@dataclass(frozen=True)
class BatchResult:
    """What `solve_many` returns, one entry a query.

    Attributes:
        lengths: path lengths in cells (``inf`` where the goal cannot be reached).
        expansions: nodes expanded (jump points for JPS; TEA*: by its search from S only).
        times_s: each query's wall time inside the compiled loop (monotonic clock; zeros on
            a platform without clock_gettime).
        wall_s, cpu_s: wall time of the whole call, checks included, and the CPU time of
            the threads that solved it.
        mode: TEA* only, each query's mode (``"astar"``, ``"straight"``, ``"switched"``);
            empty for A* and JPS.
        switch: TEA* only, (n, 2) switching points as (col, row); (-1, -1) in ``"astar"``
            mode, the goal in ``"straight"`` mode.
    """

    lengths: np.ndarray
    expansions: np.ndarray
    times_s: np.ndarray
    wall_s: float
    cpu_s: float
    mode: np.ndarray
    switch: np.ndarray

    @property
    def found(self) -> np.ndarray:
        """Which queries reached their goal."""
        return np.isfinite(self.lengths)


def batch_settings(planner: str, settings: dict[str, Any]) -> dict[str, Any]:
    """``settings`` checked for ``planner`` (`settings.kernel_settings`), with the keys the
    compiled loop reads filled in; SettingError if bad."""
    checked = kernel_settings(planner, settings)
    search = "jps" if planner == "jps" else checked.get("search", "astar")
    return {
        "search": search,
        "connectivity": checked["connectivity"],
        "weight": checked["weight"],
        "precompute_heuristic": checked.get("precompute_heuristic", False),
        "proximity": checked.get("proximity", 0.0),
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
        planner: ``"astar"``, ``"jps"`` or ``"teastar"``.
        threads: how many threads share the queries (each with its own workspace; the
            kernels release the GIL); `default_threads` gives the cores this process may use.
            The results do not depend on it and come in input order.
        settings: as the one-query drivers take them: ``connectivity``, ``weight``,
            ``precompute_heuristic`` (A*); ``weight`` (JPS); and for TEA* ``proximity`` and
            ``search`` (``"astar"`` or ``"jps"``, its search from the switching point).

    The results equal those of `astar`, `jps_search.jps` and `teastar` one by one. The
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
    use_jps = s["search"] == "jps"
    bits = packed(grid) if use_jps else None
    teastar = planner == "teastar"
    lengths = np.empty(n, dtype=np.float64)
    expansions = np.empty(n, dtype=np.int64)
    times = np.empty(n, dtype=np.float64)
    modes = np.empty(n, dtype=np.int8)
    switches = np.empty((n, 2), dtype=np.int64)
    no_bits = np.zeros(1, dtype=np.uint64)
    fixed = (
        teastar,
        use_jps,
        float(s["proximity"]) if teastar else 0.0,
        grid.blocked,
        grid.moves,
        bits.bits if bits else (no_bits, no_bits, 0),
        grid.stride,
    )
    eight, weight = s["connectivity"] == 8, float(s["weight"])
    chunks = _Chunks(n)
    helpers_cpu: list[float] = []

    def work() -> None:
        """Solve chunk after chunk on this thread's workspace until none is left."""
        cpu = time.thread_time()
        ws = grid.workspace
        ws.next_stamp(q)  # claims the workspace; the kernel stamps each query afresh
        hfull = np.zeros(grid.blocked.size) if s["precompute_heuristic"] else _NO_TABLE
        cells = np.empty(grid.width + grid.height + 1 if teastar else 0, dtype=np.int64)
        size = _FIRST_CHUNK
        while (span := chunks.take(size)) is not None:
            i, j = span
            t = time.perf_counter()
            solve_kernel(
                *fixed,
                ws.arrays,
                q[i:j],
                eight,
                weight,
                hfull,
                cells,
                (lengths[i:j], expansions[i:j], times[i:j], modes[i:j], switches[i:j]),
            )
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
    return BatchResult(
        lengths,
        expansions,
        times,
        time.perf_counter() - t0,
        time.thread_time() - c0 + sum(helpers_cpu),
        mode,
        switches if teastar else np.empty((0, 2), dtype=np.int64),
    )
