"""Search kernels on binary grids: A*, TEA* and supercover line of sight (no OMPL here).

The hot loops are compiled with numba (cached on disk, so only the first run compiles); the
Python layer validates input, keeps the workspace and shapes the results.
"""

from teastar_ompl.search.astar_search import AstarSearch, astar
from teastar_ompl.search.search_grid import SearchGrid
from teastar_ompl.search.line_of_sight import line_cells, line_clear, point_segment_clear
from teastar_ompl.search.result import SearchResult, SearchStatus, TeastarResult
from teastar_ompl.search.teastar_search import DEFAULT_PROXIMITY, TeastarSearch, teastar

__all__ = [
    "DEFAULT_PROXIMITY",
    "AstarSearch",
    "SearchGrid",
    "SearchResult",
    "SearchStatus",
    "TeastarResult",
    "TeastarSearch",
    "astar",
    "line_cells",
    "line_clear",
    "point_segment_clear",
    "teastar",
    "warm_up",
]


def warm_up() -> None:
    """Load (or compile, the first time) every kernel, so later timings hold no compilation."""
    import numpy as np

    grid = SearchGrid(np.array([[0, 0, 0], [0, 1, 0], [0, 0, 0]], dtype=bool))
    for connectivity in (4, 8):
        astar(grid, (0, 0), (2, 2), connectivity=connectivity, precompute_heuristic=True)
        teastar(grid, (0, 0), (2, 2), proximity=0.0, connectivity=connectivity)
    point_segment_clear(grid, 0.5, 0.5, 2.5, 0.5)
