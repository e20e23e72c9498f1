"""Many threads planning on one map: each thread searches its own workspace, so every answer
equals the serial one, and `solve_many` splits a batch over threads with the same results."""

from __future__ import annotations

import faulthandler
import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from conftest import DATA

from teastar_ompl.maps import GridMap
from teastar_ompl.maps.scenarios import read_scenarios
from teastar_ompl.planning import plan, search_grid
from teastar_ompl.search import AstarSearch, warm_up
from teastar_ompl.search.batch import solve_many

THREADS = 4
PLANNERS = (("astar", {}), ("jps", {}), ("teastar", {}), ("teastar", {"search": "jps"}))


@pytest.fixture(scope="module")
def random_map() -> tuple[GridMap, list[tuple[tuple[float, float], tuple[float, float]]]]:
    grid_map = GridMap.load(DATA / "random512-10-0.map")
    scenarios = read_scenarios(DATA / "random512-10-0.map.scen")[::8][:200]
    queries = [(grid_map.cell_center(*s.start), grid_map.cell_center(*s.goal)) for s in scenarios]
    warm_up()
    return grid_map, queries


def _in_threads(task: Callable[[int], list[float]], timeout: float = 120.0) -> list[list[float]]:
    """``task(k)`` for k in range(THREADS), all at once; fails (with every thread's stack on
    stderr) instead of hanging."""
    faulthandler.dump_traceback_later(timeout, exit=True)
    try:
        with ThreadPoolExecutor(THREADS) as pool:
            return list(pool.map(task, range(THREADS)))
    finally:
        faulthandler.cancel_dump_traceback_later()


@pytest.mark.parametrize(("planner", "settings"), PLANNERS)
def test_plan_in_threads_equals_serial(random_map, planner, settings) -> None:
    grid_map, queries = random_map

    def lengths(k: int = 0) -> list[float]:
        order = queries[k:] + queries[:k]  # each thread at another query at a time
        out = [plan(grid_map, a, b, planner, **settings).length for a, b in order]
        return out[-k:] + out[:-k] if k else out

    serial = lengths()
    for answers in _in_threads(lengths):
        assert answers == serial


def test_each_thread_has_its_own_workspace(random_map) -> None:
    grid = search_grid(random_map[0])
    here = grid.workspace
    there: list[object] = []
    t = threading.Thread(target=lambda: there.append(grid.workspace))
    t.start()
    t.join()
    assert there[0] is not here and grid.workspace is here


def test_a_search_is_stepped_in_its_own_thread(random_map) -> None:
    grid_map = random_map[0]
    scenario = read_scenarios(DATA / "random512-10-0.map.scen")[-1]
    search = AstarSearch(search_grid(grid_map), scenario.start, scenario.goal)
    errors: list[BaseException] = []

    def step() -> None:
        try:
            search.step()
        except RuntimeError as exc:
            errors.append(exc)

    t = threading.Thread(target=step)
    t.start()
    t.join()
    assert len(errors) == 1 and "thread that started it" in str(errors[0])


@pytest.mark.parametrize(("planner", "settings"), PLANNERS)
def test_solve_many_in_threads_equals_one_thread(random_map, planner, settings) -> None:
    grid_map = random_map[0]
    scenarios = read_scenarios(DATA / "random512-10-0.map.scen")
    queries = np.array([[*s.start, *s.goal] for s in scenarios], dtype=np.int64)
    grid = search_grid(grid_map)
    one = solve_many(grid, queries, planner, **settings)
    two = solve_many(grid, queries, planner, threads=3, **settings)
    np.testing.assert_array_equal(one.lengths, two.lengths)
    np.testing.assert_array_equal(one.expansions, two.expansions)
    np.testing.assert_array_equal(one.mode, two.mode)
    np.testing.assert_array_equal(one.switch, two.switch)
    assert (two.times_s > 0).all()


def test_solve_many_batches_in_threads_at_once(random_map) -> None:
    grid = search_grid(random_map[0])
    scenarios = read_scenarios(DATA / "random512-10-0.map.scen")[:400]
    queries = np.array([[*s.start, *s.goal] for s in scenarios], dtype=np.int64)
    serial = solve_many(grid, queries, "jps").lengths.tolist()
    answers = _in_threads(lambda _: solve_many(grid, queries, "jps", threads=2).lengths.tolist())
    assert all(a == serial for a in answers)


OMPL_PLANNERS = ("GridAstar", "GridJPS", "GridThetaStar", "TEAstar")


def _ompl_lengths(grid_map: GridMap, name: str, queries, settings=None) -> list[float]:
    """Each query's solution length through a SimpleSetup of its own with planner ``name``."""
    import ompl.util as ou

    from teastar_ompl import make_setup, set_query
    from teastar_ompl.planners.registry import make_planner

    ou.setLogLevel(ou.LOG_NONE)
    ss = make_setup(grid_map)
    ss.setPlanner(make_planner(name, ss.getSpaceInformation(), **(settings or {})))
    out = []
    for a, b in queries:
        ss.clear()
        set_query(ss, a, b)
        assert ss.solve(5.0)
        out.append(round(ss.getSolutionPath().length(), 9))
    return out


@pytest.mark.parametrize(
    ("name", "settings"),
    [(n, {}) for n in OMPL_PLANNERS] + [("TEAstar", {"search": "jps"})],
)
def test_ompl_planners_in_threads_equal_serial(random_map, name, settings) -> None:
    grid_map, queries = random_map
    queries = queries[:100]
    serial = _ompl_lengths(grid_map, name, queries, settings)
    answers = _in_threads(
        lambda k: _ompl_lengths(grid_map, name, queries[k:] + queries[:k], settings)
    )
    for k, got in enumerate(answers):
        assert (got[-k:] + got[:-k] if k else got) == serial


@pytest.mark.parametrize("names", [("TEAstar", "GridAstar"), ("GridJPS", "GridThetaStar")])
def test_planners_sharing_one_problem_solve_in_threads(random_map, names) -> None:
    """What og.ParallelPlan does (the 2.0.1 wheel does not bind it): planners on one
    SpaceInformation and one ProblemDefinition, each solving in a thread of its own, every
    solution added to the shared definition. Both solutions are there, and the best is the
    shorter serial answer."""
    import ompl.base as ob

    from teastar_ompl import make_setup, set_query
    from teastar_ompl.planners.registry import make_planner

    grid_map, queries = random_map
    queries = queries[:60]
    serial = {name: _ompl_lengths(grid_map, name, queries) for name in names}
    ss = make_setup(grid_map)
    si, pdef = ss.getSpaceInformation(), ss.getProblemDefinition()
    planners = [make_planner(name, si) for name in names]
    for planner in planners:
        planner.setProblemDefinition(pdef)
        planner.setup()

    def solve(planner) -> bool:
        return bool(planner.solve(ob.timedPlannerTerminationCondition(5.0)))

    faulthandler.dump_traceback_later(120, exit=True)
    try:
        with ThreadPoolExecutor(len(planners)) as pool:
            for i, (a, b) in enumerate(queries):
                set_query(ss, a, b)
                pdef.clearSolutionPaths()
                for planner in planners:
                    planner.clear()
                assert all(pool.map(solve, planners))
                assert pdef.getSolutionCount() == len(planners)
                best = pdef.getSolutionPath()
                assert best.check()
                assert round(best.length(), 9) == min(serial[name][i] for name in names)
    finally:
        faulthandler.cancel_dump_traceback_later()


@pytest.mark.parametrize("sig", ["SIGTERM", "SIGINT"])
def test_a_long_scen_stops_within_a_second_of_a_signal(sig, tmp_path) -> None:
    """The compiled loops run in chunks of about 50 ms, so `teastar scen` hears a signal
    between two of them (before, it ran the whole file in one call)."""
    import signal
    import subprocess
    import sys
    import time

    scen = DATA / "random512-10-0.map.scen"
    # theta on the whole file, three times over: several seconds of compiled work
    many = tmp_path / "many.map.scen"
    lines = scen.read_text().splitlines()
    many.write_text("\n".join([lines[0], *lines[1:] * 3]) + "\n")
    (tmp_path / "random512-10-0.map").write_bytes((DATA / "random512-10-0.map").read_bytes())
    command = [
        sys.executable,
        "-m",
        "teastar_ompl.cli",
        "scen",
        str(many),
        "--planner",
        "theta",
        "--threads",
        "1",
        "--map",
        str(tmp_path / "random512-10-0.map"),
    ]
    proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(4.0)  # loaded and solving
    assert proc.poll() is None, proc.communicate()
    t0 = time.perf_counter()
    proc.send_signal(getattr(signal, sig))
    _, err = proc.communicate(timeout=30)
    assert time.perf_counter() - t0 < 1.0
    assert proc.returncode == 130 and "interrupted" in err, err
