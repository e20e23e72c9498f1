"""Whether OMPL's log reader can read a Benchmark log: its reads, mirrored without acting.

``ompl.tools.readBenchmarkLog`` trusts every count a log declares: it loops forever on a
multi-line block without its end mark, reads past the end for a count larger than the lines
left (``99999999 common properties``), and raises a bare ValueError, IndexError or SQLite
error on a count that is not a number, a negative one (``-5 runs``), a short line or a run
with the wrong number of values. `log_damage` walks a log the way that reader does (OMPL
2.0.1's ``_benchmark_statistics.py``, non-MoveIt format) and says what it would trip on, so
that a damaged log is run again instead of reaching it.
"""

from __future__ import annotations

import re

_WHOLE = re.compile(r"[0-9]{1,9}")
_SIGNED = re.compile(r"[-+]?[0-9]{1,18}")
# Digits, then an optional fraction: one way to match, so a failed match is linear in the
# line's length (``[0-9]+\.?[0-9]*`` splits a run of digits every way before it fails).
_NUMBER = re.compile(r"[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][-+]?[0-9]+)?|[-+]?(?:inf|nan)")


class _Damaged(Exception):
    """What the reader would trip on (the message)."""


class _Lines:
    """The log's lines with a read position, as the reader's file object has."""

    def __init__(self, lines: list[str]) -> None:
        self.lines = lines
        self.at = 0

    def next(self) -> str:
        if self.at >= len(self.lines):
            raise _Damaged("cut short (the reader would read past its end)")
        self.at += 1
        return self.lines[self.at - 1]

    def where(self) -> str:
        return f"line {self.at}"

    def value(self, index: int, expected: dict[int, str], required: str = "") -> str | None:
        """``readLogValue``: the token at ``index`` when the tokens at ``expected``'s
        positions are those words; else the line is put back (None, or _Damaged when
        ``required`` names the value)."""
        start = self.at
        tokens = self.next().split()
        try:
            if any(tokens[k] != word for k, word in expected.items()):
                self.at = start
                if required:
                    raise _Damaged(f"line {start + 1}: no {required} line")
                return None
            return tokens[index]
        except IndexError:
            raise _Damaged(f"line {start + 1}: a line too short for its place") from None

    def count(self, raw: str | None, what: str) -> int:
        """``raw`` as a count of lines to come: a whole number no larger than the lines
        left."""
        if raw is None:
            return 0
        if not _WHOLE.fullmatch(raw) or int(raw) > len(self.lines) - self.at:
            shown = raw if len(raw) <= 20 else raw[:17] + "..."
            raise _Damaged(f"{self.where()}: {what} count {shown!r} is not within the file")
        return int(raw)

    def leading_count(self, what: str) -> int:
        """``int(readline().split()[0])``."""
        tokens = self.next().split()
        if not tokens:
            raise _Damaged(f"{self.where()}: no {what} count")
        return self.count(tokens[0], what)

    def number(self, index: int, expected: dict[int, str], what: str, pattern: re.Pattern) -> None:
        raw = self.value(index, expected, what)
        if raw is not None and not pattern.fullmatch(raw):
            raise _Damaged(f"{self.where()}: {what} is not a number")

    def block(self, required: bool) -> None:
        """A ``<<<|`` ... ``|>>>`` block (the reader loops forever without its end)."""
        start = self.at
        if not self.next().startswith("<<<|"):
            if required:
                raise _Damaged(f"line {start + 1}: no <<<| block")
            self.at = start
            return
        while not self.next().startswith("|>>>"):
            pass


def log_damage(text: str) -> str | None:
    """What OMPL's log reader would hang or fail on in the log ``text`` (one line, naming
    the line), or None when it reads the log to its end."""
    r = _Lines(text.splitlines())
    try:
        r.value(0, {1: "version"})
        r.value(-1, {0: "Experiment"}, "experiment name")
        for _ in range(
            r.count(r.value(0, {-2: "experiment", -1: "properties"}), "experiment property")
        ):
            if " = " not in r.next():
                raise _Damaged(f"{r.where()}: an experiment property without ' = '")
        r.value(-1, {0: "Running"}, "host name")
        if not r.next().startswith("Starting"):
            raise _Damaged(f"{r.where()}: no 'Starting at' line")
        r.block(required=True)
        r.block(required=False)
        r.value(0, {-2: "random", -1: "seed"}, "random seed")
        r.number(0, {-3: "seconds", -2: "per", -1: "run"}, "time limit", _NUMBER)
        r.number(0, {-3: "MB", -2: "per", -1: "run"}, "memory limit", _NUMBER)
        runs = r.value(0, {-3: "runs", -2: "per", -1: "planner"})
        if runs is not None and not _SIGNED.fullmatch(runs):
            raise _Damaged(f"{r.where()}: runs per planner is not a whole number")
        r.number(0, {-3: "collect", -2: "the", -1: "data"}, "total time", _NUMBER)
        for _ in range(r.count(r.value(0, {-2: "enum"}), "enum")):
            r.next()
        for _ in range(r.count(r.value(0, {-1: "planners"}, "planner count"), "planner")):
            _planner(r)
    except _Damaged as exc:
        return str(exc)
    return None


def _planner(r: _Lines) -> None:
    r.next()  # its name
    for _ in range(r.leading_count("common property")):
        r.next()
    properties = r.leading_count("run property")
    for _ in range(properties):
        if not r.next().split():
            raise _Damaged(f"{r.where()}: an empty run property line")
    for _ in range(r.leading_count("run")):
        if len(r.next().split("; ")[:-1]) != properties:
            raise _Damaged(f"{r.where()}: a run without {properties} values")
    following = r.next().strip()
    if following == ".":
        return
    # progress properties, then a line of samples per run, then the "."
    tokens = following.split()
    progress = r.count(tokens[0] if tokens else "", "progress property")
    for _ in range(progress):
        if not r.next().split():
            raise _Damaged(f"{r.where()}: an empty progress property line")
    for _ in range(r.leading_count("progress run")):
        for sample in r.next().split(";")[:-1]:
            if len(sample.split(",")[:-1]) != progress:
                raise _Damaged(f"{r.where()}: a progress sample without {progress} values")
    r.next()


__all__ = ["log_damage"]
