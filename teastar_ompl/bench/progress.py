"""Progress of a benchmark run on stderr: a one-line bar on a terminal, a line per finished
experiment elsewhere (logs, CI)."""

from __future__ import annotations

import sys
import time
from typing import TextIO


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


__all__ = [
    "Progress",
]
