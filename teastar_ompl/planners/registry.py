"""Planner names -> factories, for ours and OMPL's bound geometric planners.

``PLANNER_FACTORIES[name](si, **settings)`` builds a planner; `make_planner` does the same with
one-line `SettingError`s for an unknown planner or setting. Settings of our planners are their
keyword arguments; a setting ``foo_bar`` of an OMPL planner calls its ``setFooBar`` (e.g.
``range`` -> ``setRange``, ``goal_bias`` -> ``setGoalBias``; camelCase ``goalBias`` works too).

Left out: OMPL's ``AORRTC``, which segfaults on grid maps in the OMPL 2.0.1 wheel.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from typing import Any

import ompl.base as ob
import ompl.geometric as og

from teastar_ompl.errors import SettingError
from teastar_ompl.planners.grid_astar import GridAstar
from teastar_ompl.planners.grid_jps import GridJPS
from teastar_ompl.planners.grid_theta import GridThetaStar
from teastar_ompl.planners.teastar import TEAstar

PlannerFactory = Callable[..., ob.Planner]

#: OMPL geometric planners offered by name (all bound in the 2.0.1 wheel and tested on grids).
OMPL_PLANNERS = (
    "RRTstar",
    "RRTConnect",
    "RRT",
    "PRM",
    "PRMstar",
    "BITstar",
    "InformedRRTstar",
    "SORRTstar",
    "FMT",
    "BFMT",
    "KPIECE1",
    "BKPIECE1",
    "LBKPIECE1",
)
#: Bound OMPL planners left out, and why.
EXCLUDED = {"AORRTC": "segfaults on grid maps in the OMPL 2.0.1 wheel"}


def _setter_name(setting: str) -> str:
    """``goal_bias`` or ``goalBias`` -> ``setGoalBias``."""
    camel = re.sub(r"_([a-z0-9])", lambda m: m.group(1).upper(), setting)
    return "set" + camel[:1].upper() + camel[1:]


def _ompl_factory(name: str) -> PlannerFactory:
    cls = getattr(og, name)

    def build(si: ob.SpaceInformation, **settings: Any) -> ob.Planner:
        planner = cls(si)
        for key, value in settings.items():
            setter = getattr(planner, _setter_name(key), None)
            if setter is None:
                raise SettingError(f"{name}: unknown setting {key!r} (no {_setter_name(key)})")
            try:
                setter(value)
            except (TypeError, ValueError, RuntimeError) as exc:  # OMPL's refusals too
                first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
                raise SettingError(f"{name}: bad setting {key}={value!r}: {first}") from None
        return planner

    build.__name__ = f"make_{name}"
    build.__doc__ = f"OMPL's {name}, with settings applied through its setters."
    return build


PLANNER_FACTORIES: dict[str, PlannerFactory] = {
    "TEAstar": TEAstar,
    "GridAstar": GridAstar,
    "GridJPS": GridJPS,
    "GridThetaStar": GridThetaStar,
    **{name: _ompl_factory(name) for name in OMPL_PLANNERS if hasattr(og, name)},
}


def make_planner(name: str, si: ob.SpaceInformation, **settings: Any) -> ob.Planner:
    """The planner called ``name`` on ``si``, with ``settings``.

    Raises:
        SettingError: one line, for an unknown planner or an unknown or bad setting.
    """
    factory = PLANNER_FACTORIES.get(name)
    if factory is None:
        hint = f" ({EXCLUDED[name]})" if name in EXCLUDED else ""
        choices = ", ".join(PLANNER_FACTORIES)
        raise SettingError(f"unknown planner {name!r}{hint}; choose from {choices}")
    return factory(si, **settings)
