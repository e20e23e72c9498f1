"""Search kernels on binary grids: A*, jump point search, TEA* (bounded too), Lazy Theta*,
path shortening, supercover line of sight, and whole lists of queries in compiled loops (no
OMPL here).

The hot loops are compiled with numba (cached on disk, so only the first run compiles); the
Python layer validates input, keeps the workspace and shapes the results. Settings are
declared in `teastar_ompl.search.settings`, which loads no numba: names here load their
module on first use.
"""

import functools

from teastar_ompl._lazy import lazy_exports

_EXPORTS = {
    "AstarSearch": "astar_search",
    "astar": "astar_search",
    "BatchResult": "batch",
    "solve_many": "batch",
    "JpsSearch": "jps_search",
    "jps": "jps_search",
    "line_cells": "line_of_sight",
    "line_clear": "line_of_sight",
    "point_segment_clear": "line_of_sight",
    "SearchResult": "result",
    "SearchStatus": "result",
    "TeastarResult": "result",
    "SearchGrid": "search_grid",
    "DEFAULT_PROXIMITY": "settings",
    "KERNELS": "settings",
    "TeastarSearch": "teastar_search",
    "teastar": "teastar_search",
    "ThetaSearch": "theta_search",
    "theta": "theta_search",
    "shorten": "shortening",
}
__all__ = sorted([*_EXPORTS, "warm_up"])
__getattr__, _exported = lazy_exports(__name__, _EXPORTS)


def __dir__() -> list[str]:
    return sorted([*_exported(), "warm_up"])


@functools.cache
def warm_up() -> None:
    """Load (or compile, the first time) every kernel once per process, so later timings hold
    no compilation."""
    import numpy as np

    from teastar_ompl.search.astar_search import astar
    from teastar_ompl.search.batch import solve_many
    from teastar_ompl.search.jps_search import jps
    from teastar_ompl.search.line_of_sight import point_segment_clear
    from teastar_ompl.search.search_grid import SearchGrid
    from teastar_ompl.search.teastar_search import teastar
    from teastar_ompl.search.theta_search import theta

    grid = SearchGrid(np.array([[0, 0, 0], [0, 1, 0], [0, 0, 0]], dtype=bool))
    for connectivity in (4, 8):
        astar(grid, (0, 0), (2, 2), connectivity=connectivity, precompute_heuristic=True)
        teastar(grid, (0, 0), (2, 2), proximity=0.0, connectivity=connectivity, shorten=True)
    jps(grid, (0, 0), (2, 2))
    theta(grid, (0, 0), (2, 2))
    teastar(grid, (0, 0), (2, 2), proximity=0.0, search="jps", bound=0.0)
    point_segment_clear(grid, 0.5, 0.5, 2.5, 0.5)
    query = np.array([[0, 0, 2, 2]])
    for planner, extra in (
        ("astar", {}),
        ("jps", {}),
        ("theta", {}),
        ("teastar", {}),
        ("teastar", {"search": "jps", "bound": 0.0, "shorten": True}),
    ):
        solve_many(grid, query, planner, **extra)
