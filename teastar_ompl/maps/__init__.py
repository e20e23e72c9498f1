"""Maps: occupancy grids in a world frame, their loaders, and Moving AI scenarios."""

from teastar_ompl.maps.grid import GridMap

__all__ = ["GridMap"]
