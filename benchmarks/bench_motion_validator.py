"""Benchmark of the pixel motion validator against OMPL's sampling DiscreteMotionValidator.

Not part of CI (a full run takes a few minutes). Both validators sit on the same pixel state
validity checker (`PixelValidityChecker`); OMPL's validator runs at its default resolution
(states 1 % of the map's diagonal apart) and at half a cell. On 512 x 512 Moving AI maps it
measures:

* motion checks per second, through ``si.checkMotion`` on the same random motions (start on a
  free cell, length uniform up to RRTConnect's default range of 20 % of the diagonal), and
  how many answers are wrong against an exact reference (shapely: does the segment touch a
  blocked cell?);
* RRTConnect, RRTstar and PRM time to first exact solution on scenarios of the maps, with
  each validator, and how many of those solutions cross a blocked cell.

Motion check times are thread CPU time of a Python loop over ``si.checkMotion`` (the loop's
own cost, measured with ``si.distance`` in its place, is shown and taken off in the "net"
columns); medians over ``--repeats`` passes. Planner times are OMPL's plan computation time
(PRM grows its roadmap in a second thread, so CPU time of one thread would not do), medians
over every run, unsolved runs counted at the time limit. Usage (from the repository root)::

    PYTHONPATH=. python benchmarks/bench_motion_validator.py [--maps maze512-1-0 ...]
        [--motions 10000] [--repeats 5] [--queries 8] [--runs 3] [--time-limit 5]
        [--write]

``--write`` also writes the report to benchmarks/motion_validator.md.
"""

from __future__ import annotations

import argparse
import datetime
import gc
import itertools
import math
import os
import platform
import shlex
import statistics
import subprocess
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import ompl
import ompl.base as ob
import ompl.util as ou
import shapely

from teastar_ompl.maps import GridMap
from teastar_ompl.maps.scenarios import read_scenarios, sample_scenarios
from teastar_ompl.planners import PixelMotionValidator, make_setup, set_query
from teastar_ompl.planners.registry import make_planner
from teastar_ompl.planning import cells_to_world

MAPS = ("maze512-1-0", "random512-10-0")
PLANNER_MAPS = ("random512-10-0",)
PLANNERS = ("RRTConnect", "RRTstar", "PRM")
ROOT = Path(__file__).resolve().parents[1]
DEFAULT_DATA = ROOT.parent / "shared" / "benchdata" / "movingai"
FALLBACK_DATA = ROOT / "tests" / "data" / "movingai"
REPORT = Path(__file__).resolve().parent / "motion_validator.md"


@dataclass(frozen=True)
class Validator:
    """One motion validator configuration: a label and `make_setup`'s arguments."""

    label: str
    kind: str
    check_cells: float | None = None  # discrete: cells between checked states; None: OMPL's

    def setup(self, grid_map: GridMap) -> object:
        res = None if self.check_cells is None else self.check_cells * grid_map.resolution
        return make_setup(grid_map, motion_validator=self.kind, check_resolution=res)


VALIDATORS = (
    Validator("pixel (ours)", "pixel"),
    Validator("OMPL default (1 % of diagonal)", "discrete"),
    Validator("OMPL, 0.5 cell", "discrete", 0.5),
)


def map_path(name: str, data: Path) -> Path:
    for folder in (data, FALLBACK_DATA):
        if (folder / f"{name}.map").is_file():
            return folder / f"{name}.map"
    raise SystemExit(f"map {name}.map not found in {data} or {FALLBACK_DATA}")


# -- motions ---------------------------------------------------------------------------------
def _free(grid_map: GridMap, points: np.ndarray) -> np.ndarray:
    x0, y0, _, _ = grid_map.extent
    cols = ((points[:, 0] - x0) / grid_map.resolution).astype(int)
    rows = grid_map.height - 1 - ((points[:, 1] - y0) / grid_map.resolution).astype(int)
    return ~grid_map.occupied[rows, cols]


#: Motion sets: which motions a planner asks about.
MOTION_KINDS = {
    "valid": "valid motions (the validator must walk the whole segment)",
    "free ends": "both ends on free cells (what PRM and path simplification ask)",
    "any end": "the end anywhere (what RRT-style extensions toward uniform samples ask)",
}


def random_motions(grid_map: GridMap, n: int, rng: np.random.Generator, kind: str) -> np.ndarray:
    """(n, 4) world x0, y0, x1, y1 of one of the `MOTION_KINDS`: the start on a free cell,
    the end in bounds (on a free cell for "free ends"; the whole segment clear for "valid"),
    the length uniform in [0, 20 % of the diagonal] (RRTConnect's default range)."""
    x0, y0, x1, y1 = grid_map.extent
    reach = 0.2 * math.hypot(x1 - x0, y1 - y0)
    out = np.empty((0, 4))
    while len(out) < n:
        m = 4 * n
        start = rng.uniform((x0, y0), (x1, y1), size=(m, 2))
        angle = rng.uniform(0, 2 * math.pi, m)
        length = rng.uniform(0, reach, m)
        end = start + length[:, None] * np.stack([np.cos(angle), np.sin(angle)], axis=1)
        keep = (end[:, 0] > x0) & (end[:, 0] < x1) & (end[:, 1] > y0) & (end[:, 1] < y1)
        keep &= _free(grid_map, start)
        if kind != "any end":
            keep[keep] &= _free(grid_map, end[keep])
        batch = np.concatenate([start, end], axis=1)[keep]
        if kind == "valid":
            batch = _shorten_to_clear(grid_map, batch, rng)
            batch = batch[exact_validity(grid_map, batch)]
        out = np.concatenate([out, batch])
    return out[:n]


def _shorten_to_clear(
    grid_map: GridMap, motions: np.ndarray, rng: np.random.Generator
) -> np.ndarray:
    """Each motion cut to a length uniform in [0, its distance to the first blocked cell],
    so valid motions come in all lengths (drawn whole, they would nearly all be short)."""
    tree = _blocked_tree(grid_map)
    starts = shapely.points(motions[:, :2])
    lines = shapely.linestrings(motions.reshape(-1, 2, 2))
    line_idx, box_idx = tree.query(lines, predicate="intersects")
    entry = shapely.distance(
        starts[line_idx], shapely.intersection(lines[line_idx], tree.geometries[box_idx])
    )
    length = np.hypot(*(motions[:, 2:] - motions[:, :2]).T)
    first = length.copy()
    np.minimum.at(first, line_idx, entry)
    scale = rng.uniform(0, 1, len(motions)) * np.divide(
        first, length, out=np.zeros_like(first), where=length > 0
    )
    cut = motions.copy()
    cut[:, 2:] = motions[:, :2] + scale[:, None] * (motions[:, 2:] - motions[:, :2])
    return cut


def exact_validity(grid_map: GridMap, motions: np.ndarray) -> np.ndarray:
    """Whether each segment touches no blocked cell (closed squares), by shapely."""
    tree = _blocked_tree(grid_map)
    lines = shapely.linestrings(motions.reshape(-1, 2, 2))
    hit = tree.query(lines, predicate="intersects")[0]
    valid = np.ones(len(motions), dtype=bool)
    valid[hit] = False
    return valid


def _blocked_tree(grid_map: GridMap) -> shapely.STRtree:
    cached = _TREES.get(id(grid_map))
    if cached is None:
        rows, cols = np.nonzero(grid_map.occupied)
        res, (ox, oy), h = grid_map.resolution, grid_map.origin, grid_map.height
        boxes = shapely.box(
            ox + res * cols, oy + res * (h - rows - 1), ox + res * (cols + 1), oy + res * (h - rows)
        )
        cached = _TREES[id(grid_map)] = shapely.STRtree(boxes)
    return cached


_TREES: dict[int, shapely.STRtree] = {}


@dataclass
class MotionResult:
    label: str
    seconds: float  # median over passes, the whole loop
    loop_seconds: float  # median over passes of the same loop around si.distance
    answers: np.ndarray

    def per_second(self, n: int, net: bool = False) -> float:
        spent = self.seconds - self.loop_seconds if net else self.seconds
        return n / spent if spent > 0 else math.inf


def time_motions(grid_map: GridMap, motions: np.ndarray, repeats: int) -> list[MotionResult]:
    """Time ``si.checkMotion`` over ``motions`` with each validator, passes in turn."""
    setups = [v.setup(grid_map) for v in VALIDATORS]
    sis = [ss.getSpaceInformation() for ss in setups]
    pairs = []
    for si in sis:
        si.setup()
        states = []
        for x0, y0, x1, y1 in motions:
            a, b = si.allocState(), si.allocState()
            a[0], a[1], b[0], b[1] = x0, y0, x1, y1
            states.append((a, b))
        pairs.append(states)
    times: list[list[float]] = [[] for _ in VALIDATORS]
    loops: list[list[float]] = [[] for _ in VALIDATORS]
    answers = []
    for _ in range(repeats):
        gc.collect()
        for k, (si, states) in enumerate(zip(sis, pairs, strict=True)):
            check, distance = si.checkMotion, si.distance
            t0 = time.thread_time()
            got = [check(a, b) for a, b in states]
            times[k].append(time.thread_time() - t0)
            t0 = time.thread_time()
            _ = [distance(a, b) for a, b in states]
            loops[k].append(time.thread_time() - t0)
            if len(answers) < len(VALIDATORS):
                answers.append(np.array(got, dtype=bool))
    results = [
        MotionResult(v.label, statistics.median(t), statistics.median(lp), ans)
        for v, t, lp, ans in zip(VALIDATORS, times, loops, answers, strict=True)
    ]
    del pairs, sis, setups, states, a, b
    gc.collect()
    return results


# -- planners --------------------------------------------------------------------------------
@dataclass
class PlannerRuns:
    times: list[float] = field(default_factory=list)  # unsolved: the limit
    solved: int = 0
    crossing: int = 0  # exact solutions that touch a blocked cell
    lengths: list[float] = field(default_factory=list)


def run_planners(
    grid_map: GridMap,
    scenarios: Sequence,
    runs: int,
    limit: float,
    planners: Sequence[str],
) -> dict[tuple[str, str], PlannerRuns]:
    """Time to first exact solution of each planner with each validator."""
    results: dict[tuple[str, str], PlannerRuns] = {}
    for validator in VALIDATORS:
        ss = validator.setup(grid_map)
        si = ss.getSpaceInformation()
        # Any path satisfies the objective, so the optimising planners (PRM, RRT*) stop at
        # their first solution instead of improving it until the limit.
        objective = ob.PathLengthOptimizationObjective(si)
        objective.setCostThreshold(ob.Cost(math.inf))
        ss.setOptimizationObjective(objective)
        exact = PixelMotionValidator(si, grid_map)
        for name in planners:
            record = results.setdefault((name, validator.label), PlannerRuns())
            planner = make_planner(name, si)
            ss.setPlanner(planner)
            for s in scenarios:
                (sx, sy), (gx, gy) = cells_to_world(grid_map, [s.start, s.goal])
                set_query(ss, (sx, sy), (gx, gy))
                for _ in range(runs):
                    ss.clear()
                    pdef = ss.getProblemDefinition()
                    ptc = ob.plannerOrTerminationCondition(
                        ob.timedPlannerTerminationCondition(limit),
                        ob.exactSolnPlannerTerminationCondition(pdef),
                    )
                    ss.solve(ptc)
                    if ss.haveExactSolutionPath():
                        record.solved += 1
                        record.times.append(ss.getLastPlanComputationTime())
                        path = ss.getSolutionPath()
                        record.lengths.append(path.length())
                        pts = [(st[0], st[1]) for st in path.getStates()]
                        if not all(exact.segment_clear(*p, *q) for p, q in itertools.pairwise(pts)):
                            record.crossing += 1
                        del path
                    else:
                        record.times.append(limit)
                    del pdef, ptc
            ss.clear()
            del planner
        del ss, si, exact, objective
        gc.collect()
    return results


# -- report ----------------------------------------------------------------------------------
def fmt_rate(x: float) -> str:
    return f"{x / 1e6:.3g} M" if x >= 1e6 else f"{x / 1e3:.3g} k"


def motion_table(
    name: str,
    grid_map: GridMap,
    kind: str,
    n: int,
    results: list[MotionResult],
    truth: np.ndarray,
) -> list[str]:
    ours = results[0]
    lines = [
        f"**{name}** ({grid_map.width}x{grid_map.height}, {int(grid_map.occupied.sum()):,} "
        f"blocked cells), {MOTION_KINDS[kind]}: {n:,} motions, {int(truth.sum()):,} "
        "valid by the exact reference.",
        "",
        "| validator | us / check | checks / s | net of loop: us / check | net checks / s "
        "| its time / ours (net) | wrongly valid | wrongly invalid |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in results:
        us = r.seconds / n * 1e6
        net = (r.seconds - r.loop_seconds) / n * 1e6
        ratio = (r.seconds - r.loop_seconds) / (ours.seconds - ours.loop_seconds)
        wrong_valid = int((r.answers & ~truth).sum())
        wrong_invalid = int((~r.answers & truth).sum())
        lines.append(
            f"| {r.label} | {us:.2f} | {fmt_rate(r.per_second(n))} | {net:.2f} | "
            f"{fmt_rate(r.per_second(n, net=True))} | "
            f"{'-' if r is ours else f'{ratio:.1f}x'} | {wrong_valid} | {wrong_invalid} |"
        )
    lines.append(
        f"\nLoop cost (the same loop around `si.distance`): "
        f"{ours.loop_seconds / n * 1e6:.2f} us a motion."
    )
    return lines


def planner_table(
    name: str,
    results: dict[tuple[str, str], PlannerRuns],
    limit: float,
    total: int,
    planners: Sequence[str],
) -> list[str]:
    lines = [
        f"**{name}**: time to first exact solution (s), median over {total} runs per cell "
        f"(unsolved runs count as the {limit:g} s limit); solved runs; solutions crossing a "
        "blocked cell.",
        "",
        "| planner | validator | median time (s) | its time / ours | solved | crossing "
        "| median length |",
        "|---|---|---:|---:|---:|---:|---:|",
    ]
    for planner in planners:
        ours = statistics.median(results[(planner, VALIDATORS[0].label)].times)
        for v in VALIDATORS:
            r = results[(planner, v.label)]
            med = statistics.median(r.times)
            length = f"{statistics.median(r.lengths):.1f}" if r.lengths else "-"
            ratio = "-" if v is VALIDATORS[0] else f"{med / ours:.2g}x"
            lines.append(
                f"| {planner} | {v.label} | {med:.3f} | {ratio} | {r.solved}/{total} | "
                f"{r.crossing} | {length} |"
            )
    return lines


def machine() -> str:
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"],
            cwd=ROOT,
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        commit = "unknown"
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return (
        f"{os.cpu_count()} cores, {cpu}; Python {platform.python_version()}, "
        f"OMPL wheel {getattr(ompl, '__version__', '2.0.1')}, numpy {np.__version__}; "
        f"code at {commit}"
    )


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--maps", nargs="+", default=list(MAPS))
    parser.add_argument("--planner-maps", nargs="*", default=list(PLANNER_MAPS))
    parser.add_argument("--planners", nargs="*", default=list(PLANNERS))
    parser.add_argument("--data", type=Path, default=DEFAULT_DATA)
    parser.add_argument("--motions", type=int, default=10000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--queries", type=int, default=8)
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--time-limit", type=float, default=5.0)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--write", action="store_true", help=f"write the report to {REPORT}")
    args = parser.parse_args(argv)
    ou.setLogLevel(ou.LOG_ERROR)
    ou.RNG.setSeed(args.seed)
    rng = np.random.default_rng(args.seed)
    started = time.perf_counter()
    load0 = os.getloadavg()[0]

    out: list[str] = []
    out.append("### Motion checks\n")
    for name in args.maps:
        grid_map = GridMap.load(map_path(name, args.data))
        for kind in MOTION_KINDS:
            motions = random_motions(grid_map, args.motions, rng, kind)
            truth = exact_validity(grid_map, motions)
            results = time_motions(grid_map, motions, args.repeats)
            out += motion_table(name, grid_map, kind, len(motions), results, truth)
            out.append("")
            print("\n".join(out[-10:]), flush=True)

    planner_maps = args.planner_maps if args.planners else []
    if planner_maps:
        out.append("### Time to first solution\n")
    for name in planner_maps:
        path = map_path(name, args.data)
        grid_map = GridMap.load(path)
        scenarios = sample_scenarios(read_scenarios(f"{path}.scen"), args.queries)
        results = run_planners(grid_map, scenarios, args.runs, args.time_limit, args.planners)
        out += planner_table(
            name, results, args.time_limit, len(scenarios) * args.runs, args.planners
        )
        out.append("")
        print("\n".join(out[-(4 + 3 * len(args.planners)) :]), flush=True)

    minutes = (time.perf_counter() - started) / 60
    command = "PYTHONPATH=. python benchmarks/bench_motion_validator.py " + shlex.join(
        sys.argv[1:] if argv is None else argv
    )
    header = [
        f"Measured {datetime.date.today()} with `{command.strip()}` ({minutes:.1f} min).",
        "",
        f"Machine: {machine()}. 1-minute load average {load0:.1f} at the start and "
        f"{os.getloadavg()[0]:.1f} at the end.",
        "",
    ]
    report = "\n".join(header + out)
    print("\n" + report)
    if args.write:
        REPORT.write_text(INTRO + "\n" + report + "\n")
        print(f"wrote {REPORT}")
    return 0


INTRO = """# Motion validation

`bench_motion_validator.py` compares the pixel motion validator (`PixelMotionValidator`: the
whole segment in one compiled supercover walk) with OMPL's sampling `DiscreteMotionValidator`,
both on the pixel state validity checker, on 512 x 512 Moving AI maps. See the script's
docstring for what is measured and how. Target: ours at least 5x faster per motion, and exact.
"""


if __name__ == "__main__":
    sys.exit(main())
