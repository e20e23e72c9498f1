"""Maps: occupancy grids in a world frame, their loaders, and Moving AI scenarios."""

from teastar_ompl.maps.grid import GridMap
from teastar_ompl.maps.loaders import load_map, rasterize_polygons
from teastar_ompl.maps.scenarios import Scenario, read_scenarios

__all__ = ["GridMap", "Scenario", "load_map", "rasterize_polygons", "read_scenarios"]
