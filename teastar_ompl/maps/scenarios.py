"""Moving AI ``.scen`` scenario files: reading, checking against a map, and sampling.

Format (https://movingai.com/benchmarks/formats.html): a ``version 1`` line, then one row
per scenario of nine tab-separated fields: bucket, map, map width, map height, start x,
start y, goal x, goal y, optimal length. x is the column and y the row counted down from the
top, which is the same (col, row) a :class:`~teastar_ompl.maps.grid_map.GridMap` uses.
"""

from __future__ import annotations

import math
import os
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from teastar_ompl.errors import ScenarioError
from teastar_ompl.files import read_input
from teastar_ompl.maps.grid_map import GridMap


@dataclass(frozen=True)
class Scenario:
    """One Moving AI scenario; ``start`` and ``goal`` are (x = column, y = row).

    ``line`` is the row's line number in its file (0 when built by hand); it is for error
    messages and does not take part in comparisons.
    """

    bucket: int
    map_name: str
    width: int
    height: int
    start: tuple[int, int]
    goal: tuple[int, int]
    optimal_length: float
    line: int = field(default=0, compare=False, repr=False)


def read_scenarios(path: str | os.PathLike[str]) -> list[Scenario]:
    """The scenarios in the ``.scen`` file at ``path``, in file order. Blank lines are
    skipped; rows split on tabs (or, failing that, on whitespace).

    Raises:
        ScenarioError: one line naming the file, the line and the problem.
    """
    path = Path(path)
    lines = read_input(path, ScenarioError).splitlines()
    if not lines or lines[0].split() not in (["version", "1"], ["version", "1.0"]):
        first = lines[0][:40] if lines else ""
        raise ScenarioError(f"{path}: line 1: expected 'version 1', got {first!r}")
    scenarios = []
    for n, raw in enumerate(lines[1:], start=2):
        if raw.strip():
            try:
                scenarios.append(_parse_row(raw, n))
            except ScenarioError as exc:
                raise ScenarioError(f"{path}: line {n}: {exc}") from None
    return scenarios


def check_scenarios(
    scenarios: Sequence[Scenario], grid: GridMap, path: str | os.PathLike[str]
) -> None:
    """Raise :class:`ScenarioError` (naming ``path`` and the line) unless every scenario is
    for a map of ``grid``'s size and has its start and goal on free cells of ``grid``."""
    label = f"map {grid.name!r}" if grid.name else "the map"
    for i, s in enumerate(scenarios):
        where = f"{path}: line {s.line}" if s.line else f"{path}: scenario {i}"
        if (s.width, s.height) != (grid.width, grid.height):
            raise ScenarioError(
                f"{where}: scenario is for a {s.width}x{s.height} map, "
                f"but {label} is {grid.width}x{grid.height}"
            )
        for end, (x, y) in (("start", s.start), ("goal", s.goal)):
            if not grid.contains_cell(x, y):
                raise ScenarioError(f"{where}: {end} ({x}, {y}) is outside the map")
            if not grid.is_free(x, y):
                raise ScenarioError(f"{where}: {end} ({x}, {y}) is on an obstacle")


def find_scenario_map(scen_path: str | os.PathLike[str], scenarios: Sequence[Scenario]) -> Path:
    """The map file the scenarios name (its base name), looked up beside ``scen_path``."""
    scen_path = Path(scen_path)
    # Scenario files often carry the authors' folders, with either kind of slash.
    names = sorted({s.map_name.replace("\\", "/").rsplit("/", 1)[-1] for s in scenarios})
    if not names:
        raise ScenarioError(f"{scen_path}: has no scenarios, so names no map")
    if len(names) > 1:
        raise ScenarioError(f"{scen_path}: scenarios name several maps: {', '.join(names)}")
    candidate = scen_path.parent / names[0]
    if not candidate.is_file():
        raise ScenarioError(f"{scen_path}: map {names[0]!r} not found beside it ({candidate})")
    return candidate


def sample_scenarios(scenarios: Sequence[Scenario], k: int) -> list[Scenario]:
    """``k`` scenarios (all of them, if there are fewer) spread evenly over the buckets,
    always including the hardest bucket, returned in their original order.

    Each bucket gets an equal share; a remainder goes to buckets evenly spaced from the
    hardest down; shares a small bucket cannot fill pass to the others. Within a bucket the
    picks are evenly spaced and include its last (longest) scenario. Deterministic.
    """
    if isinstance(k, bool) or not isinstance(k, int) or k < 0:
        raise ScenarioError(f"sample size must be a non-negative integer, got {k!r}")
    groups: dict[int, list[int]] = defaultdict(list)
    for i, s in enumerate(scenarios):
        groups[s.bucket].append(i)
    members = [groups[b] for b in sorted(groups)]
    quota = [0] * len(members)
    left = min(k, len(scenarios))
    while left:
        open_ = [b for b, m in enumerate(members) if quota[b] < len(m)]
        chosen = open_ if left >= len(open_) else [open_[j] for j in _spread(len(open_), left)]
        for b in chosen:
            quota[b] += 1
        left -= len(chosen)
    picked = [m[j] for m, q in zip(members, quota, strict=True) for j in _spread(len(m), q)]
    return [scenarios[i] for i in sorted(picked)]


def _spread(n: int, q: int) -> list[int]:
    """``q`` distinct indices in ``range(n)``, evenly spaced, always including ``n - 1``."""
    if q <= 0:
        return []
    if q == 1:
        return [n - 1]
    # floor(i * (n - 1) / (q - 1) + 1/2) in integers: strictly increasing when q <= n.
    return [(2 * i * (n - 1) + q - 1) // (2 * (q - 1)) for i in range(q)]


def _parse_row(raw: str, n: int) -> Scenario:
    fields = raw.split("\t")
    if len(fields) != 9:
        fields = raw.split()
    if len(fields) != 9:
        raise ScenarioError(f"expected 9 tab-separated fields, found {len(fields)}")
    bucket, map_name, *numbers, length = (f.strip() for f in fields)
    try:
        width, height, sx, sy, gx, gy = (int(v) for v in numbers)
        bucket_no = int(bucket)
        optimal = float(length)
    except ValueError:
        raise ScenarioError(
            "bucket, sizes and coordinates must be integers, length a number"
        ) from None
    if not map_name:
        raise ScenarioError("empty map name")
    if bucket_no < 0 or width <= 0 or height <= 0:
        raise ScenarioError("bucket must be >= 0 and the map size positive")
    for label, x, y in (("start", sx, sy), ("goal", gx, gy)):
        if not (0 <= x < width and 0 <= y < height):
            raise ScenarioError(f"{label} ({x}, {y}) is outside the {width}x{height} map")
    if not (math.isfinite(optimal) and optimal >= 0):
        raise ScenarioError(f"optimal length must be a finite number >= 0, got {length!r}")
    return Scenario(bucket_no, map_name, width, height, (sx, sy), (gx, gy), optimal, n)


__all__ = [
    "Scenario",
    "check_scenarios",
    "find_scenario_map",
    "read_scenarios",
    "sample_scenarios",
]
