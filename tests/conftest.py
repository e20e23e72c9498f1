"""What the tests share: where the test data lives, and a database query helper.

Test modules import these directly (``from conftest import DATA``): pytest puts this folder
on the import path.
"""

from __future__ import annotations

import contextlib
import sqlite3
from pathlib import Path

#: The repository's root (its README, maps/, planners/, notebooks/).
ROOT = Path(__file__).resolve().parents[1]
#: Moving AI maps and scenario files the tests carry (ODC-By, see its README).
DATA = Path(__file__).resolve().parent / "data" / "movingai"
#: ROS map_server maps the tests carry (Apache-2.0, see its README).
ROS_MAPS = Path(__file__).resolve().parent / "data" / "ros-maps"
#: The bundled maps and problem files.
MAPS = ROOT / "maps"
#: Benchmark data beside the repository on the developers' machines (absent in CI clones).
SHARED = ROOT.parent / "shared" / "benchdata"


def rows(db: Path, sql: str, *params: object) -> list[tuple]:
    """The rows of ``sql`` on the SQLite database ``db``."""
    with contextlib.closing(sqlite3.connect(db)) as conn:
        return conn.execute(sql, params).fetchall()
