"""Maps: occupancy grids in a world frame, their files, and Moving AI scenarios.

Names load their module on first use (``teastar_ompl.maps.options`` alone stays light).
"""

from teastar_ompl._lazy import lazy_exports

_EXPORTS = {
    "GridMap": "grid_map",
    "load_map": "grid_map",
    "Scenario": "scenarios",
    "read_scenarios": "scenarios",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
