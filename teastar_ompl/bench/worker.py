"""The body of a benchmark worker process (`backends`).

This module imports nothing heavy at the top, so that a spawned worker asks to die with its
parent within milliseconds of starting, before it loads numba, OMPL or the map (seconds): a
parent killed while its workers start must not leave them behind. The map and the log level
come through the inbox, after that.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import sys
from typing import Any

_PR_SET_PDEATHSIG = 1


def die_with_parent(parent: int) -> None:
    """Ask Linux to kill this process when its parent dies (no-op elsewhere); exit at once
    if the parent died before we asked."""
    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
    if os.getppid() != parent:
        os._exit(1)


def main(wid: int, parent: int, inbox: Any, results: Any, max_tasks: int) -> None:
    """Run the experiments the inbox hands over (after the map and the log level), at most
    ``max_tasks``; report each one's runs and outcome on ``results``; then exit."""
    die_with_parent(parent)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides about Ctrl-C
    import ompl.util as ou

    from teastar_ompl.bench.experiment import failure, run_experiment

    grid_map, log_level = inbox.get()
    ou.setLogLevel(log_level)  # as the parent's: a spawned process starts afresh
    for _ in range(max_tasks):
        task = inbox.get()
        if task is None:
            break
        try:
            outcome = run_experiment(task, grid_map, on_run=lambda: results.put(("run", wid)))
        except Exception as exc:
            outcome = failure(task, exc)
        results.put(("done", wid, outcome))
    results.close()
    results.join_thread()  # everything sent is in the pipe
    # No interpreter teardown: nanobind would report the objects OMPL's wheel never frees.
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)


__all__ = [
    "die_with_parent",
    "main",
]
