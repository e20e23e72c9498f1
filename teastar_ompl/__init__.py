"""teastar-ompl: the time-efficient A* (TEA*) grid planner in OMPL."""

from __future__ import annotations

from typing import Any

__version__ = "0.1.0"

# The OMPL side, loaded on first use (PEP 562) so `import teastar_ompl` does not import OMPL.
_OMPL_EXPORTS = ("GridAstar", "GridJPS", "GridThetaStar", "TEAstar", "make_setup", "set_query")
__all__ = ["__version__", *_OMPL_EXPORTS]


def __getattr__(name: str) -> Any:
    if name in _OMPL_EXPORTS:
        from teastar_ompl import planners

        return getattr(planners, name)
    raise AttributeError(f"module 'teastar_ompl' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), *_OMPL_EXPORTS])
