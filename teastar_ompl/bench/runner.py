"""`teastar bench`: one OMPL Benchmark experiment per case, run serially, in processes or on a
Dask cluster, resumable, with seeds recorded.

An experiment is one case of a problem: a `SimpleSetup` on the map with the case's query, an
`ompl.tools.Benchmark` named after the case, every planner of the planner set under its label,
``runs`` runs of ``time_limit`` seconds each. Workers never write into the output folder: an
experiment returns its log text and its median paths, and the calling process writes
``logs/<case>.log`` (aside, then renamed) and records it in ``run.json``. A case counts as
finished when ``run.json`` says so and its log is there; a rerun on the same folder runs only
the others. A folder's settings (problem, planners, runs, time limit, seed) are fixed by its
first run: a rerun that asks for different ones is refused rather than mixing them.

Seeds: each experiment calls ``ompl.util.RNG.setSeed`` with a seed derived from the run's
``--seed`` and the case name before it builds anything random, so OMPL's planners draw the
same random numbers on every rerun (their results still depend on timing, as any time-limited
sampling planner's do). The seed is an experiment parameter (``experiment_seed``) and is in
``run.json``; OMPL's own ``seed`` column holds the process's first seed only.

Dask workers need teastar-ompl installed, nothing else: the map is sent to each worker once
and the logs come back to the calling process, so no shared file system is assumed.

Paths: OMPL logs keep no paths, so a post-run event copies each exact solution's waypoints;
per planner the run of median length is kept (``logs/<case>.paths.json``) for the pictures.
"""

from __future__ import annotations

import contextlib
import dataclasses
import gc
import hashlib
import json
import math
import os
import re
import secrets
import signal
import socket
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import asdict, dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, TextIO

from teastar_ompl.bench.database import DB_NAME, build_database
from teastar_ompl.bench.planner_sets import PlannerSet, PlannerSpec
from teastar_ompl.bench.problems import Case, Problem
from teastar_ompl.errors import TeastarError
from teastar_ompl.files import write_atomically
from teastar_ompl.maps.grid import GridMap

MANIFEST = "run.json"
LOGS = "logs"
DEFAULT_MEMORY_MB = 4096.0
#: How long to wait for a Dask scheduler before saying it cannot be reached.
DASK_CONNECT_TIMEOUT = "10s"
#: Seconds between the progress samples OMPL takes of planners that report progress.
_PROGRESS_INTERVAL = 0.05
#: One experiment at a time per process: OMPL's seed and output handler are process-wide, and
#: two benchmarks sharing a process would also distort each other's times.
_EXPERIMENT_LOCK = threading.Lock()


# -- tasks and results ---------------------------------------------------------------------------
@dataclass(frozen=True)
class ExperimentTask:
    """Everything one experiment needs except the map (sent once per process)."""

    problem: Problem
    case: Case
    planners: tuple[PlannerSpec, ...]
    planner_set: str
    runs: int
    time_limit: float
    memory_limit: float
    base_seed: int
    seed: int

    @property
    def total_runs(self) -> int:
        """Runs in this experiment, over all planners."""
        return self.runs * len(self.planners)


@dataclass(frozen=True)
class ExperimentResult:
    """A finished experiment: its OMPL log and each planner's median-length path."""

    case: str
    seed: int
    log_text: str
    paths: dict[str, dict[str, Any]]
    wall_s: float
    worker: str


@dataclass(frozen=True)
class ExperimentFailure:
    """An experiment that raised (or whose process died); the others go on."""

    case: str
    error: str


Outcome = ExperimentResult | ExperimentFailure


def experiment_seed(base_seed: int, case: str) -> int:
    """The seed of case ``case`` in a run with seed ``base_seed``: deterministic, 1 .. 2^31-1
    (OMPL takes 0 as "pick one")."""
    digest = hashlib.sha256(f"{base_seed}/{case}".encode()).digest()
    return (int.from_bytes(digest[:4], "big") & 0x7FFFFFFF) or 1


def log_name(case: str) -> str:
    """The file stem of a case's log: the name with anything but ``A-Za-z0-9._-`` as ``_``."""
    return re.sub(r"[^A-Za-z0-9._-]", "_", case) or "_"


def _column(name: str) -> str:
    """An experiment parameter name that is a plain SQL column name (Planner Arena's tables)."""
    name = re.sub(r"[^a-z0-9_]", "_", name.lower())
    return name if name[:1].isalpha() else f"p_{name}"


def _parameters(task: ExperimentTask) -> list[tuple[str, str, str]]:
    """The experiment parameters: problem, map, case, query, seeds, planner set, case data."""
    case = task.case
    params = [
        ("problem", "VARCHAR(512)", task.problem.name),
        ("map", "VARCHAR(512)", task.problem.map_path.name),
        ("case_name", "VARCHAR(512)", case.name),
        ("start_x", "REAL", repr(case.start[0])),
        ("start_y", "REAL", repr(case.start[1])),
        ("goal_x", "REAL", repr(case.goal[0])),
        ("goal_y", "REAL", repr(case.goal[1])),
        ("experiment_seed", "INTEGER", str(task.seed)),
        ("base_seed", "INTEGER", str(task.base_seed)),
        ("planner_set", "VARCHAR(512)", task.planner_set),
    ]
    for key, value in case.extra.items():
        if isinstance(value, bool):
            params.append((_column(f"case_{key}"), "BOOLEAN", str(int(value))))
        elif isinstance(value, int):
            params.append((_column(f"case_{key}"), "INTEGER", str(value)))
        elif isinstance(value, float) and math.isfinite(value):
            params.append((_column(f"case_{key}"), "REAL", repr(value)))
        elif isinstance(value, str) and "\n" not in value and " = " not in value:
            params.append((_column(f"case_{key}"), "VARCHAR(512)", value))
    return params


# -- one experiment ------------------------------------------------------------------------------
@contextlib.contextmanager
def _quiet_ompl() -> Iterator[None]:
    """OMPL's log silenced for a moment (messages expected and handled)."""
    import ompl.util as ou

    level = ou.getLogLevel()
    ou.setLogLevel(ou.LOG_NONE)
    try:
        yield
    finally:
        ou.setLogLevel(level)


def _set_seed(seed: int) -> None:
    """Re-seed OMPL's seed generator; every RNG made after this draws from it. OMPL logs an
    error when RNGs exist already (in a long-lived process they do), which is expected here."""
    import ompl.util as ou

    with _quiet_ompl():
        ou.RNG.setSeed(seed)


def _median_run(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """The run of median length (the lower one for an even count)."""
    ordered = sorted(runs, key=lambda r: (r["length"], r["run"]))
    return ordered[(len(ordered) - 1) // 2]


def _label_planners(bench: Any, labels: Sequence[str]) -> None:
    """Log each planner under its label. ``setName`` mostly suffices, but some OMPL planners
    rename themselves (BIT* with k-nearest neighbours insists on ``kBITstar``), so the recorded
    names are set too."""
    experiment = bench.getRecordedExperimentData()
    recorded = experiment.planners
    for entry, label in zip(recorded, labels, strict=True):
        entry.name = f"geometric_{label}"
    experiment.planners = recorded


def run_experiment(
    task: ExperimentTask, grid_map: GridMap, on_run: Callable[[], None] | None = None
) -> ExperimentResult:
    """Run one experiment (all planners on ``task.case``) in this process.

    Args:
        task: the experiment.
        grid_map: the problem's map.
        on_run: called after every run (for a progress bar).

    Raises:
        TeastarError: a planner of the set that cannot be built (checked before, so rare).
    """
    import ompl.tools as ot
    import ompl.util as ou

    from teastar_ompl.planners import make_setup, set_query
    from teastar_ompl.planners.experiment import record_extras
    from teastar_ompl.planners.registry import make_planner

    with _EXPERIMENT_LOCK:
        t0 = time.perf_counter()
        _set_seed(task.seed)  # before the setup and planners make their RNGs
        ss = make_setup(grid_map)
        set_query(ss, task.case.start, task.case.goal)
        si = ss.getSpaceInformation()
        bench = ot.Benchmark(ss, task.case.name)
        for name, kind, value in _parameters(task):
            bench.addExperimentParameter(name, kind, value)
        planners = []
        for spec in task.planners:
            planner = make_planner(spec.type, si, **spec.settings)
            with _quiet_ompl():  # BIT* warns when it keeps its own name; _label_planners copes
                planner.setName(spec.label)  # OMPL logs it as geometric_<label>
            bench.addPlanner(planner)
            planners.append(planner)

        labels = [spec.label for spec in task.planners]
        solved: dict[str, list[dict[str, Any]]] = {label: [] for label in labels}
        done = [0]

        def post_run(planner: Any, _run: Any) -> None:
            # OMPL runs planner after planner, `runs` times each: the count says whose run
            # this is (a planner's own name need not be its label, see _label_planners).
            label, run = labels[done[0] // task.runs], done[0] % task.runs
            done[0] += 1
            try:  # nothing may escape into OMPL's C++ loop
                pdef = planner.getProblemDefinition()
                if pdef is not None and pdef.hasExactSolution():
                    path = pdef.getSolutionPath()
                    points = [[float(s[0]), float(s[1])] for s in path.getStates()]
                    solved[label].append(
                        {"run": run, "length": float(path.length()), "path": points}
                    )
                if on_run is not None:
                    on_run()
            except Exception as exc:
                ou.OMPL_ERROR(f"teastar bench: post-run event: {type(exc).__name__}: {exc}")

        bench.setPostRunEvent(post_run)
        # No console output (it would interleave with the progress bar), no simplification:
        # the grid planners' paths are the result being compared.
        request = ot.Request(
            task.time_limit, task.memory_limit, task.runs, _PROGRESS_INTERVAL, False, False, False
        )
        bench.benchmark(request)
        record_extras(bench, planners)
        _label_planners(bench, labels)
        with tempfile.TemporaryDirectory(prefix="teastar-bench-") as tmp:
            log = Path(tmp) / "experiment.log"
            if not bench.saveResultsToFile(str(log)):
                raise TeastarError(f"case {task.case.name!r}: OMPL could not write its log")
            text = log.read_text()
        del bench, planners, planner, ss, si  # free OMPL's objects before the next experiment
        gc.collect()
        paths = {label: _median_run(runs) for label, runs in solved.items() if runs}
        return ExperimentResult(
            case=task.case.name,
            seed=task.seed,
            log_text=text,
            paths=paths,
            wall_s=time.perf_counter() - t0,
            worker=f"{socket.gethostname()}:{os.getpid()}",
        )


# -- backends ------------------------------------------------------------------------------------
_worker_state: dict[str, Any] = {}


def _init_worker(grid_map: GridMap, queue: Any) -> None:
    """A pool process: keep the map (sent once) and the progress queue; leave Ctrl-C to the
    parent, which ends the pool."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _worker_state["map"] = grid_map
    _worker_state["queue"] = queue


def _pool_experiment(task: ExperimentTask) -> ExperimentResult:
    queue = _worker_state["queue"]
    return run_experiment(task, _worker_state["map"], on_run=lambda: queue.put(1))


def _dask_experiment(task: ExperimentTask, grid_map: GridMap) -> ExperimentResult:
    return run_experiment(task, grid_map)


def _failure(task: ExperimentTask, exc: BaseException) -> ExperimentFailure:
    first = (str(exc).splitlines() or [""])[0]
    return ExperimentFailure(task.case.name, f"{type(exc).__name__}: {first}".rstrip(": "))


def _portable(grid_map: GridMap) -> GridMap:
    """The map without the search caches planners attach to it (cheaper to send)."""
    return GridMap(grid_map.occupied, grid_map.resolution, grid_map.origin, grid_map.name)


def _serial(
    tasks: Sequence[ExperimentTask], grid_map: GridMap, progress: Progress
) -> Iterator[Outcome]:
    for task in tasks:
        try:
            yield run_experiment(task, grid_map, on_run=progress.run_done)
        except Exception as exc:  # as a pool reports it: this experiment failed, go on
            yield _failure(task, exc)


def _processes(
    tasks: Sequence[ExperimentTask], grid_map: GridMap, workers: int, progress: Progress
) -> Iterator[Outcome]:
    import multiprocessing as mp
    import queue as queue_mod
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    ctx = mp.get_context("spawn")  # fork would copy OMPL's and numba's threads' state
    runs_queue = ctx.Queue()
    pool = ProcessPoolExecutor(
        max_workers=min(workers, len(tasks)),
        mp_context=ctx,
        initializer=_init_worker,
        initargs=(_portable(grid_map), runs_queue),
    )
    finished = False
    try:
        pending = {pool.submit(_pool_experiment, task): task for task in tasks}
        while pending:
            done, _ = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
            with contextlib.suppress(queue_mod.Empty):
                while True:
                    runs_queue.get_nowait()
                    progress.run_done()
            for future in done:
                task = pending.pop(future)
                exc = future.exception()
                yield _failure(task, exc) if exc is not None else future.result()
        finished = True
    finally:
        if not finished:  # interrupted: end the workers now rather than after their experiment
            for process in list(getattr(pool, "_processes", {}).values()):
                process.terminate()
        pool.shutdown(wait=finished, cancel_futures=True)
        runs_queue.close()


def _dask(
    tasks: Sequence[ExperimentTask], grid_map: GridMap, address: str, progress: Progress
) -> Iterator[Outcome]:
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise TeastarError(
            "--scheduler needs Dask distributed: pip install 'teastar-ompl[distributed]'"
        ) from None
    try:
        client = Client(address, timeout=DASK_CONNECT_TIMEOUT)
    except (OSError, TimeoutError, ValueError) as exc:
        raise TeastarError(f"cannot reach the Dask scheduler at {address}: {exc}") from None
    futures: dict[Any, ExperimentTask] = {}
    try:
        shared_map = client.scatter(_portable(grid_map), broadcast=True)  # once per worker
        futures = {
            client.submit(_dask_experiment, task, shared_map, pure=False): task for task in tasks
        }
        for future in as_completed(futures):
            task = futures[future]
            try:
                yield future.result()
            except Exception as exc:  # a worker's error, or a worker that died (KilledWorker)
                yield _failure(task, exc)
    finally:
        with contextlib.suppress(Exception):
            client.cancel(list(futures))  # any not finished (an interrupted run)
        client.close()


def execute(
    tasks: Sequence[ExperimentTask],
    grid_map: GridMap,
    *,
    workers: int = 1,
    scheduler: str | None = None,
    progress: Progress | None = None,
) -> Iterator[Outcome]:
    """Run ``tasks`` serially (``workers`` 1), in ``workers`` spawned processes, or on the Dask
    scheduler at ``scheduler``; yields each experiment's outcome as it finishes."""
    progress = progress or Progress(0, 0, enabled=False)
    if not tasks:
        return iter(())
    if scheduler:
        return _dask(tasks, grid_map, scheduler, progress)
    if workers > 1:
        return _processes(tasks, grid_map, workers, progress)
    return _serial(tasks, grid_map, progress)


# -- progress ------------------------------------------------------------------------------------
class Progress:
    """A one-line progress bar over experiments and runs on a terminal; a line per finished
    experiment elsewhere (logs, CI)."""

    def __init__(
        self, experiments: int, runs: int, stream: TextIO | None = None, enabled: bool = True
    ) -> None:
        self.experiments, self.runs = experiments, runs
        self.done_experiments = 0
        self._live = 0  # runs reported one by one (serial, processes)
        self._completed = 0  # runs of finished experiments (all a Dask run reports)
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled and experiments > 0
        self.tty = self.enabled and hasattr(self.stream, "isatty") and self.stream.isatty()
        self._t0 = time.perf_counter()
        self._drawn = 0.0

    @property
    def done_runs(self) -> int:
        """Runs finished so far (per-run reports may lag an experiment's end)."""
        return min(self.runs, max(self._live, self._completed))

    def run_done(self) -> None:
        """One run finished somewhere."""
        self._live += 1
        self._draw()

    def experiment_done(self, case: str, runs: int, note: str = "") -> None:
        """An experiment of ``runs`` runs finished."""
        self.done_experiments += 1
        self._completed += runs
        if self.enabled and not self.tty:
            line = f"[{self.done_experiments}/{self.experiments}] {case} {note}".rstrip()
            self.stream.write(line + "\n")
            self.stream.flush()
        self._draw(force=True)

    def _draw(self, force: bool = False) -> None:
        if not self.tty:
            return
        now = time.perf_counter()
        if not force and now - self._drawn < 0.1:
            return
        self._drawn = now
        width = 30
        filled = width * self.done_runs // self.runs if self.runs else width
        bar = "#" * filled + "." * (width - filled)
        self.stream.write(
            f"\r[{bar}] {self.done_experiments}/{self.experiments} experiments, "
            f"{self.done_runs}/{self.runs} runs, {now - self._t0:.1f} s"
        )
        self.stream.flush()

    def close(self) -> None:
        """End the bar's line."""
        if self.tty:
            self._draw(force=True)
            self.stream.write("\n")
            self.stream.flush()


# -- the run manifest ----------------------------------------------------------------------------
def _now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


def _planner_specs(planner_set: PlannerSet) -> list[dict[str, Any]]:
    return [asdict(spec) for spec in planner_set.planners]


def read_manifest(out: Path) -> dict[str, Any] | None:
    """``run.json`` of an output folder, or None when there is none."""
    path = Path(out) / MANIFEST
    if not path.is_file():
        return None
    try:
        manifest = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise TeastarError(f"{path}: unreadable run manifest ({exc})") from None
    if not isinstance(manifest, dict) or not isinstance(manifest.get("config"), dict):
        raise TeastarError(f"{path}: not a teastar bench run manifest")
    return manifest


def _write_manifest(out: Path, manifest: dict[str, Any]) -> None:
    text = json.dumps(manifest, indent=2) + "\n"
    write_atomically(out / MANIFEST, lambda tmp: tmp.write_text(text))


@dataclass(frozen=True)
class BenchSettings:
    """A run's settings, as fixed by the folder's first run."""

    runs: int
    time_limit: float
    seed: int
    memory_limit: float = DEFAULT_MEMORY_MB


def resolve_settings(
    out: Path,
    problem: Problem,
    planner_set: PlannerSet,
    runs: int | None,
    time_limit: float | None,
    seed: int | None,
) -> tuple[BenchSettings, dict[str, Any] | None]:
    """The settings of a run into ``out``: those asked for, else the folder's (a resume),
    else the problem's defaults and a fresh random seed. Raises TeastarError (naming
    ``run.json``) when the folder holds a run of another problem, planner set or settings."""
    if runs is not None and runs < 1:
        raise TeastarError(f"--runs must be at least 1, got {runs}")
    if time_limit is not None and not (math.isfinite(time_limit) and time_limit > 0):
        raise TeastarError(f"--time must be a positive number of seconds, got {time_limit}")
    if seed is not None and not 0 <= seed < 2**63:
        raise TeastarError(f"--seed must be a non-negative integer below 2^63, got {seed}")
    manifest = read_manifest(out)
    before = manifest["config"] if manifest else {}
    settings = BenchSettings(
        runs=runs if runs is not None else before.get("runs", problem.runs),
        time_limit=float(
            time_limit if time_limit is not None else before.get("time_limit", problem.time_limit)
        ),
        seed=seed if seed is not None else before.get("seed", secrets.randbits(31)),
    )
    if manifest:
        now = _config(problem, planner_set, settings)
        changed = [key for key in now if key in before and before[key] != now[key]]
        if changed:
            raise TeastarError(
                f"{Path(out) / MANIFEST}: this folder holds a run with another "
                f"{', '.join(changed)}; rerun with the same ones or choose another --out"
            )
    return settings, manifest


def _config(problem: Problem, planner_set: PlannerSet, s: BenchSettings) -> dict[str, Any]:
    return {
        "problem": problem.name,
        "map": problem.map_path.name,
        "map_options": problem.map_options,
        "planner_set": planner_set.name,
        "planners": _planner_specs(planner_set),
        "runs": s.runs,
        "time_limit": s.time_limit,
        "memory_limit": s.memory_limit,
        "seed": s.seed,
    }


def _is_finished(out: Path, entry: dict[str, Any] | None, case: Case) -> bool:
    return bool(
        entry
        and entry.get("status") == "done"
        and entry.get("start") == list(case.start)
        and entry.get("goal") == list(case.goal)
        and (out / entry.get("log", "")).is_file()
    )


# -- a whole run ---------------------------------------------------------------------------------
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
    progress: bool = True,
    stream: TextIO | None = None,
) -> BenchOutcome:
    """Run every unfinished case of ``problem`` with ``planner_set`` into ``out`` (logs,
    ``run.json``), then merge all finished logs into ``out/benchmark.db``.

    ``runs``, ``time_limit`` and ``seed`` default to the folder's earlier run, else to the
    problem's values and a random seed. Raises TeastarError for bad settings or a folder
    holding another run, before any experiment starts.
    """
    t0 = time.perf_counter()
    if workers < 1:
        raise TeastarError(f"--workers must be at least 1, got {workers}")
    if scheduler and workers > 1:
        raise TeastarError("choose --workers or --scheduler, not both")
    for case in problem.cases:
        if not case.name or any(c.isspace() for c in case.name):
            # OMPL's log reader keeps only the last word of an experiment's name
            raise TeastarError(f"{problem.source}: case {case.name!r}: a case name has no spaces")
    names = [log_name(case.name) for case in problem.cases]
    if len(set(names)) != len(names):
        raise TeastarError(f"{problem.source}: two cases share the log name of one file")
    out = Path(out)
    settings, manifest = resolve_settings(out, problem, planner_set, runs, time_limit, seed)
    manifest = manifest or {"format": 1, "experiments": {}, "invocations": []}
    manifest["config"] = _config(problem, planner_set, settings)
    entries: dict[str, Any] = manifest.setdefault("experiments", {})

    outcome = BenchOutcome(out=out, db=None, seed=settings.seed)
    bare = dataclasses.replace(problem, cases=())  # each task carries its own case only
    tasks = []
    for case in problem.cases:
        if _is_finished(out, entries.get(case.name), case):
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
            )
        )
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
    (out / LOGS).mkdir(parents=True, exist_ok=True)
    _write_manifest(out, manifest)

    bar = Progress(len(tasks), sum(t.total_runs for t in tasks), stream, enabled=progress)
    by_case = {t.case.name: t for t in tasks}
    try:
        grid_map = problem.load_map() if tasks else None
        for result in execute(tasks, grid_map, workers=workers, scheduler=scheduler, progress=bar):
            task = by_case[result.case]
            if isinstance(result, ExperimentFailure):
                entries[result.case] = {"status": "failed", "error": result.error, "at": _now()}
                outcome.failed[result.case] = result.error
                bar.experiment_done(result.case, task.total_runs, f"FAILED: {result.error}")
            else:
                _store(out, task, result, entries)
                outcome.ran.append(result.case)
                bar.experiment_done(result.case, task.total_runs, f"{result.wall_s:.1f} s")
            _write_manifest(out, manifest)
    finally:
        bar.close()
        invocation["finished"] = _now()
        invocation["ran"] = list(outcome.ran)
        invocation["failed"] = dict(outcome.failed)
        _write_manifest(out, manifest)

    logs = [
        out / entries[case.name]["log"]
        for case in problem.cases
        if _is_finished(out, entries.get(case.name), case)
    ]
    if logs:
        outcome.db = build_database(logs, out / DB_NAME)
    outcome.wall_s = time.perf_counter() - t0
    return outcome


def _store(
    out: Path, task: ExperimentTask, result: ExperimentResult, entries: dict[str, Any]
) -> None:
    """Write an experiment's paths, then its log (the log's presence marks it finished)."""
    stem = log_name(task.case.name)
    paths_text = json.dumps(result.paths) + "\n"
    write_atomically(out / LOGS / f"{stem}.paths.json", lambda tmp: tmp.write_text(paths_text))
    write_atomically(out / LOGS / f"{stem}.log", lambda tmp: tmp.write_text(result.log_text))
    entries[task.case.name] = {
        "status": "done",
        "log": f"{LOGS}/{stem}.log",
        "paths": f"{LOGS}/{stem}.paths.json",
        "seed": result.seed,
        "start": list(task.case.start),
        "goal": list(task.case.goal),
        "wall_s": round(result.wall_s, 4),
        "worker": result.worker,
        "at": _now(),
    }


def read_paths(out: str | Path, case: str) -> dict[str, dict[str, Any]]:
    """Each planner's median-length path of ``case`` (label -> run, length, path), as
    `run_experiment` kept it; empty when there is none."""
    path = Path(out) / LOGS / f"{log_name(case)}.paths.json"
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return {}


__all__ = [
    "BenchOutcome",
    "BenchSettings",
    "ExperimentFailure",
    "ExperimentResult",
    "ExperimentTask",
    "Progress",
    "execute",
    "experiment_seed",
    "log_name",
    "read_manifest",
    "read_paths",
    "resolve_settings",
    "run_bench",
    "run_experiment",
]
