"""``planview render`` of the shipped Argoverse 2 scenario and sensor log, run in-process through
``planview.cli.main`` (once as ``python -m planview``).

The CLI's documented contract: the PNG of frame t is ``spec.colorize(spec(log.sample(t)))`` for
``spec = planview.av2.spec(mode=..., view=...)``, computed here through those public calls; one PNG
per selected frame, named ``<scenario id or log name>_<t:04d>.png``; usage errors exit 2 and unreadable
inputs exit 1, writing nothing."""

from __future__ import annotations

import collections
import contextlib
import io
import os
import re
import shutil
import subprocess
import sys
from dataclasses import dataclass

import numpy as np
import pytest
from _helpers import REPO
from planview import cli
from planview.pictures import NAMED_COLOURS

pytest.importorskip("pyarrow")
Image = pytest.importorskip("PIL.Image")
av2 = pytest.importorskip("planview.av2")

SCENARIO_ID = "0a1e6f0a-1817-4a98-b02e-db8c9327d151"
SCENARIO_DIR = REPO / "tests" / "data" / "av2" / "motion_forecasting" / SCENARIO_ID
SCENARIO = SCENARIO_DIR / f"scenario_{SCENARIO_ID}.parquet"
MAP = SCENARIO_DIR / f"log_map_archive_{SCENARIO_ID}.json"
LOG_ID = "7fab2350-7eaf-3b7e-a39d-6937a4c1bede"
LOG = REPO / "tests" / "data" / "av2" / "sensor" / "val" / LOG_ID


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


def files_under(path):
    """Every file below path, as paths relative to it (sorted)."""
    return sorted(str(p.relative_to(path)) for p in path.rglob("*") if p.is_file())


def read_png(path):
    with Image.open(path) as im:
        assert im.format == "PNG" and im.mode == "RGB"
        return np.asarray(im)


@pytest.fixture(scope="module")
def scenario():
    return av2.read_scenario(SCENARIO, map_json=MAP)


@pytest.fixture(scope="module")
def sensor_log():
    return av2.read_sensor_log(LOG)


def picture(spec, sample):
    """What the CLI documents a frame's PNG to be."""
    return spec.colorize(spec(sample))


def class_counts(samples):
    """Objects per class name over the samples, from their "classes" (the ego is not among them)."""
    return collections.Counter(name for s in samples for name in s["classes"])


# --- scenarios ----------------------------------------------------------------------------------


def test_scenario_pngs_are_the_specs_pictures(tmp_path, scenario):
    out = tmp_path / "out"
    r = run(SCENARIO, "--out", f"{out}{os.sep}", "--frames", "0:110:50", "--jobs", "2")
    assert r.returncode == 0, r.stderr
    steps = [0, 50, 100]
    assert files_under(out) == [f"{SCENARIO_ID}_{t:04d}.png" for t in steps]
    spec = av2.spec()
    samples = [scenario.sample(t) for t in steps]
    for t, sample in zip(steps, samples):
        rgb = read_png(out / f"{SCENARIO_ID}_{t:04d}.png")
        expected = picture(spec, sample)
        assert rgb.shape == expected.shape
        np.testing.assert_array_equal(rgb, expected, err_msg=f"step {t}")
    # The map is drawn with the objects: step 100 shows the drivable area, lane boundaries, vehicles
    # and the ego in their colours.
    colours = {tuple(c) for c in np.unique(rgb.reshape(-1, 3), axis=0).tolist()}
    for name in ("drivable_area", "lane_boundary", "vehicle", "ego"):
        assert NAMED_COLOURS[name] in colours, name
    counts = class_counts(samples)
    total = sum(counts.values())
    assert total > 0
    summary = r.stdout.splitlines()[0]
    assert re.fullmatch(
        rf"planview [\w.+-]+: 3 frames of scenario {SCENARIO_ID}, {total} objects \([^)]*\), "
        r"travel view, binary mode in [\d.]+ s",
        summary,
    )
    for name, n in counts.items():
        assert re.search(rf"[(\s]{n} {name}[,)]", summary), name
    assert r.stdout.splitlines()[1] == f"wrote {out}"
    assert "3/3 frames" in r.stderr  # the plain progress


def test_scenario_north_view_coverage(tmp_path, scenario):
    out = tmp_path / "north"
    r = run(SCENARIO, "--out", out, "--frames", "60:61", "--view", "north", "--mode", "coverage")
    assert r.returncode == 0, r.stderr
    assert "1 frame of scenario" in r.stdout and "north view, coverage mode" in r.stdout
    assert files_under(out) == [f"{SCENARIO_ID}_0060.png"]
    spec = av2.spec(mode="coverage", dtype=np.float32, view="north")
    expected = picture(spec, scenario.sample(60))
    np.testing.assert_array_equal(read_png(out / f"{SCENARIO_ID}_0060.png"), expected)
    # coverage blends: not the same picture as the binary travel view
    assert not np.array_equal(expected, picture(av2.spec(), scenario.sample(60)))


def test_scenario_every_frame(tmp_path):
    out = tmp_path / "all"
    r = run(SCENARIO, "--out", out, "--frames", "::10")
    assert r.returncode == 0, r.stderr
    assert files_under(out) == [f"{SCENARIO_ID}_{t:04d}.png" for t in range(0, 110, 10)]
    assert "11 frames of scenario" in r.stdout


def test_scenario_default_map_is_the_one_beside_it(tmp_path, scenario):
    r = run(SCENARIO, "--out", tmp_path, "--frames", "30:31")
    assert r.returncode == 0, r.stderr
    np.testing.assert_array_equal(
        read_png(tmp_path / f"{SCENARIO_ID}_0030.png"), picture(av2.spec(), scenario.sample(30))
    )


def test_scenario_without_a_map(tmp_path, scenario):
    alone = tmp_path / "in" / SCENARIO.name
    alone.parent.mkdir()
    shutil.copy(SCENARIO, alone)
    out = tmp_path / "out"
    r = run(alone, "--out", out, "--frames", "30:31")
    assert r.returncode == 0, r.stderr
    assert "drawing the objects without a map (give --map JSON)" in r.stderr
    bare = av2.read_scenario(alone)
    assert bare.map is None
    rgb = read_png(out / f"{SCENARIO_ID}_0030.png")
    np.testing.assert_array_equal(rgb, picture(av2.spec(), bare.sample(30)))
    # with --map, the map is back
    r = run(alone, "--out", tmp_path / "mapped", "--frames", "30:31", "--map", MAP)
    assert r.returncode == 0, r.stderr
    mapped = read_png(tmp_path / "mapped" / f"{SCENARIO_ID}_0030.png")
    np.testing.assert_array_equal(mapped, picture(av2.spec(), scenario.sample(30)))
    assert not np.array_equal(mapped, rgb)


def test_scenario_with_two_maps_beside_it_asks_for_one(tmp_path):
    src = tmp_path / "scenario_x.parquet"
    shutil.copy(SCENARIO, src)
    shutil.copy(MAP, tmp_path / "log_map_archive_a.json")
    shutil.copy(MAP, tmp_path / "log_map_archive_b.json")
    r = run(src, "--out", tmp_path / "out", "--frames", "0:1")
    assert r.returncode == 2
    assert f"{src}: 2 log_map_archive_*.json files beside it and none named after the scenario" in r.stderr
    assert "choose one with --map" in r.stderr
    assert not (tmp_path / "out").exists()


# --- sensor logs --------------------------------------------------------------------------------


def test_sensor_log_pngs_are_the_specs_pictures(tmp_path, sensor_log):
    out = tmp_path / "log"
    r = run(LOG, "--out", out, "--frames", "0:156:75")
    assert r.returncode == 0, r.stderr
    frames = [0, 75, 150]
    assert len(sensor_log) == 156 and len(sensor_log.timestamps) == 156
    assert files_under(out) == [f"{LOG_ID}_{i:04d}.png" for i in frames]
    spec = av2.spec()
    samples = [sensor_log.sample(i) for i in frames]
    for i, sample in zip(frames, samples):
        np.testing.assert_array_equal(read_png(out / f"{LOG_ID}_{i:04d}.png"), picture(spec, sample))
    total = sum(class_counts(samples).values())
    assert f"3 frames of sensor log {LOG_ID}, {total} objects (" in r.stdout


def test_sensor_log_north_view(tmp_path, sensor_log):
    r = run(LOG, "--out", tmp_path, "--frames", "100:101", "--view", "north")
    assert r.returncode == 0, r.stderr
    expected = picture(av2.spec(view="north"), sensor_log.sample(100))
    np.testing.assert_array_equal(read_png(tmp_path / f"{LOG_ID}_0100.png"), expected)


# --- --out and usage errors ---------------------------------------------------------------------


@pytest.mark.parametrize(("src", "kind"), [(SCENARIO, "an AV2 scenario"), (LOG, "an AV2 sensor log")])
def test_png_out_is_refused(tmp_path, src, kind):
    out = tmp_path / "plan.png"
    r = run(src, "--out", out, "--frames", "0:1")
    assert r.returncode == 2
    assert f"--out {out}: {kind} renders one PNG per frame, so --out names a directory" in r.stderr
    assert r.stdout == "" and files_under(tmp_path) == []


@pytest.mark.parametrize(
    ("args", "words"),
    [
        ([SCENARIO], "an AV2 scenario renders one PNG per frame: give --out DIR/"),
        (
            [SCENARIO, "--heading", "30"],
            "--heading is for KITTI labels: an AV2 scenario carries the ego's pose",
        ),
        ([LOG, "--calib", "c.txt"], "--calib is for KITTI labels, not an AV2 sensor log"),
        ([SCENARIO, "--method", "3d"], "--method is for KITTI labels, not an AV2 scenario"),
        ([LOG, "--map", MAP], "--map is for AV2 scenario files; a sensor log reads the map in its map/"),
        (
            [SCENARIO, "--frames", "110:"],
            f"--frames 110: selects no frame: AV2 scenario {SCENARIO} has 110 frames",
        ),
        (
            [LOG, "--frames", "156:200"],
            f"--frames 156:200 selects no frame: AV2 sensor log {LOG} has 156 frames",
        ),
        ([SCENARIO, "--view", "east"], "argument --view: invalid choice: 'east'"),
        ([SCENARIO, "--mode", "soft"], "argument --mode: invalid choice: 'soft'"),
    ],
)
def test_usage_errors_write_nothing(tmp_path, monkeypatch, args, words):
    monkeypatch.chdir(tmp_path)
    out = [] if args == [SCENARIO] else ["--out", tmp_path / "out"]
    r = run(*args, *out)
    assert r.returncode == 2
    assert words in r.stderr
    assert r.stdout == "" and files_under(tmp_path) == []


def test_unreadable_inputs_exit_1(tmp_path):
    bad = tmp_path / "scenario_bad.parquet"
    bad.write_bytes(b"not a parquet file")
    r = run(bad, "--out", tmp_path / "out", "--map", MAP)
    assert r.returncode == 1 and f"{bad}: cannot read an AV2 scenario: " in r.stderr
    assert "Traceback" not in r.stderr
    missing = tmp_path / "scenario_missing.parquet"
    r = run(missing, "--out", tmp_path / "out")
    assert r.returncode == 1 and f"{missing}: no such file" in r.stderr and "map" not in r.stderr
    r = run(SCENARIO, "--out", tmp_path / "out", "--map", tmp_path / "nope.json")
    assert r.returncode == 1 and f"--map {tmp_path / 'nope.json'}: no such file" in r.stderr
    log = tmp_path / "log"
    log.mkdir()
    (log / "annotations.feather").write_bytes(b"nope")
    r = run(log, "--out", tmp_path / "out")
    assert r.returncode == 1 and f"{log}: cannot read an AV2 sensor log: " in r.stderr
    assert r.stdout == ""
    assert files_under(tmp_path) == ["log/annotations.feather", "scenario_bad.parquet"]


# --- animations ---------------------------------------------------------------------------------


def test_scenario_gif_and_pngs(tmp_path):
    pytest.importorskip("imageio")
    out, gif = tmp_path / "out", tmp_path / "scenario.gif"
    r = run(SCENARIO, "--out", out, "--gif", gif, "--frames", "0:110:20")
    assert r.returncode == 0, r.stderr
    assert r.stdout.splitlines()[1:] == [f"wrote {out}", f"wrote {gif}"]
    names = [f"{SCENARIO_ID}_{t:04d}.png" for t in range(0, 110, 20)]
    assert files_under(out) == names
    pngs = [read_png(out / n) for n in names]
    # Pillow merges a frame identical to the one before into it; these differ (the traffic moves).
    assert all(not np.array_equal(a, b) for a, b in zip(pngs, pngs[1:]))
    with Image.open(gif) as im:
        assert im.n_frames == 6
        for k in range(6):
            im.seek(k)
            assert im.info["duration"] == 100  # 10 frames per second by default
            # a binary picture has fewer than 256 colours: the GIF's palette holds it exactly
            np.testing.assert_array_equal(np.asarray(im.convert("RGB")), pngs[k], err_msg=f"frame {k}")


def test_sensor_log_gif_only(tmp_path):
    pytest.importorskip("imageio")
    gif = tmp_path / "log.gif"
    r = run(LOG, "--gif", gif, "--frames", "10:14")
    assert r.returncode == 0, r.stderr
    assert files_under(tmp_path) == ["log.gif"]
    with Image.open(gif) as im:
        assert im.n_frames == 4


def test_scenario_mp4(tmp_path):
    pytest.importorskip("imageio_ffmpeg")
    iio = pytest.importorskip("imageio.v3")
    mp4 = tmp_path / "scenario.mp4"
    r = run(SCENARIO, "--mp4", mp4, "--frames", "0:8", "--fps", "5")
    assert r.returncode == 0, r.stderr
    assert files_under(tmp_path) == ["scenario.mp4"]
    frames = iio.imread(mp4, plugin="FFMPEG", index=None)
    assert frames.shape[0] == 8 and frames.shape[1:] == (512, 512, 3)


# --- the entry point ----------------------------------------------------------------------------


def test_python_m_planview_renders_a_scenario(tmp_path, scenario):
    out = tmp_path / "out"
    r = subprocess.run(
        [sys.executable, "-m", "planview", "render", str(SCENARIO), "--out", str(out), "--frames", "10:12"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0, r.stderr
    assert "2 frames of scenario" in r.stdout
    assert files_under(out) == [f"{SCENARIO_ID}_0010.png", f"{SCENARIO_ID}_0011.png"]
    np.testing.assert_array_equal(
        read_png(out / f"{SCENARIO_ID}_0011.png"), picture(av2.spec(), scenario.sample(11))
    )


def test_render_help_states_the_out_rules():
    out = io.StringIO()
    with contextlib.redirect_stdout(out), pytest.raises(SystemExit) as e:
        cli.main(["render", "--help"])
    assert e.value.code == 0
    text = out.getvalue()
    assert "--out rules:" in text and "created, with its parents" in text
    assert "<ID>_<step:04d>.png" in text and "--gif FILE" in text
