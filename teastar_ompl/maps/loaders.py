"""Map files read into cell layers: images, ROS map_server YAML, Moving AI ``.map``, polygons.

`read_layers` picks the reader by the file's extension (case-insensitive), and reads any other
file OpenCV can decode as an image; `GridMap.load` builds the map and applies the options
every kind takes (``unknown``, ``cell_size``, ``robot_radius``). Every failure is a one-line
:class:`~teastar_ompl.errors.MapError` that starts with the file's path. These readers know
nothing of `GridMap` (which calls them), so the two make no import circle. OpenCV, PyYAML and
Shapely are imported by the readers that use them: a Moving AI map loads without any of the
three (a tenth of a second of ``teastar scen``'s start-up).

Options by kind:

* images (PNG, PGM/PPM/PNM/PBM, JPEG, BMP, TIFF, WebP, ... whatever OpenCV reads, by content
  when the extension is unusual): ``threshold=127`` (a number, or ``"otsu"``),
  ``negate=False``, ``resolution=1.0``, ``origin=(0, 0)``. Dark is obstacle: a pixel is
  occupied when its gray value is ``<= threshold`` (OpenCV's ``THRESH_BINARY`` rule, so an
  Otsu threshold is applied the same way); ``negate=True`` makes light the obstacle. OMPL's
  demo mazes (``ppm``, black walls) load as they are.
* ROS map_server ``.yaml``/``.yml``: no options; see :func:`_read_yaml` (unknown space,
  origin yaw).
* Moving AI ``.map``: ``resolution=1.0``, ``origin=(0, 0)``.
* polygons ``.wkt``, ``.geojson``, ``.json``: ``bounds=(xmin, ymin, xmax, ymax)`` and
  ``resolution`` (required, unless a GeoJSON object carries top-level ``"bounds"`` and
  ``"resolution"`` members, which then serve as defaults).
"""

from __future__ import annotations

import contextlib
import functools
import json
import math
import os
import sys
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from teastar_ompl import bundled
from teastar_ompl.errors import MapError, TeastarError
from teastar_ompl.files import read_input
from teastar_ompl.maps.options import CELL_SIZE
from teastar_ompl.values import boolean, point, positive, probability, real, shown

#: Extensions OpenCV's image readers use (others are read as images too, by content).
IMAGE_EXTENSIONS = (
    ".png",
    ".pgm",
    ".ppm",
    ".pnm",
    ".pbm",
    ".pam",
    ".pfm",
    ".jpg",
    ".jpeg",
    ".jpe",
    ".jp2",
    ".bmp",
    ".dib",
    ".tif",
    ".tiff",
    ".webp",
    ".avif",
    ".exr",
    ".hdr",
    ".pic",
    ".sr",
    ".ras",
)
YAML_EXTENSIONS = (".yaml", ".yml")
POLYGON_EXTENSIONS = (".wkt", ".geojson", ".json")
MOVINGAI_EXTENSION = ".map"

_IMAGE_OPTIONS = {"threshold", "negate", "resolution", "origin"}
_MOVINGAI_OPTIONS = {"resolution", "origin"}
_POLYGON_OPTIONS = {"bounds", "resolution"}
#: Bytes a cell costs from loading to searching: the loaded layers and the search grid's
#: arrays and workspace (see `teastar_ompl.search.search_grid`).
BYTES_PER_CELL = 36
#: The search kernels' limit on a grid, with its one-cell border (int32 indices).
MAX_PADDED_CELLS = 2**31 - 1


class MapLayers(NamedTuple):
    """A map file's contents: obstacle cells, unknown cells (None: the file has no unknown
    space), the frame (resolution, lower-left origin, yaw in radians), and the planning cell
    size the file asks for (None: its own cells)."""

    occupied: np.ndarray
    unknown: np.ndarray | None = None
    resolution: float = 1.0
    origin: tuple[float, float] = (0.0, 0.0)
    yaw: float = 0.0
    cell_size: float | None = None


def resolve_map_path(path: str | os.PathLike[str]) -> Path:
    """``path`` as given when it exists or names a folder; else the bundled map of that name
    (``paper-arena`` is ``maps/paper-arena.yaml``)."""
    return bundled.resolve(path, "maps", suffix=".yaml")


def check_grid_size(width: int, height: int, what: str = "the map") -> None:
    """MapError (one line naming the size) for a grid the search kernels cannot index or this
    machine's available memory cannot hold, before anything that size is allocated."""
    cells = width * height
    padded = (width + 2) * (height + 2)
    if padded > MAX_PADDED_CELLS:
        raise MapError(
            f"{what} is {width:,} x {height:,} cells, too large to search "
            f"(at most 2^31 - 1 cells with a one-cell border)"
        )
    available = _available_memory()
    if available is not None and cells * BYTES_PER_CELL > available:
        raise MapError(
            f"{what} is {width:,} x {height:,} cells and needs about "
            f"{_size(cells * BYTES_PER_CELL)} to plan on; this machine has {_size(available)} free"
        )


def _available_memory() -> int | None:
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return None


def _size(nbytes: float) -> str:
    for unit in ("B", "kB", "MB", "GB", "TB"):
        if nbytes < 1000 or unit == "TB":
            return f"{nbytes:.3g} {unit}"
        nbytes /= 1000
    raise AssertionError  # pragma: no cover


def read_layers(path: str | os.PathLike[str], **options: Any) -> MapLayers:
    """Read the map file at ``path``; see the module docstring for the kinds and options.

    Raises:
        MapError: one line naming the file and the problem.
    """
    path = Path(path)
    try:
        return _dispatch(path, options)
    except TeastarError as exc:
        raise MapError(_naming(path, exc)) from None
    except RecursionError:
        raise MapError(f"{path}: nested too deeply to read") from None
    except MemoryError:
        raise MapError(f"{path}: too large for the memory available") from None


# Moving AI terrain: '.' ground, 'G' ground, 'S' swamp are passable; '@'/'O' out of bounds,
# 'T' trees, 'W' water are blocked.
_MOVINGAI_PASSABLE = b".GS"
_MOVINGAI_BLOCKED = b"@OTW"


def polygon_cells(
    geoms: Iterable[Any], bounds: tuple[float, float, float, float], resolution: float
) -> MapLayers:
    """Cells over ``bounds = (xmin, ymin, xmax, ymax)`` of ``resolution`` world units, a cell
    occupied when its centre lies inside or on (to within 1e-9 of a cell) one of ``geoms``.

    ``geoms`` are shapely Polygons or MultiPolygons (GeometryCollections of them are
    unpacked); the bounds' width and height must be whole multiples of ``resolution``.
    """
    import shapely

    res = positive(resolution, "resolution", MapError)
    xmin, ymin, xmax, ymax = _bounds(bounds)
    width = _whole_cells(xmax - xmin, res, "bounds width")
    height = _whole_cells(ymax - ymin, res, "bounds height")
    check_grid_size(width, height, "the polygons' grid")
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
    return MapLayers(occupied, None, res, (xmin, ymin))


# -- dispatch and file access -------------------------------------------------------------------
def _dispatch(path: Path, options: dict[str, Any]) -> MapLayers:
    ext = path.suffix.lower()
    if ext in YAML_EXTENSIONS:
        _check_options(options, set(), "ROS map_server YAML")
        return _read_yaml(path)
    if ext == MOVINGAI_EXTENSION:
        _check_options(options, _MOVINGAI_OPTIONS, "Moving AI .map")
        return _read_movingai(path, **options)
    if ext in POLYGON_EXTENSIONS:
        _check_options(options, _POLYGON_OPTIONS, "polygon")
        return _read_polygons(path, **options)
    # Anything else is an image if OpenCV can decode it, whatever its extension says.
    _check_options(options, _IMAGE_OPTIONS, "image")
    return _read_image(path, **options)


def _check_options(options: dict[str, Any], allowed: set[str], kind: str) -> None:
    unknown = sorted(set(options) - allowed)
    if unknown:
        accepted = ", ".join(sorted(allowed)) or "none"
        raise MapError(
            f"unknown option(s) {', '.join(unknown)} for {kind} maps (accepted: {accepted})"
        )


def _read_bytes(path: Path) -> bytes:
    return read_input(path, MapError, text=False)  # its errors name the file


def _naming(path: Path, exc: Exception) -> str:
    """``exc``'s message, starting with ``path`` (once)."""
    message = _one_line(str(exc))
    return message if message.startswith(f"{path}:") else f"{path}: {message}"


def _one_line(message: str) -> str:
    return " ".join(part.strip() for part in message.splitlines() if part.strip())


# -- images -------------------------------------------------------------------------------------
def _read_image(
    path: Path,
    threshold: float | str = 127,
    negate: bool = False,
    resolution: float = 1.0,
    origin: tuple[float, float] = (0.0, 0.0),
) -> MapLayers:
    otsu = isinstance(threshold, str) and threshold.lower() == "otsu"
    level = 0.0 if otsu else real(threshold, "threshold (a number or 'otsu')", error=MapError)
    res = positive(resolution, "resolution", MapError)
    corner = point(origin, "origin", MapError)
    negate = boolean(negate, "negate", MapError)  # "false" is a word, not a true value
    gray = _read_gray(path)
    if otsu:
        import cv2

        level, _ = cv2.threshold(gray, 0, 255, cv2.THRESH_BINARY | cv2.THRESH_OTSU)
    occupied = gray <= level
    if negate:
        occupied = ~occupied
    return MapLayers(occupied, None, res, corner)


@contextlib.contextmanager
def _quiet_decoders() -> Iterator[None]:
    """OpenCV's log and the image libraries' own lines on stderr (libpng's "libpng error:
    IDAT: incorrect data check") off while an image decodes: a file that does not decode is
    reported by our one-line error, and their lines before it would say it twice. OpenCV's
    level is set back after; file descriptor 2 is pointed at /dev/null for the call (libpng
    writes to it directly), where it can be."""
    import cv2

    logging = cv2.utils.logging
    level = logging.getLogLevel()
    logging.setLogLevel(logging.LOG_LEVEL_SILENT)
    saved = None
    try:
        sys.stderr.flush()
        saved = os.dup(2)
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, 2)
        os.close(null)
    except OSError:  # no stderr to silence
        pass
    try:
        yield
    finally:
        if saved is not None:
            os.dup2(saved, 2)
            os.close(saved)
        logging.setLogLevel(level)


def _image_size(data: bytes) -> tuple[int, int] | None:
    """(width, height) an image file declares in its header, read without decoding it: PNG,
    the PNM family (PBM, PGM, PPM), BMP and JPEG; None for other formats or a header too
    damaged to read (the decoder then says so)."""
    if data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR" and len(data) >= 24:
        return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    if data[:2] == b"BM" and len(data) >= 26:
        width = int.from_bytes(data[18:22], "little", signed=True)
        height = int.from_bytes(data[22:26], "little", signed=True)
        return abs(width), abs(height)
    if data[:1] == b"P" and data[1:2] in b"123456" and len(data) > 2:
        return _pnm_size(data)
    if data[:2] == b"\xff\xd8":
        return _jpeg_size(data)
    return None


def _pnm_size(data: bytes) -> tuple[int, int] | None:
    fields: list[int] = []
    for line in data[2:4096].split(b"\n"):
        for word in line.split(b"#", 1)[0].split():
            if not word.isdigit() or len(word) > 12:
                return None
            fields.append(int(word))
            if len(fields) == 2:
                return fields[0], fields[1]
    return None


def _jpeg_size(data: bytes) -> tuple[int, int] | None:
    """From the first start-of-frame marker (SOF0..SOF15 but DHT, JPG and DAC)."""
    at = 2
    while at + 9 <= len(data):
        if data[at] != 0xFF:
            return None
        marker = data[at + 1]
        if marker == 0xFF:  # fill byte
            at += 1
            continue
        length = int.from_bytes(data[at + 2 : at + 4], "big")
        if 0xC0 <= marker <= 0xCF and marker not in (0xC4, 0xC8, 0xCC):
            height = int.from_bytes(data[at + 5 : at + 7], "big")
            width = int.from_bytes(data[at + 7 : at + 9], "big")
            return width, height
        if marker == 0xDA or length < 2:  # the image data: no frame header before it
            return None
        at += 2 + length
    return None


def _read_gray(path: Path) -> np.ndarray:
    """The image at ``path`` as 8-bit gray; 16-bit is scaled down, floating point (EXR, PFM,
    HDR) read as 0..1, colour converted with OpenCV's luminance weights, and transparency
    composited over white (free space)."""
    import cv2

    data = _read_bytes(path)
    if not data:
        raise MapError("empty file, not an image")
    size = _image_size(data)
    if size is not None:  # before decoding: a 1 MB PNG may declare 30000 x 30000 pixels
        check_grid_size(*size, f"the image its header declares ({size[0]} x {size[1]})")
    # imdecode rather than imread: same decoders, but non-ASCII paths work and read errors
    # surface above as OSError instead of a bare None.
    with _quiet_decoders():
        try:
            img = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_UNCHANGED)
        except cv2.error:
            img = None
    if img is None:
        if path.suffix.lower() in IMAGE_EXTENSIONS:
            raise MapError("not an image OpenCV can read")
        known = " ".join((*YAML_EXTENSIONS, MOVINGAI_EXTENSION, *POLYGON_EXTENSIONS))
        raise MapError(
            f"unknown map extension {path.suffix or '(none)'!r} and not an image OpenCV can "
            f"read; maps are images or {known} files"
        )
    if img.size == 0:
        raise MapError("empty image (0 pixels)")
    check_grid_size(img.shape[1], img.shape[0], f"the image ({img.shape[1]} x {img.shape[0]})")
    if img.dtype == np.uint16:
        img = np.round(img / 257.0).astype(np.uint8)  # 65535 -> 255
    elif img.dtype in (np.float32, np.float64):
        img = np.round(np.clip(np.nan_to_num(img), 0.0, 1.0) * 255.0).astype(np.uint8)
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
def _unquoted(value: Any) -> Any:
    """A YAML value as a number also when quoted (map_server parses ``"0.05"`` as 0.05)."""
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            pass
    return value


def _yaml_number(doc: dict[str, Any], key: str, default: Any = None) -> Any:
    return _unquoted(doc.get(key, default))


#: The largest map YAML read, and the most values (nodes) in it: map_server's files are a
#: few hundred bytes and a dozen values; PyYAML's pure-Python parser takes seconds over
#: 100,000 values.
MAX_YAML_BYTES = 1_000_000
MAX_YAML_NODES = 10_000


@functools.cache
def _map_yaml_loader() -> type:
    """YAML's safe loader without aliases and with a bounded number of values: a few hundred
    bytes of nested aliases ("billion laughs") expand to gigabytes, and a map YAML has no use
    for them. Made on first use, with PyYAML's import."""
    import yaml

    class MapYamlLoader(yaml.SafeLoader):
        nodes = 0

        def compose_node(self, parent: Any, index: Any) -> Any:
            mark = self.peek_event().start_mark
            if self.check_event(yaml.AliasEvent):
                raise MapError(f"line {mark.line + 1}: YAML aliases (*name) are not accepted")
            self.nodes += 1
            if self.nodes > MAX_YAML_NODES:
                raise MapError(f"line {mark.line + 1}: more than {MAX_YAML_NODES:,} YAML values")
            return super().compose_node(parent, index)

    return MapYamlLoader


def _load_yaml(path: Path) -> Any:
    """The YAML document at ``path``, read with `_map_yaml_loader`, at most `MAX_YAML_BYTES`."""
    import yaml

    data = read_input(path, MapError, text=False, limit=MAX_YAML_BYTES)
    try:
        return yaml.load(data.decode("utf-8"), Loader=_map_yaml_loader())
    except TeastarError:
        raise
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        raise MapError(f"not valid YAML: {exc}") from None
    except ValueError:  # int() refuses more digits than sys.get_int_max_str_digits()
        raise MapError("not valid YAML: a number too long to read") from None


def _read_yaml(path: Path) -> MapLayers:
    """A ROS map_server map. ``image``, ``resolution`` and ``origin`` (``[x, y, yaw]``) are
    required; an optional ``cell_size`` key (ours, not map_server's) coarsens the map to cells
    of that size; ``free_thresh`` (0.196), ``occupied_thresh`` (0.65), ``negate`` (0) and
    ``mode`` (``trinary``; ``scale`` is read the same; ``raw`` is refused) default as shown.

    map_server's trinary rule: each pixel's occupancy probability is ``p = (255 - v) / 255``
    (``v / 255`` when negated); the pixel is occupied when ``p > occupied_thresh``, free when
    ``p < free_thresh``, unknown otherwise. The unknown cells are a layer of their own;
    `GridMap.load` makes them obstacles (the default, ``unknown="occupied"``: a robot should
    not plan through unmapped space) or free (``unknown="free"``, ROS's ``allow_unknown``).
    """
    doc = _load_yaml(path)
    if not isinstance(doc, dict):
        raise MapError("not a ROS map_server YAML mapping")
    for key in ("image", "resolution", "origin"):
        if key not in doc:
            raise MapError(f"missing required key {key!r}")
    if not isinstance(doc["image"], str) or not doc["image"].strip():
        raise MapError(f"'image' must be a file name, got {shown(doc['image'])}")
    resolution = positive(_yaml_number(doc, "resolution"), "resolution", MapError)
    origin = doc["origin"]
    if not isinstance(origin, list | tuple) or len(origin) not in (2, 3):
        raise MapError(f"'origin' must be [x, y, yaw], got {shown(origin)}")
    x0, y0, *yaw = (real(_unquoted(v), "origin", error=MapError) for v in origin)
    free = probability(_yaml_number(doc, "free_thresh", 0.196), "free_thresh", MapError)
    occ = probability(_yaml_number(doc, "occupied_thresh", 0.65), "occupied_thresh", MapError)
    if free > occ:
        raise MapError(f"free_thresh {free} is above occupied_thresh {occ}")
    negate = boolean(doc.get("negate", 0), "'negate' (0 or 1)", MapError)
    mode = doc.get("mode", "trinary")
    if mode not in ("trinary", "scale"):
        raise MapError(f"map mode {shown(mode)} is not supported (use trinary or scale)")

    image = Path(os.path.expanduser(doc["image"]))
    if not image.is_absolute():
        image = path.parent / image
    try:
        gray = _read_gray(image)
    except MapError as exc:
        raise MapError(f"image {_naming(image, exc)}") from None
    value = gray.astype(np.float64)
    p = value / 255.0 if negate else (255.0 - value) / 255.0
    occupied = p > occ
    unknown = ~occupied & ~(p < free)
    # ``cell_size`` is our extension: the map's own planning cell size.
    cell_size = doc.get("cell_size")
    if cell_size is not None:
        cell_size = CELL_SIZE.parse(_yaml_number(doc, "cell_size"), "cell_size", MapError)
    return MapLayers(
        occupied,
        unknown if unknown.any() else None,
        resolution,
        (x0, y0),
        yaw[0] if yaw else 0.0,
        cell_size,
    )


# -- Moving AI .map -----------------------------------------------------------------------------
def _read_movingai(
    path: Path, resolution: float = 1.0, origin: tuple[float, float] = (0.0, 0.0)
) -> MapLayers:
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
        if key in header:  # which of two widths would be the map's?
            raise MapError(f"line {n}: a second {key!r} line in the header")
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
    check_grid_size(width, height, f"the map its header declares ({width} x {height})")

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
    res = positive(resolution, "resolution", MapError)
    return MapLayers(blocked, None, res, point(origin, "origin", MapError))


# -- polygon files ------------------------------------------------------------------------------
def _read_polygons(path: Path, bounds: Any = None, resolution: Any = None) -> MapLayers:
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
    return polygon_cells(geoms, bounds, resolution)


def _read_wkt(text: str) -> Iterator[Any]:
    """The polygons of a WKT file: one geometry per line, or one geometry over many lines."""
    import shapely
    import shapely.errors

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
    import shapely.errors
    import shapely.geometry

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
    import shapely  # polygon files only: it takes a tenth of a second to import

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
def _bounds(bounds: Any) -> tuple[float, float, float, float]:
    if not isinstance(bounds, list | tuple | np.ndarray) or len(bounds) != 4:
        raise MapError(f"bounds must be (xmin, ymin, xmax, ymax), got {shown(bounds)}")
    xmin, ymin, xmax, ymax = (real(v, "bounds", error=MapError) for v in bounds)
    if not (xmax > xmin and ymax > ymin):
        raise MapError(f"bounds must have xmax > xmin and ymax > ymin, got {shown(tuple(bounds))}")
    return xmin, ymin, xmax, ymax


def _whole_cells(length: float, resolution: float, what: str) -> int:
    cells = length / resolution
    count = round(cells)
    if count < 1 or abs(cells - count) > 1e-9 * max(1.0, cells):
        raise MapError(f"{what} {length} is not a whole number of {resolution}-unit cells")
    return count


__all__ = [
    "BYTES_PER_CELL",
    "IMAGE_EXTENSIONS",
    "MAX_PADDED_CELLS",
    "MAX_YAML_BYTES",
    "MAX_YAML_NODES",
    "MOVINGAI_EXTENSION",
    "POLYGON_EXTENSIONS",
    "YAML_EXTENSIONS",
    "MapLayers",
    "check_grid_size",
    "polygon_cells",
    "read_layers",
    "resolve_map_path",
]
