"""Reference searches the search-kernel benchmark compares against.

* `python_astar`: a plain pure-Python A* on a `PythonGrid` with ``heapq``, the same semantics as
  the compiled kernel (8-connected, diagonal cost sqrt 2, no corner cutting, octile heuristic);
  it reproduces the Moving AI optimal lengths.
* `octile_graph`: the same move set as a scipy sparse graph, for
  ``scipy.sparse.csgraph.dijkstra``.
* `pyastar2d_length`: the octile length of a pyastar2d path, whose own semantics differ.

Cells are (col, row) with row 0 at the top, as in `teastar_ompl.search`.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numpy as np
import scipy.sparse

SQRT2 = math.sqrt(2.0)
# The kernel's tie-break weight (teastar_ompl.search.astar_search.TIE).
TIE = 1e-10

# (column step, row step): 4 orthogonal moves, then 4 diagonal ones.
MOVES: tuple[tuple[int, int], ...] = (
    (1, 0),
    (-1, 0),
    (0, 1),
    (0, -1),
    (1, 1),
    (1, -1),
    (-1, 1),
    (-1, -1),
)


@dataclass(frozen=True)
class ReferenceResult:
    """What `python_astar` returns.

    Attributes:
        found: whether the goal is reachable.
        length: path length in cells (``inf`` when not found).
        expansions: nodes expanded (closed), the goal not counted, as the kernel counts them.
        path: (col, row) cells from start to goal; empty when not found.
    """

    found: bool
    length: float
    expansions: int
    path: list[tuple[int, int]]


class PythonGrid:
    """A grid laid flat for `python_astar`, built once per map as `SearchGrid` is.

    Args:
        occupied: H x W array, true = blocked; row 0 is the top row.
    """

    def __init__(self, occupied: np.ndarray) -> None:
        occ = np.asarray(occupied, dtype=bool)
        self.height, self.width = occ.shape
        # One blocked border cell on every side: neighbour lookups need no bounds checks.
        self.stride = self.width + 2
        padded = np.ones((self.height + 2, self.stride), dtype=bool)
        padded[1:-1, 1:-1] = occ
        self.blocked: list[bool] = padded.ravel().tolist()
        # (offset, cost, and for a diagonal the offsets of the two orthogonal cells it passes
        # between, else 0)
        self.moves: list[tuple[int, float, int, int]] = [
            (
                dr * self.stride + dc,
                SQRT2 if dc and dr else 1.0,
                dc if dr else 0,
                dr * self.stride if dc else 0,
            )
            for dc, dr in MOVES
        ]

    def index(self, cell: tuple[int, int]) -> int:
        """Flat index of (col, row)."""
        return (cell[1] + 1) * self.stride + cell[0] + 1


def python_astar(
    grid: PythonGrid, start: tuple[int, int], goal: tuple[int, int]
) -> ReferenceResult:
    """A* from ``start`` to ``goal`` (cells as (col, row)) in pure Python.

    Heap entries are ``((1 - TIE) g + h, -g, cell)``, the kernel's key: among equal f the
    deeper node pops first, and the TIE term keeps ties tied through the rounding of g and h
    (with a plain ``(f, -g)`` key the tie-break rarely fires, and on open maps single
    queries expand tens of times as many nodes). So the expansion counts match the
    kernel's, and lengths stay within 1e-10 of optimal. Stale entries (a node already
    closed) are skipped on pop instead of decreasing keys. Per-cell state lives in flat
    lists (faster than dicts, at one O(cells) fill a query).
    """
    blocked, stride, moves = grid.blocked, grid.stride, grid.moves
    s, t = grid.index(start), grid.index(goal)
    if blocked[s] or blocked[t]:
        raise ValueError("start and goal must be free cells")
    tc, tr = t % stride, t // stride
    n = len(blocked)
    g = [math.inf] * n
    closed = bytearray(n)
    came_by = bytearray(n)  # index into MOVES of the move that reached the cell
    g[s] = 0.0
    heap: list[tuple[float, float, int]] = [(0.0, -0.0, s)]
    push, pop = heapq.heappush, heapq.heappop
    k = SQRT2 - 1.0
    keep = 1.0 - TIE
    expansions = 0
    while heap:
        u = pop(heap)[2]
        if closed[u]:
            continue
        if u == t:
            break
        closed[u] = 1
        expansions += 1
        gu = g[u]
        for d, (off, cost, side_a, side_b) in enumerate(moves):
            v = u + off
            if blocked[v] or closed[v]:
                continue
            if side_a and (blocked[u + side_a] or blocked[u + side_b]):
                continue  # no corner cutting
            ng = gu + cost
            if ng < g[v]:
                g[v] = ng
                came_by[v] = d
                dx = abs(v % stride - tc)
                dy = abs(v // stride - tr)
                h = dx + k * dy if dx > dy else dy + k * dx  # octile
                push(heap, (keep * ng + h, -ng, v))
    else:
        return ReferenceResult(False, math.inf, expansions, [])
    path = [goal]
    v = t
    while v != s:
        v -= moves[came_by[v]][0]
        path.append((v % stride - 1, v // stride - 1))
    path.reverse()
    return ReferenceResult(True, g[t], expansions, path)


def octile_graph(occupied: np.ndarray) -> scipy.sparse.csr_matrix:
    """The 8-connected, no-corner-cutting move graph of ``occupied`` as a directed CSR matrix.

    Node ``row * W + col`` is cell (col, row); edges join free cells with weight 1
    (orthogonal) or sqrt 2 (diagonal, only when both orthogonal cells between are free).
    """
    free = ~np.asarray(occupied, dtype=bool)
    height, width = free.shape
    ids = np.arange(height * width, dtype=np.int64).reshape(height, width)
    src: list[np.ndarray] = []
    dst: list[np.ndarray] = []
    wts: list[np.ndarray] = []
    for dc, dr in MOVES:
        # u ranges over the cells whose neighbour (col + dc, row + dr) is inside the grid.
        r0, r1 = max(0, -dr), height - max(0, dr)
        c0, c1 = max(0, -dc), width - max(0, dc)
        ok = free[r0:r1, c0:c1] & free[r0 + dr : r1 + dr, c0 + dc : c1 + dc]
        if dc and dr:
            ok &= free[r0 + dr : r1 + dr, c0:c1] & free[r0:r1, c0 + dc : c1 + dc]
        u = ids[r0:r1, c0:c1][ok]
        src.append(u)
        dst.append(u + dr * width + dc)
        wts.append(np.full(u.size, SQRT2 if dc and dr else 1.0))
    n = height * width
    return scipy.sparse.csr_matrix(
        (np.concatenate(wts), (np.concatenate(src), np.concatenate(dst))), shape=(n, n)
    )


def pyastar2d_weights(occupied: np.ndarray) -> np.ndarray:
    """pyastar2d's input: float32 weights, 1 on free cells and ``inf`` on obstacles."""
    return np.where(np.asarray(occupied, dtype=bool), np.inf, 1.0).astype(np.float32)


def pyastar2d_length(path: np.ndarray | None) -> float:
    """Octile length of a pyastar2d path ((row, col) rows), ``inf`` for None (no path).

    pyastar2d itself charges every move the weight of the cell it enters (1 here, diagonals
    included), so its own cost is a step count; this measures the path it returns in sqrt-2
    diagonals for comparison with the Moving AI optimum.
    """
    if path is None:
        return math.inf
    steps = np.abs(np.diff(np.asarray(path, dtype=np.int64), axis=0))
    diagonal = np.count_nonzero((steps[:, 0] == 1) & (steps[:, 1] == 1))
    return float(len(steps) - diagonal + SQRT2 * diagonal)


def cuts_corner(occupied: np.ndarray, path: np.ndarray) -> bool:
    """Whether a (row, col) path takes a diagonal step past a blocked orthogonal cell."""
    p = np.asarray(path, dtype=np.int64)
    a, b = p[:-1], p[1:]
    diag = (a[:, 0] != b[:, 0]) & (a[:, 1] != b[:, 1])
    a, b = a[diag], b[diag]
    return bool(np.any(occupied[a[:, 0], b[:, 1]] | occupied[b[:, 0], a[:, 1]]))
