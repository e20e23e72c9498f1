"""The ``teastar`` command.

Bad input is one line on stderr and exit code 2; "no path" is an answer (exit code 1).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn

from teastar_ompl.errors import TeastarError
from teastar_ompl.files import write_atomically

EXIT_OK, EXIT_NO_PATH, EXIT_BAD_INPUT = 0, 1, 2


class _Parser(argparse.ArgumentParser):
    """argparse whose errors are one line (no usage block) with exit code 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def _point(text: str) -> tuple[float, float]:
    parts = text.split(",")
    try:
        x, y = (float(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected X,Y (two numbers), got {text!r}") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise argparse.ArgumentTypeError(f"expected finite X,Y, got {text!r}")
    return x, y


def _kernel_settings(args: argparse.Namespace) -> dict[str, Any]:
    settings: dict[str, Any] = {"connectivity": args.connectivity, "weight": args.weight}
    if args.planner == "teastar":
        settings["proximity"] = args.proximity
    return settings


# -- teastar plan ---------------------------------------------------------------------------------
def _cmd_plan(args: argparse.Namespace) -> int:
    from teastar_ompl.maps import GridMap
    from teastar_ompl.planning import plan, query_cell
    from teastar_ompl.search import warm_up

    grid_map = GridMap.load(args.map, **({"cell_size": args.cell_size} if args.cell_size else {}))
    query_cell(grid_map, args.start, "start")
    query_cell(grid_map, args.goal, "goal")
    warm_up()
    result = plan(grid_map, args.start, args.goal, args.planner, **_kernel_settings(args))
    record: dict[str, Any] = {
        "planner": args.planner,
        "map": str(args.map),
        "start": list(args.start),
        "goal": list(args.goal),
        "solved": result.solved,
        "time_s": result.time_s,
        "path_length": result.length if result.solved else None,
        "expansions": result.result.expansions,
        "path": result.path.tolist(),
    }
    if args.planner == "teastar":
        r = result.result
        record.update(
            mode=r.mode,
            switch=list(result.switch) if result.switch else None,
            straight_length=r.straight_length * grid_map.resolution,
            phase_times=r.phase_times,
        )
    if args.plot:
        from teastar_ompl.plotting import label_text, plot_paths

        text = label_text(result.time_s, result.length) if result.solved else "no path"
        plot_paths(
            grid_map,
            [result.path],
            args.plot,
            labels=[args.planner],
            texts=[text],
            switches=[result.switch],
            title=f"{grid_map.name}: {args.planner}",
        )
    if args.json:
        print(json.dumps(record))
    else:
        print(f"planner     {args.planner}")
        print(
            f"map         {args.map} ({grid_map.width} x {grid_map.height} cells, "
            f"resolution {grid_map.resolution:g})"
        )
        if not result.solved:
            print("no path")
        else:
            print(f"time        {result.time_s:.6f} s")
            print(f"path length {result.length:.4f}")
            print(f"expansions  {result.result.expansions}")
            if record.get("switch"):
                sx, sy = record["switch"]
                print(
                    f"switch S    ({sx:g}, {sy:g}) after a straight segment of "
                    f"{record['straight_length']:.4f}"
                )
        if args.plot:
            print(f"plot        {args.plot}")
    return EXIT_OK if result.solved else EXIT_NO_PATH


# -- teastar scen ---------------------------------------------------------------------------------
def _cmd_scen(args: argparse.Namespace) -> int:
    from teastar_ompl.maps import GridMap
    from teastar_ompl.maps.scenarios import check_scenarios, find_scenario_map, read_scenarios
    from teastar_ompl.scenario_runs import run_scenarios, write_paths
    from teastar_ompl.search import warm_up

    scenarios = read_scenarios(args.scen)
    map_path = Path(args.map) if args.map else find_scenario_map(args.scen, scenarios)
    grid_map = GridMap.load(map_path)
    check_scenarios(scenarios, grid_map, args.scen)
    warm_up()
    summary, runs = run_scenarios(grid_map, scenarios, args.planner, **_kernel_settings(args))
    summary = {"planner": args.planner, "scen": str(args.scen), "map": str(map_path), **summary}
    if args.paths:
        write_atomically(args.paths, lambda tmp: write_paths(tmp, runs))
    if args.json:
        print(json.dumps(summary))
    else:
        for key in (
            "planner",
            "scen",
            "map",
            "scenarios",
            "solved",
            "optimal",
            "mismatches",
            "shorter",
            "longer",
            "search_time_s",
            "expansions",
            "ns_per_expansion",
        ):
            value = summary[key]
            print(f"{key:17} {value:.6g}" if isinstance(value, float) else f"{key:17} {value}")
    return EXIT_OK if summary["solved"] == summary["scenarios"] else EXIT_NO_PATH


# -- teastar reproduce ----------------------------------------------------------------------------
def _cmd_reproduce(args: argparse.Namespace) -> int:
    from teastar_ompl.bench.reproduce import reproduce
    from teastar_ompl.bundled import resolve

    if args.runs < 1:
        raise TeastarError(f"--runs must be at least 1, got {args.runs}")
    markdown, out = reproduce(resolve(args.problem, "maps"), args.out, runs=args.runs)
    print(markdown)
    print(f"wrote {out / 'table2.csv'}, {out / 'table2.md'} and {out / 'figures'}/")
    return EXIT_OK


# -- teastar bench --------------------------------------------------------------------------------
EXIT_PARTIAL = 1  # some experiments failed: the results are there, but incomplete


def _cmd_bench(args: argparse.Namespace) -> int:
    from teastar_ompl.bench.planner_sets import load_planner_set
    from teastar_ompl.bench.problems import load_problem
    from teastar_ompl.bench.runner import run_bench
    from teastar_ompl.bench.summary import DEFAULT_BASELINE
    from teastar_ompl.bundled import resolve

    problem_path = resolve(args.problem, "maps")
    if args.sample is not None and problem_path.suffix.lower() != ".scen":
        raise TeastarError(f"{problem_path}: --sample applies to a Moving AI .scen problem")
    problem = load_problem(problem_path, sample=args.sample)
    planner_set = load_planner_set(resolve(args.planners, "planners"))
    baseline = args.baseline or DEFAULT_BASELINE
    if args.baseline and baseline not in planner_set.labels:
        raise TeastarError(
            f"{planner_set.source}: no planner labelled {baseline!r} for --baseline; "
            f"labels are {', '.join(planner_set.labels)}"
        )
    out = args.out or Path("results") / "bench" / problem.name
    outcome = run_bench(
        problem,
        planner_set,
        out,
        runs=args.runs,
        time_limit=args.time,
        seed=args.seed,
        workers=args.workers,
        scheduler=args.scheduler,
        progress=not args.quiet,
    )
    for case, error in outcome.failed.items():
        print(f"teastar bench: experiment {case!r} failed: {error}", file=sys.stderr)
    if outcome.db is None:
        print("teastar bench: no experiment finished; nothing to summarise", file=sys.stderr)
        return EXIT_PARTIAL
    _report(args, problem, planner_set, outcome, baseline)
    return EXIT_PARTIAL if outcome.failed else EXIT_OK


def _report(
    args: argparse.Namespace, problem: Any, planner_set: Any, outcome: Any, baseline: str
) -> None:
    """summary.csv, summary.md and plots/ from the merged database; a few lines on stdout."""
    from teastar_ompl.bench.plots import draw_plots
    from teastar_ompl.bench.summary import write_summary

    out = outcome.out
    _, md_path, _ = write_summary(
        outcome.db,
        out,
        baseline=baseline,
        length_scale=problem.length_scale,
        length_unit=problem.length_unit,
        title=f"{problem.name}: {planner_set.name} planners",
    )
    if not args.no_plots:
        draw_plots(
            outcome.db,
            out,
            problem.load_map(),
            length_scale=problem.length_scale,
            unit=problem.length_unit,
        )
    if not args.quiet:
        print(md_path.read_text())
    print(
        f"{len(outcome.ran)} experiments run, {len(outcome.skipped)} already finished, "
        f"{len(outcome.failed)} failed; seed {outcome.seed} (--seed {outcome.seed} reproduces)"
    )
    plots = "" if args.no_plots else f" and {out / 'plots'}/"
    print(f"wrote {outcome.db}, {out / 'summary.csv'}, {md_path}{plots}")


# -- teastar arena --------------------------------------------------------------------------------
def _cmd_arena(args: argparse.Namespace) -> int:
    from teastar_ompl.bench.arena import HOST, check_port, find_database, load_app, serve

    db = find_database(args.dir)
    check_port(args.port)
    load_app(db)  # fails here, in one line, when Planner Arena is not installed
    print(f"Planner Arena on http://{HOST}:{args.port}/ serving {db} (Ctrl-C stops)", flush=True)
    serve(db, port=args.port)
    return EXIT_OK


# -- parser ---------------------------------------------------------------------------------------
def _add_kernel_options(p: argparse.ArgumentParser) -> None:
    from teastar_ompl.search.teastar_search import DEFAULT_PROXIMITY

    p.add_argument(
        "--planner",
        choices=("astar", "teastar"),
        default="teastar",
        help="search algorithm (default: teastar)",
    )
    p.add_argument(
        "--connectivity",
        type=int,
        choices=(4, 8),
        default=8,
        help="grid moves: 8 (diagonals, no corner cutting) or 4 (default: 8)",
    )
    p.add_argument(
        "--weight", type=float, default=1.0, help="heuristic weight, >= 1 (default: 1, optimal A*)"
    )
    p.add_argument(
        "--proximity",
        type=float,
        default=DEFAULT_PROXIMITY,
        help="TEA*: plain A* below this start-goal distance, in cells "
        f"(default: {DEFAULT_PROXIMITY:g})",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object")


def build_parser() -> argparse.ArgumentParser:
    """The ``teastar`` argument parser."""
    parser = _Parser(prog="teastar", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("plan", help="plan one query on a map")
    p.add_argument("map", type=Path, help="map file: image, ROS YAML, Moving AI .map, WKT/GeoJSON")
    p.add_argument("--start", type=_point, required=True, help="X,Y in world units")
    p.add_argument("--goal", type=_point, required=True, help="X,Y in world units")
    p.add_argument("--cell-size", type=float, help="plan on cells of this size (world units)")
    p.add_argument("--plot", type=Path, help="draw the map and path to this PNG")
    _add_kernel_options(p)
    p.set_defaults(run=_cmd_plan)

    p = sub.add_parser("scen", help="solve every scenario of a Moving AI .scen file")
    p.add_argument("scen", type=Path, help="Moving AI .scen file")
    p.add_argument("--map", type=Path, help="the .map (default: found beside the .scen)")
    p.add_argument("--paths", type=Path, help="write one JSON line per scenario here")
    _add_kernel_options(p)
    p.set_defaults(run=_cmd_scen)

    p = sub.add_parser("reproduce", help="the paper's Table 2 on the reconstructed arena")
    p.add_argument(
        "--problem",
        default="paper-cases",
        help="problem file (default: the bundled paper-cases.toml)",
    )
    p.add_argument(
        "--out",
        type=Path,
        default=Path("results/reproduce"),
        help="output folder (default: results/reproduce)",
    )
    p.add_argument("--runs", type=int, default=20, help="repeats per planner and case")
    p.set_defaults(run=_cmd_reproduce)

    p = sub.add_parser("bench", help="OMPL benchmark: every planner of a set on every case")
    p.add_argument("problem", help="problem .toml, a Moving AI .scen, or a bundled problem's name")
    p.add_argument(
        "--planners", required=True, help="planner-set .toml or a bundled set's name (paper, all)"
    )
    p.add_argument("--runs", type=int, help="runs per planner and case (default: the problem's)")
    p.add_argument("--time", type=float, help="seconds per run (default: the problem's)")
    p.add_argument(
        "--out", type=Path, help="output folder (default: results/bench/<problem>); rerun to resume"
    )
    p.add_argument("--workers", type=int, default=1, help="run experiments in N processes")
    p.add_argument("--scheduler", metavar="ADDRESS", help="run on this Dask distributed scheduler")
    p.add_argument("--seed", type=int, help="base random seed (default: random, recorded)")
    p.add_argument("--sample", type=int, help=".scen: K scenarios spread over its buckets")
    p.add_argument(
        "--baseline", help="planner label the summary compares against (default: GridAstar)"
    )
    p.add_argument("--no-plots", action="store_true", help="skip plots/ (summary only)")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no table")
    p.set_defaults(run=_cmd_bench)

    p = sub.add_parser("arena", help="serve a benchmark database in Planner Arena (loopback)")
    p.add_argument("dir", type=Path, help="a teastar bench output folder, or a benchmark .db")
    p.add_argument("--port", type=int, default=8888, help="port on 127.0.0.1 (default: 8888)")
    p.set_defaults(run=_cmd_arena)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``teastar`` command; returns the exit code."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, or a usage error already printed as one line
        return int(exc.code or 0)
    try:
        return args.run(args)
    except TeastarError as exc:
        print(f"teastar {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as exc:  # e.g. an output folder we may not write
        name = exc.filename or ""
        print(f"teastar {args.command}: error: {name}: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print(f"teastar {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
