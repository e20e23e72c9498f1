"""`KernelSearch`: what the resumable searches (A*, jump point search) share.

A search owns its thread's workspace of the grid from its construction until another search
starts on the grid in that thread (threads never share a workspace); it runs its kernel in
slices (`step`), keeps its own clock (``time_s``: the checks, the set-up, every slice, and the
path's reconstruction from the parents, the last part of any A*), and gives its path once
finished (`result`). A subclass starts its kernel in ``__init__`` (after `_claim`), and
implements `_run` and `_path`.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Mapping
from typing import Any

import numpy as np

from teastar_ompl.search.result import SearchResult, SearchStatus, not_found
from teastar_ompl.search.search_grid import CTL_EXPANSIONS, CTL_STATUS, SearchGrid
from teastar_ompl.search.settings import EIGHT_ONLY, SHORTEN, WEIGHT, kernel_settings
from teastar_ompl.search.shortening import shorten

_FOUND = int(SearchStatus.FOUND)
_STATUSES = tuple(SearchStatus)  # by code, without the enum's call
_STALE = "another search has started on this grid since this one"
_FOREIGN = "a search runs in the thread that started it (each thread has its own workspace)"
_UNFINISHED = "the search has not finished; call step() until it does"
_NO_PATH = "the search found no path"


#: A cell as (col, row).
Cell = tuple[int, int]


class StartsFromSettings:
    """A search that can start from settings checked beforehand (`checked`); a subclass
    starts in `_start_search`, which its constructor calls after checking its keywords."""

    @classmethod
    def checked(cls, grid: SearchGrid, start: Cell, goal: Cell, settings: Mapping) -> Any:
        """The search, from ``settings`` that `settings.kernel_settings` has checked for this
        kernel: the constructor without the check (callers that check once, at their own
        boundary, such as the planners when a setting is set, start their searches here)."""
        search = cls.__new__(cls)
        search._start_search(grid, start, goal, settings, time.perf_counter())
        return search

    def _start_search(
        self, grid: SearchGrid, start: Cell, goal: Cell, settings: Mapping, t0: float
    ) -> None:
        """Start the search with checked ``settings``; ``t0``: when its clock started."""
        raise NotImplementedError


class KernelSearch(StartsFromSettings):
    """A resumable search from one cell to another on a `SearchGrid`'s workspace."""

    def _claim(
        self,
        grid: SearchGrid,
        start: tuple[int, int],
        goal: tuple[int, int],
        shorten: bool = False,
    ) -> None:
        """Check the query, and take the grid's workspace (earlier searches go stale);
        ``shorten``: shorten the path once found (`shortening`)."""
        grid.require_free("start", start)
        grid.require_free("goal", goal)
        self.grid = grid
        self.shorten = shorten
        #: Once found with ``shorten``: the length before shortening and the time it took.
        self.raw_length: float | None = None
        self.shorten_time_s = 0.0
        self._start = grid.index(*start)
        self._goal = grid.index(*goal)
        self._ws = grid.workspace  # the calling thread's
        self._thread = threading.get_ident()
        self._ws.next_stamp(self)
        self._turns: np.ndarray | None = None  # the turning points, once found
        self._length = math.inf  # their length, once found

    def resumable(self) -> bool:
        """Whether `step` may go on: no other search has taken the workspace since, and this
        is the thread that started it."""
        return self._ws.owner is self and threading.get_ident() == self._thread

    def _owned(self) -> None:
        if self._ws.owner is not self:
            raise RuntimeError(_STALE)
        if threading.get_ident() != self._thread:
            raise RuntimeError(_FOREIGN)

    @property
    def status(self) -> SearchStatus:
        """RUNNING until the goal is reached (FOUND) or the open list runs dry (NO_PATH)."""
        return _STATUSES[self._ws.ctl[CTL_STATUS]]

    @property
    def expansions(self) -> int:
        """Nodes expanded so far (jump points, for jump point search)."""
        return int(self._ws.ctl[CTL_EXPANSIONS])

    @property
    def length(self) -> float:
        """The found path's length in cells, shortened with ``shorten`` (``inf`` until the
        goal is reached)."""
        if self.status != SearchStatus.FOUND:
            return math.inf
        self._owned()
        return self._length

    def step(self, max_expansions: int = 1 << 62) -> SearchStatus:
        """Expand up to ``max_expansions`` nodes; returns the status."""
        self._owned()
        t0 = time.perf_counter()
        status = self._run(max_expansions)
        if status == _FOUND and self._turns is None:
            self._finish()  # compiled, while the parents are in the cache
        self.time_s += time.perf_counter() - t0
        return _STATUSES[status]

    def _finish(self) -> None:
        """Read the found path's turning points and length (shortened with ``shorten``)."""
        turns, length = self._path(True), float(self._ws.g[self._goal])
        if self.shorten:
            t0 = time.perf_counter()
            self.raw_length = length
            turns, length = shorten(self.grid.blocked, self.grid.stride, turns)
            self.shorten_time_s = time.perf_counter() - t0
        self._turns, self._length = turns, length

    def path(self, turns_only: bool = False) -> np.ndarray:
        """The found path as (n, 2) int64 (col, row) vertices from start to goal: every cell
        the search steps through, or with ``turns_only`` its turning points only (what
        planners need; a jump point search, Theta* and a shortened path always give turning
        points). The turning points are the search's own array, made once: do not write to
        it."""
        status = self.status
        if status != SearchStatus.FOUND:
            raise RuntimeError(_UNFINISHED if status == SearchStatus.RUNNING else _NO_PATH)
        self._owned()
        if (turns_only or self.shorten) and self._turns is not None:
            return self._turns
        return self._path(turns_only)

    def found_path(self) -> tuple[np.ndarray, float]:
        """The found path's turning points (as ``path(turns_only=True)``) and its length in
        cells, in one call: what a planner reads after every solve."""
        return self.path(True), self._length

    def result(self, turns_only: bool = False) -> SearchResult:
        """The outcome; call once `step` has returned FOUND or NO_PATH. ``turns_only`` as for
        `path`."""
        status = self.status
        if status == SearchStatus.RUNNING:
            raise RuntimeError(_UNFINISHED)
        if status == SearchStatus.NO_PATH:
            return not_found(self.expansions, self.time_s)
        return SearchResult(
            True,
            self.path(turns_only),
            self.length,
            self.expansions,
            self.time_s,
            raw_length=self.raw_length,
            shorten_time_s=self.shorten_time_s,
        )

    def _run(self, max_expansions: int) -> int:
        """Run the kernel for up to ``max_expansions`` expansions; returns its status code."""
        raise NotImplementedError

    def _path(self, turns_only: bool) -> np.ndarray:
        """The found path as (n, 2) int64 (col, row) vertices, start to goal."""
        raise NotImplementedError


class EightConnectedSearch(KernelSearch):
    """A `KernelSearch` whose settings are ``weight`` and ``shorten`` on 8 moves only (jump
    point search, Theta*); a subclass names its `KERNEL` and starts it in `_begin`.

    Args:
        grid: the grid; its workspace (shared with A*) serves one search at a time.
        connectivity: 8 only (accepted so that A*'s settings pass through unchanged).
        weight: heuristic weight (1 = optimal for JPS, the usual Theta*).
        shorten: shorten the path found (`shortening`).

    Raises:
        QueryError: a start or goal outside the grid or blocked.
        SettingError: a bad setting.
    """

    KERNEL = ""

    def __init__(
        self,
        grid: SearchGrid,
        start: tuple[int, int],
        goal: tuple[int, int],
        *,
        connectivity: int = EIGHT_ONLY.default,
        weight: float = WEIGHT.default,
        shorten: bool = SHORTEN.default,
    ) -> None:
        t0 = time.perf_counter()
        settings = kernel_settings(
            self.KERNEL, {"connectivity": connectivity, "weight": weight, "shorten": shorten}
        )
        self._start_search(grid, start, goal, settings, t0)

    def _start_search(
        self, grid: SearchGrid, start: Cell, goal: Cell, settings: Mapping, t0: float
    ) -> None:
        self.weight = settings["weight"]
        self.stop_key = math.inf  # bounded TEA* sets its own (A* and JPS take one)
        self._claim(grid, start, goal, settings["shorten"])
        self._begin()
        self.time_s = time.perf_counter() - t0

    def _begin(self) -> None:
        """Seed the kernel's open list (the workspace is claimed)."""
        raise NotImplementedError


__all__ = ["Cell", "EightConnectedSearch", "KernelSearch", "StartsFromSettings"]
