"""Where experiments run: in this process, each in a fresh process of its own, or on a Dask
cluster. Each backend yields the experiments' outcomes as they finish.

Processes: every experiment gets a fresh spawned process (never fork: it would copy OMPL's and
numba's threads' state), at most ``workers`` at a time. A fresh process per experiment is the
memory ceiling of a long run: some OMPL planners (BIT* in the 2.0.1 wheel) never free their
SpaceInformation, and a process's memory returns whole when it ends. A worker dies with its
parent (Linux's parent-death signal), so a killed run leaves no process behind; an
interrupted one stops its workers before it returns.

Dask workers need teastar-ompl installed, nothing else: the map is sent to each worker once
and the logs come back to the calling process, so no shared file system is assumed.
"""

from __future__ import annotations

import contextlib
import ctypes
import multiprocessing as mp
import os
import queue as queue_mod
import signal
import sys
from collections.abc import Iterator, Sequence
from typing import Any

from teastar_ompl.bench.experiment import (
    ExperimentFailure,
    ExperimentResult,
    ExperimentTask,
    Outcome,
    run_experiment,
)
from teastar_ompl.bench.progress import Progress
from teastar_ompl.errors import TeastarError
from teastar_ompl.maps.grid_map import GridMap

#: How long to wait for a Dask scheduler before saying it cannot be reached.
DASK_CONNECT_TIMEOUT = "10s"
#: Planners whose objects the OMPL 2.0.1 wheel never frees: with them in a set, even a serial
#: run puts each experiment in a process of its own.
LEAKING_PLANNERS = frozenset({"BITstar"})
_PR_SET_PDEATHSIG = 1


def failure(task: ExperimentTask, exc: BaseException | str) -> ExperimentFailure:
    """An experiment that raised (or whose process died), in one line."""
    if isinstance(exc, str):
        return ExperimentFailure(task.case.name, exc)
    first = (str(exc).splitlines() or [""])[0]
    return ExperimentFailure(task.case.name, f"{type(exc).__name__}: {first}".rstrip(": "))


# -- in this process -----------------------------------------------------------------------------
def _serial(
    tasks: Sequence[ExperimentTask], grid_map: GridMap, progress: Progress
) -> Iterator[Outcome]:
    for task in tasks:
        try:
            yield run_experiment(task, grid_map, on_run=progress.run_done)
        except Exception as exc:  # as a process reports it: this experiment failed, go on
            yield failure(task, exc)


# -- a fresh process per experiment --------------------------------------------------------------
def _die_with_parent() -> None:
    """Ask Linux to kill this process when its parent dies (no-op elsewhere)."""
    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)


def _child(task: ExperimentTask, grid_map: GridMap, results: Any, log_level: Any) -> None:
    """A worker process: run one experiment, report its runs and its outcome, exit."""
    import ompl.util as ou

    _die_with_parent()
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides about Ctrl-C
    ou.setLogLevel(log_level)  # as the parent's: a spawned process starts afresh
    try:
        outcome: Outcome = run_experiment(task, grid_map, on_run=lambda: results.put(("run",)))
    except Exception as exc:
        outcome = failure(task, exc)
    results.put(("done", outcome))
    results.close()
    results.join_thread()  # the outcome is in the pipe
    # No interpreter teardown: nanobind would report the objects OMPL's wheel never frees.
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)


def _processes(
    tasks: Sequence[ExperimentTask], grid_map: GridMap, workers: int, progress: Progress
) -> Iterator[Outcome]:
    import ompl.util as ou

    ctx = mp.get_context("spawn")
    results = ctx.Queue()
    log_level = ou.getLogLevel()  # an enum that pickles
    waiting = list(tasks)
    running: dict[str, tuple[Any, ExperimentTask]] = {}
    reported: set[str] = set()
    try:
        while waiting or running:
            while waiting and len(running) < workers:
                task = waiting.pop(0)
                process = ctx.Process(
                    target=_child, args=(task, grid_map, results, log_level), daemon=True
                )
                process.start()
                running[task.case.name] = (process, task)
            try:
                message = results.get(timeout=0.2)
            except queue_mod.Empty:
                message = None
            if message is not None and message[0] == "run":
                progress.run_done()
            elif message is not None:
                outcome = message[1]
                reported.add(outcome.case)
                yield outcome
            for case, (process, task) in list(running.items()):
                if case in reported:
                    process.join()
                    del running[case]
                elif not process.is_alive() and results.empty():
                    # it ended without a word: a crash in C++ (segfault, abort)
                    del running[case]
                    yield failure(task, f"worker process died (exit code {process.exitcode})")
    finally:  # interrupted, or the consumer stopped: end the workers now
        for process, _ in running.values():
            if process.is_alive():
                process.terminate()
        for process, _ in running.values():
            process.join(timeout=5)
            if process.is_alive():
                process.kill()
        results.close()
        results.join_thread()


# -- on a Dask cluster ---------------------------------------------------------------------------
def _dask_experiment(task: ExperimentTask, grid_map: GridMap) -> ExperimentResult:
    return run_experiment(task, grid_map)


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
        shared_map = client.scatter(grid_map, broadcast=True)  # once per worker
        futures = {
            client.submit(_dask_experiment, task, shared_map, pure=False): task for task in tasks
        }
        for future in as_completed(futures):
            task = futures[future]
            try:
                yield future.result()
            except Exception as exc:  # a worker's error, or a worker that died (KilledWorker)
                yield failure(task, exc)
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
    """Run ``tasks`` here (``workers`` 1, unless a planner leaks), each in a fresh process
    (``workers`` > 1: that many at a time), or on the Dask scheduler at ``scheduler``; yields
    each experiment's outcome as it finishes."""
    progress = progress or Progress(0, 0, enabled=False)
    if not tasks:
        return iter(())
    if scheduler:
        return _dask(tasks, grid_map, scheduler, progress)
    leaks = any(spec.type in LEAKING_PLANNERS for task in tasks for spec in task.planners)
    if workers > 1 or leaks:
        return _processes(tasks, grid_map, workers, progress)
    return _serial(tasks, grid_map, progress)


__all__ = ["DASK_CONNECT_TIMEOUT", "LEAKING_PLANNERS", "execute", "failure"]
