"""The floor planner the solve-time benchmarks measure ours against: a sibling module, as
`_common` is."""

from __future__ import annotations

from time import perf_counter as clock

import numpy as np
import ompl.base as ob
import ompl.geometric as og

from teastar_ompl.planners.state_buffer import StateBuffer


class FloorPlanner(ob.Planner):
    """The least any Python planner does: read its start (`nextStart`, which calls the
    validity checker back) and goal state, add a path of ``n`` states (the start, n - 2
    copies of the goal and the goal, filled by a `StateBuffer` as ours are) and return
    EXACT_SOLUTION; each call's own time goes to ``own``. Inside a Benchmark this is the floor
    under any planner written in Python against this wheel. With ``sweep`` bytes, the solve
    first writes to every cache line of an array that large, outside its own time, as a
    search through a workspace of that size would (ours subtract the search's time)."""

    def __init__(self, si: ob.SpaceInformation, n: int, sweep: np.ndarray | None = None) -> None:
        swept = 0 if sweep is None else sweep.nbytes
        super().__init__(si, f"Floor{n}s{swept >> 20}")
        self.n = n
        self.key = (n, swept)
        self._si = si
        self.buffer = StateBuffer(si, n)
        self.sweep = sweep
        self.own: list[float] = []

    def solve(self, ptc: ob.PlannerTerminationCondition) -> ob.PlannerStatus:
        if self.sweep is not None:
            self.sweep[::8] += 1.0  # one write a 64-byte line
        t0 = clock()
        status = ob.PlannerStatus.EXACT_SOLUTION
        try:
            pdef = self.getProblemDefinition()
            pis = self.getPlannerInputStates()
            pis.restart()
            start, goal = pis.nextStart(), pdef.getGoal().getState()
            rows = self.buffer.rows
            rows[0] = start[0], start[1]
            rows[1 : self.n] = goal[0], goal[1]
            path = og.PathGeometric(self._si, self.buffer.states(self.n))
            pdef.addSolutionPath(path, False, 0.0, self.getName())
        except Exception:  # raising into C++ would abort the process
            status = ob.PlannerStatus.CRASH
        self.own.append(clock() - t0)
        return ob.PlannerStatus(status)


__all__ = ["FloorPlanner"]
