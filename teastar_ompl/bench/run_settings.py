"""A benchmark run's settings, declared once (the ``teastar bench`` options and the problem
files' ``runs`` and ``time_limit`` keys), with the limits that keep a run finite.

A folder's settings (problem, planners, runs, time limit, seed) are fixed by its first run: a
rerun that asks for other ones is refused rather than mixing them.
"""

from __future__ import annotations

import secrets
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from teastar_ompl.bench.folder import MANIFEST, read_manifest
from teastar_ompl.errors import TeastarError
from teastar_ompl.values import Setting

if TYPE_CHECKING:  # the command line reads the declarations without loading the maps
    from teastar_ompl.bench.planner_sets import PlannerSet
    from teastar_ompl.bench.problems import Problem

#: The longest time budget a run may have (one day): OMPL's clock overflows on absurd ones.
MAX_TIME_LIMIT = 86400.0
#: The most runs per planner and case: the results of every run are kept in memory.
MAX_RUNS = 100_000
DEFAULT_MEMORY_MB = 4096.0

RUNS = Setting("runs", 10, "runs per planner and case", int, low=1, high=MAX_RUNS)
TIME_LIMIT = Setting(
    "time_limit",
    5.0,
    f"seconds per run (at most {MAX_TIME_LIMIT:g}, a day)",
    float,
    low=0.0,
    low_open=True,
    high=MAX_TIME_LIMIT,
    flag="--time",
)
WORKERS = Setting("workers", 1, "run experiments in N processes at a time", int, low=1, high=256)
SEED = Setting(
    "seed", None, "base random seed (default: random, recorded)", int, low=0, high=2**63 - 1
)
SAMPLE = Setting(
    "sample", None, ".scen: K scenarios spread over its buckets", int, low=1, high=1_000_000
)
SPACE = Setting(
    "space",
    "rv2",
    "state space: rv2 (points in the plane) or se2 (a mobile robot's x, y and heading)",
    str,
    choices=("rv2", "se2"),
)
#: The ``teastar bench`` options, in ``--help`` order.
BENCH_OPTIONS = (RUNS, TIME_LIMIT, WORKERS, SEED, SAMPLE, SPACE)


@dataclass(frozen=True)
class BenchSettings:
    """A run's settings, as fixed by the folder's first run."""

    runs: int
    time_limit: float
    seed: int
    space: str = SPACE.default
    memory_limit: float = DEFAULT_MEMORY_MB


def config(problem: Problem, planner_set: PlannerSet, s: BenchSettings) -> dict[str, Any]:
    """What ``run.json`` records of a run's settings (and a rerun must match)."""
    return {
        "problem": problem.name,
        "map": problem.map_path.name,
        "map_options": problem.map_options,
        "planner_set": planner_set.name,
        "planners": [asdict(spec) for spec in planner_set.planners],
        "runs": s.runs,
        "time_limit": s.time_limit,
        "space": s.space,
        "memory_limit": s.memory_limit,
        "seed": s.seed,
    }


def resolve_settings(
    out: Path,
    problem: Problem,
    planner_set: PlannerSet,
    runs: int | None,
    time_limit: float | None,
    seed: int | None,
    space: str | None = None,
) -> tuple[BenchSettings, dict[str, Any] | None]:
    """The settings of a run into ``out``: those asked for, else the folder's (a resume),
    else the problem's defaults and a fresh random seed. Raises TeastarError (naming
    ``run.json``) when the folder holds a run of another problem, planner set or settings."""
    runs = RUNS.parse(runs, "--runs") if runs is not None else None
    time_limit = TIME_LIMIT.parse(time_limit, "--time") if time_limit is not None else None
    seed = SEED.parse(seed, "--seed")
    manifest = read_manifest(out)
    before = manifest["config"] if manifest else {}
    settings = BenchSettings(
        runs=runs if runs is not None else before.get("runs", problem.runs),
        time_limit=float(
            time_limit if time_limit is not None else before.get("time_limit", problem.time_limit)
        ),
        seed=seed if seed is not None else before.get("seed", secrets.randbits(31)),
        space=SPACE.parse(space, "--space") if space else before.get("space", SPACE.default),
    )
    if manifest:
        now = config(problem, planner_set, settings)
        changed = [key for key in now if key in before and before[key] != now[key]]
        if changed:
            raise TeastarError(
                f"{Path(out) / MANIFEST}: this folder holds a run with other settings "
                f"({', '.join(changed)}); rerun with the same ones or choose another --out"
            )
    return settings, manifest


__all__ = [
    "BENCH_OPTIONS",
    "MAX_RUNS",
    "MAX_TIME_LIMIT",
    "RUNS",
    "SAMPLE",
    "SEED",
    "SPACE",
    "TIME_LIMIT",
    "WORKERS",
    "BenchSettings",
    "config",
    "resolve_settings",
]
