"""`GridMap`: a binary occupancy grid placed in a world frame (x right, y up, as ROS map_server)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from teastar_ompl.errors import MapError


@dataclass(frozen=True, eq=False)
class GridMap:
    """A binary occupancy grid in a world frame.

    Attributes:
        occupied: H x W bool array, True = obstacle; row 0 is the image's top row.
        resolution: world units per cell.
        origin: world (x, y) of the map's lower-left corner.
        name: a label for reports (usually the file's stem).

    The centre of cell (column c, row r) is at ``origin + resolution * (c + 0.5, H - r - 0.5)``.
    """

    occupied: np.ndarray
    resolution: float = 1.0
    origin: tuple[float, float] = (0.0, 0.0)
    name: str = ""
    _distance: list[np.ndarray] = field(default_factory=list, repr=False, compare=False)

    def __post_init__(self) -> None:
        occ = np.asarray(self.occupied)
        if occ.ndim != 2 or occ.shape[0] == 0 or occ.shape[1] == 0:
            raise MapError(f"a grid map needs a non-empty 2-D array, got shape {occ.shape}")
        if not (math.isfinite(self.resolution) and self.resolution > 0):
            raise MapError(f"resolution must be a positive number, got {self.resolution}")
        # A private copy: the caller's array stays writable and cannot change the map later.
        occ = np.array(occ, dtype=bool, order="C")
        occ.setflags(write=False)
        object.__setattr__(self, "occupied", occ)
        object.__setattr__(self, "resolution", float(self.resolution))
        object.__setattr__(self, "origin", (float(self.origin[0]), float(self.origin[1])))

    # -- construction -------------------------------------------------------------------------
    @classmethod
    def from_array(
        cls,
        occupied: Any,
        resolution: float = 1.0,
        origin: tuple[float, float] = (0.0, 0.0),
        name: str = "",
    ) -> GridMap:
        """A map from an H x W array whose true (non-zero) cells are obstacles."""
        return cls(np.asarray(occupied, dtype=bool), resolution, tuple(origin), name)

    @classmethod
    def load(cls, path: str | Path, **options: Any) -> GridMap:
        """Read a map, choosing the loader by the file's extension.

        Images (``.png .pgm .jpg .jpeg .bmp .tif .tiff``), ROS map_server ``.yaml``, Moving AI
        ``.map``, and polygon files (``.wkt``, ``.geojson``, ``.json``). ``options`` go to the
        loader; see :mod:`teastar_ompl.maps.loaders`.
        """
        from teastar_ompl.maps.loaders import load_map

        return load_map(path, **options)

    # -- shape and frame ------------------------------------------------------------------------
    @property
    def height(self) -> int:
        """Number of rows."""
        return int(self.occupied.shape[0])

    @property
    def width(self) -> int:
        """Number of columns."""
        return int(self.occupied.shape[1])

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """World bounds ``(xmin, ymin, xmax, ymax)``."""
        x0, y0 = self.origin
        return (x0, y0, x0 + self.width * self.resolution, y0 + self.height * self.resolution)

    def cell_center(self, col: int, row: int) -> tuple[float, float]:
        """World (x, y) of the centre of cell (col, row)."""
        return (
            self.origin[0] + self.resolution * (col + 0.5),
            self.origin[1] + self.resolution * (self.height - row - 0.5),
        )

    def cell_centers(self, cells: Any) -> np.ndarray:
        """World (x, y) of the centres of many (col, row) cells, as an (n, 2) array."""
        cells = np.asarray(cells, dtype=np.float64).reshape(-1, 2)
        x = self.origin[0] + self.resolution * (cells[:, 0] + 0.5)
        y = self.origin[1] + self.resolution * (self.height - cells[:, 1] - 0.5)
        return np.stack([x, y], axis=1)

    def world_to_cell(self, x: float, y: float) -> tuple[int, int]:
        """The (col, row) of the cell holding world point (x, y); may lie outside the map.

        A point on a cell boundary belongs to the cell to its right and above it, except on
        the map's top and right edges, which belong to the last column and the first row.
        """
        fx = (x - self.origin[0]) / self.resolution
        fy = (y - self.origin[1]) / self.resolution
        col = math.floor(fx)
        up = math.floor(fy)
        # Test the edges in world units, as contains_point does: the quotient in cells can
        # round past the edge (with resolution 0.05, 0.3 / 0.05 is 6.000000000000001).
        _, _, x1, y1 = self.extent
        if col >= self.width and x <= x1:
            col = self.width - 1
        if up >= self.height and y <= y1:
            up = self.height - 1
        return col, self.height - 1 - up

    def contains_cell(self, col: int, row: int) -> bool:
        """Whether (col, row) is inside the map."""
        return 0 <= col < self.width and 0 <= row < self.height

    def contains_point(self, x: float, y: float) -> bool:
        """Whether world point (x, y) lies inside the map's extent (edges included)."""
        x0, y0, x1, y1 = self.extent
        return x0 <= x <= x1 and y0 <= y <= y1

    def is_free(self, col: int, row: int) -> bool:
        """Whether cell (col, row) is inside the map and not an obstacle."""
        return self.contains_cell(col, row) and not self.occupied[row, col]

    # -- derived maps ---------------------------------------------------------------------------
    def coarsen(self, cell_size: float) -> GridMap:
        """A map with cells of ``cell_size`` world units; a coarse cell is blocked if any of
        its pixels is. ``cell_size`` must be a whole multiple of the resolution."""
        from teastar_ompl.maps.transforms import coarsen

        return coarsen(self, cell_size)

    def inflate(self, radius: float) -> GridMap:
        """A map whose obstacles grow by ``radius`` world units (a disc robot's configuration
        space): a cell is blocked when its centre lies within ``radius`` of an obstacle cell."""
        from teastar_ompl.maps.transforms import inflate

        return inflate(self, radius)

    def distance_field(self) -> np.ndarray:
        """H x W float array: world distance from each cell centre to the nearest obstacle
        cell's centre (0 on obstacles; the map's border does not count as an obstacle)."""
        if not self._distance:
            from teastar_ompl.maps.transforms import distance_field

            self._distance.append(distance_field(self))
        return self._distance[0]

    def __repr__(self) -> str:
        return (
            f"GridMap(name={self.name!r}, {self.width}x{self.height}, "
            f"resolution={self.resolution}, origin={self.origin}, "
            f"blocked={int(self.occupied.sum())})"
        )
