"""pv.render pixel for pixel against a brute-force point-in-polygon reference.

Reference: a pixel belongs to a box when its centre (documented formula, _helpers.pixel_centres) lies
inside the box's polygon (numpy corners, shapely.contains_xy). Pixel centres within TOL of a box edge are
ambiguous in floating point (the library and the reference round differently), so they are left out of
the strict comparison and counted; the top-left rule on exact edges is checked with dyadic boxes at
yaw 0, where all the arithmetic is exact, against the rule worked out by hand (and by rational arithmetic).
"""

from __future__ import annotations

import math

import numpy as np
import planview as pv
import pytest
import shapely
from _helpers import boundary_distance, corners_np, exact_yaw0_mask, pixel_centres, polygons
from conftest import BACKENDS

TOL = 1e-9  # metres (scaled by the coordinates' magnitude below)

SPECIAL_YAWS = [
    0.0,
    -0.0,
    math.pi / 2,
    math.pi,
    3 * math.pi / 2,
    2 * math.pi,
    -math.pi / 2,
    math.pi / 4,
    1e-12,
    -1e-15,
    1e-300,
    math.pi / 2 + 1e-12,
    math.pi - 1e-13,
    7 * math.pi,
]


def check_boxes_one_per_channel(boxes, grid_args, stats, dtype=np.uint8):
    """Render boxes with class i for box i and compare every channel with the reference.

    Only a window of pixels around each box (its corners' pixel range plus 2) is compared with shapely;
    everything outside the window must be 0. Returns nothing; accumulates ambiguous-pixel counts."""
    size, x_range, y_range = grid_args
    grid = pv.PlanGrid(size=size, x_range=x_range, y_range=y_range)
    n = len(boxes)
    img = pv.render(boxes, np.arange(n), grid, n, dtype=dtype)
    assert img.shape == (n, *size) and img.dtype == np.dtype(dtype)
    assert np.all((img == 0) | (img == 1))
    img = img.view(np.uint8) if img.dtype.itemsize == 1 else img.astype(np.uint8)
    h, w = size
    (x0, x1), (y0, y1) = x_range, y_range
    sx, sy = (x1 - x0) / w, (y1 - y0) / h
    cx, cy = pixel_centres(size, x_range, y_range)
    corners = corners_np(boxes)
    polys = polygons(boxes)
    for i in range(n):
        ch = img[i]
        assert ch.max(initial=0) <= 1
        col = (corners[i, :, 0] - x0) / sx - 0.5
        row = (y1 - corners[i, :, 1]) / sy - 0.5
        c0 = int(np.clip(np.floor(col.min()) - 2, 0, w))
        c1 = int(np.clip(np.ceil(col.max()) + 3, 0, w))
        r0 = int(np.clip(np.floor(row.min()) - 2, 0, h))
        r1 = int(np.clip(np.ceil(row.max()) + 3, 0, h))
        inside = int(ch[r0:r1, c0:c1].sum()) if (r0 < r1 and c0 < c1) else 0
        assert int(ch.sum()) == inside, f"box {i} {boxes[i]} drew pixels far outside itself"
        if not (r0 < r1 and c0 < c1):
            stats["outside"] += 1
            continue
        px, py = cx[r0:r1, c0:c1], cy[r0:r1, c0:c1]
        ref = shapely.contains_xy(polys[i], px, py)
        scale = max(1.0, float(np.abs(boxes[i, :2]).max()), abs(x0), abs(x1), abs(y0), abs(y1))
        amb = np.abs(boundary_distance(boxes[i], px, py)) < TOL * scale
        got = ch[r0:r1, c0:c1].astype(bool)
        bad = (got != ref) & ~amb
        assert not bad.any(), (
            f"box {i} {boxes[i].tolist()} on grid {grid_args}: {int(bad.sum())} pixels differ, "
            f"first at {np.argwhere(bad)[0] + [r0, c0]}"
        )
        stats["ambiguous"] += int(amb.sum())
        stats["compared"] += int((~amb).sum())
        stats["set"] += int(got.sum())
        stats["boxes"] += 1


def random_grid(rng, kind):
    if kind == "small":
        h, w = rng.integers(1, 9, 2)
    elif kind == "medium":
        h, w = rng.integers(8, 121, 2)
    else:
        h, w = rng.integers(200, 513, 2)
    sx = 10 ** rng.uniform(-2, 0.5)  # metres per column, independent of the rows: non-square pixels
    sy = 10 ** rng.uniform(-2, 0.5)
    x0 = rng.uniform(-100, 100)
    y0 = rng.uniform(-100, 100)
    return (int(h), int(w)), (x0, x0 + w * sx), (y0, y0 + h * sy)


def random_boxes(rng, n, grid_args):
    (h, w), (x0, x1), (y0, y1) = grid_args
    ex, ey = x1 - x0, y1 - y0
    pix = min(ex / w, ey / h)
    diag = math.hypot(ex, ey)
    kind = rng.choice(["tiny", "normal", "huge", "thin", "pixel"], size=n, p=[0.15, 0.45, 0.1, 0.15, 0.15])
    length = np.empty(n)
    width = np.empty(n)
    for i, k in enumerate(kind):
        if k == "tiny":  # smaller than a pixel
            length[i], width[i] = pix * 10 ** rng.uniform(-2, 0, 2)
        elif k == "normal":
            length[i], width[i] = pix * 10 ** rng.uniform(0, 1.5, 2)
        elif k == "huge":  # larger than the grid
            length[i], width[i] = diag * 10 ** rng.uniform(0, 0.7, 2)
        elif k == "thin":  # one side under a pixel, the other long
            length[i] = diag * 10 ** rng.uniform(-1, 0.5)
            width[i] = pix * 10 ** rng.uniform(-2, -0.3)
        else:  # about a pixel
            length[i], width[i] = pix * rng.uniform(0.5, 2.0, 2)
    # centres: mostly over the grid, some across its edges, some outside
    cx = rng.uniform(x0 - 0.4 * ex, x1 + 0.4 * ex, n)
    cy = rng.uniform(y0 - 0.4 * ey, y1 + 0.4 * ey, n)
    yaw = rng.uniform(-4 * math.pi, 4 * math.pi, n)
    special = rng.random(n) < 0.15
    yaw[special] = rng.choice(SPECIAL_YAWS, size=int(special.sum()))
    return np.column_stack([cx, cy, yaw, length, width])


@pytest.mark.parametrize("seed", range(6))
def test_random_boxes_small_and_medium_grids(backend, seed):
    rng = np.random.default_rng(100 + seed)
    stats = dict.fromkeys(["boxes", "outside", "ambiguous", "compared", "set"], 0)
    for scene in range(80):
        grid_args = random_grid(rng, "small" if scene % 4 == 0 else "medium")
        boxes = random_boxes(rng, int(rng.integers(1, 25)), grid_args)
        check_boxes_one_per_channel(boxes, grid_args, stats)
    assert stats["boxes"] > 500 and stats["set"] > 20000  # the test really exercised something
    assert stats["ambiguous"] <= 1e-5 * stats["compared"]
    print(stats)


def test_random_boxes_large_grids(backend):
    rng = np.random.default_rng(200)
    stats = dict.fromkeys(["boxes", "outside", "ambiguous", "compared", "set"], 0)
    for _ in range(4):
        grid_args = random_grid(rng, "large")
        check_boxes_one_per_channel(random_boxes(rng, 20, grid_args), grid_args, stats)
    # and the paper's grid with vehicle- and pedestrian-sized boxes anywhere in front of the ego
    default = ((512, 512), (-32.0, 32.0), (0.0, 64.0))
    n = 120
    boxes = np.column_stack(
        [
            rng.uniform(-36, 36, n),
            rng.uniform(-4, 68, n),
            rng.uniform(0, 2 * math.pi, n),
            rng.choice([0.6, 4.5, 12.0], n) * rng.uniform(0.8, 1.2, n),
            rng.choice([0.6, 1.9, 2.6], n) * rng.uniform(0.8, 1.2, n),
        ]
    )
    check_boxes_one_per_channel(boxes, default, stats)
    assert stats["ambiguous"] <= 1e-5 * stats["compared"]
    print(stats)


@pytest.mark.parametrize("yaw", [0.0, math.pi / 2, math.pi, 3 * math.pi / 2, 1e-9, math.pi / 2 - 1e-9])
def test_edges_just_off_pixel_centres(backend, yaw):
    """Boxes whose edges pass 1e-7 to 1e-6 m to either side of pixel centre lines of the default grid (far
    above the 1e-9 ambiguity, far below a pixel): the rasterizer must resolve them like shapely does,
    at the yaws where its edges are parallel or nearly parallel to the rows."""
    rng = np.random.default_rng(int(1e6 * yaw) % 1000 + 1)
    n = 200
    c = (rng.integers(10, 500, (n, 2)) + 0.5) / 8  # pixel centre lines, from the grid's corner
    half_w = rng.integers(1, 24, n) / 8 + rng.choice([-1, 1], n) * 10 ** rng.uniform(-7, -6, n)
    half_l = rng.integers(1, 24, n) / 8 + rng.choice([-1, 1], n) * 10 ** rng.uniform(-7, -6, n)
    boxes = np.column_stack([-32 + c[:, 0], 64 - c[:, 1], np.full(n, yaw), 2 * half_l, 2 * half_w])
    stats = dict.fromkeys(["boxes", "outside", "ambiguous", "compared", "set"], 0)
    check_boxes_one_per_channel(boxes, ((512, 512), (-32.0, 32.0), (0.0, 64.0)), stats)
    assert stats["ambiguous"] == 0 and stats["boxes"] == n


def test_more_boxes_than_the_fused_chunk(backend):
    """The renderer sets up the first 256 boxes of a frame together and draws later ones afterwards:
    700 boxes (one channel each) and 1500 boxes in 3 OR-ed classes must both match the reference."""
    rng = np.random.default_rng(250)
    grid_args = ((60, 70), (-5.0, 9.0), (1.0, 13.0))
    stats = dict.fromkeys(["boxes", "outside", "ambiguous", "compared", "set"], 0)
    check_boxes_one_per_channel(random_boxes(rng, 700, grid_args), grid_args, stats)
    assert stats["boxes"] + stats["outside"] == 700 and stats["ambiguous"] == 0
    n = 1500
    boxes = random_boxes(rng, n, grid_args)
    boxes[:, 3:] = np.minimum(boxes[:, 3:], 3.0)  # keep the union from covering everything
    classes = rng.integers(0, 3, n)
    img = pv.render(boxes, classes, pv.PlanGrid(*grid_args), 3)
    px, py = pixel_centres(*grid_args)
    polys = polygons(boxes)
    for k in range(3):
        sel = np.flatnonzero(classes == k)
        ref = np.zeros(grid_args[0], bool)
        unsure = np.zeros(grid_args[0], bool)
        for i in sel:
            ref |= shapely.contains_xy(polys[i], px, py)
            unsure |= np.abs(boundary_distance(boxes[i], px, py)) < 1e-9
        assert unsure.sum() == 0
        assert np.array_equal(img[k].astype(bool), ref)
        assert 0 < ref.sum() < ref.size


@pytest.mark.parametrize(
    "yaw_scale", [1e3, 1e5, 823549.0, 823550.0, 1e6, 1e10, 1e15, 1e300], ids=lambda v: f"{v:g}"
)
def test_huge_yaws(backend, yaw_scale):
    """Yaws far outside [0, 2 pi) (the fast sine/cosine switches to libm near 8.2e5): the box must be
    rotated by the yaw's true sine and cosine (numpy's, correctly reduced)."""
    rng = np.random.default_rng(int(math.log10(yaw_scale) * 10))
    grid_args = ((80, 90), (-10.0, 10.0), (0.0, 18.0))
    n = 60
    boxes = random_boxes(rng, n, grid_args)
    boxes[:, 2] = yaw_scale * rng.uniform(0.5, 1.0, n) * rng.choice([-1, 1], n)
    boxes[:, 3:] = np.clip(boxes[:, 3:], 0.5, 12.0)  # rotation visible: neither tiny nor huge
    stats = dict.fromkeys(["boxes", "outside", "ambiguous", "compared", "set"], 0)
    check_boxes_one_per_channel(boxes, grid_args, stats)
    assert stats["ambiguous"] == 0 and stats["set"] > 1000


@pytest.mark.parametrize(
    "dtype", [np.uint8, np.bool_, np.float32, np.float64], ids=lambda d: np.dtype(d).name
)
@pytest.mark.parametrize(
    "grid_args",
    [
        ((3, 5000), (-20.0, 20.0), (0.0, 0.3)),  # wider than a 16 KiB tile row
        ((3000, 5), (-0.5, 0.5), (0.0, 300.0)),  # taller than many tiles
        ((257, 129), (-16.0, 16.0), (0.0, 64.0)),  # non-square pixels, odd sizes
    ],
    ids=["wide", "tall", "odd"],
)
def test_every_dtype_against_the_reference(backend, dtype, grid_args):
    """The output is written tile by tile, and a tile's rows depend on the element size: every dtype
    against the reference on grids whose rows are wide, short or odd."""
    rng = np.random.default_rng(260 + grid_args[0][1])
    stats = dict.fromkeys(["boxes", "outside", "ambiguous", "compared", "set"], 0)
    check_boxes_one_per_channel(random_boxes(rng, 24, grid_args), grid_args, stats, dtype=dtype)
    assert stats["ambiguous"] == 0 and stats["set"] > 0


def test_backends_give_identical_images():
    """Documented: every SIMD backend gives bit-identical output (the reference tests above check
    each one against shapely; this checks them against one another, on the ambiguous pixels too)."""
    if len(BACKENDS) < 2:
        pytest.skip("one backend only")
    rng = np.random.default_rng(270)
    scenes = []
    for kind in ("small", "medium", "large"):
        grid_args = random_grid(rng, kind)
        scenes.append((grid_args, random_boxes(rng, 300, grid_args)))  # > 256 boxes: both paths
    # exact edges through pixel centres, where rounding would show first
    n = 400
    c = (rng.integers(0, 512, (n, 2)) + 0.5) / 8
    edge = np.column_stack(
        [-32 + c[:, 0], 64 - c[:, 1], rng.choice(SPECIAL_YAWS, n), rng.integers(1, 40, (n, 2)) / 8]
    )
    scenes.append((((512, 512), (-32.0, 32.0), (0.0, 64.0)), edge))
    previous = pv.simd_backend()
    try:
        for grid_args, boxes in scenes:
            g = pv.PlanGrid(*grid_args)
            classes = rng.integers(0, 4, len(boxes))
            for dt in (np.uint8, np.bool_, np.float32, np.float64):
                imgs = []
                for b in BACKENDS:
                    pv.set_simd_backend(b)
                    imgs.append(pv.render(boxes, classes, g, 4, dtype=dt))
                for b, img in zip(BACKENDS[1:], imgs[1:]):
                    assert np.array_equal(img, imgs[0]), (
                        f"{b} differs from {BACKENDS[0]} ({np.dtype(dt).name})"
                    )
    finally:
        pv.set_simd_backend(previous)


def test_boxes_wholly_outside_draw_nothing(backend):
    g = pv.PlanGrid()
    boxes = np.array(
        [
            [-40.0, 30.0, 0.3, 4.0, 2.0],  # left of the grid
            [40.0, 30.0, 1.0, 4.0, 2.0],  # right
            [0.0, 70.0, 2.0, 4.0, 2.0],  # beyond y1
            [0.0, -5.0, 0.0, 4.0, 2.0],  # behind the ego
            [1e300, 1e300, 0.7, 10.0, 10.0],  # astronomically far
            [-32.5, 30.0, 0.0, 1.0, 1.0],  # right edge exactly on x0 = -32: no centre is inside
        ]
    )
    img = pv.render(boxes, np.arange(len(boxes)), g, len(boxes))
    assert img.sum() == 0


@pytest.mark.parametrize("size", [1e3, 1e10, 1e100, 1e300, 1.7e308])
@pytest.mark.parametrize("yaw", [0.0, 0.3, math.pi / 2, math.pi, 1e-19, 2.5])
def test_boxes_far_larger_than_the_grid_fill_it(backend, size, yaw):
    img = pv.render(np.array([[0.0, 32.0, yaw, size, size]]), [0], pv.PlanGrid(), 1)
    assert img.sum() == 512 * 512


@pytest.mark.parametrize("yaw, axis", [(0.0, 0), (math.pi / 2, 1), (math.pi, 0), (3 * math.pi / 2, 1)])
def test_long_thin_stripe_through_the_grid(backend, yaw, axis):
    """A 1 m wide box 1e300 m long through the grid centre. Its long edges are 1/2 pixel from the nearest
    pixel centres, so even with cos(pi/2) = 6e-17 the result is exact: 8 full columns (yaw 0, pi: the
    width lies along X, X in [-0.5, 0.5] holds the centres of columns 252..259) or 8 full rows."""
    img = pv.render(np.array([[0.0, 32.0, yaw, 1e300, 1.0]]), [0], pv.PlanGrid(), 1)[0]
    expected = np.zeros((512, 512), np.uint8)
    if axis == 0:
        expected[:, 252:260] = 1
    else:  # Y in [31.5, 32.5]: rows 252..259
        expected[252:260, :] = 1
    assert np.array_equal(img, expected)


# --- exact edges: dyadic boxes at yaw 0 on the default grid (pixel 0.125 m) --------------------------
#
# Column c's centre is X = -32 + (c + 1/2)/8, row r's is Y = 64 - (r + 1/2)/8. A centre exactly on an
# edge is inside for the left edge and the top edge (larger Y), outside for the right and bottom edges.

HAND_CASES = [
    # (description, box (x, y, yaw, length, width), rows slice, cols slice)
    ("edges on pixel boundaries, at the grid corner", (-31.5, 63.5, 0.0, 1.0, 1.0), (0, 8), (0, 8)),
    # X in [-31.5625, -31.0625] = centres of columns 3 and 7; Y in [63.1875, 63.6875] = centres of rows 6, 2
    ("edges through pixel centres", (-31.3125, 63.4375, 0.0, 0.5, 0.5), (2, 6), (3, 7)),
    # corners on four neighbouring pixel centres (columns 10, 11; rows 20, 21): only the top-left one
    ("one pixel between four centres", (-32 + 11 / 8, 64 - 21 / 8, 0.0, 0.125, 0.125), (20, 21), (10, 11)),
    # a pixel-sized box centred on the centre of pixel (100, 200): edges on its boundaries
    ("exactly one pixel", (-32 + 200.5 / 8, 64 - 100.5 / 8, 0.0, 0.125, 0.125), (100, 101), (200, 201)),
    # far smaller than a pixel, around the centre of pixel (5, 6)
    ("tiny box on a centre", (-32 + 6.5 / 8, 64 - 5.5 / 8, 0.0, 0.01, 0.01), (5, 6), (6, 7)),
    # tiny box centred on a pixel corner: no centre inside
    ("tiny box on a corner", (-32 + 6 / 8, 64 - 5 / 8, 0.0, 0.01, 0.01), (0, 0), (0, 0)),
    # across the left edge: X in [-32.25, -31.75] holds the centres of columns 0 and 1
    ("clipped at x0", (-32.0, 40.0, 0.0, 0.25, 0.5), (191, 193), (0, 2)),
    # across the bottom: Y in [-0.125, 0.125] holds only row 511's centre (Y = 0.0625)
    ("clipped at y0", (0.0, 0.0, 0.0, 0.25, 0.125), (511, 512), (255, 256)),
    # top edge on row 0's centre (inclusive), bottom edge on row 4's centre (exclusive)
    ("top edge on the first row", (10.0625, 63.6875, 0.0, 0.5, 0.125), (0, 4), (336, 337)),
    # left edge on column 507's centre (inclusive), right edge on column 511's centre (exclusive)
    ("right edge on the last column", (31.6875, 10.0, 0.0, 0.125, 0.5), (431, 432), (507, 511)),
    # the same box, with -0.0 as yaw
    ("yaw -0.0", (-31.3125, 63.4375, -0.0, 0.5, 0.5), (2, 6), (3, 7)),
    # length along Y, width along X: 2 m long, 0.25 m wide, edges through centres
    ("length along Y", (0.0625, 20.0625, 0.0, 2.0, 0.25), (343, 359), (255, 257)),
]


@pytest.mark.parametrize("case", HAND_CASES, ids=[c[0] for c in HAND_CASES])
def test_exact_edges_by_hand(backend, case):
    _, box, (r0, r1), (c0, c1) = case
    expected = np.zeros((512, 512), np.uint8)
    expected[r0:r1, c0:c1] = 1
    img = pv.render(np.array([box]), [0], pv.PlanGrid(), 1)[0]
    assert np.array_equal(img, expected), np.argwhere(img != expected)[:5]
    # the rational-arithmetic model of the rule agrees with the hand derivation
    assert np.array_equal(exact_yaw0_mask(box, (512, 512), (-32, 32), (0, 64)), expected)


@pytest.mark.parametrize(
    "size, x_range, y_range",
    [
        ((512, 512), (-32.0, 32.0), (0.0, 64.0)),  # the paper's, 0.125 m pixels
        ((64, 32), (-4.0, 4.0), (0.0, 8.0)),  # 0.25 m columns, 0.125 m rows
        ((48, 80), (-3.0, 7.0), (10.0, 16.0)),  # 0.125 m, offset ranges
        ((40, 24), (-0.75, 0.75), (-1.25, 1.25)),  # 0.0625 m pixels around the origin
    ],
)
def test_exact_edges_random_dyadic_boxes(backend, size, x_range, y_range):
    """Random yaw-0 boxes whose edges lie on half-pixel multiples (pixel boundaries and centre lines),
    against the top-left rule in exact rational arithmetic (_helpers.exact_yaw0_mask)."""
    rng = np.random.default_rng(300 + size[0])
    h, w = size
    sx, sy = (x_range[1] - x_range[0]) / w, (y_range[1] - y_range[0]) / h
    n = 150
    # edges in half-pixel units, some beyond the grid
    left = rng.integers(-6, 2 * w + 2, n)
    right = left + rng.integers(1, min(2 * w, 60), n)
    bottom = rng.integers(-6, 2 * h + 2, n)
    top = bottom + rng.integers(1, min(2 * h, 60), n)
    xl = x_range[0] + left * sx / 2
    xr = x_range[0] + right * sx / 2
    yb = y_range[0] + bottom * sy / 2
    yt = y_range[0] + top * sy / 2
    boxes = np.column_stack([(xl + xr) / 2, (yb + yt) / 2, np.zeros(n), yt - yb, xr - xl])
    # every number is exact in binary64 (dyadic, few bits), so the boxes' edges are exactly these
    assert np.array_equal(boxes[:, 0] - boxes[:, 4] / 2, xl) and np.array_equal(
        boxes[:, 1] + boxes[:, 3] / 2, yt
    )
    img = pv.render(boxes, np.arange(n), pv.PlanGrid(size=size, x_range=x_range, y_range=y_range), n)
    on_centre_edges = 0
    for i in range(n):
        expected = exact_yaw0_mask(boxes[i], size, x_range, y_range)
        assert np.array_equal(img[i], expected), (boxes[i], np.argwhere(img[i] != expected)[:5])
        on_centre_edges += int(left[i] % 2 == 1) + int(top[i] % 2 == 1)
    assert on_centre_edges > 50  # many boxes had edges exactly through pixel centres


# --- several boxes per class ------------------------------------------------------------------------


def test_multiple_classes_or_per_class_random(backend):
    rng = np.random.default_rng(400)
    grid_args = ((96, 80), (-10.0, 10.0), (0.0, 24.0))
    g = pv.PlanGrid(size=grid_args[0], x_range=grid_args[1], y_range=grid_args[2])
    n, c = 80, 4
    boxes = np.column_stack(
        [
            rng.uniform(-11, 11, n),
            rng.uniform(-1, 25, n),
            rng.uniform(0, 2 * math.pi, n),
            rng.uniform(0.3, 8, n),
            rng.uniform(0.3, 5, n),
        ]
    )
    classes = rng.integers(0, c, n)
    img = pv.render(boxes, classes, g, c)
    assert img.shape == (c, 96, 80)
    px, py = pixel_centres(*grid_args)
    polys = polygons(boxes)
    inside = shapely.contains_xy(polys[:, None, None], px[None], py[None])  # (n, H, W)
    amb = np.stack([np.abs(boundary_distance(b, px, py)) < 1e-8 for b in boxes])
    overlaps = 0
    for k in range(c):
        sel = classes == k
        ref = inside[sel].any(axis=0)
        unsure = amb[sel].any(axis=0)
        assert unsure.sum() <= 3
        assert np.array_equal(img[k].astype(bool)[~unsure], ref[~unsure])
        overlaps += int((inside[sel].sum(axis=0) >= 2).sum())
    assert overlaps > 500  # boxes overlapped a lot: an even-odd fill would have left holes


def test_overlapping_boxes_of_one_class_leave_no_holes(backend):
    # Dyadic yaw-0 boxes on the default grid, overlapping; the result is their union, by hand:
    # A: X in [-1, 1], Y in [10, 12]; B: X in [0, 2], Y in [11, 13];
    # C inside A: X in [-0.5, 0.5], Y in [10.5, 11.5]; D = A again.
    boxes = np.array(
        [
            [0.0, 11.0, 0.0, 2.0, 2.0],
            [1.0, 12.0, 0.0, 2.0, 2.0],
            [0.0, 11.0, 0.0, 1.0, 1.0],
            [0.0, 11.0, 0.0, 2.0, 2.0],
        ]
    )
    img = pv.render(boxes, [1, 1, 1, 1], pv.PlanGrid(), 2)
    expected = np.zeros((512, 512), np.uint8)
    # X in [-1, 1]: columns 248..263; Y in [10, 12]: rows 416..431 (edges on pixel boundaries)
    expected[416:432, 248:264] = 1
    # X in [0, 2]: columns 256..271; Y in [11, 13]: rows 408..423
    expected[408:424, 256:272] = 1
    assert img[0].sum() == 0
    assert np.array_equal(img[1], expected)


def test_classes_are_separate_channels():
    g = pv.PlanGrid()
    box = np.array([[0.0, 11.0, 0.0, 2.0, 2.0]])
    for k in range(3):
        img = pv.render(box, [k], g, 3)
        assert img[k].sum() == 256 and img.sum() == 256  # 16 x 16 pixels


def test_empty_input_gives_zeros():
    g = pv.PlanGrid(size=(7, 5))
    for boxes, classes in [(np.zeros((0, 5)), np.zeros(0, np.int64)), ([], []), (np.zeros((0, 5)), [])]:
        img = pv.render(boxes, classes, g, 3)
        assert img.shape == (3, 7, 5) and img.dtype == np.uint8 and not img.any()


# --- dtypes and out= ------------------------------------------------------------------------------

DTYPES = [np.uint8, np.bool_, np.float32, np.float64]


def _scene():
    rng = np.random.default_rng(500)
    n = 30
    boxes = np.column_stack(
        [
            rng.uniform(-30, 30, n),
            rng.uniform(0, 64, n),
            rng.uniform(0, 2 * math.pi, n),
            rng.uniform(1, 10, n),
            rng.uniform(1, 4, n),
        ]
    )
    return boxes, rng.integers(0, 3, n)


def test_all_dtypes_give_the_same_pattern(backend):
    boxes, classes = _scene()
    g = pv.PlanGrid(size=(128, 128))
    base = pv.render(boxes, classes, g, 3)
    assert base.dtype == np.uint8 and base.sum() > 1000
    for dt in DTYPES:
        for spelling in (dt, np.dtype(dt), np.dtype(dt).name):
            img = pv.render(boxes, classes, g, 3, dtype=spelling)
            assert img.dtype == np.dtype(dt) and img.shape == (3, 128, 128)
            assert img.flags.c_contiguous
            assert np.array_equal(img != 0, base != 0)
            assert np.all((img == 0) | (img == 1))  # the value inside is exactly 1 (True, 1.0)


@pytest.mark.parametrize("dt", DTYPES)
def test_out_is_written_in_place_and_returned(backend, dt):
    boxes, classes = _scene()
    g = pv.PlanGrid(size=(64, 96))
    expected = pv.render(boxes, classes, g, 3, dtype=dt)
    out = np.full((3, 64, 96), 7, dtype=dt)
    res = pv.render(boxes, classes, g, 3, out=out)
    assert res is out
    assert np.array_equal(out, expected)  # the sentinel is gone everywhere: out was zeroed first
    res = pv.render(boxes, classes, g, 3, dtype=dt, out=out)  # a matching dtype argument is fine
    assert res is out and np.array_equal(out, expected)


def test_out_may_be_a_view_into_a_larger_buffer():
    boxes, classes = _scene()
    g = pv.PlanGrid(size=(64, 96))
    expected = pv.render(boxes, classes, g, 3)
    big = np.full((5, 64, 96), 7, np.uint8)
    view = big[1:4]  # C-contiguous
    assert view.flags.c_contiguous
    pv.render(boxes, classes, g, 3, out=view)
    assert np.array_equal(big[1:4], expected)
    assert np.all(big[0] == 7) and np.all(big[4] == 7)  # nothing written outside the view


@pytest.mark.parametrize("name", ["uint8", "bool", "float32", "float64"])
def test_torch_numpy_view_as_out_is_zero_copy(name):
    torch = pytest.importorskip("torch")
    boxes, classes = _scene()
    g = pv.PlanGrid(size=(64, 96))
    expected = pv.render(boxes, classes, g, 3, dtype=name)
    t = (
        torch.full((3, 64, 96), 7, dtype=getattr(torch, name))
        if name != "bool"
        else torch.ones(3, 64, 96).bool()
    )
    arr = t.numpy()
    res = pv.render(boxes, classes, g, 3, out=arr)
    assert res is arr
    assert res.ctypes.data == t.data_ptr()
    assert torch.equal(t, torch.from_numpy(expected))
