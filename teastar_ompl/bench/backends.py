"""Where experiments run: in this process, each in a fresh process of its own, or on a Dask
cluster. Each backend yields the experiments' outcomes as they finish.

Processes: ``workers`` spawned processes (never fork: it would copy OMPL's and numba's threads'
state) take the experiments one at a time. With a planner that leaks in the set (BIT* in the
OMPL 2.0.1 wheel never frees its SpaceInformation), each experiment gets a fresh process, even
in a serial run: a process's memory returns whole when it ends, so the leak cannot accumulate
over a long run. Otherwise a worker runs experiment after experiment (a process takes a few
seconds to start: numba, OMPL, the kernels). A worker dies with its
parent (Linux's parent-death signal), so a killed run leaves no process behind; an
interrupted one stops its workers before it returns.

Dask workers need teastar-ompl installed, nothing else: the map is sent to each worker once
and the logs come back to the calling process, so no shared file system is assumed.
"""

from __future__ import annotations

import collections
import contextlib
import multiprocessing as mp
import os
import queue as queue_mod
from collections.abc import Iterator, Sequence
from typing import Any

from teastar_ompl.bench.experiment import (
    ExperimentResult,
    ExperimentTask,
    Outcome,
    failure,
    run_experiment,
)
from teastar_ompl.bench.progress import Progress
from teastar_ompl.bench.worker import main as worker_main
from teastar_ompl.errors import SettingError, TeastarError
from teastar_ompl.maps.grid_map import GridMap

#: How long to wait for a Dask scheduler before saying it cannot be reached.
DASK_CONNECT_TIMEOUT = "10s"
#: Planners whose objects the OMPL 2.0.1 wheel never frees: with them in a set, even a serial
#: run puts each experiment in a process of its own.
LEAKING_PLANNERS = frozenset({"BITstar"})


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
class _Worker:
    """A worker process and the experiment it is running (None: idle)."""

    def __init__(
        self, ctx: Any, wid: int, results: Any, setup: tuple[Any, ...], max_tasks: int
    ) -> None:
        self.inbox = ctx.SimpleQueue()
        self.process = ctx.Process(
            target=worker_main,
            args=(wid, os.getpid(), self.inbox, results, max_tasks),
            daemon=True,
        )
        self.process.start()
        self.inbox.put(setup)  # the map and the log level, once the worker is safe
        self.task: ExperimentTask | None = None
        self.left = max_tasks

    def give(self, task: ExperimentTask) -> None:
        self.task = task
        self.left -= 1
        self.inbox.put(task)


def _processes(
    tasks: Sequence[ExperimentTask],
    grid_map: GridMap,
    workers: int,
    progress: Progress,
    tasks_per_worker: int,
) -> Iterator[Outcome]:
    import ompl.util as ou

    ctx = mp.get_context("spawn")
    results = ctx.Queue()
    setup = (grid_map, ou.getLogLevel())  # the log level: an enum that pickles
    pending = collections.deque(tasks)
    pool: dict[int, _Worker] = {}
    next_id = 0
    try:
        while pending or any(w.task is not None for w in pool.values()):
            for worker in pool.values():  # idle workers with experiments left take the next
                if worker.task is None and worker.left > 0 and pending:
                    worker.give(pending.popleft())
            while pending and len(pool) < workers:
                pool[next_id] = worker = _Worker(ctx, next_id, results, setup, tasks_per_worker)
                worker.give(pending.popleft())
                next_id += 1
            try:
                message = results.get(timeout=0.2)
            except queue_mod.Empty:
                message = None
            if message is not None and message[0] == "run":
                progress.run_done()
            elif message is not None:
                _, wid, outcome = message
                worker = pool[wid]
                worker.task = None
                if worker.left == 0:  # done with its share: a fresh one takes over
                    worker.process.join()
                    del pool[wid]
                yield outcome
            for wid, worker in list(pool.items()):
                if not worker.process.is_alive() and results.empty():
                    # it ended without a word: a crash in C++ (segfault, abort)
                    del pool[wid]
                    if worker.task is not None:
                        code = worker.process.exitcode
                        yield failure(worker.task, f"worker process died (exit code {code})")
    finally:  # finished, interrupted, or the consumer stopped: end the workers now
        for worker in pool.values():
            if worker.process.is_alive():
                worker.inbox.put(None)
        for worker in pool.values():
            worker.process.join(timeout=0.5 if worker.task is None else 0)
            if worker.process.is_alive():
                worker.process.terminate()
                worker.process.join(timeout=5)
            if worker.process.is_alive():
                worker.process.kill()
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
        raise SettingError(
            "scheduler needs Dask distributed: pip install 'teastar-ompl[distributed]'",
            setting="scheduler",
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
        # a leaking planner's memory returns whole only when its process ends
        per_worker = 1 if leaks else len(tasks)
        return _processes(tasks, grid_map, workers, progress, per_worker)
    return _serial(tasks, grid_map, progress)


__all__ = ["DASK_CONNECT_TIMEOUT", "LEAKING_PLANNERS", "execute"]
