"""The map options every kind of map file takes, declared once (`GridMap.load`'s keywords, the
``teastar`` command's ``--unknown``, ``--cell-size`` and ``--robot-radius``, and a problem
file's ``[map_options]``).

Lengths are bounded at 1e9 world units, far beyond any map in any unit: a cell or a robot
larger than the map it is on means a mistyped value."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from teastar_ompl.values import Setting

UNKNOWN = Setting(
    "unknown",
    "occupied",
    "unknown space (map_server's grey): an obstacle, or free to plan through "
    "(ROS planners' allow_unknown)",
    str,
    choices=("occupied", "free"),
)
CELL_SIZE = Setting(
    "cell_size",
    None,
    "plan on cells of this size (world units, a whole multiple of the map's resolution); a "
    "cell is blocked when any pixel in it is",
    float,
    low=0.0,
    low_open=True,
    high=1e9,
)
ROBOT_RADIUS = Setting(
    "robot_radius",
    0.0,
    "robot radius (world units): cells closer than this to an obstacle are blocked, so "
    "paths keep that clearance",
    float,
    low=0.0,
    high=1e9,
)

MAP_OPTIONS: tuple[Setting, ...] = (UNKNOWN, CELL_SIZE, ROBOT_RADIUS)


def split_options(options: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """``options`` split into the common map options and the loader's own."""
    names = {s.name for s in MAP_OPTIONS}
    common = {k: v for k, v in options.items() if k in names}
    own = {k: v for k, v in options.items() if k not in names}
    return common, own


__all__ = [
    "CELL_SIZE",
    "MAP_OPTIONS",
    "ROBOT_RADIUS",
    "UNKNOWN",
    "split_options",
]
