"""TEA* and grid A* as OMPL planners, with pixel-exact validity checking.

`make_setup` and `set_query` build an OMPL `SimpleSetup` on a `GridMap`; `TEAstar` and
`GridAstar` are `ompl.base.Planner` subclasses that run wherever OMPL planners run
(`SimpleSetup`, `ompl.tools.Benchmark`); `registry.make_planner` builds them and OMPL's own
geometric planners by name; `experiment.record_extras` puts their settings and per-run extras
into a Benchmark's results.

Importing this package lowers OMPL's log level from its default (debug) to warnings, unless
the caller has already chosen a level other than debug.
"""

import ompl.util as _ou

if _ou.getLogLevel() in (_ou.LOG_DEBUG, _ou.LOG_DEV1, _ou.LOG_DEV2):
    _ou.setLogLevel(_ou.LOG_WARN)

from teastar_ompl.planners.grid_astar import GridAstar
from teastar_ompl.planners.grid_planner import GridPlanner
from teastar_ompl.planners.space import make_setup, set_query
from teastar_ompl.planners.teastar import TEAstar
from teastar_ompl.planners.validity import PixelMotionValidator, PixelValidityChecker

__all__ = [
    "GridAstar",
    "GridPlanner",
    "PixelMotionValidator",
    "PixelValidityChecker",
    "TEAstar",
    "make_setup",
    "set_query",
]
