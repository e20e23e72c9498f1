"""The search kernels' settings, declared once.

The Python drivers (`AstarSearch`, `TeastarSearch`, ...), the OMPL planners, the ``teastar``
command's options and the planner-set files all take these declarations; nothing else
declares or checks a kernel setting. This module imports neither numba nor numpy, so the CLI
can build its options from it cheaply.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from teastar_ompl.errors import SettingError
from teastar_ompl.values import Setting, parse_settings

#: Default proximity threshold in cells. The paper names the check but no number; ten cells
#: (a tenth of its 100 x 100 arena) sends none of its six cases to plain A*.
DEFAULT_PROXIMITY = 10.0

CONNECTIVITY = Setting(
    "connectivity",
    8,
    "grid moves: 8 (diagonals, no corner cutting) or 4",
    int,
    choices=(8, 4),
)
WEIGHT = Setting(
    "weight",
    1.0,
    "heuristic weight; 1 = optimal, above 1 = weighted A* (faster, longer paths)",
    float,
    low=1.0,
)
PRECOMPUTE_HEURISTIC = Setting(
    "precompute_heuristic",
    False,
    "fill the heuristic of every free cell before searching (the paper's conventional A*)",
    bool,
)
PROXIMITY = Setting(
    "proximity",
    DEFAULT_PROXIMITY,
    "TEA*: plain A* below this start-goal distance, in cells",
    float,
    low=0.0,
)
SEARCH = Setting(
    "search",
    "astar",
    "TEA*: the search from the switching point, A* (the paper's) or jump point search",
    str,
    choices=("astar", "jps"),
)

SHORTEN = Setting(
    "shorten",
    False,
    "remove every turning point whose neighbours see each other (any-angle path through cell "
    "centres, never longer, still valid)",
    bool,
)
BOUND = Setting(
    "bound",
    None,
    "TEA*: return paths at most (1 + BOUND) times the grid's shortest, on every query "
    "(e.g. 0.0389, the paper's; default: none, the paper's TEA*)",
    float,
    low=0.0,
    high=10.0,
)

#: Jump point search and Theta* move in 8 directions only (the setting is there so that A*'s
#: pass).
EIGHT_ONLY = Setting("connectivity", 8, "grid moves: this search is 8-connected", int, choices=(8,))

#: Each kernel's settings, in the order ``--help`` and the docs list them.
KERNEL_SETTINGS: dict[str, tuple[Setting, ...]] = {
    "astar": (CONNECTIVITY, WEIGHT, PRECOMPUTE_HEURISTIC, SHORTEN),
    "jps": (EIGHT_ONLY, WEIGHT, SHORTEN),
    "teastar": (PROXIMITY, SEARCH, BOUND, CONNECTIVITY, WEIGHT, PRECOMPUTE_HEURISTIC, SHORTEN),
    "theta": (EIGHT_ONLY, WEIGHT, SHORTEN),
}


def _first_of_each_name(kinds: tuple[tuple[Setting, ...], ...]) -> tuple[Setting, ...]:
    first: dict[str, Setting] = {}
    for kind in kinds:
        for setting in kind:
            first.setdefault(setting.name, setting)
    return tuple(first.values())


#: Every kernel setting once, for the command line: the first declaration of a name (A*'s
#: connectivity takes 4 or 8; the 8-only kernels check theirs when they run).
ALL_SETTINGS: tuple[Setting, ...] = _first_of_each_name(tuple(KERNEL_SETTINGS.values()))
#: The kernels by name.
KERNELS = tuple(KERNEL_SETTINGS)


def kernel_settings(kernel: str, given: Mapping[str, Any]) -> dict[str, Any]:
    """``given`` checked for ``kernel`` ("astar", "teastar", ...), defaults filled in.

    Raises:
        SettingError: one line, for an unknown kernel, an unknown setting or a bad value.
    """
    declared = KERNEL_SETTINGS.get(kernel)
    if declared is None:
        raise SettingError(f"unknown planner {kernel!r}; choose from {', '.join(KERNELS)}")
    settings = parse_settings(declared, given, kernel)
    if settings.get("bound") is not None and settings["weight"] != 1.0:
        raise SettingError(f"{kernel}: bound needs weight 1 (its certificate is A*'s own)")
    if settings.get("search") == "jps":  # TEA* from S: what JPS takes
        if settings["connectivity"] != 8:
            raise SettingError(f"{kernel}: search='jps' is 8-connected only, not connectivity 4")
        if settings["precompute_heuristic"]:
            raise SettingError(f"{kernel}: precompute_heuristic applies to search='astar' only")
    return settings


__all__ = [
    "ALL_SETTINGS",
    "BOUND",
    "CONNECTIVITY",
    "DEFAULT_PROXIMITY",
    "EIGHT_ONLY",
    "KERNELS",
    "KERNEL_SETTINGS",
    "PRECOMPUTE_HEURISTIC",
    "PROXIMITY",
    "SEARCH",
    "SHORTEN",
    "WEIGHT",
    "kernel_settings",
]
