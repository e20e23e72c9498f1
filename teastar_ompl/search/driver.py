"""`KernelSearch`: what the resumable searches (A*, jump point search) share.

A search owns its grid's workspace from its construction until another search starts on the
grid; it runs its kernel in slices (`step`), keeps its own clock (``time_s``: the checks, the
set-up and every slice), and gives its path once finished (`result`). A subclass starts its
kernel in ``__init__`` (after `_claim`), and implements `_run` and `_path`.
"""

from __future__ import annotations

import time

import numpy as np

from teastar_ompl.search.result import SearchResult, SearchStatus, not_found
from teastar_ompl.search.search_grid import CTL_EXPANSIONS, CTL_STATUS, SearchGrid

_STALE = "another search has started on this grid since this one"


class KernelSearch:
    """A resumable search from one cell to another on a `SearchGrid`'s workspace."""

    def _claim(self, grid: SearchGrid, start: tuple[int, int], goal: tuple[int, int]) -> None:
        """Check the query, and take the grid's workspace (earlier searches go stale)."""
        grid.require_free("start", start)
        grid.require_free("goal", goal)
        self.grid = grid
        self._start = grid.index(*start)
        self._goal = grid.index(*goal)
        self._ws = grid.workspace
        self._ws.next_stamp(self)

    def _owned(self) -> None:
        if self._ws.owner is not self:
            raise RuntimeError(_STALE)

    @property
    def status(self) -> SearchStatus:
        """RUNNING until the goal is reached (FOUND) or the open list runs dry (NO_PATH)."""
        return SearchStatus(int(self._ws.ctl[CTL_STATUS]))

    @property
    def expansions(self) -> int:
        """Nodes expanded so far (jump points, for jump point search)."""
        return int(self._ws.ctl[CTL_EXPANSIONS])

    def step(self, max_expansions: int = 1 << 62) -> SearchStatus:
        """Expand up to ``max_expansions`` nodes; returns the status."""
        self._owned()
        t0 = time.perf_counter()
        status = self._run(max_expansions)
        self.time_s += time.perf_counter() - t0
        return SearchStatus(int(status))

    def result(self, turns_only: bool = False) -> SearchResult:
        """The outcome; call once `step` has returned FOUND or NO_PATH. The path holds every
        cell the search steps through, or with ``turns_only`` its turning points only (what
        planners need); a jump point search always gives turning points."""
        status = self.status
        if status == SearchStatus.RUNNING:
            raise RuntimeError("the search has not finished; call step() until it does")
        if status == SearchStatus.NO_PATH:
            return not_found(self.expansions, self.time_s)
        self._owned()
        length = float(self._ws.g[self._goal])
        return SearchResult(True, self._path(turns_only), length, self.expansions, self.time_s)

    def _run(self, max_expansions: int) -> int:
        """Run the kernel for up to ``max_expansions`` expansions; returns its status code."""
        raise NotImplementedError

    def _path(self, turns_only: bool) -> np.ndarray:
        """The found path as (n, 2) int64 (col, row) vertices, start to goal."""
        raise NotImplementedError
