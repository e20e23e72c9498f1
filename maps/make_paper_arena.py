"""Rasterise paper-arena.geojson into paper-arena.png; --check prints the Table 2 comparison.

Pixel (col c, row r) centre is world (0.2 * (c + 0.5), 100 - 0.2 * (r + 0.5)), row 0 at the top;
it is black (0) when it lies inside or on an obstacle polygon, white (255) otherwise.
"""

import heapq
import json
import math
import sys
from pathlib import Path

import cv2
import numpy as np
import shapely

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

HERE = Path(__file__).resolve().parent
R2 = math.sqrt(2.0)


def rasterise() -> np.ndarray:
    gj = json.loads((HERE / "paper-arena.geojson").read_text())
    x0, y0, x1, y1 = gj["bounds"]
    res = gj["resolution"]
    w, h = round((x1 - x0) / res), round((y1 - y0) / res)
    xs = x0 + res * (np.arange(w) + 0.5)
    ys = y1 - res * (np.arange(h) + 0.5)
    px, py = np.meshgrid(xs, ys)
    black = np.zeros((h, w), dtype=bool)
    for f in gj["features"]:
        black |= shapely.intersects_xy(shapely.geometry.shape(f["geometry"]), px, py)
    return np.where(black, 0, 255).astype(np.uint8)


def dijkstra(occ, s, g):
    """Exact 8-connected shortest path (no corner cutting) between cells (col, row)."""
    dist = {s: 0.0}
    pq = [(0.0, s)]
    while pq:
        d, (c, r) = heapq.heappop(pq)
        if (c, r) == g:
            return d
        if d > dist[(c, r)]:
            continue
        for dc, dr in ((1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)):
            n = (c + dc, r + dr)
            if not (0 <= n[0] < occ.shape[1] and 0 <= n[1] < occ.shape[0]) or occ[n[1], n[0]]:
                continue
            if dc and dr and (occ[r, c + dc] or occ[r + dr, c]):
                continue
            nd = d + (R2 if dc and dr else 1.0)
            if nd < dist.get(n, math.inf):
                dist[n] = nd
                heapq.heappush(pq, (nd, n))
    return math.inf


def trace(occ, a, b):
    """Cells entered from a's centre towards b's (supercover, vertices touch all four cells),
    up to the first blocked touched cell; returns (cells, clear)."""
    (c, r), (c1, r1) = a, b
    dx, dy, sx, sy = abs(c1 - c), abs(r1 - r), 1 if c1 > c else -1, 1 if r1 > r else -1
    cells, i, j = [(c, r)], 0, 0
    while i < dx or j < dy:
        lhs = (2 * i + 1) * dy if i < dx and j < dy else (0 if i < dx else 1)
        rhs = (2 * j + 1) * dx if i < dx and j < dy else (1 if i < dx else 0)
        if lhs == rhs and (occ[r, c + sx] or occ[r + sy, c]):
            return cells, False
        c, i = (c + sx, i + 1) if lhs <= rhs else (c, i)
        r, j = (r + sy, j + 1) if lhs >= rhs else (r, j)
        if occ[r, c]:
            return cells, False
        cells.append((c, r))
    return cells, True


def check(img: np.ndarray) -> None:
    """Coarsen to cell_size cells (blocked if any pixel is black) and compare with Table 2."""
    cfg = tomllib.loads((HERE / "paper-cases.toml").read_text())
    k = round(cfg["map_options"]["cell_size"] / 0.2)
    occ = (img < 128).reshape(img.shape[0] // k, k, img.shape[1] // k, k).any(axis=(1, 3))

    def cell(p):  # world point -> (col, row), row 0 at the top
        return math.floor(p[0]), occ.shape[0] - 1 - math.floor(p[1])

    print("case   paper A*   ours A*   diff%  blocked    S (x,y)   ours TEA*  paper TEA*  diff%")
    for name, c in cfg["cases"].items():
        s, g = cell(c["start"]), cell(c["goal"])
        a = 5 * dijkstra(occ, s, g)
        cells, clear = trace(occ, s, g)
        n = len(cells) - 1
        while n > 0 and not trace(occ, s, cells[n])[1]:
            n -= 1
        sw = cells[n]
        t = 5 * (math.dist(s, sw) + dijkstra(occ, sw, g))
        pa, pt = c["paper_astar_length_px"], c["paper_teastar_length_px"]
        print(
            f"{name}  {pa:9.4f} {a:9.4f} {100 * (a - pa) / pa:+6.2f}  {not clear!s:7} "
            f"({sw[0] + 0.5:4.1f},{occ.shape[0] - sw[1] - 0.5:4.1f}) {t:9.4f}   {pt:9.4f} "
            f"{100 * (t - pt) / pt:+6.2f}"
        )


if __name__ == "__main__":
    img = rasterise()
    if "--check" in sys.argv[1:]:
        on_disk = cv2.imread(str(HERE / "paper-arena.png"), cv2.IMREAD_GRAYSCALE)
        print(
            "paper-arena.png matches the GeoJSON:", on_disk is not None and (on_disk == img).all()
        )
        check(img if on_disk is None else on_disk)
    else:
        cv2.imwrite(str(HERE / "paper-arena.png"), img, [cv2.IMWRITE_PNG_COMPRESSION, 9])
        print(f"wrote paper-arena.png ({img.shape[1]} x {img.shape[0]}, {(img == 0).sum()} black)")
