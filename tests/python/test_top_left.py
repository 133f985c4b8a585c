"""The top-left rule: tilings whose shared edges pass exactly through pixel centres cover each pixel
exactly once.

Each tile is rendered on its own (its own class, or its own render call) and the channels are summed:
the sum must be 1 on every pixel of the tiled region and 0 elsewhere. The region's pixels come from the
rule itself, worked out by hand for the literal case and in rational arithmetic (_helpers.exact_yaw0_mask)
for random tilings.

Exactness needs yaw 0 (or -0.0) and dyadic coordinates: then cos = 1, sin = 0 and every step of the
rasterizer is exact in binary64. A tiling rotated by 180 degrees is *not* tested for exact coverage:
yaw = pi in binary64 has sin(pi) = 1.2e-16, so every edge is tilted by 1.2e-16 rad about its own box's
centre. A pixel centre exactly on a nominal edge then lies a few 1e-15 m to one side or the other of the
edge actually computed, depending on where along the edge it is, and the two tiles sharing an edge compute
two slightly different lines (each tilted about its own centre); such a pixel may be covered twice or not
at all. That is floating point, not the rule; rotated tilings are instead checked to cover every pixel
exactly once away from (beyond 1e-9 m of) their shared edges.
"""

from __future__ import annotations

import math

import numpy as np
import planview as pv
import pytest
from _helpers import boundary_distance, exact_yaw0_mask

DEFAULT = ((512, 512), (-32.0, 32.0), (0.0, 64.0))


def render_tiles(tiles, grid_args, per_call=False):
    size, x_range, y_range = grid_args
    g = pv.PlanGrid(size=size, x_range=x_range, y_range=y_range)
    tiles = np.asarray(tiles, float)
    if per_call:
        return np.stack([pv.render(t[None], [0], g, 1)[0] for t in tiles])
    return pv.render(tiles, np.arange(len(tiles)), g, len(tiles))


def box_from_edges(xl, xr, yb, yt, yaw=0.0):
    return [(xl + xr) / 2, (yb + yt) / 2, yaw, yt - yb, xr - xl]


def test_four_tiles_with_cuts_through_pixel_centres_by_hand(backend):
    # Region X in [-1, 1], Y in [10, 12] (edges on pixel boundaries: columns 248..263, rows 416..431).
    # Cut X = 0.0625 is column 256's centre line; cut Y = 11.0625 is row 423's centre line.
    xl, xm, xr = -1.0, 0.0625, 1.0
    yb, ym, yt = 10.0, 11.0625, 12.0
    tiles = [
        box_from_edges(xl, xm, ym, yt),  # top-left
        box_from_edges(xm, xr, ym, yt),  # top-right
        box_from_edges(xl, xm, yb, ym),  # bottom-left
        box_from_edges(xm, xr, yb, ym),  # bottom-right
    ]
    img = render_tiles(tiles, DEFAULT)
    # Column 256 (on the vertical cut) goes to the right tiles, whose left edge it is; row 423 (on the
    # horizontal cut) to the bottom tiles, whose top edge it is.
    expected = np.zeros((4, 512, 512), np.uint8)
    expected[0, 416:423, 248:256] = 1
    expected[1, 416:423, 256:264] = 1
    expected[2, 423:432, 248:256] = 1
    expected[3, 423:432, 256:264] = 1
    assert np.array_equal(img, expected)
    region = np.zeros((512, 512), np.uint8)
    region[416:432, 248:264] = 1
    assert np.array_equal(img.sum(axis=0), region)


def test_strips_between_consecutive_pixel_centres(backend):
    # Vertical strips one pixel wide whose edges are all on column centre lines: each takes exactly the
    # one column on its left edge. Horizontal strips likewise take the row on their top edge.
    xs = -32 + (np.arange(100, 141) + 0.5) / 8  # centres of columns 100..140
    tiles = [box_from_edges(a, b, 20.0, 21.0) for a, b in zip(xs[:-1], xs[1:])]
    img = render_tiles(tiles, DEFAULT)
    for i in range(len(tiles)):
        expected = np.zeros((512, 512), np.uint8)
        expected[344:352, 100 + i] = 1  # Y in [20, 21]: rows 344..351
        assert np.array_equal(img[i], expected)
    ys = 64 - (np.arange(50, 91) + 0.5) / 8  # centres of rows 50..90, decreasing Y
    tiles = [box_from_edges(-1.0, 1.0, b, a) for a, b in zip(ys[:-1], ys[1:])]
    img = render_tiles(tiles, DEFAULT)
    for i in range(len(tiles)):
        expected = np.zeros((512, 512), np.uint8)
        expected[50 + i, 248:264] = 1
        assert np.array_equal(img[i], expected)


def guillotine(rng, x0, x1, y0, y1, unit, depth, top=True):
    """Split [x0, x1] x [y0, y1] recursively at random multiples of unit (exact dyadic cuts)."""
    nx, ny = round((x1 - x0) / unit), round((y1 - y0) / unit)
    if depth == 0 or (nx < 2 and ny < 2) or (not top and rng.random() < 0.08):
        return [(x0, x1, y0, y1)]
    if nx >= 2 and (ny < 2 or rng.random() < 0.5):
        cut = x0 + int(rng.integers(1, nx)) * unit
        return guillotine(rng, x0, cut, y0, y1, unit, depth - 1, False) + guillotine(
            rng, cut, x1, y0, y1, unit, depth - 1, False
        )
    cut = y0 + int(rng.integers(1, ny)) * unit
    return guillotine(rng, x0, x1, y0, cut, unit, depth - 1, False) + guillotine(
        rng, x0, x1, cut, y1, unit, depth - 1, False
    )


GRIDS = [
    DEFAULT,
    ((128, 128), (-8.0, 8.0), (0.0, 16.0)),  # 0.125 m
    ((64, 32), (-4.0, 4.0), (0.0, 8.0)),  # 0.25 m columns, 0.125 m rows
    ((40, 72), (-2.25, 2.25), (-1.25, 1.25)),  # 0.0625 m, the origin in the middle
]


@pytest.mark.parametrize("grid_args", GRIDS, ids=["default", "square", "non-square", "small-pixels"])
@pytest.mark.parametrize("seed", range(3))
def test_random_guillotine_tilings_cover_once(backend, grid_args, seed):
    """Random tilings cut at multiples of half a pixel: cuts on pixel boundaries and on pixel centre lines.
    Regions reach beyond the grid on some sides, so clipping is part of it."""
    rng = np.random.default_rng(600 + 10 * seed + len(grid_args[0]) + grid_args[0][1])
    size, (gx0, gx1), (gy0, gy1) = grid_args
    h, w = size
    sx, sy = (gx1 - gx0) / w, (gy1 - gy0) / h
    unit = min(sx, sy) / 2  # both are powers of two here: every multiple of unit is a half-pixel multiple
    # region: edges on half-pixel multiples, possibly outside the grid
    x0 = gx0 + int(rng.integers(-8, w)) * unit
    x1 = min(x0 + int(rng.integers(8, 2 * w)) * unit, gx1 + 8 * unit)
    y0 = gy0 + int(rng.integers(-8, h)) * unit
    y1 = min(y0 + int(rng.integers(8, 2 * h)) * unit, gy1 + 8 * unit)
    cells = guillotine(rng, x0, x1, y0, y1, unit, depth=9)
    assert len(cells) >= 4
    tiles = [box_from_edges(*c) for c in cells]
    img = render_tiles(tiles, grid_args)
    cover = img.sum(axis=0, dtype=np.int64)
    region = exact_yaw0_mask(box_from_edges(x0, x1, y0, y1), size, (gx0, gx1), (gy0, gy1))
    assert region.sum() > 0
    assert np.array_equal(cover, region), f"{int((cover != region).sum())} pixels covered != once"
    # every tile, on its own, is exactly its top-left-rule pixels
    for i, t in enumerate(tiles):
        assert np.array_equal(img[i], exact_yaw0_mask(t, size, (gx0, gx1), (gy0, gy1)))
    # the cuts really did go through pixel centres (odd multiples of half a column / row)
    xs = {round((c[0] - gx0) / (sx / 2)) for c in cells} | {round((c[1] - gx0) / (sx / 2)) for c in cells}
    ys = {round((gy1 - c[3]) / (sy / 2)) for c in cells} | {round((gy1 - c[2]) / (sy / 2)) for c in cells}
    assert any(v % 2 == 1 for v in xs | ys)


@pytest.mark.parametrize("offset", [0.0, 0.0625], ids=["cuts-on-boundaries", "cuts-on-centres"])
@pytest.mark.parametrize("yaw", [0.0, -0.0])
def test_regular_tiling_all_cuts_on_centres_or_boundaries(backend, offset, yaw):
    # 12 x 10 tiles of 0.75 m x 1.25 m (6 x 10 pixels) on the default grid, every cut on a pixel
    # boundary (offset 0) or every cut on a pixel centre line (offset half a pixel).
    xs = -5.0 + offset + 0.75 * np.arange(13)
    ys = 20.0 + offset + 1.25 * np.arange(11)
    tiles = [box_from_edges(xs[i], xs[i + 1], ys[j], ys[j + 1], yaw) for i in range(12) for j in range(10)]
    img = render_tiles(tiles, DEFAULT)
    assert np.all(img.sum(axis=(1, 2)) == 60)  # every tile gets 6 x 10 pixels either way
    cover = img.sum(axis=0)
    region = exact_yaw0_mask(box_from_edges(xs[0], xs[-1], ys[0], ys[-1]), *DEFAULT)
    assert region.sum() == 72 * 100
    assert np.array_equal(cover, region)


def test_tiling_one_box_per_render_call(backend):
    rng = np.random.default_rng(700)
    grid_args = ((64, 48), (-3.0, 3.0), (0.0, 8.0))  # 0.125 m
    cells = guillotine(rng, -3.5, 2.5625, -0.4375, 7.0, 0.0625, depth=7)
    tiles = [box_from_edges(*c) for c in cells]
    img = render_tiles(tiles, grid_args, per_call=True)
    cover = img.sum(axis=0, dtype=np.int64)
    region = exact_yaw0_mask(box_from_edges(-3.5, 2.5625, -0.4375, 7.0), *grid_args)
    assert np.array_equal(cover, region)


@pytest.mark.parametrize("theta", [0.3, math.pi / 6, 1.0, 2.0, math.pi, 4.0])
def test_rotated_tilings_cover_once_away_from_shared_edges(backend, theta):
    """A 5 x 4 grid of 1.5 m x 2 m tiles rotated by theta about the origin: every pixel whose centre is
    more than 1e-9 m from every tile edge is covered once inside the union and never outside it; pixels
    closer than that are counted (they should be very rare) and only checked to be covered at most twice."""
    grid_args = ((160, 160), (-10.0, 10.0), (-10.0, 10.0))
    c, s = math.cos(theta), math.sin(theta)
    tiles = []
    for i in range(5):
        for j in range(4):
            u, v = -3.75 + 1.5 * (i + 0.5), -4.0 + 2.0 * (j + 0.5)  # tile centre before rotation
            tiles.append([c * u - s * v, s * u + c * v, theta, 2.0, 1.5])
    img = render_tiles(tiles, grid_args)
    cover = img.sum(axis=0, dtype=np.int64)
    (h, w), (x0, x1), (y0, y1) = grid_args
    px = x0 + (np.arange(w) + 0.5) * (x1 - x0) / w
    py = y1 - (np.arange(h) + 0.5) * (y1 - y0) / h
    px, py = np.meshgrid(px, py)
    dist = np.stack([boundary_distance(t, px, py) for t in tiles])
    near = (np.abs(dist) < 1e-9).any(axis=0)
    # inside the union: local coordinates of the whole 7.5 m x 8 m block
    u = c * px + s * py
    v = -s * px + c * py
    union = (np.abs(u) < 3.75) & (np.abs(v) < 4.0)
    assert near.sum() <= 5
    assert np.all(cover[~near] == union[~near])
    assert np.all(cover[near] <= 2)
    assert cover.sum() > 3000
