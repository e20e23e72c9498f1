"""numba's on-disk cache, made to notice an edit to any kernel file.

numba stamps a cached function with its own file only, but the machine code it caches holds
the code of every kernel it calls (inlined or compiled in): `solve_many`'s loop holds A*'s,
JPS's and the line walk's, TEA*'s switching point the line walk's. An edit to a callee's file
would leave the caller running stale code. Here every function of this package's files is
stamped with all of them, so any edit recompiles them all (once, tens of seconds; an installed
package never changes, so its cache is never invalidated).

This reaches into numba's cache locators (``numba.core.caching``): with a numba without them
nothing changes, and numba's own stamps apply. Kernel modules take ``njit`` from here, so the
locator is in place before the first of them is decorated.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from numba import njit

_HERE = Path(__file__).resolve().parent
_installed = False


def watch_package() -> None:
    """Install the locator (once per process), before any kernel of ours is compiled."""
    global _installed
    if _installed:
        return
    _installed = True
    try:
        from numba.core import caching

        bases = (caching.UserProvidedCacheLocator, caching.InTreeCacheLocator)
        classes = caching.CacheImpl._locator_classes
    except (ImportError, AttributeError):
        return
    watched = sorted(_HERE.glob("*.py"))

    def locator(base: type) -> type:
        class PackageLocator(base):
            @classmethod
            def from_function(cls, py_func: Any, py_file: str) -> Any:
                if Path(py_file).resolve().parent != _HERE:
                    return None  # not ours: numba's own locators decide
                return super().from_function(py_func, py_file)

            def get_source_stamp(self) -> Any:
                stamps = tuple((os.stat(p).st_mtime, os.stat(p).st_size) for p in watched)
                return super().get_source_stamp(), stamps

        return PackageLocator

    classes[:0] = [locator(base) for base in bases]


watch_package()

__all__ = ["njit", "watch_package"]
