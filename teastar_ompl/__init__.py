"""teastar-ompl: the time-efficient A* (TEA*) grid planner in OMPL."""

__version__ = "0.1.0"
