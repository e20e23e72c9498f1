"""Solving Moving AI scenario files in one compiled call, and checking the lengths against the
files' optimal ones."""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from teastar_ompl.maps.grid_map import GridMap
from teastar_ompl.maps.scenarios import Scenario
from teastar_ompl.planning import run_search, search_grid
from teastar_ompl.search import BatchResult, solve_many

#: Scenario files print lengths with 6 to 8 significant digits.
LENGTH_RTOL = 1e-5


@dataclass(frozen=True)
class ScenarioRuns:
    """Scenarios solved by one planner: the scenarios, in order, and the batch's arrays
    (cells: x = col, y = row)."""

    scenarios: tuple[Scenario, ...]
    planner: str
    settings: dict[str, Any]
    batch: BatchResult

    @property
    def optimal_lengths(self) -> np.ndarray:
        """The files' optimal lengths."""
        return np.array([s.optimal_length for s in self.scenarios], dtype=np.float64)

    @property
    def optimal(self) -> np.ndarray:
        """Whether each length matches the file's optimal length (relative 1e-5)."""
        return self.batch.found & np.isclose(
            self.batch.lengths, self.optimal_lengths, rtol=LENGTH_RTOL, atol=1e-9
        )

    def straight_lengths(self) -> np.ndarray:
        """TEA*: each straight segment's length, start to S (0 where the proximity check sent
        the query to a plain search)."""
        starts = np.array([s.start for s in self.scenarios], dtype=np.float64).reshape(-1, 2)
        lengths = np.hypot(*(self.batch.switch - starts).T)
        return np.where(self.batch.mode == "astar", 0.0, lengths)

    def summary(self, length_bound_pct: float | None = None) -> dict[str, Any]:
        """Counts, the length ratio against the file's optimum (mean, 99th percentile and
        worst, over the solved scenarios with a nonzero optimum) and the kernels' total time
        and expansions; with ``shorten``, the mean ratio before shortening
        (``mean_raw_length_ratio``) and the shortening's total time (``shorten_time_s``, part
        of ``search_time_s``); for bounded TEA*, how many queries fell back to a search from
        the start (``fell_back``); with ``length_bound_pct``, also how many paths are longer
        than the optimum by more than that many percent (``beyond_length_bound``)."""
        found, lengths, optimum = self.batch.found, self.batch.lengths, self.optimal_lengths
        mismatched = found & ~self.optimal
        rated = found & (optimum > 0)
        ratios = lengths[rated] / optimum[rated]
        time_s = float(self.batch.times_s.sum())
        expansions = int(self.batch.expansions.sum())
        extra: dict[str, Any] = {}
        batch = self.batch
        if length_bound_pct is not None:
            # within the files' print tolerance of the bound counts as on it
            limit = (1.0 + length_bound_pct / 100.0) * (1.0 + LENGTH_RTOL)
            extra["length_bound_pct"] = length_bound_pct
            extra["beyond_length_bound"] = int((ratios > limit).sum())
        if self.settings.get("shorten"):
            raw = batch.raw_lengths[rated] / optimum[rated]
            extra["mean_raw_length_ratio"] = float(np.mean(raw)) if raw.size else math.nan
            extra["shorten_time_s"] = float(batch.shorten_times_s.sum())
        if batch.bound_outcome.size:  # bounded TEA*: how often it searched from the start
            extra["fell_back"] = int(batch.fell_back.sum())
        return {
            "scenarios": len(self.scenarios),
            "solved": int(found.sum()),
            "optimal": int(self.optimal.sum()),
            "mismatches": int(mismatched.sum()),
            "shorter": int((mismatched & (lengths < optimum)).sum()),
            "longer": int((mismatched & (lengths > optimum)).sum()),
            "mean_length_ratio": float(np.mean(ratios)) if ratios.size else math.nan,
            "p99_length_ratio": float(np.percentile(ratios, 99)) if ratios.size else math.nan,
            "worst_length_ratio": float(ratios.max()) if ratios.size else math.nan,
            **extra,
            "search_time_s": time_s,
            "expansions": expansions,
            "ns_per_expansion": time_s / expansions * 1e9 if expansions else math.nan,
        }


def run_scenarios(
    grid_map: GridMap,
    scenarios: Sequence[Scenario],
    planner: str,
    *,
    threads: int = 1,
    length_bound_pct: float | None = None,
    **settings: Any,
) -> tuple[dict[str, Any], ScenarioRuns]:
    """Solve every scenario with ``planner`` ("astar", "jps", "teastar", "theta") in compiled loops
    (`teastar_ompl.search.solve_many`); returns the summary (`ScenarioRuns.summary`, with
    ``length_bound_pct``) and the runs.

    The summary's ``search_time_s`` is the sum of the queries' own times inside the compiled
    loop (no loading; call `teastar_ompl.search.warm_up` first to keep compilation out).
    """
    queries = np.array([(*s.start, *s.goal) for s in scenarios], dtype=np.int64).reshape(-1, 4)
    batch = solve_many(search_grid(grid_map), queries, planner, threads=threads, **settings)
    runs = ScenarioRuns(tuple(scenarios), planner, dict(settings), batch)
    return runs.summary(length_bound_pct), runs


def write_paths(path: str | Path, grid_map: GridMap, runs: ScenarioRuns) -> None:
    """One JSON line per scenario: ``start, goal, length, optimal, optimal_length, path`` (the
    path's turning points in cells, start first and goal last; empty when unsolved). The batch
    keeps no paths, so each scenario is solved again, one by one, for its path."""
    grid = search_grid(grid_map)
    with open(path, "w", encoding="utf-8") as out:
        for scenario, optimal in zip(runs.scenarios, runs.optimal, strict=True):
            r = run_search(grid, runs.planner, scenario.start, scenario.goal, **runs.settings)
            record = {
                "start": list(scenario.start),
                "goal": list(scenario.goal),
                "length": r.length if r.found else None,
                "optimal": bool(optimal),
                "optimal_length": scenario.optimal_length,
                "path": r.waypoints.tolist(),
            }
            out.write(json.dumps(record) + "\n")


__all__ = [
    "LENGTH_RTOL",
    "ScenarioRuns",
    "run_scenarios",
    "write_paths",
]
