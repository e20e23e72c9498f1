"""What the benchmark scripts share: the machine line of a report, the code's revision, and
writing a generated block between two markers of a markdown file.

A sibling module, not a package (benchmarks/ is none): each script puts its own folder on
``sys.path`` before importing it.
"""

from __future__ import annotations

import os
import platform
import subprocess
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def cpu_model() -> str:
    """The CPU's model name (from /proc/cpuinfo, else lscpu, else platform)."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    try:
        lscpu = subprocess.run(["lscpu"], capture_output=True, text=True, check=True).stdout
        for line in lscpu.splitlines():
            if "Model name" in line:
                return line.split(":", 1)[1].strip()
    except (OSError, subprocess.CalledProcessError):
        pass
    return platform.processor() or platform.machine() or "unknown CPU"


def machine(extra: Sequence[str] = ()) -> str:
    """One line on the hardware and software of a run: cores, CPU, Python, numpy, then
    ``extra`` (such as ``"numba 0.60.0"``)."""
    versions = [f"Python {platform.python_version()}", f"numpy {np.__version__}", *extra]
    return f"{os.cpu_count()} cores, {cpu_model()}; {', '.join(versions)}"


def revision(paths: Sequence[str] = ()) -> str:
    """The repository's short commit, flagged when ``paths`` (or, with none, anything) hold
    uncommitted edits; ``"unknown (no git)"`` outside a repository."""

    def git(*args: str) -> str:
        return subprocess.run(
            ["git", "-C", str(ROOT), *args], capture_output=True, text=True, check=True
        ).stdout.strip()

    try:
        head = git("rev-parse", "--short", "HEAD")
        dirty = git("status", "--porcelain", "--", *paths)
    except (OSError, subprocess.CalledProcessError):
        return "unknown (no git)"
    if not dirty:
        return head
    return f"{head} + uncommitted edits" + (f" in {', '.join(paths)}" if paths else "")


def write_between(
    path: Path, begin: str, end: str, block: str, missing: Callable[[str], str]
) -> None:
    """Put ``block`` between the lines ``begin`` and ``end`` of the file at ``path``, keeping
    everything around them; if the markers are not there, write ``missing(text)`` instead
    (``text``: the file's content, empty for a new file), which should place them."""
    text = path.read_text() if path.is_file() else ""
    if begin in text and end in text:
        head, rest = text.split(begin, 1)
        text = f"{head}{begin}\n{block}\n{end}{rest.split(end, 1)[1]}"
    else:
        text = missing(text)
    path.write_text(text)


def write_section(path: Path, begin: str, end: str, block: str, intro: str) -> None:
    """`write_between`, appending ``intro`` (a heading and its text) and the markers to the
    end of the file when they are not there yet."""
    write_between(
        path, begin, end, block, lambda text: f"{text.rstrip()}\n\n{intro}{begin}\n{block}\n{end}\n"
    )
