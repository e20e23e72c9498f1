"""Solving Moving AI scenario files and checking the lengths against their optimal ones."""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from teastar_ompl.maps.grid_map import GridMap
from teastar_ompl.maps.scenarios import Scenario
from teastar_ompl.planning import run_search, search_grid
from teastar_ompl.search import SearchResult

#: Scenario files print lengths with 6 to 8 significant digits.
LENGTH_RTOL = 1e-5


@dataclass(frozen=True)
class ScenarioRun:
    """One scenario solved: the scenario and the search's result (cells, x = col, y = row)."""

    scenario: Scenario
    result: SearchResult

    @property
    def optimal(self) -> bool:
        """Whether the length matches the file's optimal length (relative 1e-5)."""
        return self.result.found and math.isclose(
            self.result.length, self.scenario.optimal_length, rel_tol=LENGTH_RTOL, abs_tol=1e-9
        )


def run_scenarios(
    grid_map: GridMap, scenarios: Sequence[Scenario], planner: str, **settings: Any
) -> tuple[dict[str, Any], list[ScenarioRun]]:
    """Solve each scenario with ``planner``; returns a summary and the runs.

    The summary's ``search_time_s`` is the kernels' own time (no loading; call
    `teastar_ompl.search.warm_up` first to keep compilation out of it).
    """
    grid = search_grid(grid_map)
    runs = [
        ScenarioRun(s, run_search(grid, planner, s.start, s.goal, **settings)) for s in scenarios
    ]
    solved = sum(r.result.found for r in runs)
    optimal = sum(r.optimal for r in runs)
    mismatched = [r for r in runs if r.result.found and not r.optimal]
    time_s = sum(r.result.time_s for r in runs)
    expansions = sum(r.result.expansions for r in runs)
    found = [r for r in runs if r.result.found and r.scenario.optimal_length > 0]
    ratio = (
        sum(r.result.length / r.scenario.optimal_length for r in found) / len(found)
        if found
        else math.nan
    )
    summary = {
        "scenarios": len(runs),
        "solved": solved,
        "optimal": optimal,
        "mismatches": len(mismatched),
        "shorter": sum(r.result.length < r.scenario.optimal_length for r in mismatched),
        "longer": sum(r.result.length > r.scenario.optimal_length for r in mismatched),
        "mean_length_ratio": ratio,
        "search_time_s": time_s,
        "expansions": expansions,
        "ns_per_expansion": time_s / expansions * 1e9 if expansions else math.nan,
    }
    return summary, runs


def write_paths(path: str | Path, runs: Sequence[ScenarioRun]) -> None:
    """One JSON line per run: ``start, goal, length, optimal, path`` (the path's turning points
    in the scenario's cell coordinates, start first and goal last; empty when unsolved)."""
    with open(path, "w", encoding="utf-8") as out:
        for run in runs:
            r = run.result
            out.write(
                json.dumps(
                    {
                        "start": list(run.scenario.start),
                        "goal": list(run.scenario.goal),
                        "length": r.length if r.found else None,
                        "optimal": run.optimal,
                        "optimal_length": run.scenario.optimal_length,
                        "path": r.waypoints.tolist(),
                    }
                )
                + "\n"
            )
