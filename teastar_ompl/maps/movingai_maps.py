"""Moving AI ``.map`` files: an octile header and rows of terrain characters."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from teastar_ompl.errors import MapError
from teastar_ompl.maps.map_files import MapLayers, check_grid_size, read_map_bytes
from teastar_ompl.values import point, positive

# Moving AI terrain: '.' ground, 'G' ground, 'S' swamp are passable; '@'/'O' out of bounds,
# 'T' trees, 'W' water are blocked.
_MOVINGAI_PASSABLE = b".GS"
_MOVINGAI_BLOCKED = b"@OTW"


def read_movingai(
    path: Path, resolution: float = 1.0, origin: tuple[float, float] = (0.0, 0.0)
) -> MapLayers:
    """A Moving AI map: ``type octile``, ``height H``, ``width W``, ``map``, then H rows of W
    characters. Row y of the file (y counted down from the top) is GridMap row y."""
    # latin-1 maps every byte to one character, so stray bytes are reported, not fatal.
    lines = read_map_bytes(path).decode("latin-1").splitlines()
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


__all__ = ["read_movingai"]
