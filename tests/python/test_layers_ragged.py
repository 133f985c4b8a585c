"""Whole map layers in one call: the flat vertices + offsets layout against the list form,
world-frame inputs with ego_pose against an independent numpy transform (and by hand), the
saturating coverage sum of render_polygons and render_polylines against shapely's exact areas,
and the errors (raised before anything is written)."""

from __future__ import annotations

import math

import numpy as np
import planview as pv
import pytest
import shapely
from _helpers import pixel_centres

SIZE, XR, YR = (48, 64), (-8.0, 8.0), (-6.0, 6.0)  # 0.25 m pixels, the ego at the centre
GRID = pv.PlanGrid(size=SIZE, x_range=XR, y_range=YR)
SX, SY = (XR[1] - XR[0]) / SIZE[1], (YR[1] - YR[0]) / SIZE[0]
CX, CY = pixel_centres(SIZE, XR, YR)
PIXELS = shapely.box(CX - SX / 2, CY - SY / 2, CX + SX / 2, CY + SY / 2)  # (H, W) pixel squares


def area_fraction(shape):
    """Fraction of each pixel's area inside a shapely geometry."""
    return shapely.area(shapely.intersection(shape, PIXELS)) / (SX * SY)


def flat(shapes):
    """The shapes as one (M, 2) array and (P + 1,) offsets."""
    offsets = np.concatenate([[0], np.cumsum([len(s) for s in shapes])]).astype(np.int64)
    vertices = (
        np.concatenate([np.asarray(s, float).reshape(-1, 2) for s in shapes]) if shapes else np.zeros((0, 2))
    )
    return vertices, offsets


def to_ego(xy, pose):
    """World points to the ego frame, written out: R(-psi) (p - (x, y))."""
    x, y, psi = pose
    d = np.asarray(xy, float)[..., :2] - [x, y]
    c, s = math.cos(psi), math.sin(psi)
    return np.stack([c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1]], axis=-1)


def to_world(xy, pose):
    """The inverse: p = (x, y) + R(psi) p_ego."""
    x, y, psi = pose
    xy = np.asarray(xy, float)
    c, s = math.cos(psi), math.sin(psi)
    return np.stack([x + c * xy[..., 0] - s * xy[..., 1], y + s * xy[..., 0] + c * xy[..., 1]], axis=-1)


def random_shapes(rng, count, lo=3, hi=8):
    """Star-shaped polygons (concave in general) and polylines' vertices, in the ego frame."""
    shapes = []
    for _ in range(count):
        n = int(rng.integers(lo, hi))
        a = np.sort(rng.uniform(0, 2 * np.pi, n))
        r = rng.uniform(0.4, 3.0, n)
        c = rng.uniform([-8, -6], [8, 6])
        shapes.append(c + np.stack([r * np.cos(a), r * np.sin(a)], axis=1))
    return shapes


POSE = (1834.25, -722.5, 2.4)  # world coordinates of the size of a city map's


# --- flat + offsets equals the list form -----------------------------------------------------------


@pytest.mark.parametrize(
    "mode, dtype", [("binary", np.uint8), ("binary", np.float32), ("coverage", np.float64)]
)
@pytest.mark.parametrize("combine", ["sum", "max"])
def test_flat_polygons_equal_the_list_form(mode, dtype, combine):
    rng = np.random.default_rng(3)
    shapes = random_shapes(rng, 9)
    shapes.insert(4, np.zeros((0, 2)))  # an empty polygon among them
    channels = rng.integers(0, 3, len(shapes))
    vertices, offsets = flat(shapes)
    want = pv.render_polygons(shapes, channels, GRID, 3, value=0.5, dtype=dtype, mode=mode, combine=combine)
    got = pv.render_polygons(
        vertices, channels, GRID, 3, value=0.5, dtype=dtype, mode=mode, combine=combine, offsets=offsets
    )
    np.testing.assert_array_equal(got, want)
    assert want.any()
    # One integer for every polygon equals a full channels array.
    one = pv.render_polygons(vertices, 2, GRID, 3, dtype=dtype, mode=mode, combine=combine, offsets=offsets)
    full = pv.render_polygons(shapes, [2] * len(shapes), GRID, 3, dtype=dtype, mode=mode, combine=combine)
    np.testing.assert_array_equal(one, full)
    assert not one[:2].any()


@pytest.mark.parametrize("mode", ["binary", "coverage"])
@pytest.mark.parametrize("combine", ["sum", "max"])
def test_flat_polylines_equal_the_list_form(mode, combine):
    rng = np.random.default_rng(4)
    lines = [rng.uniform([-9, -7], [9, 7], (int(rng.integers(1, 6)), 2)) for _ in range(8)]
    channels = rng.integers(0, 2, len(lines))
    thickness = rng.uniform(0.1, 0.8, len(lines))
    values = [rng.uniform(0.1, 1.0, len(line)) for line in lines]
    vertices, offsets = flat(lines)
    kw = dict(mode=mode, combine=combine, dtype=np.float32)
    want = pv.render_polylines(lines, channels, GRID, 2, thickness, values=values, **kw)
    got = pv.render_polylines(
        vertices, channels, GRID, 2, thickness, values=np.concatenate(values), offsets=offsets, **kw
    )
    np.testing.assert_array_equal(got, want)
    assert want.any()
    no_values = pv.render_polylines(vertices, 1, GRID, 2, 0.3, offsets=offsets, **kw)
    np.testing.assert_array_equal(no_values, pv.render_polylines(lines, [1] * len(lines), GRID, 2, 0.3, **kw))


def test_flat_input_in_other_dtypes_and_without_shapes():
    square = np.array([[-2, -2], [2, -2], [2, 2], [-2, 2]])
    want = pv.render_polygons([square.astype(float)], [0], GRID, 1)
    for vertices, offsets in [
        (square.astype(np.float32), np.array([0, 4], np.int32)),
        (square, np.array([0, 4], np.uint64)),  # integer vertices
        (square.tolist(), [0, 4]),
        (np.asfortranarray(square.astype(float)), np.array([0, 4], np.int16)),
    ]:
        np.testing.assert_array_equal(pv.render_polygons(vertices, 0, GRID, 1, offsets=offsets), want)
    # No shapes at all: offsets [0] and zero vertices draw nothing.
    out = np.full((1, *SIZE), 3, np.uint8)
    pv.render_polygons(np.zeros((0, 2)), [], GRID, 1, offsets=[0], out=out)
    pv.render_polylines([], 0, GRID, 1, 0.5, offsets=np.array([0]), out=out)
    assert (out == 3).all()


# --- ego_pose --------------------------------------------------------------------------------------


@pytest.mark.parametrize("heading", [0.0, 0.9])
@pytest.mark.parametrize("mode", ["binary", "coverage"])
def test_layers_with_ego_pose_equal_an_independent_transform(heading, mode):
    rng = np.random.default_rng(5)
    grid = pv.PlanGrid(size=SIZE, x_range=XR, y_range=YR, ego_heading=heading)
    ego_polys = random_shapes(rng, 6)
    ego_lines = [rng.uniform([-9, -7], [9, 7], (int(rng.integers(2, 6)), 2)) for _ in range(6)]
    poses = np.cumsum(rng.uniform(-1.5, 1.5, (12, 3)), axis=0)
    world_polys = [to_world(p, POSE) for p in ego_polys]
    world_lines = [to_world(p, POSE) for p in ego_lines]
    world_poses = np.concatenate([to_world(poses[:, :2], POSE), poses[:, 2:]], axis=1)
    # The world vertices taken back by the test's own transform, then drawn in the ego frame.
    back_polys = [to_ego(p, POSE) for p in world_polys]
    back_lines = [to_ego(p, POSE) for p in world_lines]
    dtype = np.float64 if mode == "coverage" else np.uint8
    want = np.zeros((3, *SIZE), dtype)
    pv.render_polygons(back_polys, 0, grid, 3, out=want, mode=mode)
    pv.render_polylines(back_lines, 1, grid, 3, 0.4, out=want, mode=mode)
    pv.render_history(to_ego(world_poses, POSE), grid, 2, 3, 0.5, fade=False, out=want, mode=mode)
    got = np.zeros_like(want)
    vertices, offsets = flat(world_polys)
    pv.render_polygons(vertices, 0, grid, 3, out=got, mode=mode, offsets=offsets, ego_pose=POSE)
    vertices, offsets = flat(world_lines)
    pv.render_polylines(
        vertices, 1, grid, 3, 0.4, out=got, mode=mode, offsets=offsets, ego_pose=np.array(POSE)
    )
    pv.render_history(world_poses, grid, 2, 3, 0.5, fade=False, out=got, mode=mode, ego_pose=list(POSE))
    if mode == "coverage":  # the one motion rounds differently from two: far below any pixel
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)
    elif heading == 0:
        np.testing.assert_array_equal(got, want)  # the same arithmetic: bit for bit
    else:  # pixels whose centre lies within rounding of an edge may differ
        assert (got != want).sum() <= 2
    assert want[0].any() and want[1].any() and want[2].any()


def test_ego_pose_by_hand():
    # The ego at world (10, 5) heading psi = pi/2, towards the world's -X: R(-psi) takes (dx, dy)
    # to (dy, -dx), so the world point (10, 6), 1 m along +Y, is 1 m to the ego's right, (1, 0).
    pose = (10.0, 5.0, math.pi / 2)
    np.testing.assert_allclose(pv.world_points_to_ego([[10.0, 6.0]], pose), [[1.0, 0.0]], atol=1e-12)
    # The world rectangle X in [9, 11], Y in [6, 7.2] is the ego rectangle X in [1, 2.2], Y in [-1, 1];
    # on 1 m pixels over [-4, 4)^2 the centres inside are X = 1.5 (column 5), Y = 0.5 and -0.5 (rows 3, 4).
    grid = pv.PlanGrid(size=(8, 8), x_range=(-4, 4), y_range=(-4, 4))
    rect = np.array([[9.0, 6.0], [11.0, 6.0], [11.0, 7.2], [9.0, 7.2]])
    want = np.zeros((1, 8, 8), np.uint8)
    want[0, 3:5, 5] = 1
    np.testing.assert_array_equal(pv.render_polygons([rect], [0], grid, 1, ego_pose=pose), want)
    np.testing.assert_array_equal(pv.render_polygons(rect, 0, grid, 1, offsets=[0, 4], ego_pose=pose), want)
    # A box at world (10, 6.6) with yaw pi/2 (heading like the ego), 1.2 m long and 2 m wide, covers
    # world X in [9.4, 10.6] (its length turned onto X), Y in [5.6, 7.6]; it lies at ego (1.6, 0)
    # with yaw 0, X in [0.6, 2.6], Y in [-0.6, 0.6]: columns 5, 6 (X 1.5, 2.5; X 0.5 is out), rows 3, 4.
    box = pv.render([[10.0, 6.6, math.pi / 2, 1.2, 2.0]], [0], grid, 1, ego_pose=pose)
    want_box = np.zeros((1, 8, 8), np.uint8)
    want_box[0, 3:5, 5:7] = 1
    np.testing.assert_array_equal(box, want_box)
    # History: world poses (10, 6) -> (10, 7.2), a 2 m line: ego (1, 0) -> (2.2, 0) with square caps,
    # X in [0, 3.2], Y in [-1, 1]: columns 4, 5, 6 of rows 3, 4.
    hist = pv.render_history([[10.0, 6.0], [10.0, 7.2]], grid, 0, 1, 2.0, fade=False, ego_pose=pose)
    want_hist = np.zeros((1, 8, 8), np.float32)
    want_hist[0, 3:5, 4:7] = 1
    np.testing.assert_array_equal(hist, want_hist)


@pytest.mark.parametrize("heading", [0.0, -1.3])
@pytest.mark.parametrize(
    "kw",
    [
        {},
        {"dtype": bool},
        {"dtype": np.float32, "values": "speed"},
        {"values": "ids", "combine": "overwrite"},
        {"mode": "coverage"},
        {"mode": "coverage", "combine": "max", "dtype": np.uint8},
    ],
    ids=["binary", "bool", "values", "overwrite", "coverage", "coverage-max-u8"],
)
def test_render_with_ego_pose_equals_an_independent_transform(heading, kw):
    rng = np.random.default_rng(9)
    n = 25
    ego = np.column_stack(
        [
            rng.uniform(-9, 9, n),
            rng.uniform(-7, 7, n),
            rng.uniform(0, 2 * np.pi, n),
            rng.uniform(0.5, 5, (n, 2)),
        ]
    )
    world = ego.copy()
    world[:, :2] = to_world(ego[:, :2], POSE)
    world[:, 2] = ego[:, 2] + POSE[2]
    back = world.copy()
    back[:, :2] = to_ego(world[:, :2], POSE)
    back[:, 2] = np.mod(world[:, 2] - POSE[2], 2 * np.pi)
    kw = dict(kw)
    if kw.get("values") == "speed":
        kw["values"] = rng.uniform(0, 20, n)
    elif kw.get("values") == "ids":
        kw["values"] = np.arange(1, n + 1)
    classes = rng.integers(0, 2, n)
    grid = pv.PlanGrid(size=SIZE, x_range=XR, y_range=YR, ego_heading=heading)
    want = pv.render(back, classes, grid, 2, **kw)
    got = pv.render(world, classes, grid, 2, ego_pose=POSE, **kw)
    out = np.full_like(want, 7)
    assert pv.render(world, classes, grid, 2, out=out, ego_pose=POSE, **kw) is out
    np.testing.assert_array_equal(out, got)
    if kw.get("mode") == "coverage":
        tol = 1 if got.dtype == np.uint8 else 1e-6
        np.testing.assert_allclose(got.astype(float), want.astype(float), rtol=0, atol=tol)
    else:
        assert (got != want).sum() <= 2  # centres within rounding of an edge
    assert want.any()


# --- combine="sum": seam-free tilings --------------------------------------------------------------


def test_two_squares_sharing_an_edge_inside_a_pixel():
    # 1 m pixels over [0, 4)^2: A = X [0, 1.5] x Y [1, 3] and B = X [1.5, 3] x Y [1, 3] share the
    # line X = 1.5 through the middle of column 1; each covers half of its pixels in rows 1 and 2.
    grid = pv.PlanGrid(size=(4, 4), x_range=(0, 4), y_range=(0, 4))
    a = [[0, 1], [1.5, 1], [1.5, 3], [0, 3]]
    b = [[1.5, 1], [3, 1], [3, 3], [1.5, 3]]
    summed = pv.render_polygons([a, b], [0, 0], grid, 1, mode="coverage")
    assert summed.dtype == np.float32
    np.testing.assert_array_equal(summed[0, 1:3], [[1, 1, 1, 0], [1, 1, 1, 0]])
    maxed = pv.render_polygons([a, b], [0, 0], grid, 1, mode="coverage", combine="max")
    np.testing.assert_array_equal(maxed[0, 1:3], [[1, 0.5, 1, 0], [1, 0.5, 1, 0]])
    # uint8: each half is round(127.5) = 128, so the sum saturates at 255 (within 1 of 255 * 1)
    u8 = pv.render_polygons([a, b], [0, 0], grid, 1, mode="coverage", dtype=np.uint8)
    np.testing.assert_array_equal(u8[0, 1], [255, 255, 255, 0])
    # binary: combine changes nothing
    for combine in ("sum", "max"):
        np.testing.assert_array_equal(
            pv.render_polygons([a, b], [0, 0], grid, 1, combine=combine)[0, 1:3], [[1, 1, 1, 0], [1, 1, 1, 0]]
        )


def random_tiling(rng, cuts):
    """A rectangle cut along `cuts` random lines into convex pieces (shapely polygons)."""
    rect = shapely.box(-6.3, -4.7, 5.9, 5.1)
    pieces = [rect]
    for _ in range(cuts):
        p = rng.uniform([-5, -4], [5, 4])
        a = rng.uniform(0, np.pi)
        d = 40 * np.array([np.cos(a), np.sin(a)])
        n = np.array([-d[1], d[0]])
        halves = [
            shapely.Polygon([p - d, p + d, p + d + n, p - d + n]),
            shapely.Polygon([p - d, p + d, p + d - n, p - d - n]),
        ]
        pieces = [q for piece in pieces for h in halves if (q := piece.intersection(h)).area > 1e-9]
    return rect, [q for q in pieces if isinstance(q, shapely.Polygon)]


@pytest.mark.parametrize("seed", range(4))
def test_tilings_sum_to_the_union_exactly(seed):
    rng = np.random.default_rng(seed)
    rect, pieces = random_tiling(rng, cuts=3)
    assert len(pieces) >= 4
    assert abs(sum(p.area for p in pieces) - rect.area) < 1e-9
    shapes = [np.asarray(p.exterior.coords)[:-1] for p in pieces]
    vertices, offsets = flat(shapes)
    want = area_fraction(rect)
    f64 = pv.render_polygons(vertices, 0, GRID, 1, mode="coverage", dtype=np.float64, offsets=offsets)
    np.testing.assert_allclose(f64[0], want, rtol=0, atol=1e-9)
    f32 = pv.render_polygons(vertices, 0, GRID, 1, mode="coverage", offsets=offsets)
    np.testing.assert_allclose(f32[0], want, rtol=0, atol=1e-6)
    # max leaves the seams: somewhere along a cut the max is well below the union's coverage
    maxed = pv.render_polygons(vertices, 0, GRID, 1, mode="coverage", combine="max", offsets=offsets)
    assert (want - maxed[0]).max() > 0.2


@pytest.mark.parametrize("seed", range(4))
def test_uint8_sum_of_two_pieces_is_within_one_step(seed):
    rng = np.random.default_rng(10 + seed)
    rect, pieces = random_tiling(rng, cuts=1)
    assert len(pieces) == 2
    shapes = [np.asarray(p.exterior.coords)[:-1] for p in pieces]
    u8 = pv.render_polygons(shapes, [0, 0], GRID, 1, mode="coverage", dtype=np.uint8)
    assert np.abs(u8[0].astype(int) - np.round(255 * area_fraction(rect))).max() <= 1


def test_sum_saturates_and_composes_with_out():
    square = np.array([[-3.0, -3.0], [3.0, -3.0], [3.0, 3.0], [-3.0, 3.0]])
    inner = area_fraction(shapely.Polygon(square))
    twice = pv.render_polygons([square, square, square], 0, GRID, 1, mode="coverage", value=0.5)
    np.testing.assert_allclose(twice[0], np.minimum(1, 1.5 * inner), rtol=0, atol=1e-6)
    assert twice.max() == 1.0
    out = np.full((1, *SIZE), 0.25, np.float32)
    out[0, 0, 0] = 3.0  # above 1: kept
    pv.render_polygons([square], [0], GRID, 1, mode="coverage", value=0.5, out=out)
    want = np.minimum(1, 0.25 + 0.5 * inner).astype(np.float32)
    want[0, 0] = 3.0
    np.testing.assert_allclose(out[0], want, rtol=0, atol=1e-6)
    u8 = np.full((1, *SIZE), 200, np.uint8)
    pv.render_polygons([square], [0], GRID, 1, mode="coverage", out=u8)
    np.testing.assert_array_equal(u8[0], np.minimum(255, 200 + np.round(255 * inner)))


# --- combine="sum" for polylines ------------------------------------------------------------------


def segment_rectangles(xy, thickness):
    xy = np.asarray(xy, float)
    return [
        shapely.buffer(
            shapely.LineString(xy[i : i + 2]), thickness / 2, cap_style="square", join_style="mitre"
        )
        for i in range(len(xy) - 1)
        if not np.array_equal(xy[i], xy[i + 1])
    ]


def polyline_coverage(xy, thickness):
    """The documented coverage of one polyline: per pixel the largest of its segments' exact areas."""
    return np.max([area_fraction(r) for r in segment_rectangles(xy, thickness)], axis=0)


def test_polylines_add_across_polylines_and_not_within_one():
    rng = np.random.default_rng(12)
    lines = [rng.uniform([-9, -7], [9, 7], (4, 2)) for _ in range(6)]
    thickness = rng.uniform(0.3, 1.0, len(lines))
    per_line = [polyline_coverage(xy, t) for xy, t in zip(lines, thickness)]
    vertices, offsets = flat(lines)
    got = pv.render_polylines(
        vertices, 0, GRID, 1, thickness, mode="coverage", dtype=np.float64, offsets=offsets
    )
    np.testing.assert_allclose(got[0], np.minimum(1, np.sum(per_line, axis=0)), rtol=0, atol=1e-9)
    maxed = pv.render_polylines(
        vertices, 0, GRID, 1, thickness, mode="coverage", dtype=np.float64, combine="max", offsets=offsets
    )
    np.testing.assert_allclose(maxed[0], np.max(per_line, axis=0), rtol=0, atol=1e-9)
    # Within one polyline a joint counts once: never above the union of its rectangles (shapely's
    # buffer union), below it only at the joints' edges, and the same in both combines.
    for xy, t in zip(lines, thickness):
        one = pv.render_polylines([xy], [0], GRID, 1, t, mode="coverage", dtype=np.float64)[0]
        union = area_fraction(shapely.union_all(segment_rectangles(xy, t)))
        assert (one <= union + 1e-9).all()
        assert np.abs(one - union).sum() < 0.05 * union.sum()
        np.testing.assert_array_equal(
            one,
            pv.render_polylines([xy], [0], GRID, 1, t, mode="coverage", dtype=np.float64, combine="max")[0],
        )


def test_two_crossing_polylines_add_and_saturate():
    # 1 m pixels: a vertical and a horizontal 0.5 m line through the middle of pixel (1, 1) each
    # cover half of it: summed 1.0; where a line covers a pixel fully, the other's 0.5 saturates.
    grid = pv.PlanGrid(size=(4, 4), x_range=(0, 4), y_range=(0, 4))
    lines = [[[1.5, -1.0], [1.5, 5.0]], [[-1.0, 2.5], [5.0, 2.5]]]
    img = pv.render_polylines(lines, [0, 0], grid, 1, 0.5, mode="coverage")[0]
    assert img[1, 1] == 1.0
    assert img[1, 0] == 0.5 and img[0, 1] == 0.5 and img[0, 0] == 0
    thick = pv.render_polylines([lines[0], lines[1]], [0, 0], grid, 1, [1.0, 0.5], mode="coverage")[0]
    assert thick[1, 1] == 1.0 and thick[2, 1] == 1.0 and thick[1, 2] == 0.5
    u8 = pv.render_polylines(lines, [0, 0], grid, 1, 0.5, mode="coverage", dtype=np.uint8)[0]
    assert u8[1, 1] == 255 and u8[1, 0] == 128


# --- errors ---------------------------------------------------------------------------------------


def test_bad_ragged_inputs_name_the_argument_and_leave_out_untouched():
    out = np.full((2, *SIZE), 7, np.uint8)
    cov = np.full((2, *SIZE), 7, np.float32)
    v = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [4.0, 4.0], [6.0, 4.0], [6.0, 6.0]])
    o = np.array([0, 3, 6])
    nan = v.copy()
    nan[4, 1] = np.nan
    rp = pv.render_polygons
    rl = pv.render_polylines
    cases = [
        (lambda: rp(v, 0, GRID, 2, out=out, offsets=[1, 3, 6]), ValueError, "offsets: must start at 0"),
        (lambda: rp(v, 0, GRID, 2, out=out, offsets=[0, 4, 3, 6]), ValueError, "offsets: decreases at 2"),
        (lambda: rp(v, 0, GRID, 2, out=out, offsets=[0, 3, 5]), ValueError, "offsets: ends at 5"),
        (lambda: rp(v, 0, GRID, 2, out=out, offsets=[0, 3, 7]), ValueError, "offsets: ends at 7"),
        (
            lambda: rp(v, 0, GRID, 2, out=out, offsets=[0.0, 3.0, 6.0]),
            TypeError,
            "offsets: expected integers",
        ),
        (lambda: rp(v, 0, GRID, 2, out=out, offsets=[[0, 3, 6]]), ValueError, "offsets: expected shape"),
        (lambda: rp(v, 0, GRID, 2, out=out, offsets=[]), ValueError, "offsets: expected shape"),
        (lambda: rp(v, 0, GRID, 2, out=out, offsets="abc"), TypeError, "offsets"),
        (
            lambda: rp(v.ravel(), 0, GRID, 2, out=out, offsets=o),
            ValueError,
            "polygons: expected shape (M, 2)",
        ),
        (lambda: rp(v.astype(str), 0, GRID, 2, out=out, offsets=o), TypeError, "polygons"),
        (lambda: rp(None, 0, GRID, 2, out=out, offsets=o), TypeError, "polygons"),
        (lambda: rp(nan, 0, GRID, 2, out=out, offsets=o), ValueError, "polygons[1]: vertex 1 is not finite"),
        (lambda: rp(v, [0, 1, 1], GRID, 2, out=out, offsets=o), ValueError, "channels: expected shape (2,)"),
        (lambda: rp(v, [0, 2], GRID, 2, out=out, offsets=o), ValueError, "channels: id 2 at 1"),
        (lambda: rp(v, 2, GRID, 2, out=out, offsets=o), ValueError, "channels: id 2 is outside"),
        (lambda: rp(v, -1, GRID, 2, out=out, offsets=o), ValueError, "channels: id -1"),
        (lambda: rp(v, True, GRID, 2, out=out, offsets=o), TypeError, "channels"),
        (lambda: rp(v, 0.0, GRID, 2, out=out, offsets=o), TypeError, "channels"),
        (
            lambda: rp(v, 0, GRID, 2, out=out, offsets=o, combine="min"),
            ValueError,
            "combine: expected 'sum' or",
        ),
        (lambda: rp(v, 0, GRID, 2, out=out, offsets=o, combine="overwrite"), ValueError, "combine"),
        (lambda: rp(v, 0, GRID, 2, out=out, offsets=o, combine=None), TypeError, "combine"),
        (
            lambda: rp(v, 0, GRID, 2, out=out, offsets=o, ego_pose=(1.0, 2.0)),
            ValueError,
            "ego_pose: expected",
        ),
        (lambda: rp(v, 0, GRID, 2, out=out, offsets=o, ego_pose=np.zeros((1, 3))), ValueError, "ego_pose"),
        (
            lambda: rp(v, 0, GRID, 2, out=out, offsets=o, ego_pose=(0, np.nan, 0)),
            ValueError,
            "ego_pose: is not",
        ),
        (
            lambda: rp(v, 0, GRID, 2, out=out, offsets=o, ego_pose=[0, 0, np.inf]),
            ValueError,
            "ego_pose: is not",
        ),
        (lambda: rp(v, 0, GRID, 2, out=out, offsets=o, ego_pose=("a", 0, 0)), TypeError, "ego_pose"),
        (lambda: rp(v, 0, GRID, 2, out=out, offsets=o, ego_pose="abc"), TypeError, "ego_pose"),
        (
            lambda: rp(v, 0, GRID, 2, out=out, offsets=o, ego_pose=(1e308, 0, 0)),
            ValueError,
            "polygons[0]: vertex 0 is too far",
        ),
        (
            lambda: rl(v, 0, GRID, 2, 0.5, out=out, offsets=o, values=np.ones(5)),
            ValueError,
            "values: expected",
        ),
        (lambda: rl(v, 0, GRID, 2, 0.5, out=out, offsets=o, values=[np.ones(3)] * 2), ValueError, "values"),
        (
            lambda: rl(v, 0, GRID, 2, 0.5, out=out, offsets=o, values=np.full(6, 300.0)),
            ValueError,
            "values[0]",
        ),
        (lambda: rl(v, 0, GRID, 2, [0.5, 0.0], out=out, offsets=o), ValueError, "thickness: value"),
        (
            lambda: rl(nan, 0, GRID, 2, 0.5, out=out, offsets=o),
            ValueError,
            "polylines[1]: vertex 1 is not finite",
        ),
        (lambda: rl(v, 0, GRID, 2, 0.5, out=out, offsets=o, combine="x"), ValueError, "combine"),
        (lambda: rp(v, 0, GRID, 2, out=cov, offsets=o, mode="coverage", combine=1), TypeError, "combine"),
        (
            lambda: rl(v, 0, GRID, 2, 0.5, out=cov, offsets=o, mode="coverage", ego_pose=(0, 0)),
            ValueError,
            "ego",
        ),
        (
            lambda: pv.render_history(v, GRID, 0, 2, 0.5, False, out=out, ego_pose=(0, 0, 0, 0)),
            ValueError,
            "ego",
        ),
        (
            lambda: pv.render_history(nan, GRID, 0, 2, 0.5, False, out=out, ego_pose=(0, 0, 0)),
            ValueError,
            "poses",
        ),
    ]
    for call, error, needle in cases:
        with pytest.raises(error) as info:
            call()
        assert str(info.value).startswith(needle.split(":")[0]), (needle, str(info.value))
        assert needle in str(info.value), (needle, str(info.value))
        assert (out == 7).all() and (cov == 7).all(), needle


def test_render_ego_pose_errors_leave_out_untouched():
    boxes = np.array([[1.0, 2.0, 0.3, 4.0, 2.0]])
    out = np.full((1, *SIZE), 7, np.uint8)
    for pose, error, needle in [
        ((1.0, 2.0), ValueError, "ego_pose: expected"),
        ((0.0, np.nan, 0.0), ValueError, "ego_pose: is not finite"),
        ((None, 0.0, 0.0), TypeError, "ego_pose"),
        ("xyz", TypeError, "ego_pose"),
        (np.zeros(4), ValueError, "ego_pose"),
    ]:
        with pytest.raises(error, match="^" + needle):
            pv.render(boxes, [0], GRID, 1, out=out, ego_pose=pose)
        assert (out == 7).all()
    with pytest.raises(ValueError, match=r"^boxes: row 0 is not finite"):
        pv.render([[np.nan, 0, 0, 1, 1]], [0], GRID, 1, out=out, ego_pose=POSE)
    with pytest.raises(ValueError, match=r"^boxes: row 0 is not finite once taken to the ego frame"):
        pv.render([[1.7e308, 0, 0, 1, 1]], [0], GRID, 1, out=out, ego_pose=(-1.7e308, 0, 0))
    assert (out == 7).all()
    # None is no pose.
    np.testing.assert_array_equal(
        pv.render(boxes, [0], GRID, 1, ego_pose=None), pv.render(boxes, [0], GRID, 1)
    )


def test_docstrings_name_the_new_arguments():
    for f, names in [
        (pv.render_polygons, ("offsets", "ego_pose", "combine='sum'", "NOT zeroed")),
        (pv.render_polylines, ("offsets", "ego_pose", "combine='sum'", "NOT zeroed")),
        (pv.render_history, ("ego_pose", "NOT zeroed")),
        (pv.render, ("ego_pose", "zeroes the output")),
    ]:
        for name in names:
            assert name in f.__doc__, (f.__name__, name)
