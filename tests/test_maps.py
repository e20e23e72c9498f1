"""Map loaders, the world frame, and the derived maps (coarsen, inflate, distance field)."""

from __future__ import annotations

import json
import math
import struct
import zlib
from pathlib import Path

import cv2
import numpy as np
import pytest
import shapely
from conftest import DATA
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from teastar_ompl.errors import MapError, TeastarError
from teastar_ompl.maps import GridMap, load_map


def write_image(path: Path, pixels: np.ndarray) -> Path:
    assert cv2.imwrite(str(path), pixels), path
    return path


def write_gray_alpha_png(path: Path, pixels: np.ndarray) -> Path:
    """A PNG of colour type 4 (gray + alpha), which cv2.imwrite cannot produce."""

    def chunk(kind: bytes, data: bytes) -> bytes:
        crc = zlib.crc32(kind + data) & 0xFFFFFFFF
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", crc)

    h, w, _ = pixels.shape
    raw = b"".join(b"\0" + pixels[r].astype(np.uint8).tobytes() for r in range(h))
    header = struct.pack(">IIBBBBB", w, h, 8, 4, 0, 0, 0)
    body = chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + body)
    return path


def brute_squared_distance(occ: np.ndarray) -> np.ndarray:
    """Squared cell distance to the nearest obstacle cell, by trying every pair."""
    obstacles = np.argwhere(occ)
    rows, cols = np.indices(occ.shape)
    if len(obstacles) == 0:
        return np.full(occ.shape, np.inf)
    d2 = (rows[..., None] - obstacles[:, 0]) ** 2 + (cols[..., None] - obstacles[:, 1]) ** 2
    return d2.min(axis=-1).astype(float)


small_maps = arrays(
    bool,
    st.tuples(st.integers(1, 12), st.integers(1, 12)),
    elements=st.booleans(),
)


# -- images ---------------------------------------------------------------------------------
def test_gray_image_threshold_is_inclusive_and_options_apply(tmp_path: Path) -> None:
    pixels = np.array([[0, 126, 127, 128, 255]], dtype=np.uint8)
    path = write_image(tmp_path / "strip.png", pixels)
    grid = load_map(path, resolution=0.25, origin=(-3.0, 4.5))
    assert grid.occupied.tolist() == [[True, True, True, False, False]]
    assert (grid.name, grid.resolution, grid.origin) == ("strip", 0.25, (-3.0, 4.5))
    assert load_map(path, threshold=128).occupied.tolist() == [[True, True, True, True, False]]
    assert load_map(path, threshold=0).occupied.tolist() == [[True, False, False, False, False]]


def test_image_rows_keep_their_order_and_extension_case_is_ignored(tmp_path: Path) -> None:
    pixels = np.full((3, 2), 255, dtype=np.uint8)
    pixels[0, 1] = 0  # top-right pixel
    grid = load_map(write_image(tmp_path / "TOP.PNG", pixels))
    assert grid.occupied.tolist() == [[False, True], [False, False], [False, False]]
    # Row 0 is the top of the world: its centre has the largest y.
    assert grid.cell_center(1, 0) == (1.5, 2.5)


def test_negate_makes_light_the_obstacle(tmp_path: Path) -> None:
    pixels = np.array([[0, 100, 127, 128, 255]], dtype=np.uint8)
    path = write_image(tmp_path / "n.pgm", pixels)
    plain = load_map(path).occupied
    assert load_map(path, negate=True).occupied.tolist() == (~plain).tolist()
    assert load_map(path, negate=True).occupied.tolist() == [[False, False, False, True, True]]


def test_colour_image_uses_bgr_luminance(tmp_path: Path) -> None:
    # Pure blue is gray 29 and pure red gray 76; a threshold of 50 tells them apart, and
    # would give the opposite answer if the channels were read as RGB.
    bgr = np.array([[[255, 0, 0], [0, 0, 255], [0, 255, 0], [255, 255, 255]]], dtype=np.uint8)
    grid = load_map(write_image(tmp_path / "colour.png", bgr), threshold=50)
    assert grid.occupied.tolist() == [[True, False, False, False]]


def test_alpha_is_composited_over_white(tmp_path: Path) -> None:
    bgra = np.zeros((1, 4, 4), dtype=np.uint8)
    bgra[0, :, 3] = [255, 0, 64, 200]  # opaque, transparent, mostly and barely transparent
    grid = load_map(write_image(tmp_path / "alpha.png", bgra))
    assert grid.occupied.tolist() == [[True, False, False, True]]


def test_gray_alpha_png(tmp_path: Path) -> None:
    la = np.array([[[0, 255], [0, 0], [255, 255], [30, 220]]], dtype=np.uint8)
    grid = load_map(write_gray_alpha_png(tmp_path / "la.png", la))
    assert grid.occupied.tolist() == [[True, False, False, True]]


def test_16_bit_image_is_scaled_to_8_bits(tmp_path: Path) -> None:
    # 32000 / 257 rounds to 125 (obstacle), 33000 / 257 to 128 (free).
    pixels = np.array([[0, 32000, 33000, 65535]], dtype=np.uint16)
    path = write_image(tmp_path / "deep.png", pixels)
    assert load_map(path).occupied.tolist() == [[True, True, False, False]]
    assert load_map(path, threshold=127.9).occupied.tolist() == [[True, True, False, False]]
    assert load_map(path, threshold=128).occupied.tolist() == [[True, True, True, False]]


def test_otsu_splits_two_light_clusters(tmp_path: Path) -> None:
    rng = np.random.default_rng(7)
    pixels = np.where(np.arange(40)[None, :] < 15, 150, 250).repeat(10, axis=0)
    pixels = (pixels + rng.integers(-5, 6, pixels.shape)).astype(np.uint8)
    path = write_image(tmp_path / "light.png", pixels)
    assert not load_map(path).occupied.any()  # everything is lighter than 127
    otsu = load_map(path, threshold="otsu").occupied
    assert otsu.tolist() == (np.arange(40)[None, :] < 15).repeat(10, axis=0).tolist()
    assert load_map(path, threshold="otsu", negate=True).occupied.tolist() == (~otsu).tolist()


@pytest.mark.parametrize("ext", [".pgm", ".bmp", ".tif", ".tiff", ".jpg", ".jpeg"])
def test_other_image_formats(tmp_path: Path, ext: str) -> None:
    pixels = np.full((16, 24), 255, dtype=np.uint8)
    pixels[4:12, 8:16] = 0  # wide flat regions survive JPEG
    grid = load_map(write_image(tmp_path / f"box{ext}", pixels))
    assert grid.occupied.shape == (16, 24)
    assert grid.occupied.tolist() == (pixels < 128).tolist()


# -- ROS map_server YAML ----------------------------------------------------------------------
def write_ros_map(tmp_path: Path, pixels: np.ndarray, **keys: object) -> Path:
    (tmp_path / "img").mkdir(exist_ok=True)
    write_image(tmp_path / "img" / "floor.pgm", pixels)
    doc = {
        "image": "img/floor.pgm",
        "resolution": 0.05,
        "origin": [-1.0, 2.0, 0.0],
        "occupied_thresh": 0.65,
        "free_thresh": 0.196,
        "negate": 0,
    }
    doc.update(keys)
    doc = {k: v for k, v in doc.items() if v is not None}
    path = tmp_path / "floor.yaml"
    path.write_text("".join(f"{k}: {json.dumps(v)}\n" for k, v in doc.items()))
    return path


def test_ros_yaml_trinary_with_unknown_as_occupied(tmp_path: Path) -> None:
    # p = (255 - v) / 255: 254 and 206 are free (p < 0.196); 205 (p = 0.196) and 100 are
    # unknown, which a binary grid treats as occupied; 0 is occupied.
    pixels = np.array([[0, 100, 205, 206, 254]], dtype=np.uint8)
    grid = load_map(write_ros_map(tmp_path, pixels))
    assert grid.occupied.tolist() == [[True, True, True, False, False]]
    assert (grid.name, grid.resolution, grid.origin) == ("floor", 0.05, (-1.0, 2.0))


def test_ros_yaml_negate_and_absolute_image_path(tmp_path: Path) -> None:
    pixels = np.array([[0, 49, 50, 255]], dtype=np.uint8)
    path = write_ros_map(tmp_path, pixels, negate=1)
    # Negated, p = v / 255: 0 and 49 are free (p < 0.196), 50 and 255 are not.
    assert load_map(path).occupied.tolist() == [[False, False, True, True]]
    absolute = write_ros_map(tmp_path, pixels, image=str(tmp_path / "img" / "floor.pgm"))
    assert load_map(absolute).occupied.tolist() == [[True, True, True, False]]


def test_ros_yaml_defaults_thresholds(tmp_path: Path) -> None:
    pixels = np.array([[0, 206, 205]], dtype=np.uint8)
    path = write_ros_map(tmp_path, pixels, occupied_thresh=None, free_thresh=None, negate=None)
    assert load_map(path).occupied.tolist() == [[True, False, True]]


@pytest.mark.parametrize(
    ("keys", "needle"),
    [
        ({"image": None}, "'image'"),
        ({"resolution": None}, "'resolution'"),
        ({"origin": None}, "'origin'"),
        ({"origin": [0.0, 0.0, "north"]}, "origin"),
        ({"resolution": -1}, "resolution"),
        ({"resolution": "fine"}, "resolution"),
        ({"negate": 2}, "negate"),
        ({"free_thresh": 0.9}, "free_thresh"),
        ({"occupied_thresh": 1.5}, "occupied_thresh"),
        ({"mode": "raw"}, "raw"),
        ({"image": "img/missing.pgm"}, "missing.pgm: no such file"),
    ],
)
def test_ros_yaml_errors(tmp_path: Path, keys: dict[str, object], needle: str) -> None:
    path = write_ros_map(tmp_path, np.zeros((2, 2), dtype=np.uint8), **keys)
    with pytest.raises(MapError) as info:
        load_map(path)
    message = str(info.value)
    assert message.startswith(str(path)) and needle in message and "\n" not in message


# -- the world frame --------------------------------------------------------------------------
@settings(max_examples=200, deadline=None)
@given(
    st.integers(1, 40),
    st.integers(1, 40),
    st.floats(1e-3, 50.0),
    st.floats(-1e4, 1e4),
    st.floats(-1e4, 1e4),
    st.data(),
)
def test_cell_center_round_trips(
    height: int, width: int, resolution: float, x0: float, y0: float, data: st.DataObject
) -> None:
    grid = GridMap.from_array(np.zeros((height, width)), resolution, (x0, y0))
    col = data.draw(st.integers(0, width - 1))
    row = data.draw(st.integers(0, height - 1))
    assert grid.world_to_cell(*grid.cell_center(col, row)) == (col, row)
    x0, y0, x1, y1 = grid.extent
    assert grid.world_to_cell(x1, y1) == (width - 1, 0)  # top-right corner, despite rounding
    assert grid.world_to_cell(x0, y0) == (0, height - 1)


def test_world_frame_of_a_loaded_map(tmp_path: Path) -> None:
    grid = load_map(write_ros_map(tmp_path, np.zeros((4, 6), dtype=np.uint8)))
    assert grid.extent == pytest.approx((-1.0, 2.0, -0.7, 2.2))
    assert grid.cell_center(0, 3) == pytest.approx((-0.975, 2.025))  # bottom-left cell
    assert grid.world_to_cell(-0.7, 2.2) == (5, 0)  # top-right corner: last column, row 0
    for col, row in [(0, 0), (5, 3), (2, 1)]:
        assert grid.world_to_cell(*grid.cell_center(col, row)) == (col, row)


def test_grid_map_copies_its_array() -> None:
    source = np.zeros((3, 3), dtype=bool)
    grid = GridMap(source[:, :])
    source[1, 1] = True
    assert source.flags.writeable and not grid.occupied[1, 1]


# -- Moving AI .map ---------------------------------------------------------------------------
def test_arena2_map() -> None:
    grid = load_map(DATA / "arena2.map")
    assert grid.occupied.shape == (209, 281)
    assert (grid.name, grid.resolution, grid.origin) == ("arena2", 1.0, (0.0, 0.0))
    # File row 2 reads "...@@@@@TT....." from column 84: '@' and 'T' block, '.' is free.
    assert grid.occupied[2, 88] and grid.occupied[2, 89] and not grid.occupied[2, 91]
    lines = (DATA / "arena2.map").read_text().splitlines()[4:]
    expected = [[ch in "@OTW" for ch in line] for line in lines]
    assert grid.occupied.tolist() == expected


def test_random512_map() -> None:
    grid = load_map(DATA / "random512-10-0.map")
    assert grid.occupied.shape == (512, 512)
    assert 0.05 < grid.occupied.mean() < 0.15  # about 10% random obstacles


def test_movingai_terrain_and_orientation(tmp_path: Path) -> None:
    path = tmp_path / "tiny.map"
    path.write_text("type octile\nheight 2\nwidth 7\nmap\n.GS@OTW\n.......\n")
    grid = load_map(path)
    assert grid.occupied.tolist() == [[False] * 3 + [True] * 4, [False] * 7]
    assert grid.cell_center(3, 0) == (3.5, 1.5)  # file row 0 is the top row
    assert load_map(path, resolution=2.0, origin=(1.0, 1.0)).extent == (1.0, 1.0, 15.0, 5.0)


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        (
            "type octile\nheight 2\nwidth 3\nmap\n...\n.x.\n",
            "line 6, column 2: unknown terrain 'x'",
        ),
        ("type octile\nheight 2\nwidth 3\nmap\n...\n....\n", "line 6: row has 4 characters"),
        ("type octile\nheight 3\nwidth 3\nmap\n...\n...\n", "line 7: expected 3 map rows"),
        ("type octile\nheight 1\nwidth 3\nmap\n...\n...\n", "line 6: more than the 1 map rows"),
        ("type tile\nheight 1\nwidth 3\nmap\n...\n", "line 1: map type 'tile'"),
        ("type octile\nheight one\nwidth 3\nmap\n...\n", "line 2: height must be"),
        ("type octile\nheight 0\nwidth 3\nmap\n", "line 2: height must be"),
        ("type octile\nwidth 3\nmap\n...\n", "line 3: header has no 'height'"),
        ("type octile\nheight 1\nwidth 3\n", "line 4: header has no 'map'"),
        ("type octile\nsize 3\nmap\n", "line 2: bad header line"),
        ("", "line 1: header has no 'map'"),
    ],
)
def test_movingai_errors(tmp_path: Path, text: str, needle: str) -> None:
    path = tmp_path / "bad.map"
    path.write_text(text)
    with pytest.raises(MapError) as info:
        load_map(path)
    message = str(info.value)
    assert message.startswith(str(path)) and needle in message and "\n" not in message


# -- errors common to every kind --------------------------------------------------------------
def _error_cases(tmp: Path) -> list[tuple[Path, dict[str, object], str]]:
    (tmp / "folder.png").mkdir()
    (tmp / "text.png").write_text("this is not an image")
    (tmp / "empty.png").write_bytes(b"")
    (tmp / "zero.pgm").write_bytes(b"P5\n0 0\n255\n")
    (tmp / "notes.txt").write_text("hello")
    (tmp / "noext").write_text("hello")
    (tmp / "list.yaml").write_text("- 1\n- 2\n")
    (tmp / "broken.yaml").write_text("image: [unclosed\n")
    (tmp / "box.wkt").write_text("POLYGON ((0 0, 1 0, 1 1, 0 0))\n")
    (tmp / "line.wkt").write_text("# a path is no obstacle\nLINESTRING (0 0, 1 1)\n")
    (tmp / "garbage.wkt").write_text("POLYGON ((0 0, 1")
    (tmp / "bowtie.wkt").write_text("POLYGON ((0 0, 2 2, 2 0, 0 2, 0 0))")
    (tmp / "bad.json").write_text("{not json")
    (tmp / "point.geojson").write_text('{"type": "Point", "coordinates": [1, 2]}')
    (tmp / "nogeom.geojson").write_text('{"type": "FeatureCollection"}')
    (tmp / "array.json").write_text("[1, 2]")
    grid_opts = {"bounds": (0, 0, 4, 4), "resolution": 1.0}
    return [
        (tmp / "missing.png", {}, "no such file"),
        (tmp / "missing.map", {}, "no such file"),
        (tmp / "missing.yaml", {}, "no such file"),
        (tmp / "missing.wkt", grid_opts, "no such file"),
        (tmp / "folder.png", {}, "is a directory"),
        (tmp / "text.png", {}, "not an image"),
        (tmp / "empty.png", {}, "empty file"),
        (tmp / "zero.pgm", {}, "image"),
        (tmp / "notes.txt", {}, "unknown map extension '.txt'"),
        (tmp / "noext", {}, "unknown map extension '(none)'"),
        (tmp / "list.yaml", {}, "not a ROS map_server YAML mapping"),
        (tmp / "broken.yaml", {}, "not valid YAML"),
        (tmp / "text.png", {"threshold": "median"}, "threshold"),
        (tmp / "text.png", {"thresh": 3}, "unknown option(s) thresh"),
        (tmp / "box.wkt", {}, "bounds"),
        (tmp / "box.wkt", {"bounds": (0, 0, 4, 4), "resolution": 0.3}, "whole number"),
        (tmp / "box.wkt", {"bounds": (0, 0, -4, 4), "resolution": 1.0}, "xmax > xmin"),
        (tmp / "line.wkt", grid_opts, "line 2: LineString is not an obstacle"),
        (tmp / "garbage.wkt", grid_opts, "line 1: bad WKT"),
        (tmp / "bowtie.wkt", grid_opts, "invalid Polygon"),
        (tmp / "bad.json", grid_opts, "not valid JSON"),
        (tmp / "point.geojson", grid_opts, "Point is not an obstacle"),
        (tmp / "nogeom.geojson", grid_opts, "no 'features' list"),
        (tmp / "array.json", grid_opts, "not a GeoJSON object"),
    ]


def test_every_error_is_one_line_naming_the_file(tmp_path: Path) -> None:
    for path, options, needle in _error_cases(tmp_path):
        with pytest.raises(MapError) as info:
            load_map(path, **options)
        message = str(info.value)
        assert message.startswith(f"{path}: "), message
        assert needle in message, message
        assert "\n" not in message, message
        assert isinstance(info.value, TeastarError) and isinstance(info.value, ValueError)


# -- polygons ---------------------------------------------------------------------------------
def test_square_polygon_blocks_the_expected_cells() -> None:
    grid = GridMap.from_polygons([shapely.box(2, 3, 5, 6)], (0, 0, 10, 10), 1.0)
    expected = np.zeros((10, 10), dtype=bool)
    expected[4:7, 2:5] = True  # columns 2-4; y from 3 to 6 is rows 6 down to 4
    assert grid.occupied.tolist() == expected.tolist()
    assert (grid.origin, grid.resolution) == ((0.0, 0.0), 1.0)


def test_cell_centres_on_the_boundary_count_as_inside() -> None:
    # Edges at x = 0.5 and 2.5, y = 0.5 and 1.5 pass through cell centres.
    grid = GridMap.from_polygons([shapely.box(0.5, 0.5, 2.5, 1.5)], (0, 0, 4, 4), 1.0)
    assert int(grid.occupied.sum()) == 6
    assert grid.occupied[2:4, 0:3].all()
    # The same at a resolution that is not exact in binary.
    fine = GridMap.from_polygons([shapely.box(0.25, 0.25, 0.45, 0.35)], (0, 0, 1, 1), 0.1)
    assert int(fine.occupied.sum()) == 6


def test_polygons_match_a_cell_by_cell_reference() -> None:
    ring = shapely.Point(0.3, -0.4).buffer(1.1).difference(shapely.Point(0.3, -0.4).buffer(0.5))
    shapes = [ring, shapely.MultiPolygon([shapely.box(-2, 1, -1.5, 2), shapely.box(1, 1, 2, 1.5)])]
    grid = GridMap.from_polygons(shapes, (-2.0, -2.0, 2.0, 2.0), 0.125)
    union = shapely.union_all(shapes)
    expected = [
        [union.covers(shapely.Point(grid.cell_center(c, r))) for c in range(grid.width)]
        for r in range(grid.height)
    ]
    assert grid.occupied.shape == (32, 32)
    assert grid.occupied.tolist() == expected
    assert not grid.occupied[grid.world_to_cell(0.3, -0.4)[::-1]]  # the hole is free


def test_wkt_file_lines_comments_and_collections(tmp_path: Path) -> None:
    path = tmp_path / "arena.WKT"
    path.write_text(
        "# obstacles\n\nPOLYGON ((0 0, 1 0, 1 1, 0 1, 0 0))\n"
        "GEOMETRYCOLLECTION (POLYGON ((3 3, 4 3, 4 4, 3 4, 3 3)))\n"
    )
    grid = load_map(path, bounds=(0, 0, 4, 4), resolution=1.0)
    assert grid.name == "arena"
    assert np.argwhere(grid.occupied).tolist() == [[0, 3], [3, 0]]
    multi = tmp_path / "multi.wkt"
    multi.write_text(
        "GEOMETRYCOLLECTION (\n  POLYGON ((0 0, 1 0, 1 1, 0 1, 0 0)),\n"
        "  MULTIPOLYGON (((3 3, 4 3, 4 4, 3 4, 3 3)))\n)\n"
    )
    assert load_map(multi, bounds=(0, 0, 4, 4), resolution=1.0).occupied.tolist() == (
        grid.occupied.tolist()
    )


def test_geojson_bounds_and_resolution_from_the_file(tmp_path: Path) -> None:
    square = {"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]]]}
    doc = {
        "type": "FeatureCollection",
        "bounds": [0, 0, 2, 2],
        "resolution": 0.5,
        "features": [
            {"type": "Feature", "properties": {}, "geometry": square},
            {"type": "Feature", "properties": {}, "geometry": None},
        ],
    }
    path = tmp_path / "room.geojson"
    path.write_text(json.dumps(doc))
    grid = load_map(path)
    assert (grid.occupied.shape, grid.resolution) == ((4, 4), 0.5)
    assert grid.occupied[2:, :2].all() and int(grid.occupied.sum()) == 4
    coarse = load_map(path, resolution=1.0)  # options override the file's defaults
    assert coarse.occupied.tolist() == [[False, False], [True, False]]
    bare = tmp_path / "bare.json"
    bare.write_text(json.dumps(square))
    assert load_map(bare, bounds=(0, 0, 2, 2), resolution=1.0).occupied.tolist() == (
        coarse.occupied.tolist()
    )


def test_rasterize_rejects_lines_and_bad_bounds() -> None:
    with pytest.raises(MapError, match="LineString"):
        GridMap.from_polygons([shapely.LineString([(0, 0), (1, 1)])], (0, 0, 2, 2), 1.0)
    with pytest.raises(MapError, match="whole number"):
        GridMap.from_polygons([], (0, 0, 2.5, 2), 1.0)
    assert not GridMap.from_polygons([], (0, 0, 3, 2), 1.0).occupied.any()


# -- coarsen ----------------------------------------------------------------------------------
def test_coarsen_blocks_a_cell_when_any_pixel_is_blocked() -> None:
    occ = np.zeros((4, 6), dtype=bool)
    occ[1, 2] = True
    occ[3, 5] = True
    coarse = GridMap.from_array(occ, 0.5, (1.0, -1.0), "m").coarsen(1.0)
    assert coarse.occupied.tolist() == [[False, True, False], [False, False, True]]
    assert (coarse.resolution, coarse.origin, coarse.name) == (1.0, (1.0, -1.0), "m")


def test_coarsen_keeps_the_lower_left_corner_and_pads_top_and_right() -> None:
    occ = np.zeros((3, 3), dtype=bool)
    occ[0, 0] = True  # top-left pixel: lands in the top coarse row, with padding above it
    occ[2, 2] = True  # bottom-right pixel: lands in the right coarse column
    grid = GridMap.from_array(occ)
    coarse = grid.coarsen(2.0)
    assert coarse.occupied.tolist() == [[True, False], [False, True]]
    assert coarse.origin == grid.origin and coarse.extent == (0.0, 0.0, 4.0, 4.0)
    assert not GridMap.from_array(np.zeros((3, 3))).coarsen(2.0).occupied.any()


@settings(max_examples=100, deadline=None)
@given(small_maps, st.integers(1, 5))
def test_coarsen_matches_a_world_frame_reference(occ: np.ndarray, k: int) -> None:
    grid = GridMap.from_array(occ, 0.1, (2.0, -3.0))
    coarse = grid.coarsen(0.1 * k)
    expected = np.zeros(coarse.occupied.shape, dtype=bool)
    for row, col in np.argwhere(occ):
        c, r = coarse.world_to_cell(*grid.cell_center(col, row))
        expected[r, c] = True
    assert coarse.occupied.tolist() == expected.tolist()


def test_coarsen_and_robot_radii_far_past_the_map() -> None:
    occ = np.zeros((3, 4), dtype=bool)
    occ[1, 2] = True
    grid = GridMap.from_array(occ)
    huge = grid.coarsen(1e9)  # k * rows would overflow int64 without the clamp
    assert huge.occupied.tolist() == [[True]] and huge.resolution == 1e9
    assert grid.clear_for_robot(1e300).occupied.all() and grid.inflate(1e300).occupied.all()
    with pytest.raises(MapError, match="more than any map has"):
        GridMap.from_array(occ, 1e-9).coarsen(1e9)


def test_coarsen_rejects_sizes_that_are_not_multiples() -> None:
    grid = GridMap.from_array(np.zeros((4, 4)), 0.1)
    assert grid.coarsen(0.3).occupied.shape == (2, 2)  # 0.3 / 0.1 is 2.9999999999999996
    assert grid.coarsen(0.1).occupied.tolist() == grid.occupied.tolist()
    for bad in (0.25, 0.05, 0.0, -0.2, math.nan):
        with pytest.raises(MapError):
            grid.coarsen(bad)


# -- inflate ----------------------------------------------------------------------------------
@pytest.mark.parametrize("cells2", [1, 2, 3, 4, 5, 8, 9, 10, 13, 25, 50])
def test_inflating_one_pixel_blocks_exactly_the_disc(cells2: int) -> None:
    occ = np.zeros((21, 23), dtype=bool)
    occ[10, 11] = True
    grid = GridMap.from_array(occ, 0.3, (5.0, 5.0))
    radius = math.sqrt(cells2) * 0.3  # exactly the distance to some cells: they are in
    rows, cols = np.indices(occ.shape)
    expected = (rows - 10) ** 2 + (cols - 11) ** 2 <= cells2
    assert grid.inflate(radius).occupied.tolist() == expected.tolist()
    just_short = (rows - 10) ** 2 + (cols - 11) ** 2 < cells2
    assert grid.inflate(radius * (1 - 1e-6)).occupied.tolist() == just_short.tolist()


def test_inflate_by_zero_is_the_same_map_and_bad_radii_fail() -> None:
    occ = np.eye(5, dtype=bool)
    grid = GridMap.from_array(occ, 2.0)
    same = grid.inflate(0)
    assert same.occupied.tolist() == occ.tolist() and same.resolution == 2.0
    assert not GridMap.from_array(np.zeros((3, 3))).inflate(10.0).occupied.any()
    for bad in (-1.0, math.inf, math.nan):
        with pytest.raises(MapError):
            grid.inflate(bad)


@settings(max_examples=100, deadline=None)
@given(small_maps, st.floats(0.0, 6.0))
def test_inflate_matches_brute_force(occ: np.ndarray, radius: float) -> None:
    grid = GridMap.from_array(occ, 0.5)
    expected = brute_squared_distance(occ) * 0.25 <= radius * radius * (1 + 1e-9)
    assert grid.inflate(radius).occupied.tolist() == expected.tolist()


# -- distance field ---------------------------------------------------------------------------
@settings(max_examples=100, deadline=None)
@given(small_maps)
def test_distance_field_matches_brute_force(occ: np.ndarray) -> None:
    grid = GridMap.from_array(occ, 0.25)
    field = grid.distance_field()
    assert field.dtype == np.float64 and field.shape == occ.shape
    expected = np.sqrt(brute_squared_distance(occ)) * 0.25
    np.testing.assert_array_equal(field, expected)


def test_distance_field_details() -> None:
    occ = np.zeros((5, 40), dtype=bool)
    occ[2, 0] = True
    field = GridMap.from_array(occ, 2.0).distance_field()
    assert field[2, 0] == 0.0
    assert field[2, 39] == 78.0  # the far border is not an obstacle
    assert field[0, 3] == pytest.approx(2.0 * math.sqrt(13), rel=1e-15)
    empty = GridMap.from_array(np.zeros((2, 3))).distance_field()
    assert np.isinf(empty).all() and empty.shape == (2, 3)


def test_cell_centers_is_cell_center_for_many_cells() -> None:
    grid = GridMap.from_array(np.zeros((4, 6), dtype=bool), resolution=0.5, origin=(-1.0, 2.0))
    cells = [(0, 0), (5, 3), (2, 1)]
    np.testing.assert_allclose(grid.cell_centers(cells), [grid.cell_center(*c) for c in cells])


@settings(max_examples=150, deadline=None)
@given(
    small_maps,
    st.floats(1e-3, 50.0),
    st.floats(-1e3, 1e3),
    st.floats(-1e3, 1e3),
    st.sampled_from([0.0, 0.5, -2.0]),
    st.data(),
)
def test_free_cell_at_is_contains_world_to_cell_and_is_free(
    occ: np.ndarray, resolution: float, x0: float, y0: float, yaw: float, data: st.DataObject
) -> None:
    grid = GridMap(occ, resolution, (x0, y0), yaw=yaw)
    ex0, ey0, ex1, ey1 = grid.extent
    corners = [(ex0, ey0), (ex1, ey1), (ex0, ey1), (ex1, ey0)]
    centres = [grid.cell_center(c, r) for r in range(grid.height) for c in range(grid.width)]
    pad = resolution
    inside = st.tuples(st.floats(ex0 - pad, ex1 + pad), st.floats(ey0 - pad, ey1 + pad))
    points = [*corners, *centres[:5], (math.nan, ey0), *data.draw(st.lists(inside, max_size=20))]
    for x, y in points:
        expected = None
        if grid.contains_point(x, y):
            cell = grid.world_to_cell(x, y)
            expected = cell if grid.is_free(*cell) else None
        assert grid.free_cell_at(x, y) == expected, (x, y)
