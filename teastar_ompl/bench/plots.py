"""Benchmark figures in ``DIR/plots/``: box plots of solve time (``time.png``), OMPL's time
(``ompl-time.png``) and path length per case, success rates, and per case each planner's
median-length path over the map. On SE2 the length is the x-y distance driven, and
``turning.png`` shows the turning in radians (OMPL's SE2 length mixes the two, see `summary`).

The paths are the benchmark's own: `experiment.run_experiment` copies each exact solution in a
post-run event and keeps, per planner, the run of median length (``logs/<case>.paths.json``);
no planner is run again for the pictures.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib import ticker
from matplotlib.colors import to_rgb
from matplotlib.figure import Figure

from teastar_ompl.bench.database import RunRow, is_se2, read_runs
from teastar_ompl.bench.folder import log_name, read_paths
from teastar_ompl.maps.grid_map import GridMap
from teastar_ompl.plotting import path_colors, save_figure

_COLUMNS = 4


def _order(runs: Sequence[RunRow]) -> tuple[list[str], list[str]]:
    cases: list[str] = []
    planners: list[str] = []
    for r in runs:
        if r.experiment not in cases:
            cases.append(r.experiment)
        if r.planner not in planners:
            planners.append(r.planner)
    return cases, planners


def _colors(planners: Sequence[str]) -> dict[str, str]:
    """Each planner's colour, the one `plot_paths` gives its path."""
    return dict(zip(planners, path_colors(len(planners)), strict=True))


def _light(color: str, share: float = 0.6) -> tuple[float, float, float]:
    """``color`` mixed with white (opaque, where alpha would be: PostScript has none)."""
    r, g, b = to_rgb(color)
    return share * r + 1.0 - share, share * g + 1.0 - share, share * b + 1.0 - share


def box_plots(
    runs: Sequence[RunRow], metric: str, out: Path, *, length_scale: float = 1.0, unit: str = ""
) -> Path:
    """One panel per case with a box per planner: ``metric`` ``"solve_time"`` (the planner's
    own work) or ``"time"`` (OMPL's Benchmark measure), over all runs on a log scale, or
    ``"length"`` (OMPL's), ``"xy_length"`` or ``"turning"`` (radians) over solved runs."""
    cases, planners = _order(runs)
    colors = _colors(planners)
    ncols = min(_COLUMNS, len(cases))
    nrows = math.ceil(len(cases) / ncols)
    fig = Figure(figsize=(3.2 * ncols, 2.8 * nrows))
    axes = fig.subplots(nrows, ncols, squeeze=False)
    for ax, case in zip(axes.flat, cases, strict=False):
        data, labels = [], []
        for p in planners:
            group = [r for r in runs if r.experiment == case and r.planner == p]
            if metric == "solve_time":
                values = [r.solve_time for r in group if r.solve_time is not None]
            elif metric == "time":
                values = [r.time for r in group]
            elif metric == "turning":
                values = [r.turning for r in group if r.turning is not None]
            else:
                picked = (r.xy_length if metric == "xy_length" else r.length for r in group)
                values = [v * length_scale for v in picked if v is not None]
            data.append(values if values else [np.nan])
            labels.append(p)
        parts = ax.boxplot(data, patch_artist=True, widths=0.6)
        for patch, p in zip(parts["boxes"], planners, strict=True):
            patch.set_facecolor(_light(colors[p]))
        ax.set_xticks(range(1, len(labels) + 1), labels, rotation=45, ha="right", fontsize=7)
        ax.set_title(case, fontsize=8)
        if metric in ("time", "solve_time"):
            ax.set_yscale("log")
            # plain numbers: the default 10^x labels go through mathtext, a second a figure
            ax.yaxis.set_major_locator(ticker.LogLocator(subs=(1.0, 2.0, 5.0)))
            ax.yaxis.set_major_formatter(ticker.FuncFormatter(lambda v, _: f"{v:g}"))
            ax.yaxis.set_minor_formatter(ticker.NullFormatter())
        ax.tick_params(axis="y", labelsize=7)
    for ax in axes.flat[len(cases) :]:
        ax.set_visible(False)
    what = {
        "solve_time": "solve time (s), the planner's own work",
        "time": "OMPL's time (s), with its termination-condition thread",
        "xy_length": f"path length ({unit or 'world units'}, x-y)",
        "turning": "turning (rad)",
    }.get(metric, f"path length ({unit or 'world units'})")
    fig.suptitle(f"{what} per case", fontsize=10)
    fig.tight_layout()
    return save_figure(fig, out)


def success_plot(runs: Sequence[RunRow], out: Path) -> Path:
    """Grouped bars: each planner's share of solved runs, per case."""
    cases, planners = _order(runs)
    colors = _colors(planners)
    width = 0.8 / len(planners)
    fig = Figure(figsize=(max(4.0, 0.5 + 0.35 * len(cases) * len(planners)), 3.2))
    ax = fig.add_subplot()
    x = np.arange(len(cases))
    for i, p in enumerate(planners):
        rates = []
        for case in cases:
            group = [r for r in runs if r.experiment == case and r.planner == p]
            rates.append(100.0 * sum(r.solved for r in group) / len(group) if group else 0.0)
        ax.bar(x + (i - (len(planners) - 1) / 2) * width, rates, width, label=p, color=colors[p])
    ax.set_xticks(x, cases, rotation=45 if len(cases) > 4 else 0, ha="right", fontsize=7)
    ax.set_ylim(0, 105)
    ax.set_ylabel("solved runs (%)")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set_title("success rate", fontsize=10)
    return save_figure(fig, out)


def path_pictures(
    bench_dir: Path,
    runs: Sequence[RunRow],
    grid_map: GridMap,
    out: Path,
    *,
    length_scale: float = 1.0,
) -> list[Path]:
    """Per case, the map with each planner's median-length path (``out/paths-<case>.png``)."""
    from teastar_ompl.plotting import plot_paths

    cases, planners = _order(runs)
    written = []
    for case in cases:
        kept = read_paths(bench_dir, case)
        # Every planner gets a slot (an empty path when it solved no run), so each keeps the
        # colour it has in the other figures.
        paths = [np.asarray(kept[p]["path"] if p in kept else [], dtype=float) for p in planners]
        labels = []
        for p in planners:
            times = [r.time for r in runs if r.experiment == case and r.planner == p]
            if p in kept:
                # on SE2 the distance driven: OMPL's length there adds the turning
                length = kept[p].get("xy_length", kept[p]["length"]) * length_scale
                labels.append(f"{p}: length {length:.4g}, median time {np.median(times):.3g} s")
            else:
                labels.append(f"{p}: no path")
        missing = [p for p in planners if p not in kept]
        title = f"{case}: median-length path per planner"
        if missing:
            title += f"\n(no path: {', '.join(missing)})"
        written.append(
            plot_paths(
                grid_map, paths, out / f"paths-{log_name(case)}.png", labels=labels, title=title
            )
        )
    return written


def draw_plots(
    db: Path,
    bench_dir: Path,
    grid_map: GridMap | None,
    *,
    length_scale: float = 1.0,
    unit: str = "",
) -> list[Path]:
    """All figures of a benchmark folder into ``bench_dir/plots``; the path pictures only
    when ``grid_map`` is given."""
    runs = read_runs(db)
    out = bench_dir / "plots"
    se2 = is_se2(runs)
    length = "xy_length" if se2 else "length"
    written = [
        box_plots(runs, "solve_time", out / "time.png"),
        box_plots(runs, "time", out / "ompl-time.png"),
        box_plots(runs, length, out / "length.png", length_scale=length_scale, unit=unit),
        *([box_plots(runs, "turning", out / "turning.png")] if se2 else []),
        success_plot(runs, out / "success.png"),
    ]
    if grid_map is not None:
        written += path_pictures(bench_dir, runs, grid_map, out, length_scale=length_scale)
    return written


__all__ = ["box_plots", "draw_plots", "path_pictures", "success_plot"]
