"""`teastar bench`: one OMPL Benchmark experiment per case (`experiment`), run here, in
processes or on a Dask cluster (`backends`), into an output folder (`folder`) that a rerun
resumes; then every finished log merged into one Planner Arena database (`database`).
"""

from __future__ import annotations

import dataclasses
import json
import time
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, TextIO

from teastar_ompl.bench import folder
from teastar_ompl.bench.backends import execute
from teastar_ompl.bench.database import DB_NAME, build_database
from teastar_ompl.bench.experiment import (
    ExperimentFailure,
    ExperimentResult,
    ExperimentTask,
    experiment_seed,
)
from teastar_ompl.bench.planner_sets import PlannerSet
from teastar_ompl.bench.problems import Problem
from teastar_ompl.bench.progress import Progress
from teastar_ompl.bench.run_settings import WORKERS, BenchSettings, config, resolve_settings
from teastar_ompl.errors import TeastarError
from teastar_ompl.files import output_path, write_text_atomically


def _now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


@dataclass
class BenchOutcome:
    """What a run did: experiments run, skipped (finished before) and failed, the database."""

    out: Path
    db: Path | None
    seed: int
    ran: list[str] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)
    failed: dict[str, str] = field(default_factory=dict)
    wall_s: float = 0.0


def _check_cases(problem: Problem) -> None:
    for case in problem.cases:
        if not case.name or any(c.isspace() for c in case.name):
            # OMPL's log reader keeps only the last word of an experiment's name
            raise TeastarError(f"{problem.source}: case {case.name!r}: a case name has no spaces")
    names = [folder.log_name(case.name) for case in problem.cases]
    if len(set(names)) != len(names):
        raise TeastarError(f"{problem.source}: two cases share the log name of one file")


def run_bench(
    problem: Problem,
    planner_set: PlannerSet,
    out: str | Path,
    *,
    runs: int | None = None,
    time_limit: float | None = None,
    seed: int | None = None,
    workers: int = 1,
    scheduler: str | None = None,
    space: str | None = None,
    progress: bool = True,
    stream: TextIO | None = None,
) -> BenchOutcome:
    """Run every unfinished case of ``problem`` with ``planner_set`` into ``out`` (logs,
    ``run.json``), then merge all finished logs into ``out/benchmark.db``.

    ``runs``, ``time_limit``, ``seed`` and ``space`` (``"rv2"`` or ``"se2"``) default to the
    folder's earlier run, else to the problem's values, a random seed and the plane.
    Raises TeastarError for bad settings, a folder holding another run, or one another run
    is writing into, or an output name taken by a folder, FIFO or device, before any
    experiment starts.
    An interrupted run (Ctrl-C, SIGTERM) keeps what finished; a rerun resumes.
    """
    t0 = time.perf_counter()
    workers = WORKERS.parse(workers, "--workers")
    if scheduler and workers > 1:
        raise TeastarError("choose --workers or --scheduler, not both")
    _check_cases(problem)
    out = Path(out)
    for name in (folder.MANIFEST, folder.PROGRESS, DB_NAME, "summary.csv", "summary.md"):
        output_path(out / name)  # a FIFO or a folder in the way: refused before any work
    planners = len(planner_set.planners)
    with folder.locked(out):
        folder.remove_temporaries(out)  # left by a killed run
        settings, manifest = resolve_settings(
            out, problem, planner_set, runs, time_limit, seed, space
        )
        manifest = manifest or {"format": 1, "experiments": {}, "invocations": []}
        manifest["config"] = config(problem, planner_set, settings)
        entries: dict[str, Any] = manifest.setdefault("experiments", {})
        outcome = BenchOutcome(out=out, db=None, seed=settings.seed)
        tasks = _tasks(problem, planner_set, settings, out, entries, outcome)
        backend = f"dask {scheduler}" if scheduler else "serial"
        if workers > 1:
            backend = f"processes {workers}"
        invocation = {
            "started": _now(),
            "backend": backend,
            "to_run": [t.case.name for t in tasks],
            "skipped": list(outcome.skipped),
        }
        manifest.setdefault("invocations", []).append(invocation)
        (out / folder.LOGS).mkdir(parents=True, exist_ok=True)
        folder.write_manifest(out, manifest)  # folds in the progress lines of a killed run

        bar = Progress(len(tasks), sum(t.total_runs for t in tasks), stream, enabled=progress)
        by_case = {t.case.name: t for t in tasks}
        try:
            grid_map = problem.load_map() if tasks else None
            results = execute(tasks, grid_map, workers=workers, scheduler=scheduler, progress=bar)
            with folder.progress_log(out) as record:  # a line per experiment, not a rewrite
                for result in results:
                    task = by_case[result.case]
                    if isinstance(result, ExperimentFailure):
                        error = result.error
                        entries[result.case] = {"status": "failed", "error": error, "at": _now()}
                        outcome.failed[result.case] = error
                        bar.experiment_done(result.case, task.total_runs, f"FAILED: {error}")
                    else:
                        _store(out, task, result, entries)
                        outcome.ran.append(result.case)
                        bar.experiment_done(result.case, task.total_runs, f"{result.wall_s:.1f} s")
                    record(result.case, entries[result.case])
        finally:
            bar.close()
            invocation["finished"] = _now()
            invocation["ran"] = list(outcome.ran)
            invocation["failed"] = dict(outcome.failed)
            folder.write_manifest(out, manifest)

        logs = [
            log
            for case in problem.cases
            if (log := folder.finished_log(out, entries.get(case.name), case, planners))
        ]
        if logs:
            outcome.db = build_database(logs, out / DB_NAME)
    outcome.wall_s = time.perf_counter() - t0
    return outcome


def _tasks(
    problem: Problem,
    planner_set: PlannerSet,
    settings: BenchSettings,
    out: Path,
    entries: dict[str, Any],
    outcome: BenchOutcome,
) -> list[ExperimentTask]:
    """The experiments still to run (the finished ones go to ``outcome.skipped``)."""
    bare = dataclasses.replace(problem, cases=())  # each task carries its own case only
    tasks = []
    for case in problem.cases:
        if folder.finished_log(out, entries.get(case.name), case, len(planner_set.planners)):
            outcome.skipped.append(case.name)
            continue
        tasks.append(
            ExperimentTask(
                problem=bare,
                case=case,
                planners=planner_set.planners,
                planner_set=planner_set.name,
                runs=settings.runs,
                time_limit=settings.time_limit,
                memory_limit=settings.memory_limit,
                base_seed=settings.seed,
                seed=experiment_seed(settings.seed, case.name),
                space=settings.space,
            )
        )
    return tasks


def _store(
    out: Path, task: ExperimentTask, result: ExperimentResult, entries: dict[str, Any]
) -> None:
    """Write an experiment's paths, then its log (the log's presence marks it finished)."""
    case = task.case.name
    paths, log = folder.paths_path(out, case), folder.log_path(out, case)
    write_text_atomically(paths, json.dumps(result.paths) + "\n")
    write_text_atomically(log, result.log_text)
    entries[case] = {
        "status": "done",
        "log": log.relative_to(out).as_posix(),
        "paths": paths.relative_to(out).as_posix(),
        "seed": result.seed,
        "start": list(task.case.start),
        "goal": list(task.case.goal),
        "wall_s": round(result.wall_s, 4),
        "worker": result.worker,
        "max_rss_mb": round(result.max_rss_mb, 1),
        "at": _now(),
    }


__all__ = ["BenchOutcome", "run_bench"]
