"""Reading input files and writing result files so that a failure never corrupts what was there.

Every result file is written aside, flushed to disk and renamed over its name, so a crash, a
kill or a power cut leaves either the old file or the new one, never half of one.
"""

from __future__ import annotations

import functools
import os
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

from teastar_ompl.errors import TeastarError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


@functools.cache
def _umask() -> int:
    # os.umask can only be read by setting it; once per process, before any thread of ours.
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _fsync_dir(folder: Path) -> None:
    """Make a rename in ``folder`` durable (no-op where directories cannot be opened)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def write_atomically(path: str | Path, write: Callable[[Path], Any]) -> Path:
    """Call ``write(tmp)`` on a temporary file beside ``path``, flush it to disk, then rename
    it over ``path``, so a failure never leaves a half-written file where a good one was.

    The file gets the permissions the umask gives a new file (``mkstemp`` alone would make
    it private to its owner).
    """
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(
            dir=path.parent, prefix=temporary_prefix(path), suffix=path.suffix
        )
    except OSError as exc:
        raise _naming(exc, path) from None
    os.close(fd)
    try:
        write(Path(tmp))
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException as exc:
        Path(tmp).unlink(missing_ok=True)
        if isinstance(exc, OSError):  # a full disk: say which file could not be written
            raise _naming(exc, path) from None
        raise
    _fsync_dir(path.parent)
    return path


def temporary_prefix(path: Path) -> str:
    """How the temporary files `write_atomically` makes beside ``path`` begin."""
    return f".{path.name}."


def _naming(exc: OSError, path: Path) -> OSError:
    """``exc`` with ``path`` as its file name (a temporary file's name says nothing)."""
    return OSError(exc.errno, exc.strerror or str(exc), str(path))


def write_text_atomically(path: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` as `write_atomically` does."""
    return write_atomically(path, lambda tmp: tmp.write_text(text, encoding="utf-8"))


def read_input(path: Path, error: type[TeastarError], text: bool = True) -> Any:
    """An input file's text (UTF-8), or its bytes; ``error`` ("<path>: ...", one line) for a
    missing or unreadable file, a folder, or text that is not UTF-8."""
    try:
        data = Path(path).read_bytes()
        return data.decode("utf-8") if text else data
    except FileNotFoundError:
        raise error(f"{path}: no such file") from None
    except IsADirectoryError:
        raise error(f"{path}: cannot read: is a directory") from None
    except OSError as exc:
        raise error(f"{path}: cannot read: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise error(f"{path}: not a UTF-8 text file") from None


def read_toml(
    path: Path, error: type[TeastarError], keys: set[str] | None = None
) -> dict[str, Any]:
    """A TOML file as a dict; ``error`` naming the file for a missing, unreadable or malformed
    one, or for top-level keys outside ``keys`` (when given)."""
    try:
        doc = tomllib.loads(read_input(path, error))
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{path}: malformed TOML: {exc}") from None
    unknown = sorted(set(doc) - keys) if keys is not None else []
    if unknown:
        raise error(f"{path}: unknown key(s) {', '.join(unknown)}")
    return doc
