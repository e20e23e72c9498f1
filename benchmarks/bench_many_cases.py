"""How `teastar bench`'s wall time grows with the number of cases: a generated problem of N
cases on a 24 x 24 Moving AI map, 1 run each of the two grid planners at a 0.05 s limit, run
through the command in a fresh process into a fresh folder, after an unreported run of 10
cases (which compiles the kernels into numba's cache, or loads them). The experiments
themselves cost the same each, so a time per case that grows with N is the run's bookkeeping.

::

    PYTHONPATH=. python benchmarks/bench_many_cases.py [--cases 100 1000] [--keep DIR]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SIZE = 24
PLANNERS = '[planners.GridAstar]\ntype = "GridAstar"\n[planners.TEAstar]\ntype = "TEAstar"\n'


def write_inputs(folder: Path, cases: int) -> tuple[Path, Path]:
    """The map, a problem of ``cases`` cases over it and the planner set, in ``folder``."""
    rows = [
        "".join("@" if 8 <= r < 16 and 10 <= c < 14 else "." for c in range(SIZE))
        for r in range(SIZE)
    ]
    (folder / "tiny.map").write_text(
        f"type octile\nheight {SIZE}\nwidth {SIZE}\nmap\n" + "\n".join(rows) + "\n"
    )
    body = ['map = "tiny.map"\nruns = 1\ntime_limit = 0.05\n']
    for i in range(cases):
        y = 1.5 + i % 7  # left of the block, rows 1..7: every query is solvable
        body.append(f"[cases.c{i:05d}]\nstart = [1.5, {y}]\ngoal = [22.5, {23 - y}]\n")
    problem = folder / "many.toml"
    problem.write_text("".join(body))
    planners = folder / "grid.toml"
    planners.write_text(PLANNERS)
    return problem, planners


def time_bench(cases: int, keep: Path | None) -> float:
    """Seconds of ``teastar bench`` on ``cases`` cases (a fresh process and folder)."""
    with tempfile.TemporaryDirectory(prefix="teastar-many-") as tmp:
        folder = Path(keep or tmp)
        folder.mkdir(parents=True, exist_ok=True)
        problem, planners = write_inputs(folder, cases)
        argv = ["bench", str(problem), "--planners", str(planners), "--out", str(folder / "out")]
        code = "from teastar_ompl.cli import run; run()"
        t0 = time.perf_counter()
        subprocess.run(
            [sys.executable, "-c", code, *argv, "--seed", "1", "--quiet", "--no-plots"],
            check=True,
            stdout=subprocess.DEVNULL,
        )
        return time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, nargs="+", default=[100, 1000])
    parser.add_argument("--keep", type=Path, help="write the inputs and results here")
    args = parser.parse_args()
    time_bench(10, None)  # compiles or loads the kernels' cache, unreported
    print("| cases | wall (s) | ms per case |")
    print("|---:|---:|---:|")
    for n in args.cases:
        wall = time_bench(n, args.keep)
        print(f"| {n:,} | {wall:.1f} | {1000 * wall / n:.1f} |", flush=True)


if __name__ == "__main__":
    main()
