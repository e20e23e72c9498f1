"""The ``teastar`` command.

Bad input is one line on stderr; "no path" is an answer; each outcome has its own exit code
(`EXIT_CODES`). Each command imports only what it uses: ``--help`` loads no numeric library,
``plan`` and ``scen`` never load OMPL, and no command loads matplotlib unless it draws.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import signal
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn

from teastar_ompl.errors import TeastarError
from teastar_ompl.maps.options import MAP_OPTIONS
from teastar_ompl.search.settings import ALL_SETTINGS, KERNEL_SETTINGS, KERNELS
from teastar_ompl.values import Setting, add_options, given_options, printable, shown

EXIT_OK = 0
EXIT_NO_PATH = 1  # plan: the goal is unreachable; scen: some scenario has no path
EXIT_BAD_INPUT = 2  # a file, map, query or option that cannot be used
EXIT_PARTIAL = 3  # bench: some experiments failed or none finished; the others are kept
EXIT_INTERRUPTED = 130  # Ctrl-C or SIGTERM (128 + SIGINT, as shells report it)
#: What each exit code means, for ``--help`` (and the README says the same).
EXIT_CODES = (
    (EXIT_OK, "done"),
    (EXIT_NO_PATH, "no path (plan; scen: some scenario)"),
    (EXIT_BAD_INPUT, "bad input, one line on stderr"),
    (EXIT_PARTIAL, "bench: some experiments failed (the rest are kept)"),
    (EXIT_INTERRUPTED, "interrupted"),
)
#: Picture formats ``--plot`` writes, by the file's extension (matplotlib's writers).
PLOT_FORMATS = ("png", "jpg", "jpeg", "svg", "pdf", "webp", "tif", "tiff", "eps")
# One way to match each number (digits, then an optional fraction), so a failed match is
# linear in the text's length; \d+\.?\d* splits a run of digits every way before it fails.
_NUMBER = re.compile(r"[-+]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?")
_POINT_OPTIONS = ("--start", "--goal")
#: The longest X,Y text read: far more digits than a float holds.
MAX_POINT_TEXT = 200
#: The longest error message printed, in characters.
MAX_MESSAGE = 1000
#: ``teastar scen``'s length bound: the paper's worst TEA* path, 3.89 % over the optimum.
LENGTH_BOUND = Setting(
    "length_bound",
    3.89,
    "count the paths longer than the file's optimum by more than this many percent",
    float,
    low=0.0,
    flag="--length-bound",
)


class _Parser(argparse.ArgumentParser):
    """argparse whose errors are one line (no usage block) with exit code 2."""

    def error(self, message: str) -> NoReturn:
        # "argument --time: --time must be ..." says the option's name once
        message = re.sub(r"^argument (\S+): (?=\1 )", "", message)
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {_said(message)}\n")


def _said(message: str) -> str:
    """An error message as printed: `printable`, and its middle cut when it is longer than
    `MAX_MESSAGE` (a value or a path quoted whole can be megabytes)."""
    if len(message) > MAX_MESSAGE:
        message = message[: MAX_MESSAGE // 2] + " ... " + message[-MAX_MESSAGE // 2 :]
    return printable(message)


def _point(text: str) -> tuple[float, float]:
    if len(text) > MAX_POINT_TEXT:
        raise argparse.ArgumentTypeError(
            f"expected X,Y (two numbers), got {len(text):,} characters "
            f"(at most {MAX_POINT_TEXT}): {shown(text)}"
        )
    parts = text.split(",")
    try:
        x, y = (float(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected X,Y (two numbers), got {text!r}") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise argparse.ArgumentTypeError(f"expected finite X,Y, got {text!r}")
    return x, y


def join_point_arguments(argv: Sequence[str]) -> list[str]:
    """``--start -2,-0.5`` and ``--start -2 -0.5`` as ``--start=-2,-0.5``: argparse takes a
    value that starts with a minus sign for an option (every ROS map with a negative origin
    has such points)."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        arg = argv[i]
        if arg in _POINT_OPTIONS and i + 1 < len(argv):
            nxt = argv[i + 1]
            pair = (
                i + 2 < len(argv)
                and _NUMBER.fullmatch(nxt[: MAX_POINT_TEXT + 1])
                and _NUMBER.fullmatch(argv[i + 2][: MAX_POINT_TEXT + 1])
            )
            if pair:
                out.append(f"{arg}={nxt},{argv[i + 2]}")
                i += 3
                continue
            out.append(f"{arg}={nxt}")
            i += 2
            continue
        out.append(arg)
        i += 1
    return out


def _kernel_settings(args: argparse.Namespace) -> dict[str, Any]:
    """The kernel settings given on the command line, checked for ``--planner``."""
    given = given_options(args, ALL_SETTINGS)
    declared = {s.name for s in KERNEL_SETTINGS[args.planner]}
    stray = [name for name in given if name not in declared]
    if stray:
        option = "--" + stray[0].replace("_", "-")
        raise TeastarError(f"{option} does not apply to --planner {args.planner}")
    return given


def _json(record: dict[str, Any]) -> str:
    """One JSON object; non-finite numbers (JSON has none) as null."""

    def clean(value: Any) -> Any:
        if isinstance(value, float) and not math.isfinite(value):
            return None
        if isinstance(value, dict):
            return {k: clean(v) for k, v in value.items()}
        if isinstance(value, list | tuple):
            return [clean(v) for v in value]
        return value

    return json.dumps(clean(record), allow_nan=False)


def _bundled_file(name: str, kind: str, what: str) -> Path:
    """``name`` as a file, or the bundled one of that name (`teastar_ompl.bundled.resolve`);
    TeastarError naming the bundled ones when it is neither."""
    from teastar_ompl.bundled import bundled_names, resolve

    path = resolve(name, kind)
    if not path.exists():
        names = ", ".join(bundled_names(kind))
        raise TeastarError(f"{name}: no such file, nor a bundled {what} (bundled: {names})")
    return path


def _output_file(path: Path | None, option: str) -> Path | None:
    """An output file named on the command line, checked before any work: in a folder that
    exists (a typo should not make folders), a regular file or a new path (not a folder, FIFO
    or device; a symlink is written through, see `teastar_ompl.files.output_path`)."""
    from teastar_ompl.files import output_path

    if path is None:
        return None
    if not path.parent.is_dir():
        raise TeastarError(f"{option} {path}: no such folder {path.parent}")
    if path.is_dir():
        raise TeastarError(f"{option} {path}: is a folder")
    try:
        output_path(path)
    except TeastarError as exc:
        raise TeastarError(f"{option} {exc}") from None
    return path


def _plot_target(path: Path | None) -> Path | None:
    """``--plot``'s file: `_output_file`, with a picture format its extension names."""
    if path is None:
        return None
    fmt = path.suffix.lower().lstrip(".")
    if fmt not in PLOT_FORMATS:
        raise TeastarError(
            f"--plot {path}: unknown picture format {path.suffix or '(none)'!r}; "
            f"use one of {', '.join('.' + f for f in PLOT_FORMATS)}"
        )
    return _output_file(path, "--plot")


# -- teastar plan ---------------------------------------------------------------------------------
def _cmd_plan(args: argparse.Namespace) -> int:
    from teastar_ompl.maps import GridMap

    t0 = time.perf_counter()
    from teastar_ompl.planning import plan, query_cell

    loading_s = time.perf_counter() - t0
    plot = _plot_target(args.plot)
    settings = _kernel_settings(args)
    if str(args.map).lower().endswith(".scen"):
        raise TeastarError(
            f"{args.map}: a Moving AI scenario file, not a map; "
            f"teastar scen {args.map} solves its scenarios"
        )
    grid_map = GridMap.load(args.map, **given_options(args, MAP_OPTIONS))
    start, goal = args.start, args.goal
    if args.cell:  # (col, row) as Moving AI scenario files give them
        start, goal = (
            _cell_point(grid_map, p, name) for p, name in ((start, "start"), (goal, "goal"))
        )
    query_cell(grid_map, start, "start")
    query_cell(grid_map, goal, "goal")
    from teastar_ompl.search import warm_up

    t0 = time.perf_counter()
    warm_up()  # the kernels' first use (cache load, or compilation) stays out of time_s
    first_use_s = loading_s + time.perf_counter() - t0
    result = plan(grid_map, start, goal, args.planner, warm=True, **settings)
    record: dict[str, Any] = {
        "planner": args.planner,
        "map": str(args.map),
        "start": list(start),
        "goal": list(goal),
        "solved": result.solved,
        "time_s": result.time_s,
        "time_repeats": result.time_repeats,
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
    if args.verbose:
        record["first_use_s"] = first_use_s
    if plot:
        from teastar_ompl.plotting import label_text, plot_paths

        text = (
            label_text(result.time_s, result.length, result.time_repeats)
            if result.solved
            else "no path"
        )
        plot_paths(
            grid_map,
            [result.path],
            plot,
            labels=[args.planner],
            texts=[text],
            switches=[result.switch],
            ends=[(start, goal)],
            title=f"{grid_map.name}: {args.planner}",
        )
    if args.json:
        print(_json(record))
    else:
        _print_plan(args, grid_map, result, record, plot)
    return EXIT_OK if result.solved else EXIT_NO_PATH


def _cell_point(grid_map: Any, cell: tuple[float, float], name: str) -> tuple[float, float]:
    col, row = cell
    if not (col.is_integer() and row.is_integer()):
        raise TeastarError(f"--{name} {col:g},{row:g}: --cell takes whole COL,ROW numbers")
    if not grid_map.contains_cell(int(col), int(row)):
        raise TeastarError(
            f"{name} cell ({col:g}, {row:g}) is outside the {grid_map.width} x "
            f"{grid_map.height} map"
        )
    return grid_map.cell_center(int(col), int(row))


def _print_plan(args: Any, grid_map: Any, result: Any, record: dict[str, Any], plot: Any) -> None:
    print(f"planner     {args.planner}")
    print(
        f"map         {printable(args.map)} ({grid_map.width} x {grid_map.height} cells, "
        f"resolution {grid_map.resolution:g})"
    )
    if not result.solved:
        print("no path")
    else:
        print(f"time        {result.time_s:.6f} s ({_repeats(result.time_repeats)})")
        print(f"path length {result.length:.4f}")
        print(f"expansions  {result.result.expansions}")
        if record.get("switch"):
            sx, sy = record["switch"]
            print(
                f"switch S    ({sx:g}, {sy:g}) after a straight segment of "
                f"{record['straight_length']:.4f}"
            )
    if plot:
        print(f"plot        {printable(plot)}")
    if "first_use_s" in record:
        print(
            f"first use   {record['first_use_s']:.3f} s (loading the kernels, or compiling "
            "them on a first run; not in the time above)"
        )


def _repeats(count: int) -> str:
    """What a warm search time holds, said beside it."""
    return "one warm run" if count == 1 else f"median of {count} warm runs"


# -- teastar scen ---------------------------------------------------------------------------------
def _cmd_scen(args: argparse.Namespace) -> int:
    from teastar_ompl.errors import ScenarioError
    from teastar_ompl.files import write_atomically
    from teastar_ompl.maps import GridMap
    from teastar_ompl.maps.scenarios import check_scenarios, find_scenario_map, read_scenarios
    from teastar_ompl.scenario_runs import run_scenarios, write_paths
    from teastar_ompl.search import warm_up
    from teastar_ompl.search.batch import default_threads

    settings = _kernel_settings(args)
    paths_file = _output_file(args.paths, "--paths")
    scenarios = read_scenarios(args.scen)
    if args.map:
        map_path = Path(args.map)
    else:
        try:
            map_path = find_scenario_map(args.scen, scenarios)
        except ScenarioError as exc:
            raise ScenarioError(f"{exc}; name the map with --map FILE.map") from None
    grid_map = GridMap.load(map_path)
    check_scenarios(scenarios, grid_map, args.scen)
    warm_up()
    threads = default_threads() if args.threads is None else args.threads
    bound = LENGTH_BOUND.default if args.length_bound is None else args.length_bound
    summary, runs = run_scenarios(
        grid_map, scenarios, args.planner, threads=threads, length_bound_pct=bound, **settings
    )
    summary = {"planner": args.planner, "scen": str(args.scen), "map": str(map_path), **summary}
    if paths_file:
        write_atomically(paths_file, lambda tmp: write_paths(tmp, grid_map, runs))
    if args.json:
        print(_json(summary))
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
            "mean_length_ratio",
            "p99_length_ratio",
            "worst_length_ratio",
            "beyond_length_bound",
            "mean_raw_length_ratio",
            "fell_back",
            "search_time_s",
            "shorten_time_s",
            "expansions",
            "ns_per_expansion",
        ):
            if key not in summary:  # the shortening's and the bound's keys
                continue
            value = summary[key]
            if key == "beyond_length_bound":
                value = f"{value} (longer than the optimum by more than {bound:g} %)"
            said = f"{value:.6g}" if isinstance(value, float) else printable(value)
            print(f"{key:21} {said}")
        if summary["shorter"]:
            print(
                "(shorter than the optimum: any-angle segments (TEA*'s first, Theta*'s, "
                "shortened paths') against the file's 8-connected optimum)"
            )
    return EXIT_OK if summary["solved"] == summary["scenarios"] else EXIT_NO_PATH


# -- teastar reproduce ----------------------------------------------------------------------------
def _cmd_reproduce(args: argparse.Namespace) -> int:
    from teastar_ompl.bench.reproduce import reproduce
    from teastar_ompl.bench.run_settings import RUNS

    runs = RUNS.parse(args.runs, "--runs")
    problem = _bundled_file(args.problem, "maps", "problem")
    markdown, out = reproduce(problem, args.out, runs=runs)
    print(markdown)
    print(printable(f"wrote {out / 'table2.csv'}, {out / 'table2.md'} and {out / 'figures'}/"))
    return EXIT_OK


# -- teastar bench --------------------------------------------------------------------------------
def _cmd_bench(args: argparse.Namespace) -> int:
    from teastar_ompl.bench.planner_sets import load_planner_set
    from teastar_ompl.bench.problems import load_problem
    from teastar_ompl.bench.runner import run_bench

    problem_path = _bundled_file(args.problem, "maps", "problem")
    if args.sample is not None and problem_path.suffix.lower() != ".scen":
        raise TeastarError(f"{problem_path}: --sample applies to a Moving AI .scen problem")
    planners_path = _bundled_file(args.planners, "planners", "planner set")
    problem = load_problem(problem_path, sample=args.sample)
    planner_set = load_planner_set(planners_path)
    baseline = args.baseline
    if baseline is not None and baseline not in planner_set.labels:
        raise TeastarError(
            f"{planner_set.source}: no planner labelled {baseline!r} for --baseline; "
            f"labels are {', '.join(planner_set.labels)}"
        )
    _check_cost(args, problem, planner_set)
    out = args.out or Path("results") / "bench" / problem.name
    outcome = run_bench(
        problem,
        planner_set,
        out,
        runs=args.runs,
        time_limit=args.time_limit,
        seed=args.seed,
        workers=args.workers or 1,
        scheduler=args.scheduler,
        space=args.space,
        progress=not args.quiet,
    )
    for case, error in outcome.failed.items():
        print(printable(f"teastar bench: experiment {case!r} failed: {error}"), file=sys.stderr)
    if outcome.db is None:
        print("teastar bench: no experiment finished; nothing to summarise", file=sys.stderr)
        return EXIT_PARTIAL
    _report(args, problem, planner_set, outcome, baseline)
    return EXIT_PARTIAL if outcome.failed else EXIT_OK


#: Runs that may take longer than this (seconds, at most) are announced before they start...
ANNOUNCE_COST = 600.0
#: ... and those that may take longer than this need ``--yes``.
CONFIRM_COST = 3600.0


def _check_cost(args: argparse.Namespace, problem: Any, planner_set: Any) -> None:
    """Say what a long run may cost before it starts: every run of every OMPL planner on
    every case to its time limit, shared by the workers (an upper bound: such a run ends at
    its first solution or its limit; our grid planners end with their search, in
    milliseconds). One line on stderr past `ANNOUNCE_COST`; past `CONFIRM_COST`,
    TeastarError unless ``--yes``."""
    from teastar_ompl.planners.registry import OMPL_PLANNERS

    runs = args.runs or problem.runs
    limit = args.time_limit or problem.time_limit
    cases = len(problem.cases)
    planners = sum(spec.type in OMPL_PLANNERS for spec in planner_set.planners)
    workers = 1 if args.scheduler else args.workers or 1
    cost = cases * planners * runs * limit / workers
    if cost <= ANNOUNCE_COST:
        return
    shared = f" / {workers} workers" if workers > 1 else ""
    what = (
        f"up to {_duration(cost)} ({cases:,} {_plural(cases, 'case')} x {planners} OMPL "
        f"{_plural(planners, 'planner')} x {runs:,} {_plural(runs, 'run')} x {limit:g} s"
        f"{shared})"
    )
    if cost > CONFIRM_COST and not args.yes:
        raise TeastarError(f"this benchmark may take {what}; add --yes to start it")
    print(f"teastar bench: this benchmark may take {what}", file=sys.stderr, flush=True)


def _duration(seconds: float) -> str:
    for unit, size in (("days", 86400.0), ("h", 3600.0)):
        if seconds >= size:
            return f"{seconds / size:.1f} {unit}"
    return f"{seconds / 60:.0f} min"


def _plural(count: int, noun: str) -> str:
    return noun if count == 1 else noun + "s"


def _report(
    args: argparse.Namespace, problem: Any, planner_set: Any, outcome: Any, baseline: str | None
) -> None:
    """summary.csv, summary.md and plots/ from the merged database; a few lines on stdout."""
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
        from teastar_ompl.bench.plots import draw_plots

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
    print(printable(f"wrote {outcome.db}, {out / 'summary.csv'}, {md_path}{plots}"))


# -- teastar arena --------------------------------------------------------------------------------
def _cmd_arena(args: argparse.Namespace) -> int:
    from teastar_ompl.bench.arena import HOST, check_port, find_database, load_app, serve

    db = find_database(args.dir)
    check_port(args.port)
    load_app(db)  # fails here, in one line, when Planner Arena is not installed
    serving = f"Planner Arena on http://{HOST}:{args.port}/ serving {db} (Ctrl-C stops)"
    print(printable(serving), flush=True)
    serve(db, port=args.port)
    return EXIT_OK


# -- parser ---------------------------------------------------------------------------------------
def _add_kernel_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--planner",
        choices=KERNELS,
        default="teastar",
        help="search algorithm (default: teastar)",
    )
    add_options(p, ALL_SETTINGS)
    p.add_argument("--json", action="store_true", help="print one JSON object")


def build_parser() -> argparse.ArgumentParser:
    """The ``teastar`` argument parser."""
    from teastar_ompl.bench.run_settings import BENCH_OPTIONS
    from teastar_ompl.bundled import bundled_names

    problems, planner_sets = (", ".join(bundled_names(kind)) for kind in ("maps", "planners"))

    parser = _Parser(
        prog="teastar",
        description=__doc__.splitlines()[0],
        epilog="exit codes: " + "; ".join(f"{code} {what}" for code, what in EXIT_CODES),
    )
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("plan", help="plan one query on a map")
    p.add_argument("map", help="map file or bundled map name: image, ROS YAML, .map, WKT/GeoJSON")
    p.add_argument("--start", type=_point, required=True, help="X,Y in world units (or --cell)")
    p.add_argument("--goal", type=_point, required=True, help="X,Y in world units (or --cell)")
    p.add_argument(
        "--cell",
        action="store_true",
        help="--start and --goal are COL,ROW cells (row 0 at the top), as Moving AI gives them",
    )
    add_options(p, MAP_OPTIONS)
    p.add_argument("--plot", type=Path, help="draw the map and path to this picture (.png, ...)")
    _add_kernel_options(p)
    p.add_argument(
        "--verbose", action="store_true", help="also show the kernels' first-use (loading) time"
    )
    p.set_defaults(run=_cmd_plan)

    p = sub.add_parser("scen", help="solve every scenario of a Moving AI .scen file")
    p.add_argument("scen", type=Path, help="Moving AI .scen file")
    p.add_argument("--map", type=Path, help="the .map (default: found beside the .scen)")
    p.add_argument("--paths", type=Path, help="write one JSON line per scenario here")
    add_options(p, [LENGTH_BOUND])
    p.add_argument(
        "--threads",
        type=int,
        help="threads that share the scenarios (default: the cores this process may use)",
    )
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
    p.add_argument(
        "--runs", type=int, default=200, help="repeats per planner and case (default: 200)"
    )
    p.set_defaults(run=_cmd_reproduce)

    p = sub.add_parser("bench", help="OMPL benchmark: every planner of a set on every case")
    p.add_argument(
        "problem",
        help=f"problem .toml, a Moving AI .scen, or a bundled problem's name ({problems})",
    )
    p.add_argument(
        "--planners",
        required=True,
        help=f"planner-set .toml or a bundled set's name ({planner_sets})",
    )
    add_options(p, BENCH_OPTIONS)
    p.add_argument(
        "--out", type=Path, help="output folder (default: results/bench/<problem>); rerun to resume"
    )
    p.add_argument("--scheduler", metavar="ADDRESS", help="run on this Dask distributed scheduler")
    p.add_argument(
        "--baseline",
        help="planner label the summary compares against (default: GridAstar, else the set's "
        "first grid planner)",
    )
    p.add_argument("--no-plots", action="store_true", help="skip plots/ (summary only)")
    p.add_argument(
        "--yes",
        action="store_true",
        help="start even when every run to its time limit would take more than an hour",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar and no table")
    p.add_argument("--verbose", action="store_true", help="show OMPL's log messages")
    p.set_defaults(run=_cmd_bench)

    p = sub.add_parser("arena", help="serve a benchmark database in Planner Arena (loopback)")
    p.add_argument("dir", type=Path, help="a teastar bench output folder, or a benchmark .db")
    p.add_argument("--port", type=int, default=8888, help="port on 127.0.0.1 (default: 8888)")
    p.add_argument("--verbose", action="store_true", help="show OMPL's log messages")
    p.set_defaults(run=_cmd_arena)
    return parser


def _quiet_ompl(verbose: bool) -> None:
    """OMPL logs at debug level by default; our commands show warnings only (errors become
    one line of ours), unless asked."""
    import ompl.util as ou

    ou.setLogLevel(ou.LOG_INFO if verbose else ou.LOG_NONE)


def _as_options(exc: TeastarError) -> str:
    """The error's message, a setting it starts with named by its option (``runs`` as
    ``--runs``): the library names settings, the command names flags."""
    from teastar_ompl.bench.run_settings import BENCH_OPTIONS

    message = str(exc)
    name = getattr(exc, "setting", None)
    if not name or not re.match(rf"{re.escape(name)}\b", message):
        return message
    declared = {s.name: s for s in (*BENCH_OPTIONS, *ALL_SETTINGS, *MAP_OPTIONS, LENGTH_BOUND)}
    option = declared[name].option if name in declared else "--" + name.replace("_", "-")
    return option + message[len(name) :]


def _terminate(signum: int, _frame: Any) -> None:
    raise KeyboardInterrupt  # so that every finally block runs: workers stopped, files whole


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``teastar`` command; returns the exit code."""
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        args = parser.parse_args(join_point_arguments(argv))
    except SystemExit as exc:  # --help, or a usage error already printed as one line
        return int(exc.code or 0)
    if args.command in ("bench", "arena"):
        _quiet_ompl(args.verbose)
    try:
        return args.run(args)
    except TeastarError as exc:
        print(f"teastar {args.command}: error: {_said(_as_options(exc))}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as exc:  # an output folder we may not write, a full disk
        name = exc.filename or getattr(exc, "filename2", None) or "output"
        message = _said(f"{name}: {exc.strerror or exc}")
        print(f"teastar {args.command}: error: {message}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except MemoryError:
        print(f"teastar {args.command}: error: out of memory", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print(f"teastar {args.command}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


def _without_scipy() -> None:
    """Keep scipy out of this process. numba, when scipy is installed, imports scipy.linalg
    as its target loads (for np.dot and np.linalg in nopython code, which our kernels do not
    use): 0.3 s of the 1 s of CPU ``teastar plan`` takes. Only the command's own process
    goes without it (`run`, not `main`): a program that calls `main` keeps its scipy."""
    sys.modules.setdefault("scipy", None)  # None: ``import scipy`` raises ImportError


def run() -> None:
    """The console entry point: `main`, then an exit that skips the interpreter's teardown
    once OMPL is loaded (nanobind would print a leak report for objects OMPL's wheel never
    frees; everything of ours is flushed and closed by then)."""
    signal.signal(signal.SIGTERM, _terminate)
    if sys.argv[1:2] in (["plan"], ["scen"]):
        _without_scipy()
    code = main()
    if "ompl" in sys.modules:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    sys.exit(code)


__all__ = [
    "EXIT_BAD_INPUT",
    "EXIT_CODES",
    "EXIT_INTERRUPTED",
    "EXIT_NO_PATH",
    "EXIT_OK",
    "EXIT_PARTIAL",
    "LENGTH_BOUND",
    "PLOT_FORMATS",
    "build_parser",
    "join_point_arguments",
    "main",
    "run",
]


if __name__ == "__main__":  # pragma: no cover
    run()
