"""`teastar arena DIR`: a benchmark database in Planner Arena, served on this machine only.

Planner Arena (the ``plannerarena`` package on PyPI, the optional extra ``arena``) is a Shiny
app (``plannerarena.app:app``, an ASGI application) that reads the database named by its
module-level ``DATABASE`` on every page load (its default comes from the environment at
import), so we set that attribute, leave the environment alone, and run the app with
uvicorn, which Shiny depends on. The host is always 127.0.0.1: the app also accepts database
uploads, which nobody else on the network should be able to make.
"""

from __future__ import annotations

import socket
from pathlib import Path
from typing import Any

from teastar_ompl.bench.database import DB_NAME
from teastar_ompl.errors import TeastarError

HOST = "127.0.0.1"
DEFAULT_PORT = 8888


def find_database(path: str | Path) -> Path:
    """The database of a benchmark folder (``DIR/benchmark.db``) or a ``.db`` file itself."""
    path = Path(path)
    db = path / DB_NAME if path.is_dir() else path
    if not db.is_file():
        if path.is_dir():
            raise TeastarError(f"{path}: no {DB_NAME} here (run teastar bench into it first)")
        raise TeastarError(f"{path}: no such benchmark folder or database")
    with open(db, "rb") as f:
        if f.read(16) != b"SQLite format 3\x00":
            raise TeastarError(f"{db}: not an SQLite database")
    return db


def load_app(db: Path) -> Any:
    """Planner Arena's app (a ``shiny.App``), reading ``db``."""
    try:
        import plannerarena.app as arena
    except ImportError as exc:
        raise TeastarError(
            f"Planner Arena is not installed ({exc.name}): pip install 'teastar-ompl[arena]'"
        ) from None
    arena.DATABASE = str(db)  # the module may have been imported before, with another one
    return arena.app


def check_port(port: int) -> None:
    """TeastarError unless ``port`` on 127.0.0.1 is free (uvicorn would log the clash and exit
    the process; say it in one line instead)."""
    if not 0 < port < 65536:
        raise TeastarError(f"--port must be between 1 and 65535, got {port}")
    with socket.socket() as probe:
        try:
            probe.bind((HOST, port))
        except OSError as exc:
            raise TeastarError(f"cannot serve on {HOST}:{port}: {exc.strerror}") from None


def serve(db: str | Path, port: int = DEFAULT_PORT) -> None:
    """Serve ``db`` in Planner Arena on http://127.0.0.1:``port``/ until interrupted."""
    app = load_app(find_database(db).resolve())
    check_port(port)
    import uvicorn

    uvicorn.run(app, host=HOST, port=port, log_level="warning")


__all__ = ["DEFAULT_PORT", "HOST", "check_port", "find_database", "load_app", "serve"]
