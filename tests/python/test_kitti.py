"""planview.kitti on the six real KITTI frames in tests/data/kitti, against values read off the files by
hand, and the 3D-label and monocular paths against each other within derived tolerances."""

from __future__ import annotations

import math

import numpy as np
import planview as pv
import pytest
from _helpers import KITTI, kitti_objects, kitti_p2
from planview import kitti

LABELS = KITTI / "label_2"
CALIB = KITTI / "calib" / "000005.txt"
ROUNDING = 0.005  # every label number is written with two decimals
TWO_PI = 2 * math.pi


def _wrap(a: float) -> float:
    return a % TWO_PI


# --- read_labels -----------------------------------------------------------------------------------

# Counted by hand from the files: (non-DontCare types in file order, their line numbers).
FRAMES = {
    "000000": (["Pedestrian"], [1]),
    "000001": (["Truck", "Car", "Cyclist"], [1, 2, 3]),
    "000002": (["Misc", "Car"], [1, 2]),
    "000003": (["Car"], [1]),
    "000004": (["Car", "Car"], [1, 2]),
    "000005": (["Pedestrian"], [1]),
}


@pytest.mark.parametrize("frame", sorted(FRAMES))
def test_read_labels_counts_types_and_lines(frame):
    labels = kitti.read_labels(LABELS / f"{frame}.txt")
    types, lines = FRAMES[frame]
    assert labels.dtype == kitti.LABEL_DTYPE
    assert list(labels["type"]) == types
    assert list(labels["line"]) == lines
    assert np.isnan(labels["score"]).all()  # 15-column ground truth


def test_read_labels_values_of_one_line():
    # 000001.txt line 2: Car 0.00 0 1.85 387.63 181.54 423.81 203.12 1.67 1.87 3.69 -16.53 2.39 58.49 1.57
    car = kitti.read_labels(LABELS / "000001.txt")[1]
    assert car["type"] == "Car" and car["occluded"] == 0 and car["truncated"] == 0.0
    got = [car[k] for k in kitti.LABEL_COLUMNS[3:]]
    assert got == [1.85, 387.63, 181.54, 423.81, 203.12, 1.67, 1.87, 3.69, -16.53, 2.39, 58.49, 1.57]


def test_read_labels_matches_independent_parser():
    """Every field of every object against the plain split() parser of _helpers."""
    objects = kitti_objects()
    parsed = [r for p in sorted(LABELS.glob("*.txt")) for r in kitti.read_labels(p)]
    assert len(parsed) == len(objects) == 10
    for r, o in zip(parsed, objects):
        assert r["type"] == o["type"]
        for k in kitti.LABEL_COLUMNS[1:]:
            assert r[k] == o[k], k


def test_read_labels_score_column_blank_lines_and_dontcare(tmp_path):
    p = tmp_path / "det.txt"
    p.write_text(
        "Car 0.00 0 1.85 387.63 181.54 423.81 203.12 1.67 1.87 3.69 -16.53 2.39 58.49 1.57 0.93\n"
        "\n"
        "DontCare -1 -1 -10 503.89 169.71 590.61 190.13 -1 -1 -1 -1000 -1000 -1000 -10 0.5\n"
        "Pedestrian 0.50 2 -0.20 712.40 143.00 810.73 307.92 1.89 0.48 1.20 1.84 1.47 8.41 0.01 0.25\n"
    )
    labels = kitti.read_labels(p)
    assert list(labels["type"]) == ["Car", "Pedestrian"]
    assert list(labels["score"]) == [0.93, 0.25]
    assert list(labels["line"]) == [1, 4]
    assert labels[1]["occluded"] == 2 and labels[1]["truncated"] == 0.5


def test_read_labels_empty_file(tmp_path):
    p = tmp_path / "empty.txt"
    p.write_text("")
    labels = kitti.read_labels(p)
    assert labels.shape == (0,) and labels.dtype == kitti.LABEL_DTYPE
    boxes, classes, kept = kitti.to_boxes(labels)
    assert boxes.shape == (0, 5) and classes.shape == (0,) and kept.shape == (0,)


GOOD = "Car 0.00 0 1.85 387.63 181.54 423.81 203.12 1.67 1.87 3.69 -16.53 2.39 58.49 1.57"


@pytest.mark.parametrize(
    "bad_line, words",
    [
        (GOOD.rsplit(" ", 1)[0], "expected 15 or 16 columns, got 14"),  # a column missing
        (GOOD + " 0.9 7", "expected 15 or 16 columns, got 17"),
        (GOOD.replace("58.49", "58,49"), "column 'z' is not a number"),
        (GOOD.replace("1.85", "abc"), "column 'alpha' is not a number"),
        (GOOD.replace("387.63", "nan"), "column 'left' is not finite"),
        (GOOD.replace(" 0 1.85", " 1.5 1.85"), "column 'occluded' is not an integer"),
        (GOOD + " high", "column 'score' is not a number"),
    ],
)
def test_read_labels_malformed_names_file_and_line(tmp_path, bad_line, words):
    p = tmp_path / "000042.txt"
    p.write_text(f"{GOOD}\n\n{bad_line}\n{GOOD}\n")  # the bad line is line 3
    with pytest.raises(ValueError) as e:
        kitti.read_labels(p)
    assert str(e.value).startswith(f"{p}:3: ")
    assert words in str(e.value)


def test_read_labels_missing_file(tmp_path):
    with pytest.raises(OSError):
        kitti.read_labels(tmp_path / "nope.txt")


def test_read_labels_binary_file(tmp_path):
    p = tmp_path / "x.txt"
    p.write_bytes(b"\xff\xfe\x00Car")
    with pytest.raises(ValueError, match=r"x\.txt:1: "):
        kitti.read_labels(p)


# --- read_calib ------------------------------------------------------------------------------------


def test_read_calib_real_file():
    calib = kitti.read_calib(CALIB)
    # P2: 7.215377e+02 0 6.095593e+02 4.485728e+01 0 7.215377e+02 1.728540e+02 2.163791e-01 0 0 1 2.745884e-03
    assert calib.camera == pv.Camera(721.5377, 609.5593, 172.854)
    assert calib.baseline == pytest.approx(44.85728 / 721.5377, rel=1e-15)
    assert sorted(calib.matrices) == ["P0", "P1", "P2", "P3", "R0_rect", "Tr_imu_to_velo", "Tr_velo_to_cam"]
    assert calib.matrices["R0_rect"].shape == (3, 3)
    assert calib.matrices["Tr_velo_to_cam"].shape == (3, 4)
    np.testing.assert_array_equal(calib.matrices["P2"], kitti_p2())
    assert calib.matrices["P1"][0, 3] == -387.5744


@pytest.mark.parametrize(
    "text, words",
    [
        ("P0: 1 0 0 0 0 1 0 0 0 0 1 0\n", "no P2 line"),
        ("P2: 1 0 0 0 0 1 0 0 0 0 1\n", ":1: P2 must hold 12 numbers"),
        ("P0: 1 0 0\nP2: 7 0 6 4 0 7 1 2 0 0 1 x\n", ":2: column 'P2' is not a number"),
        ("P2: 0 0 6 4 0 7 1 2 0 0 1 0\n", ":1: P2[0, 0]"),
        ("P2 7 0 6 4 0 7 1 2 0 0 1 0\n", ":1: expected 'NAME: numbers'"),
    ],
)
def test_read_calib_malformed(tmp_path, text, words):
    p = tmp_path / "calib.txt"
    p.write_text(text)
    with pytest.raises(ValueError) as e:
        kitti.read_calib(p)
    assert str(e.value).startswith(str(p))
    assert words in str(e.value)


# --- to_boxes: the 3D labels -------------------------------------------------------------------------

# Kept objects per frame with the defaults (Cyclist, Misc dropped; 000001's Truck at z = 69.44 > 64 dropped).
KEPT_3D = {
    "000000": ([0], [1]),
    "000001": ([1], [0]),
    "000002": ([1], [0]),
    "000003": ([0], [0]),
    "000004": ([0, 1], [0, 0]),
    "000005": ([0], [1]),
}


@pytest.mark.parametrize("frame", sorted(KEPT_3D))
def test_to_boxes_3d_kept_and_classes(frame):
    labels = kitti.read_labels(LABELS / f"{frame}.txt")
    boxes, classes, kept = kitti.to_boxes(labels)
    assert kept.tolist() == KEPT_3D[frame][0]
    assert classes.tolist() == KEPT_3D[frame][1]
    assert boxes.shape == (len(kept), 5) and boxes.dtype == np.float64 and classes.dtype == np.int32


def test_to_boxes_3d_values_by_hand():
    # 000001 line 2: Car ... h 1.67 w 1.87 l 3.69, x -16.53, z 58.49, rotation_y 1.57
    boxes, _, _ = kitti.to_boxes(kitti.read_labels(LABELS / "000001.txt"))
    x, y, yaw, length, width = boxes[0]
    assert (x, y, length, width) == (-16.53, 58.49, 3.69, 1.87)
    assert yaw == pytest.approx(_wrap(-1.57 - math.pi / 2), abs=1e-15)  # = 3.0532...
    # 000000: Pedestrian w 0.48 l 1.20, x 1.84, z 8.41, rotation_y 0.01
    boxes, _, _ = kitti.to_boxes(kitti.read_labels(LABELS / "000000.txt"))
    assert boxes[0, [0, 1, 3, 4]].tolist() == [1.84, 8.41, 1.20, 0.48]
    assert boxes[0, 2] == pytest.approx(_wrap(-0.01 - math.pi / 2), abs=1e-15)


def test_to_boxes_class_map_and_range_filter_options():
    labels = kitti.read_labels(LABELS / "000001.txt")  # Truck (z 69.44), Car, Cyclist (x 4.59, z 45.84)
    _, classes, kept = kitti.to_boxes(labels, class_map={**kitti.DEFAULT_CLASS_MAP, "Cyclist": 1})
    assert kept.tolist() == [1, 2] and classes.tolist() == [0, 1]
    boxes, classes, kept = kitti.to_boxes(labels, range_filter=False)
    assert kept.tolist() == [0, 1] and classes.tolist() == [0, 0]
    assert boxes[0, :2].tolist() == [0.47, 69.44]
    _, classes, kept = kitti.to_boxes(labels, class_map={"Truck": 5, "Cyclist": 2}, range_filter=False)
    assert kept.tolist() == [0, 2] and classes.tolist() == [5, 2]


def test_range_filter_edges(tmp_path):
    rows = [(0.0, 64.0), (0.0, 64.01), (32.0, 10.0), (-32.01, 10.0), (-32.0, 10.0), (1.0, -2.0)]
    p = tmp_path / "edges.txt"
    p.write_text("".join(f"Car 0 0 0 0 0 10 10 1.5 1.8 4.0 {x} 1.6 {z} 0\n" for x, z in rows))
    _, _, kept = kitti.to_boxes(kitti.read_labels(p))
    assert kept.tolist() == [0, 2, 4]  # z 64 and |x| 32 kept, beyond dropped, behind the camera dropped


def test_to_boxes_errors():
    labels = kitti.read_labels(LABELS / "000004.txt")
    with pytest.raises(ValueError, match="method"):
        kitti.to_boxes(labels, method="lidar")
    with pytest.raises(ValueError, match="camera"):
        kitti.to_boxes(labels, method="monocular")
    with pytest.raises(TypeError, match="labels"):
        kitti.to_boxes(np.zeros((2, 15)))


def test_to_boxes_non_positive_size_names_line(tmp_path):
    p = tmp_path / "bad.txt"
    p.write_text(f"{GOOD}\nCar 0 0 0 0 0 10 10 1.5 1.8 -1 1.0 1.6 20 0\n")
    with pytest.raises(ValueError, match="line 2"):
        kitti.to_boxes(kitti.read_labels(p))


# --- the two methods agree -------------------------------------------------------------------------


def _atan2_rounding_bound(x, z):
    """Largest change of atan2(x, z) when x and z each move by up to ROUNDING (extremes at the corners
    of the square, atan2 being monotone in each argument there: z > 0, |x| > ROUNDING)."""
    base = math.atan2(x, z)
    return max(
        abs(math.atan2(x + sx * ROUNDING, z + sz * ROUNDING) - base) for sx in (-1, 1) for sz in (-1, 1)
    )


RIGID = {"Car", "Van", "Truck", "Tram", "Misc"}


def _projected_box_columns(r, p2):
    """Image columns (min, max) of the 8 corners of a labelled 3D box projected with P2 (independent
    geometry: KITTI's object frame has the length along the heading (cos ry, -sin ry) in (x, z))."""
    c, s = math.cos(r["rotation_y"]), math.sin(r["rotation_y"])
    cols = []
    for dl in (-r["length"] / 2, r["length"] / 2):
        for dw in (-r["width"] / 2, r["width"] / 2):
            for dh in (0.0, -r["height"]):
                px = r["x"] + c * dl + s * dw
                pz = r["z"] - s * dl + c * dw
                h = p2 @ np.array([px, r["y"] + dh, pz, 1.0])
                cols.append(h[0] / h[2])
    return min(cols), max(cols)


def test_monocular_agrees_with_3d_per_object():
    """Both methods on every object of the six frames (no class or range filter), per object.

    y: both are the labelled z: equal. length, width: copied: equal.
    x: monocular X = z (u - cx) / f with u the 2D box centre. The object's projected 3D centre u_c
    lies inside the 2D box (all objects are untruncated and the centre lies inside the convex 3D box the
    2D box bounds), so |u - u_c| <= (right - left) / 2. With P2 = K [I | t] the centre's image-2 camera
    coordinates are x2 = x + (P2[0,3] - cx P2[2,3]) / f, z2 = z + P2[2,3] and u_c = cx + f x2 / z2, so
        |X - x| <= z (right - left) / (2 f) + |x2 z / z2 - x|.
    yaw: monocular yaw - 3D yaw = (ry - alpha - atan2(x, z)) + (atan2(x, z) - atan2(x2, z2))
                                  + (atan2(x2, z2) - atan((u - cx) / f)).
    The first term is KITTI's relation ry = alpha + atan2(x, z), off by the rounding of alpha and ry
    (0.010), of x and z (_atan2_rounding_bound) and the unstated viewpoint of alpha (camera 0 or 2,
    6.2 cm apart: at most b z / (x^2 + z^2)); the second is computed exactly; the third is at most
    |u_c - u| / f <= (right - left) / (2 f) since atan has slope <= 1.
    Rigid objects (cars, vans, trucks, trams, misc) have a tighter bound on |u - u_c|: their 2D boxes are
    the image bounding boxes of their projected 3D boxes to within 2 px a side (asserted), so u lies within
    2 px of the centre c3 of the projected corners' columns, and |u - u_c| <= |c3 - u_c| + 2.
    """
    p2 = kitti_p2()
    f, cx = p2[0, 0], p2[0, 2]
    b = abs(p2[0, 3]) / f
    calib = kitti.read_calib(CALIB)
    print("\nframe  type         z       dX    bound      dyaw    bound")
    checked = 0
    for path in sorted(LABELS.glob("*.txt")):
        labels = kitti.read_labels(path)
        everything = {t: 0 for t in labels["type"]}
        b3, _, k3 = kitti.to_boxes(labels, class_map=everything, range_filter=False)
        bm, _, km = kitti.to_boxes(labels, calib, "monocular", class_map=everything, range_filter=False)
        assert k3.tolist() == km.tolist() == list(range(len(labels)))
        for r, box3, boxm in zip(labels, b3, bm):
            x, z = r["x"], r["z"]
            x2 = x + (p2[0, 3] - cx * p2[2, 3]) / f
            z2 = z + p2[2, 3]
            u = (r["left"] + r["right"]) / 2
            half = (r["right"] - r["left"]) / 2  # bound on |u - u_c|
            if r["type"] in RIGID:
                lo, hi = _projected_box_columns(r, p2)
                assert abs(r["left"] - lo) <= 2.0 and abs(r["right"] - hi) <= 2.0, (r, lo, hi)
                half = min(half, abs((lo + hi) / 2 - (cx + f * x2 / z2)) + 2.0)
            assert abs(u - (cx + f * x2 / z2)) <= half
            assert boxm[1] == box3[1] == z
            assert boxm[3] == box3[3] == r["length"] and boxm[4] == box3[4] == r["width"]
            dx = boxm[0] - box3[0]
            x_bound = z * half / f + abs(x2 * z / z2 - x)
            dyaw = pv.angle_difference(boxm[2], box3[2])
            yaw_bound = (
                2 * ROUNDING
                + _atan2_rounding_bound(x, z)
                + b * z / (x * x + z * z)
                + abs(math.atan2(x, z) - math.atan2(x2, z2))
                + half / f
                + 1e-12
            )
            print(
                f"{path.stem} {r['type']:<10} {z:6.2f} {dx:+8.4f} {x_bound:7.4f}"
                f"  {dyaw:+8.5f} {yaw_bound:7.5f}"
            )
            assert abs(dx) <= x_bound
            assert abs(dyaw) <= yaw_bound
            checked += 1
    assert checked == 10


def test_monocular_values_by_hand():
    # 000003: Car 2D box 614.24 .. 727.31, z 13.22, alpha 1.55; f 721.5377, cx 609.5593
    labels = kitti.read_labels(LABELS / "000003.txt")
    boxes, classes, kept = kitti.to_boxes(labels, kitti.read_calib(CALIB).camera, "monocular")
    u = (614.24 + 727.31) / 2
    assert kept.tolist() == [0] and classes.tolist() == [0]
    assert boxes[0, 0] == pytest.approx(13.22 * (u - 609.5593) / 721.5377, rel=1e-12)
    assert boxes[0, 1] == 13.22
    expected_yaw = _wrap((-1.55 - math.pi / 2) - math.atan((u - 609.5593) / 721.5377))
    assert boxes[0, 2] == pytest.approx(expected_yaw, abs=1e-12)
