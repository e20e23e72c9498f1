"""The reconstructed paper arena: regenerable from its polygons, and faithful to Table 2."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest
import shapely.geometry
from conftest import MAPS

from teastar_ompl.bench.problems import load_problem
from teastar_ompl.maps import GridMap
from teastar_ompl.planning import query_cell, search_grid
from teastar_ompl.search import astar, line_clear


@pytest.fixture(scope="module")
def problem():
    return load_problem(MAPS / "paper-cases.toml")


@pytest.fixture(scope="module")
def arena(problem) -> GridMap:
    return problem.load_map()


def test_the_png_is_the_rasterised_polygons() -> None:
    doc = json.loads((MAPS / "paper-arena.geojson").read_text())
    geoms = [shapely.geometry.shape(f["geometry"]) for f in doc["features"]]
    expected = GridMap.from_polygons(geoms, doc["bounds"], doc["resolution"]).occupied
    image = cv2.imread(str(MAPS / "paper-arena.png"), cv2.IMREAD_GRAYSCALE)
    assert image.shape == (500, 500)
    np.testing.assert_array_equal(image < 128, expected)


def test_the_planning_grid_is_100_by_100_in_paper_units(arena: GridMap) -> None:
    assert (arena.width, arena.height, arena.resolution) == (100, 100, 1.0)
    assert arena.extent == (0.0, 0.0, 100.0, 100.0)


def test_astar_lengths_match_table_2_and_every_line_is_blocked(problem, arena) -> None:
    grid = search_grid(arena)
    assert len(problem.cases) == 6
    for case in problem.cases:
        start = query_cell(arena, case.start)
        goal = query_cell(arena, case.goal, "goal")
        length_px = astar(grid, start, goal).length * problem.length_scale
        assert length_px == pytest.approx(case.extra["paper_astar_length_px"], rel=0.03)
        assert not line_clear(grid, start, goal), case.name
