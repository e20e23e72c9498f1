"""Map loaders: images, ROS map_server YAML, Moving AI ``.map``, and polygon files.

Use :func:`load_map` (or ``GridMap.load``); it picks the loader by the file's extension
(case-insensitive). Every failure is a one-line :class:`~teastar_ompl.errors.MapError` that
starts with the file's path.

Every kind takes ``cell_size`` (world units): coarsen to planning cells of that size, a cell
being blocked if any of its pixels is. Options by kind:

* images (``.png .pgm .jpg .jpeg .bmp .tif .tiff``): ``threshold=127`` (a number, or
  ``"otsu"``), ``negate=False``, ``resolution=1.0``, ``origin=(0, 0)``. Dark is obstacle:
  a pixel is occupied when its gray value is ``<= threshold`` (OpenCV's ``THRESH_BINARY``
  rule, so an Otsu threshold is applied the same way); ``negate=True`` makes light the obstacle.
* ROS map_server ``.yaml``/``.yml``: no options; see :func:`_load_yaml`.
* Moving AI ``.map``: ``resolution=1.0``, ``origin=(0, 0)``.
* polygons ``.wkt``, ``.geojson``, ``.json``: ``bounds=(xmin, ymin, xmax, ymax)`` and
  ``resolution`` (required, unless a GeoJSON object carries top-level ``"bounds"`` and
  ``"resolution"`` members, which then serve as defaults).
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import shapely
import shapely.errors
import shapely.geometry
import yaml

from teastar_ompl.errors import MapError
from teastar_ompl.maps.grid import GridMap
from teastar_ompl.maps.transforms import coarsen

IMAGE_EXTENSIONS = (".png", ".pgm", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff")
YAML_EXTENSIONS = (".yaml", ".yml")
POLYGON_EXTENSIONS = (".wkt", ".geojson", ".json")

_IMAGE_OPTIONS = {"threshold", "negate", "resolution", "origin"}
_MOVINGAI_OPTIONS = {"resolution", "origin"}
_POLYGON_OPTIONS = {"bounds", "resolution"}

# Moving AI terrain: '.' ground, 'G' ground, 'S' swamp are passable; '@'/'O' out of bounds,
# 'T' trees, 'W' water are blocked.
_MOVINGAI_PASSABLE = b".GS"
_MOVINGAI_BLOCKED = b"@OTW"


def load_map(path: str | os.PathLike[str], **options: Any) -> GridMap:
    """Read the map at ``path``, choosing the loader by extension; see the module docstring.

    Raises:
        MapError: one line naming the file and the problem.
    """
    path = Path(path)
    cell_size = options.pop("cell_size", None)
    try:
        grid = _dispatch(path, options)
        # A planning cell of several pixels (any blocked pixel blocks the cell).
        return grid if cell_size is None else coarsen(grid, _positive(cell_size, "cell_size"))
    except MapError as exc:
        raise MapError(_one_line(f"{path}: {exc}")) from None


def rasterize_polygons(
    geoms: Iterable[Any],
    bounds: tuple[float, float, float, float],
    resolution: float,
    name: str = "",
) -> GridMap:
    """A grid over ``bounds = (xmin, ymin, xmax, ymax)`` with cells of ``resolution`` world
    units, where a cell is occupied when its centre lies inside or on (to within 1e-9 of a
    cell) one of ``geoms``.

    ``geoms`` are shapely Polygons or MultiPolygons (GeometryCollections of them are
    unpacked); the bounds' width and height must be whole multiples of ``resolution``.
    """
    res = _positive(resolution, "resolution")
    xmin, ymin, xmax, ymax = _bounds(bounds)
    width = _whole_cells(xmax - xmin, res, "bounds width")
    height = _whole_cells(ymax - ymin, res, "bounds height")
    occupied = np.zeros((height, width), dtype=bool)
    for geom in _polygons(geoms):
        if geom.is_empty:
            continue
        # Grow by a billionth of a cell so that a centre lying on an edge counts as on it
        # despite rounding (0.1 * 3.5 is 0.35000000000000003); mitred joins keep corners.
        geom = geom.buffer(1e-9 * res, join_style="mitre")
        gx0, gy0, gx1, gy1 = geom.bounds
        # Test only the cells whose centres fall in the geometry's bounding box, widened by a
        # cell so that rounding cannot drop a centre lying exactly on the boundary.
        c0 = max(0, math.floor((gx0 - xmin) / res - 0.5))
        c1 = min(width - 1, math.ceil((gx1 - xmin) / res - 0.5))
        u0 = max(0, math.floor((gy0 - ymin) / res - 0.5))  # u counts rows up from the bottom
        u1 = min(height - 1, math.ceil((gy1 - ymin) / res - 0.5))
        if c0 > c1 or u0 > u1:
            continue
        cols = np.arange(c0, c1 + 1)
        ups = np.arange(u0, u1 + 1)
        xs = xmin + res * (cols + 0.5)
        ys = ymin + res * (ups + 0.5)
        inside = shapely.intersects_xy(geom, xs[None, :], ys[:, None])
        rows = height - 1 - ups
        occupied[rows[:, None], cols[None, :]] |= inside
    return GridMap(occupied, res, (xmin, ymin), name)


# -- dispatch and file access -------------------------------------------------------------------
def _dispatch(path: Path, options: dict[str, Any]) -> GridMap:
    ext = path.suffix.lower()
    if ext in IMAGE_EXTENSIONS:
        _check_options(options, _IMAGE_OPTIONS, "image")
        return _load_image(path, **options)
    if ext in YAML_EXTENSIONS:
        _check_options(options, set(), "ROS map_server YAML")
        return _load_yaml(path)
    if ext == ".map":
        _check_options(options, _MOVINGAI_OPTIONS, "Moving AI .map")
        return _load_movingai(path, **options)
    if ext in POLYGON_EXTENSIONS:
        _check_options(options, _POLYGON_OPTIONS, "polygon")
        return _load_polygons(path, **options)
    known = " ".join((*IMAGE_EXTENSIONS, *YAML_EXTENSIONS, ".map", *POLYGON_EXTENSIONS))
    raise MapError(f"unknown map extension {path.suffix or '(none)'!r}; expected one of {known}")


def _check_options(options: dict[str, Any], allowed: set[str], kind: str) -> None:
    unknown = sorted(set(options) - allowed)
    if unknown:
        accepted = ", ".join(sorted(allowed)) or "none"
        raise MapError(
            f"unknown option(s) {', '.join(unknown)} for {kind} maps (accepted: {accepted})"
        )


def _read_bytes(path: Path) -> bytes:
    if not path.exists():
        raise MapError("no such file")
    if path.is_dir():
        raise MapError("cannot read: is a directory")
    try:
        return path.read_bytes()
    except OSError as exc:
        raise MapError(f"cannot read: {exc.strerror or exc}") from None


def _one_line(message: str) -> str:
    return " ".join(part.strip() for part in message.splitlines() if part.strip())


# -- images -------------------------------------------------------------------------------------
def _load_image(
    path: Path,
    threshold: float | str = 127,
    negate: bool = False,
    resolution: float = 1.0,
    origin: tuple[float, float] = (0.0, 0.0),
) -> GridMap:
    otsu = isinstance(threshold, str) and threshold.lower() == "otsu"
    level = 0.0 if otsu else _number(threshold, "threshold (a number or 'otsu')")
    res, corner = _positive(resolution, "resolution"), _origin(origin)
    gray = _read_gray(path)
    if otsu:
        level, _ = cv2.threshold(gray, 0, 255, cv2.THRESH_BINARY | cv2.THRESH_OTSU)
    occupied = gray <= level
    if negate:
        occupied = ~occupied
    return GridMap(occupied, res, corner, path.stem)


def _read_gray(path: Path) -> np.ndarray:
    """The image at ``path`` as 8-bit gray; 16-bit is scaled down, colour is converted with
    OpenCV's luminance weights, and transparency is composited over white (free space)."""
    data = _read_bytes(path)
    if not data:
        raise MapError("empty file, not an image")
    # imdecode rather than imread: same decoders, but non-ASCII paths work and read errors
    # surface above as OSError instead of a bare None.
    try:
        img = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_UNCHANGED)
    except cv2.error:
        img = None
    if img is None:
        raise MapError("not an image OpenCV can read")
    if img.size == 0:
        raise MapError("empty image (0 pixels)")
    if img.dtype == np.uint16:
        img = np.round(img / 257.0).astype(np.uint8)  # 65535 -> 255
    elif img.dtype != np.uint8:
        raise MapError(f"unsupported pixel type {img.dtype} (need 8- or 16-bit integers)")
    if img.ndim == 3 and img.shape[2] == 1:
        img = img[:, :, 0]
    if img.ndim == 2:
        return img
    channels = img.shape[2]
    if channels == 3:
        return cv2.cvtColor(img, cv2.COLOR_BGR2GRAY)
    if channels in (2, 4):
        gray = img[:, :, 0] if channels == 2 else cv2.cvtColor(img[:, :, :3], cv2.COLOR_BGR2GRAY)
        alpha = img[:, :, -1].astype(np.float64) / 255.0
        return np.round(gray * alpha + 255.0 * (1.0 - alpha)).astype(np.uint8)
    raise MapError(f"unsupported image with {channels} channels")


# -- ROS map_server YAML ------------------------------------------------------------------------
def _load_yaml(path: Path) -> GridMap:
    """A ROS map_server map. ``image``, ``resolution`` and ``origin`` are required; an optional
    ``cell_size`` key (ours, not map_server's) coarsens the map to cells of that size;
    ``free_thresh`` (0.196), ``occupied_thresh`` (0.65), ``negate`` (0) and ``mode``
    (``trinary``; ``scale`` is read the same; ``raw`` is refused) default as shown.

    Each pixel's occupancy probability is ``p = (255 - v) / 255`` (``v / 255`` when negated);
    map_server calls a pixel free when ``p < free_thresh``, occupied when
    ``p > occupied_thresh`` and unknown otherwise. A binary grid must decide the unknown
    pixels, and we make them occupied (a robot should not plan through unmapped space), so a
    cell is free exactly when ``p < free_thresh``.
    """
    try:
        doc = yaml.safe_load(_read_bytes(path).decode("utf-8"))
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        raise MapError(f"not valid YAML: {exc}") from None
    if not isinstance(doc, dict):
        raise MapError("not a ROS map_server YAML mapping")
    for key in ("image", "resolution", "origin"):
        if key not in doc:
            raise MapError(f"missing required key {key!r}")
    if not isinstance(doc["image"], str) or not doc["image"].strip():
        raise MapError(f"'image' must be a file name, got {doc['image']!r}")
    resolution = _positive(doc["resolution"], "resolution")
    origin = doc["origin"]
    if not isinstance(origin, list | tuple) or len(origin) not in (2, 3):
        raise MapError(f"'origin' must be [x, y, yaw], got {origin!r}")
    x0, y0, *yaw = (_number(v, "origin") for v in origin)
    if yaw and yaw[0] != 0.0:
        raise MapError(f"origin yaw {yaw[0]} is not supported (rotated maps); use yaw 0")
    free = _probability(doc.get("free_thresh", 0.196), "free_thresh")
    occ = _probability(doc.get("occupied_thresh", 0.65), "occupied_thresh")
    if free > occ:
        raise MapError(f"free_thresh {free} is above occupied_thresh {occ}")
    negate = doc.get("negate", 0)
    if negate not in (0, 1):  # also admits True/False
        raise MapError(f"'negate' must be 0 or 1, got {negate!r}")
    mode = doc.get("mode", "trinary")
    if mode not in ("trinary", "scale"):
        raise MapError(f"map mode {mode!r} is not supported (use trinary or scale)")

    image = Path(os.path.expanduser(doc["image"]))
    if not image.is_absolute():
        image = path.parent / image
    try:
        gray = _read_gray(image)
    except MapError as exc:
        raise MapError(f"image {image}: {exc}") from None
    value = gray.astype(np.float64)
    p = value / 255.0 if negate else (255.0 - value) / 255.0
    grid = GridMap(~(p < free), resolution, (x0, y0), path.stem)
    # ``cell_size`` is our extension: plan on cells of that many world units.
    if doc.get("cell_size") is not None:
        grid = coarsen(grid, _positive(doc["cell_size"], "cell_size"))
    return grid


# -- Moving AI .map -----------------------------------------------------------------------------
def _load_movingai(
    path: Path, resolution: float = 1.0, origin: tuple[float, float] = (0.0, 0.0)
) -> GridMap:
    """A Moving AI map: ``type octile``, ``height H``, ``width W``, ``map``, then H rows of W
    characters. Row y of the file (y counted down from the top) is GridMap row y."""
    # latin-1 maps every byte to one character, so stray bytes are reported, not fatal.
    lines = _read_bytes(path).decode("latin-1").splitlines()
    header: dict[str, int | str] = {}
    n = 0
    for n, raw in enumerate(lines, start=1):
        line = raw.strip()
        if line == "map":
            break
        key, _, value = line.partition(" ")
        value = value.strip()
        if not value.isascii():
            raise MapError(f"line {n}: bad header line {raw[:40]!r}")
        if key == "type":
            if value != "octile":
                raise MapError(f"line {n}: map type {value!r} is not supported (need octile)")
            header[key] = value
        elif key in ("height", "width"):
            if not value.isdigit() or int(value) == 0:
                raise MapError(f"line {n}: {key} must be a positive integer, got {value!r}")
            header[key] = int(value)
        else:
            raise MapError(f"line {n}: bad header line {raw[:40]!r}")
    else:
        raise MapError(f"line {n + 1}: header has no 'map' line")
    for key in ("type", "height", "width"):
        if key not in header:
            raise MapError(f"line {n}: header has no {key!r} line")
    height, width = int(header["height"]), int(header["width"])

    rows = lines[n : n + height]
    extra = [i for i, line in enumerate(lines[n + height :], start=n + height + 1) if line.strip()]
    if len(rows) < height:
        raise MapError(f"line {n + len(rows) + 1}: expected {height} map rows, found {len(rows)}")
    if extra:
        raise MapError(f"line {extra[0]}: more than the {height} map rows the header declares")
    for i, row in enumerate(rows, start=n + 1):
        if len(row) != width:
            raise MapError(f"line {i}: row has {len(row)} characters, expected {width}")
    cells = np.frombuffer("".join(rows).encode("latin-1"), dtype=np.uint8).reshape(height, width)
    passable = np.isin(cells, np.frombuffer(_MOVINGAI_PASSABLE, np.uint8))
    blocked = np.isin(cells, np.frombuffer(_MOVINGAI_BLOCKED, np.uint8))
    bad = ~(passable | blocked)
    if bad.any():
        r, c = (int(v) for v in np.argwhere(bad)[0])
        raise MapError(f"line {n + 1 + r}, column {c + 1}: unknown terrain {chr(cells[r, c])!r}")
    return GridMap(blocked, _positive(resolution, "resolution"), _origin(origin), path.stem)


# -- polygon files ------------------------------------------------------------------------------
def _load_polygons(path: Path, bounds: Any = None, resolution: Any = None) -> GridMap:
    try:
        text = _read_bytes(path).decode("utf-8")
    except UnicodeDecodeError:
        raise MapError("not a UTF-8 text file") from None
    if path.suffix.lower() == ".wkt":
        geoms = list(_read_wkt(text))
    else:
        try:
            doc = json.loads(text)
        except json.JSONDecodeError as exc:
            raise MapError(f"not valid JSON: {exc}") from None
        if not isinstance(doc, dict):
            raise MapError("not a GeoJSON object")
        bounds = doc.get("bounds") if bounds is None else bounds
        resolution = doc.get("resolution") if resolution is None else resolution
        geoms = list(_read_geojson(doc, "GeoJSON"))
    if bounds is None or resolution is None:
        raise MapError(
            "polygon maps need the bounds=(xmin, ymin, xmax, ymax) and resolution options"
        )
    return rasterize_polygons(geoms, bounds, resolution, path.stem)


def _read_wkt(text: str) -> Iterator[Any]:
    """The polygons of a WKT file: one geometry per line, or one geometry over many lines."""
    lines = [
        (n, raw.strip())
        for n, raw in enumerate(text.splitlines(), start=1)
        if raw.strip() and not raw.strip().startswith("#")
    ]
    parsed = []
    for n, line in lines:
        try:
            parsed.append((n, shapely.from_wkt(line)))
        except shapely.errors.ShapelyError as exc:
            try:  # perhaps one geometry (say a GEOMETRYCOLLECTION) spread over several lines
                parsed = [(lines[0][0], shapely.from_wkt(" ".join(t for _, t in lines)))]
            except shapely.errors.ShapelyError:
                raise MapError(f"line {n}: bad WKT: {exc}") from None
            break
    for n, geom in parsed:
        try:
            yield from _polygons([geom])
        except MapError as exc:
            raise MapError(f"line {n}: {exc}") from None


def _read_geojson(doc: Any, where: str) -> Iterator[Any]:
    if not isinstance(doc, dict) or "type" not in doc:
        raise MapError(f"{where}: not a GeoJSON object with a 'type'")
    kind = doc["type"]
    if kind == "FeatureCollection":
        features = doc.get("features")
        if not isinstance(features, list):
            raise MapError(f"{where}: FeatureCollection has no 'features' list")
        for i, feature in enumerate(features):
            yield from _read_geojson(feature, f"feature {i}")
    elif kind == "Feature":
        if doc.get("geometry") is not None:  # GeoJSON allows features without a geometry
            yield from _read_geojson(doc["geometry"], where)
    else:
        try:
            geom = shapely.geometry.shape(doc)
        except (shapely.errors.ShapelyError, ValueError, TypeError, KeyError, IndexError) as exc:
            raise MapError(f"{where}: bad {kind} geometry: {exc}") from None
        try:
            yield from _polygons([geom])
        except MapError as exc:
            raise MapError(f"{where}: {exc}") from None


def _polygons(geoms: Iterable[Any]) -> Iterator[Any]:
    """The Polygons and MultiPolygons in ``geoms``, unpacking GeometryCollections."""
    for geom in geoms:
        if isinstance(geom, shapely.GeometryCollection):
            yield from _polygons(geom.geoms)
        elif isinstance(geom, shapely.Polygon | shapely.MultiPolygon):
            if not geom.is_valid:
                reason = shapely.is_valid_reason(geom)
                raise MapError(f"invalid {geom.geom_type}: {reason}")
            yield geom
        else:
            kind = getattr(geom, "geom_type", type(geom).__name__)
            raise MapError(f"{kind} is not an obstacle; only Polygon and MultiPolygon are")


# -- value checks -------------------------------------------------------------------------------
def _number(value: Any, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise MapError(f"{what} must be a number, got {value!r}")
    if not math.isfinite(value):
        raise MapError(f"{what} must be finite, got {value!r}")
    return float(value)


def _positive(value: Any, what: str) -> float:
    number = _number(value, what)
    if number <= 0:
        raise MapError(f"{what} must be positive, got {value!r}")
    return number


def _probability(value: Any, what: str) -> float:
    number = _number(value, what)
    if not 0.0 <= number <= 1.0:
        raise MapError(f"{what} must be between 0 and 1, got {value!r}")
    return number


def _origin(origin: Any) -> tuple[float, float]:
    if not isinstance(origin, list | tuple | np.ndarray) or len(origin) != 2:
        raise MapError(f"origin must be (x, y), got {origin!r}")
    return (_number(origin[0], "origin"), _number(origin[1], "origin"))


def _bounds(bounds: Any) -> tuple[float, float, float, float]:
    if not isinstance(bounds, list | tuple | np.ndarray) or len(bounds) != 4:
        raise MapError(f"bounds must be (xmin, ymin, xmax, ymax), got {bounds!r}")
    xmin, ymin, xmax, ymax = (_number(v, "bounds") for v in bounds)
    if not (xmax > xmin and ymax > ymin):
        raise MapError(f"bounds must have xmax > xmin and ymax > ymin, got {tuple(bounds)!r}")
    return xmin, ymin, xmax, ymax


def _whole_cells(length: float, resolution: float, what: str) -> int:
    cells = length / resolution
    count = round(cells)
    if count < 1 or abs(cells - count) > 1e-9 * max(1.0, cells):
        raise MapError(f"{what} {length} is not a whole number of {resolution}-unit cells")
    return count
