"""``planview render`` of the shipped KITTI frames, run in-process through ``planview.cli.main`` (and as
``python -m planview`` where the entry point or the environment matters): pixels at positions computed
by hand from the label numbers, the summary's counts read off the files, the --out rules, and clean
failures that write nothing."""

from __future__ import annotations

import contextlib
import io
import math
import os
import re
import shutil
import subprocess
import sys
from dataclasses import dataclass

import numpy as np
import pytest
import shapely
from _helpers import KITTI, polygons
from planview import cli

Image = pytest.importorskip("PIL.Image")

LABELS = KITTI / "label_2"
CALIB = KITTI / "calib" / "000005.txt"
GREEN, BLUE, RED, BG = [40, 200, 60], [60, 110, 255], [230, 40, 40], [24, 24, 24]


@dataclass
class Result:
    returncode: int
    stdout: str
    stderr: str


@pytest.fixture(autouse=True)
def no_tqdm(monkeypatch):
    """In-process runs show the plain progress lines: tqdm, when installed, is hidden from the CLI."""
    monkeypatch.setitem(sys.modules, "tqdm", None)


def run(*args):
    """``planview render ARGS`` in this process; argparse's own errors exit through SystemExit."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = cli.main(["render", *map(str, args)])
        except SystemExit as e:
            code = e.code
    r = Result(code, out.getvalue(), err.getvalue())
    print(r.stdout, r.stderr)
    return r


def run_subprocess(*args, env=None, cwd=None):
    """``python -m planview render ARGS`` in a new interpreter."""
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


def files_under(path):
    """Every file below path, as paths relative to it (sorted)."""
    return sorted(str(p.relative_to(path)) for p in path.rglob("*") if p.is_file())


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


def test_render_default_out_is_plan_png(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = run(LABELS / "000000.txt")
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
    assert "6/6 frames" in r.stderr  # plain progress (tqdm hidden)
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
    r = run_subprocess(LABELS, "--out", tmp_path / "out", env=env)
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
    assert "1 of 6 files failed; nothing written" in r.stderr and "Traceback" not in r.stderr
    assert r.stdout == ""  # no summary of frames that were never written
    assert not out.exists()


def test_render_unreadable_files(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # the last run has no --out: plan.png would land here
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


def test_render_file_out_in_a_missing_directory_is_refused(tmp_path):
    bad = tmp_path / "no" / "such" / "x.png"
    r = run(LABELS / "000003.txt", "--out", bad)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert f"--out {bad}: the directory {bad.parent} does not exist" in r.stderr
    assert r.stdout == ""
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


# --- --out: a directory or a file ---------------------------------------------------------------


def test_render_one_file_into_a_new_directory(tmp_path):
    out = tmp_path / "a" / "b"
    r = run(LABELS / "000004.txt", "--out", f"{out}{os.sep}")  # the trailing slash makes it a directory
    assert r.returncode == 0, r.stderr
    assert f"wrote {out}" in r.stdout
    assert files_under(tmp_path) == [os.path.join("a", "b", "000004.png")]  # parents created
    assert read_png(out / "000004.png")[pixel(-15.71, 38.26)].tolist() == GREEN


def test_render_one_file_into_an_existing_directory(tmp_path):
    r = run(LABELS / "000003.txt", "--out", tmp_path)  # no slash: it exists, so it is a directory
    assert r.returncode == 0, r.stderr
    assert files_under(tmp_path) == ["000003.png"]
    # 000003: one Car at (x, z) = (1.00, 13.22)
    assert read_png(tmp_path / "000003.png")[pixel(1.00, 13.22)].tolist() == GREEN


def test_render_file_out_without_suffix_is_a_file(tmp_path):
    out = tmp_path / "plan"
    r = run(LABELS / "000003.txt", "--out", out)
    assert r.returncode == 0, r.stderr
    assert out.is_file() and files_under(tmp_path) == ["plan"]
    assert read_png(out)[pixel(1.00, 13.22)].tolist() == GREEN


def test_render_directory_out_that_is_a_file_is_refused(tmp_path):
    existing = tmp_path / "notes"
    existing.write_text("keep me")
    r = run(LABELS / "000003.txt", "--out", f"{existing}{os.sep}")
    assert r.returncode == 2 and f"--out {existing}{os.sep}: is a file, not a directory" in r.stderr
    r = run(LABELS, "--out", existing)
    assert r.returncode == 2
    assert f"--out {existing}: is a file; a label directory needs an output directory" in r.stderr
    assert existing.read_text() == "keep me" and files_under(tmp_path) == ["notes"]


@pytest.mark.parametrize("name", ["plans.png", "plans.PNG", "plans.gif", "plans.mp4", "plans.jpg"])
def test_render_directory_with_file_out_is_refused(tmp_path, name):
    out = tmp_path / name
    r = run(LABELS, "--out", out)
    assert r.returncode == 2, r.stderr
    assert f"--out {out}: a label directory renders one PNG per frame, so --out names a directory" in r.stderr
    assert f"e.g. --out {tmp_path / 'plans'}{os.sep}" in r.stderr
    assert r.stdout == "" and files_under(tmp_path) == []


def test_render_directory_bare_name_is_a_new_directory(tmp_path):
    out = tmp_path / "x" / "plans"
    r = run(LABELS, "--out", out, "--frames", "4:")
    assert r.returncode == 0, r.stderr
    assert files_under(tmp_path) == [os.path.join("x", "plans", n) for n in ("000004.png", "000005.png")]


def test_render_directory_needs_an_out(tmp_path):
    r = run(LABELS)
    assert r.returncode == 2
    assert "a label directory renders one PNG per frame: give --out DIR/" in r.stderr


def test_render_write_failure_names_the_file(tmp_path):
    out = tmp_path / "out"
    (out / "000003.png").mkdir(parents=True)  # a directory where a PNG should go
    r = run(LABELS, "--out", out, "--jobs", "2")
    assert r.returncode == 1
    assert f"{out / '000003.png'}: cannot write" in r.stderr
    assert "1 of 6 frames could not be written" in r.stderr
    assert r.stdout == ""  # no summary
    assert sorted(p.name for p in out.iterdir()) == [f"00000{i}.png" for i in range(6)]  # no .tmp left
    assert (out / "000003.png").is_dir()


# --- summaries, --frames, --mode ----------------------------------------------------------------


@pytest.mark.parametrize(
    ("label", "summary"),
    [
        ("000003.txt", "1 frame, 1 object (1 vehicle, 0 pedestrian) by the 3d method"),  # one Car
        ("000004.txt", "1 frame, 2 objects (2 vehicle, 0 pedestrian) by the 3d method"),  # two Cars
        ("000000.txt", "1 frame, 1 object (0 vehicle, 1 pedestrian) by the 3d method"),  # one Pedestrian
    ],
)
def test_render_summary_counts_and_plurals(tmp_path, label, summary):
    r = run(LABELS / label, "--out", tmp_path / "p.png")
    assert r.returncode == 0, r.stderr
    assert re.fullmatch(rf"planview [\w.+-]+: {re.escape(summary)} in [\d.]+ s\nwrote \S+\n", r.stdout)


def test_render_directory_frames(tmp_path):
    out = tmp_path / "out"
    r = run(LABELS, "--out", out, "--frames", "1:5:2")
    assert r.returncode == 0, r.stderr
    # 000001: a Car in range (its Truck at z 69.44 is not); 000003: one Car
    assert "2 frames, 2 objects (2 vehicle, 0 pedestrian)" in r.stdout
    assert files_under(out) == ["000001.png", "000003.png"]


@pytest.mark.parametrize(
    ("args", "code", "words"),
    [
        ([LABELS, "--frames", "6:"], 2, "--frames 6: selects no frame: "),
        ([LABELS, "--frames", "3"], 2, "argument --frames: expected START:STOP[:STEP]"),
        ([LABELS, "--frames", "a:b"], 2, "argument --frames: expected integers START:STOP[:STEP]"),
        ([LABELS, "--frames", "0:4:0"], 2, "argument --frames: STEP must be >= 1"),
        ([LABELS / "000003.txt", "--frames", "0:1"], 2, "--frames selects frames of a label directory"),
        ([LABELS, "--jobs", "-1"], 2, "argument --jobs: expected a number of threads >= 0"),
        ([LABELS, "--map", "m.json"], 2, "--map is for AV2 scenario files"),
        ([LABELS, "--fps", "5"], 2, "--fps is the frame rate of --gif and --mp4"),
        ([LABELS, "--fps", "0", "--gif", "a.gif"], 2, "argument --fps: expected frames per second > 0"),
        ([LABELS, "--gif", "a.png"], 2, "--gif a.png: expected a file name ending in .gif"),
        ([LABELS, "--mp4", "a.gif"], 2, "--mp4 a.gif: expected a file name ending in .mp4"),
        ([LABELS, "--out", ""], 2, "--out: expected a path, got an empty string"),
    ],
)
def test_render_usage_errors_write_nothing(tmp_path, monkeypatch, args, code, words):
    monkeypatch.chdir(tmp_path)
    r = run(*args, *([] if "--out" in args else ["--out", tmp_path / "out"]))
    assert r.returncode == code
    assert words in r.stderr
    assert r.stdout == "" and files_under(tmp_path) == []


def test_render_frames_error_counts_the_files(tmp_path):
    r = run(LABELS, "--frames", "6:", "--out", tmp_path / "out")
    assert f"--frames 6: selects no frame: {LABELS} has 6 frames (0 to 5)" in r.stderr


def test_render_animation_in_a_missing_directory_is_refused(tmp_path):
    gif = tmp_path / "no" / "a.gif"
    r = run(LABELS, "--gif", gif)
    assert r.returncode == 2 and f"--gif {gif}: the directory {gif.parent} does not exist" in r.stderr
    assert files_under(tmp_path) == []


def test_render_coverage_mode_blends_the_edges(tmp_path):
    out = tmp_path / "cov.png"
    r = run(LABELS / "000003.txt", "--mode", "coverage", "--out", out)
    assert r.returncode == 0, r.stderr
    assert "by the 3d method, coverage mode" in r.stdout
    rgb = read_png(out)
    # 000003's Car: (x, z) = (1.00, 13.22), length 4.15, width 1.73, rotation_y 1.62 -> plan yaw
    # -1.62 - pi/2 (KITTI's rotation_y is about the camera's down axis, from its x axis).
    car = polygons(np.array([[1.00, 13.22, -1.62 - math.pi / 2, 4.15, 1.73]]))[0]
    assert rgb[pixel(1.00, 13.22)].tolist() == GREEN  # fully covered
    # Every pixel the car's outline crosses holds (1 - a) BG + a GREEN, a the area covered (exact, by
    # shapely), rounded; pixels whose blend lies within 0.05 of a rounding tie are skipped (the
    # renderer's float32 coverage may round either way there).
    checked = 0
    for row in range(math.floor((64 - 16) / 0.125), math.floor((64 - 10) / 0.125)):
        for col in range(math.floor((32 - 2) / 0.125), math.floor((32 + 4) / 0.125)):
            x0, y1 = -32 + col * 0.125, 64 - row * 0.125
            a = shapely.box(x0, y1 - 0.125, x0 + 0.125, y1).intersection(car).area / 0.125**2
            if not 0.05 < a < 0.95:
                continue
            blend = (1 - a) * np.array(BG) + a * np.array(GREEN)
            if np.any(np.abs(blend - np.floor(blend) - 0.5) < 0.05):
                continue
            assert rgb[row, col].tolist() == np.rint(blend).astype(int).tolist(), (row, col, a)
            checked += 1
    assert checked > 50


# --- animations ---------------------------------------------------------------------------------


def test_render_directory_gif_only(tmp_path):
    pytest.importorskip("imageio")
    gif = tmp_path / "labels.gif"
    r = run(LABELS, "--gif", gif, "--fps", "4")
    assert r.returncode == 0, r.stderr
    assert f"wrote {gif}" in r.stdout and "6 frames" in r.stdout
    assert files_under(tmp_path) == ["labels.gif"]  # no PNGs without --out
    with Image.open(gif) as im:
        assert im.n_frames == 6 and im.size == (512, 512)
        im.seek(1)
        assert im.info["duration"] == 250  # 4 frames per second
        # GIF frames are palette images; a binary plan view has fewer than 256 colours, so they are
        # exact: 000001's Car at (x, z) = (-16.53, 58.49).
        assert np.asarray(im.convert("RGB"))[pixel(-16.53, 58.49)].tolist() == GREEN


def test_render_gif_without_imageio_or_pillow(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "imageio", None)
    monkeypatch.setitem(sys.modules, "PIL", None)
    r = run(LABELS, "--out", tmp_path / "out", "--gif", tmp_path / "a.gif")
    assert r.returncode == 1
    assert "--gif needs imageio (or Pillow): pip install imageio" in r.stderr
    assert files_under(tmp_path) == []


def test_render_mp4_without_imageio_ffmpeg(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)
    r = run(LABELS, "--out", tmp_path / "out", "--mp4", tmp_path / "a.mp4")
    assert r.returncode == 1
    assert "--mp4 needs imageio and imageio-ffmpeg: pip install imageio imageio-ffmpeg" in r.stderr
    assert files_under(tmp_path) == []
