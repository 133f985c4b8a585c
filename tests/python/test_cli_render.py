"""``planview render`` run as a subprocess on the shipped KITTI frames: pixels at positions computed by
hand from the label numbers, the summary's counts read off the files, and clean failures."""

from __future__ import annotations

import math
import os
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest
from _helpers import KITTI

Image = pytest.importorskip("PIL.Image")

LABELS = KITTI / "label_2"
CALIB = KITTI / "calib" / "000005.txt"
GREEN, BLUE, RED, BG = [40, 200, 60], [60, 110, 255], [230, 40, 40], [24, 24, 24]


def run(*args, env=None, cwd=None):
    r = subprocess.run(
        [sys.executable, "-m", "planview", "render", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
        cwd=cwd,
    )
    print(r.stdout, r.stderr)
    return r


def read_png(path):
    with Image.open(path) as im:
        assert im.format == "PNG" and im.mode == "RGB" and im.size == (512, 512)
        return np.asarray(im)


def pixel(x, y):
    """(row, col) of the default grid's pixel holding plan point (x, y): 512 x 512 over X in [-32, 32),
    Y in [0, 64), 0.125 m per pixel, row 0 at Y = 64 (README, The grid)."""
    return math.floor((64.0 - y) / 0.125), math.floor((x + 32.0) / 0.125)


def test_render_one_file_3d(tmp_path):
    out = tmp_path / "plan.png"
    r = run(LABELS / "000004.txt", "--out", out)
    assert r.returncode == 0, r.stderr
    # 000004: two Cars, (x, z) = (-15.71, 38.26) and (-15.89, 51.17), 4.01 and 3.41 m long
    assert "1 frame, 2 objects (2 vehicle, 0 pedestrian) by the 3d method" in r.stdout
    assert f"wrote {out}" in r.stdout
    rgb = read_png(out)
    assert rgb[pixel(-15.71, 38.26)].tolist() == GREEN
    assert rgb[pixel(-15.89, 51.17)].tolist() == GREEN
    assert rgb[pixel(-15.71, 38.26 + 2.5)].tolist() == BG  # beyond the car's half length (2.0 m)
    assert rgb[pixel(0.0, 2.25)].tolist() == RED  # the ego
    assert rgb[pixel(10.0, 30.0)].tolist() == BG
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan.png"]


def test_render_default_out_is_plan_png(tmp_path):
    r = run(LABELS / "000000.txt", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    rgb = read_png(tmp_path / "plan.png")
    assert rgb[pixel(1.84, 8.41)].tolist() == BLUE  # 000000: a Pedestrian at x 1.84, z 8.41


def test_render_one_file_monocular(tmp_path):
    out = tmp_path / "m.png"
    r = run(LABELS / "000003.txt", "--calib", CALIB, "--method", "monocular", "--out", out)
    assert r.returncode == 0, r.stderr
    assert "by the monocular method" in r.stdout
    # 000003: a Car with 2D box columns 614.24 .. 727.31 at z 13.22; P2: f 721.5377, cx 609.5593
    x = 13.22 * ((614.24 + 727.31) / 2 - 609.5593) / 721.5377  # 0.979 m
    assert read_png(out)[pixel(x, 13.22)].tolist() == GREEN


def test_render_monocular_finds_calib_in_kitti_layout(tmp_path):
    (tmp_path / "training" / "label_2").mkdir(parents=True)
    (tmp_path / "training" / "calib").mkdir()
    shutil.copy(LABELS / "000005.txt", tmp_path / "training" / "label_2")
    shutil.copy(CALIB, tmp_path / "training" / "calib")
    out = tmp_path / "p.png"
    r = run(tmp_path / "training" / "label_2" / "000005.txt", "--method", "monocular", "--out", out)
    assert r.returncode == 0, r.stderr
    # 000005: a Pedestrian with 2D box columns 330.06 .. 360.77 at z 23.02
    x = 23.02 * ((330.06 + 360.77) / 2 - 609.5593) / 721.5377
    assert read_png(out)[pixel(x, 23.02)].tolist() == BLUE


def test_render_monocular_without_calib_fails(tmp_path):
    out = tmp_path / "p.png"
    r = run(LABELS / "000000.txt", "--method", "monocular", "--out", out)  # no calib/000000.txt shipped
    assert r.returncode == 1
    assert str(LABELS / "000000.txt") in r.stderr and "--calib" in r.stderr
    assert "Traceback" not in r.stderr
    assert list(tmp_path.iterdir()) == []


def test_render_directory(tmp_path):
    out = tmp_path / "out"
    r = run(LABELS, "--out", out, "--jobs", "3")
    assert r.returncode == 0, r.stderr
    # By hand from the files, default class map and range: vehicles 000001 Car, 000002 Car, 000003 Car,
    # 000004 two Cars (000001's Truck at z 69.44 is out of range, Cyclist and Misc are not mapped);
    # pedestrians 000000 and 000005.
    assert re.search(
        r"6 frames, 7 objects \(5 vehicle, 2 pedestrian\) by the 3d method in [\d.]+ s", r.stdout
    )
    assert "6/6 frames" in r.stderr  # plain progress (no tqdm installed in this environment)
    names = sorted(p.name for p in out.iterdir())
    assert names == [f"00000{i}.png" for i in range(6)]
    assert read_png(out / "000001.png")[pixel(-16.53, 58.49)].tolist() == GREEN
    assert read_png(out / "000005.png")[pixel(-8.50, 23.02)].tolist() == BLUE
    # one thread gives the same pictures
    out1 = tmp_path / "out1"
    assert run(LABELS, "--out", out1, "--jobs", "1").returncode == 0
    for name in names:
        np.testing.assert_array_equal(read_png(out / name), read_png(out1 / name))


def test_render_directory_uses_tqdm_when_installed(tmp_path):
    fake = tmp_path / "fake"
    fake.mkdir()
    (fake / "tqdm.py").write_text(
        "import sys\n"
        "class tqdm:\n"
        "    def __init__(self, total, desc, unit, file):\n"
        "        self.n = 0\n"
        "        print(f'FAKE-TQDM total={total} unit={unit}', file=sys.stderr)\n"
        "    def update(self, k):\n"
        "        self.n += k\n"
        "    def close(self):\n"
        "        print(f'FAKE-TQDM closed n={self.n}', file=sys.stderr)\n"
    )
    env = dict(
        os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(fake), os.environ.get("PYTHONPATH")]))
    )
    r = run(LABELS, "--out", tmp_path / "out", env=env)
    assert r.returncode == 0, r.stderr
    assert "FAKE-TQDM total=6 unit=frame" in r.stderr and "FAKE-TQDM closed n=6" in r.stderr
    assert "6/6 frames" not in r.stderr


def _copy_labels(tmp_path):
    d = tmp_path / "labels"
    shutil.copytree(LABELS, d)
    return d


@pytest.mark.parametrize(
    "corrupt, words",
    [
        ("Car 0.00 0 1.85 387.63 181.54\n", ":2: expected 15 or 16 columns, got 6"),
        ("Car 0.00 0 1.85 387.63 181.54 423.81 203.12 1.67 1.87 3.69 -16.53 2.39 x 1.57\n", ":2: column 'z'"),
    ],
)
def test_render_directory_malformed_file_writes_nothing(tmp_path, corrupt, words):
    d = _copy_labels(tmp_path)
    bad = d / "000003.txt"
    bad.write_text(bad.read_text().splitlines()[0] + "\n" + corrupt)  # line 2 is bad
    out = tmp_path / "out"
    r = run(d, "--out", out)
    assert r.returncode == 1
    assert f"{bad}{words}" in r.stderr
    assert "nothing written" in r.stderr and "Traceback" not in r.stderr
    assert not out.exists() or list(out.iterdir()) == []


def test_render_unreadable_files(tmp_path):
    missing = tmp_path / "nope.txt"
    r = run(missing, "--out", tmp_path / "x.png")
    assert r.returncode == 1 and str(missing) in r.stderr and "cannot read" in r.stderr
    binary = tmp_path / "bin.txt"
    binary.write_bytes(b"\xff\xfe\x00\x01")
    r = run(binary, "--out", tmp_path / "x.png")
    assert r.returncode == 1 and f"{binary}:1:" in r.stderr
    r = run(LABELS / "000003.txt", "--calib", tmp_path / "no_calib.txt", "--method", "monocular")
    assert r.returncode == 1 and "no_calib.txt" in r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bin.txt"]


def test_render_malformed_calib_names_file_and_line(tmp_path):
    calib = tmp_path / "calib.txt"
    calib.write_text(CALIB.read_text().replace("P2: 7.215377000000e+02", "P2: seven"))
    r = run(LABELS / "000003.txt", "--calib", calib, "--method", "monocular", "--out", tmp_path / "x.png")
    assert r.returncode == 1 and f"{calib}:3:" in r.stderr
    assert not (tmp_path / "x.png").exists()


def test_render_unwritable_output(tmp_path):
    bad = tmp_path / "no" / "such" / "x.png"
    r = run(LABELS / "000003.txt", "--out", bad)
    assert r.returncode == 1 and str(bad) in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "no").exists()


def test_render_directory_needs_out_and_labels(tmp_path):
    r = run(LABELS)
    assert r.returncode == 2 and "--out" in r.stderr
    empty = tmp_path / "empty"
    empty.mkdir()
    r = run(empty, "--out", tmp_path / "o")
    assert r.returncode == 1 and "no *.txt" in r.stderr


def centred_pixel(x, y):
    """(row, col) of the north view's grid pixel holding plan point (x, y): 512 x 512 over X and Y in
    [-32, 32), 0.125 m per pixel, row 0 at Y = 32."""
    return math.floor((32.0 - y) / 0.125), math.floor((x + 32.0) / 0.125)


@pytest.mark.parametrize("heading", [90, -90])
def test_render_north_view(tmp_path, heading):
    out = tmp_path / "north.png"
    r = run(LABELS / "000003.txt", "--view", "north", "--heading", heading, "--out", out)
    assert r.returncode == 0, r.stderr
    assert f"north up (heading {heading} deg)" in r.stdout
    rgb = read_png(out)
    # 000003: one Car at (x, z) = (1.00, 13.22). A quarter turn counter-clockwise takes (x, y) to
    # (-y, x): (-13.22, 1.00); clockwise (heading -90) to (y, -x): (13.22, -1.00).
    s = 1 if heading == 90 else -1
    assert rgb[centred_pixel(-13.22 * s, 1.00 * s)].tolist() == GREEN
    assert rgb[centred_pixel(1.00, 13.22)].tolist() == BG  # where the travel view has it
    # The ego's box, centre (0, 2.25) heading +Y, turned: centre (-2.25 s, 0), lying along X.
    assert rgb[centred_pixel(-2.25 * s, 0.0)].tolist() == RED
    assert rgb[centred_pixel(-4.0 * s, 0.5)].tolist() == RED
    assert rgb[centred_pixel(0.0, 2.25)].tolist() == BG


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--view", "north"], "--view north needs --heading"),
        (["--heading", "30"], "--heading is only used with --view north"),
        (["--view", "north", "--heading", "nan"], "--heading must be a finite number"),
    ],
)
def test_render_view_usage_errors(tmp_path, args, words):
    out = tmp_path / "plan.png"
    r = run(LABELS / "000003.txt", *args, "--out", out)
    assert r.returncode == 2
    assert words in r.stderr
    assert not out.exists()
