"""The installed package: version, docstrings, stubs, the command line, and the GIL."""

from __future__ import annotations

import ast
import importlib.metadata
import inspect
import re
import shutil
import subprocess
import sys
import sysconfig
import threading
import time
from pathlib import Path

import numpy as np
import planview as pv
import pytest
from _helpers import REPO, main_thread_progress
from planview import _core

HEADER = REPO / "include" / "planview" / "version.hpp"


def header_version() -> str:
    text = HEADER.read_text()
    string = re.search(r'#define\s+PLANVIEW_VERSION_STRING\s+"([^"]+)"', text).group(1)
    parts = [
        int(re.search(rf"#define\s+PLANVIEW_VERSION_{k}\s+(\d+)", text).group(1))
        for k in ("MAJOR", "MINOR", "PATCH")
    ]
    assert string == ".".join(map(str, parts)), "version.hpp disagrees with itself"
    return string


# --- version -------------------------------------------------------------------------------------


def test_version_matches_header_and_metadata():
    v = header_version()
    assert pv.__version__ == v
    assert _core.__version__ == v
    assert importlib.metadata.version("planview") == v


def test_version_matches_installed_cmake_package():
    text = (Path(pv.cmake_dir()) / "planview-config-version.cmake").read_text()
    assert re.search(r'set\(PACKAGE_VERSION "([^"]+)"\)', text).group(1) == header_version()


def test_cli_version():
    r = subprocess.run(
        [sys.executable, "-m", "planview", "--version"], capture_output=True, text=True, timeout=60
    )
    assert r.returncode == 0 and r.stdout.strip() == f"planview {header_version()}"


# --- docstrings and stubs ----------------------------------------------------------------------------

SIGNATURE = re.compile(r"^\s*(\d+\.\s*)?[\w.]+\(.*\)(\s*->\s*.+)?\s*$")


def user_doc(obj) -> str:
    """The docstring without pybind11's generated signature lines."""
    doc = inspect.getdoc(obj) or ""
    lines = [
        ln for ln in doc.splitlines() if not SIGNATURE.match(ln) and ln.strip() != "Overloaded function."
    ]
    return "\n".join(lines).strip()


def public_members(cls):
    for name, raw in vars(cls).items():
        if name.startswith("_") and name != "__init__":
            continue
        yield name, raw


def test_every_public_name_has_a_docstring():
    assert len(user_doc(pv)) > 20 and len(_core.__doc__ or "") > 20
    missing = []
    for name in pv.__all__:
        obj = getattr(pv, name)
        if not (callable(obj) or inspect.isclass(obj)):
            continue  # __version__, max_pixels_per_channel: values
        if len(user_doc(obj)) < 10:
            missing.append(name)
        if inspect.isclass(obj):
            for attr, raw in public_members(obj):
                target = raw.fget if isinstance(raw, property) else getattr(obj, attr)
                doc = user_doc(raw) if isinstance(raw, property) else user_doc(target)
                if len(doc) < 5:
                    missing.append(f"{name}.{attr}")
    assert not missing, f"no docstring: {missing}"


def test_public_names_and_constants():
    assert sorted(pv.__all__) == sorted(set(pv.__all__))
    for name in pv.__all__:
        assert hasattr(pv, name)
    assert isinstance(pv.__version__, str)
    assert pv.max_pixels_per_channel == 2**31 - 1


def test_package_ships_py_typed_and_complete_stubs():
    pkg = Path(pv.__file__).parent
    assert (pkg / "py.typed").is_file()
    stub = pkg / "_core.pyi"
    assert stub.is_file(), "the package must ship .pyi stubs for planview._core"
    tree = ast.parse(stub.read_text())
    top, members = set(), {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            top.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            top.add(node.target.id)
        elif isinstance(node, ast.Assign):
            top.update(t.id for t in node.targets if isinstance(t, ast.Name))
        if isinstance(node, ast.ClassDef):
            members[node.name] = {
                n.name if isinstance(n, ast.FunctionDef) else n.target.id
                for n in node.body
                if isinstance(n, ast.FunctionDef)
                or (isinstance(n, ast.AnnAssign) and isinstance(n.target, ast.Name))
            }
    core_names = [n for n in pv.__all__ if getattr(pv, n) is getattr(_core, n, None) or n == "__version__"]
    assert set(core_names) <= top, f"not in the stub: {set(core_names) - top}"
    for cls in (pv.Camera, pv.PlanGrid):
        declared = members[cls.__name__]
        public = {a for a, _ in public_members(cls)}
        assert public <= declared, f"{cls.__name__}: not in the stub: {public - declared}"


# --- command line ----------------------------------------------------------------------------------


def test_python_m_planview_cmakedir():
    r = subprocess.run(
        [sys.executable, "-m", "planview", "--cmakedir"], capture_output=True, text=True, timeout=60
    )
    assert r.returncode == 0, r.stderr
    path = Path(r.stdout.strip())
    assert r.stdout.count("\n") == 1
    assert path.is_dir() and (path / "planview-config.cmake").is_file()
    assert (path / "planview-config-version.cmake").is_file()
    assert path == Path(pv.cmake_dir())


def test_python_m_planview_includedir():
    r = subprocess.run(
        [sys.executable, "-m", "planview", "--includedir"], capture_output=True, text=True, timeout=60
    )
    assert r.returncode == 0, r.stderr
    path = Path(r.stdout.strip())
    assert (path / "planview" / "planview.hpp").is_file()
    text = (path / "planview" / "version.hpp").read_text()
    assert f'"{header_version()}"' in text


def planview_script() -> str:
    found = shutil.which("planview")
    if found is None:
        candidate = Path(sysconfig.get_path("scripts")) / "planview"
        assert candidate.is_file(), "the `planview` console script is not installed"
        found = str(candidate)
    return found


def test_planview_demo_writes_a_png(tmp_path):
    from PIL import Image
    from planview.cli import DEMO_COLOURS

    out = tmp_path / "tmp.png"
    r = subprocess.run(
        [planview_script(), "demo", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=tmp_path,
    )
    assert r.returncode == 0, r.stderr
    print(r.stdout)
    with Image.open(out) as im:
        assert im.format == "PNG"
        im.verify()
    with Image.open(out) as im:
        assert im.mode == "RGB" and im.size == (512, 512)
        rgb = np.asarray(im)
    m = re.search(r"rendered (\d+) boxes \(([^)]*)\)", r.stdout)
    assert m, r.stdout
    per_class = [int(k) for k in re.findall(r"(\d+) \w+", m.group(2))]
    assert sum(per_class) == int(m.group(1)) and len(per_class) == 3
    counts = [int(c) for c in re.findall(r"channel \d+ \w+\s+(\d+) pixels set", r.stdout)]
    assert len(counts) == 3 and all(c > 0 for c in counts)
    # The ego's box (0, 2.25, yaw 0, length 4.5, width 1.9) on the 0.125 m grid, by hand: X in [-0.95, 0.95]
    # holds the centres +-0.0625 ... +-0.9375 (16 columns), Y in [0, 4.5] the centres 0.0625 ... 4.4375
    # (36 rows): 576 pixels.
    assert counts[2] == 576
    # The picture shows what was counted: the last channel is painted on top, so its colour appears on
    # exactly its pixels; earlier channels on at most theirs.
    painted = [int(np.all(rgb == DEMO_COLOURS[c], axis=-1).sum()) for c in range(3)]
    assert painted[2] == counts[2]
    assert all(0 < p <= c for p, c in zip(painted, counts))
    assert f"wrote {out}" in r.stdout


def test_planview_demo_unwritable_path_fails_cleanly(tmp_path):
    bad = tmp_path / "no" / "such" / "dir" / "x.png"
    r = subprocess.run(
        [planview_script(), "demo", "--out", str(bad)], capture_output=True, text=True, timeout=120
    )
    assert r.returncode != 0
    assert "Traceback" not in r.stderr and str(bad) in r.stderr
    assert not bad.exists()


# --- the GIL -------------------------------------------------------------------------------------------


def _full_boxes(n):
    return np.tile([[0.0, 32.0, 0.3, 200.0, 200.0]], (n, 1))  # each covers the whole default-extent grid


@pytest.mark.parametrize("fn", ["render", "render_batch"])
def test_gil_is_released_while_rendering(fn):
    """A render that takes >= 0.15 s runs in a thread while the main thread records timestamps of Python
    loop iterations. If the call held the GIL, the main thread could not run any Python during it (only
    just before it starts and after it returns); so iterations in the middle half of the call's time
    window prove the GIL was released. Timing-robust: no threshold depends on the machine's speed."""
    if not hasattr(pv, fn):
        pytest.skip(f"no {fn}")
    grid = pv.PlanGrid(size=(2048, 2048))
    out = np.empty((1, 1, 2048, 2048), np.uint8)

    def call(boxes):
        n = len(boxes)
        if fn == "render":
            pv.render(boxes, np.zeros(n, int), grid, 1, out=out[0])
        else:
            pv.render_batch(boxes, np.zeros(n, int), np.zeros(n, int), 1, grid, 1, out=out, threads=1)

    n = 8
    while True:  # calibrate: enough full-grid boxes for the call to take >= 0.15 s
        t = time.perf_counter()
        call(_full_boxes(n))
        if time.perf_counter() - t >= 0.15 or n >= 1 << 14:
            break
        n *= 2
    boxes = _full_boxes(n)
    _, elapsed, during = main_thread_progress(lambda: call(boxes))
    assert np.all(out == 1)
    assert elapsed >= 0.1 or n >= 1 << 14
    print(f"{fn} of {n} boxes took {elapsed:.3f} s; main-thread iterations in its middle half: {during}")
    assert during >= 5


def test_concurrent_renders_are_independent():
    rng = np.random.default_rng(800)
    grid = pv.PlanGrid(size=(256, 256))
    scenes = []
    for _ in range(4):
        n = 200
        b = np.column_stack(
            [
                rng.uniform(-32, 32, n),
                rng.uniform(0, 64, n),
                rng.uniform(0, 6.3, n),
                rng.uniform(0.5, 8, n),
                rng.uniform(0.5, 3, n),
            ]
        )
        scenes.append((b, rng.integers(0, 5, n)))
    serial = [pv.render(b, c, grid, 5) for b, c in scenes]
    results = [[None] * 10 for _ in scenes]

    def work(i):
        for k in range(10):
            results[i][k] = pv.render(scenes[i][0], scenes[i][1], grid, 5)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(scenes))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for i, ref in enumerate(serial):
        for img in results[i]:
            assert np.array_equal(img, ref)


@pytest.mark.parametrize("order", ["C", "F", "strided", "float32", "int", "list", "swapped", "longlong"])
def test_box_and_class_inputs_are_converted(order):
    rng = np.random.default_rng(900)
    boxes = np.column_stack(
        [
            rng.integers(-30, 30, 20),
            rng.integers(2, 60, 20),
            np.zeros(20),
            rng.integers(1, 6, 20),
            rng.integers(1, 4, 20),
        ]
    ).astype(np.float64)
    classes = rng.integers(0, 3, 20)
    grid = pv.PlanGrid(size=(128, 128))
    ref = pv.render(boxes, classes, grid, 3)
    if order == "F":
        b, c = np.asfortranarray(boxes), classes.astype(np.int8)
    elif order == "strided":
        big = np.zeros((40, 10))
        big[::2, ::2] = boxes
        b, c = big[::2, ::2], np.repeat(classes, 2)[::2]
    elif order == "float32":
        b, c = boxes.astype(np.float32), classes.astype(np.uint16)  # integers and halves: exact in float32
    elif order == "int":
        b, c = boxes.astype(np.int64), classes.astype(np.uint64)
    elif order == "list":
        b, c = boxes.tolist(), classes.tolist()
    elif order == "swapped":  # non-native byte order: same values, converted (not read as native)
        swapped = ">" if np.little_endian else "<"
        b, c = boxes.astype(swapped + "f8"), classes.astype(swapped + "i8")
    elif order == "longlong":  # int64 under another dtype number ('q' beside 'l')
        b, c = boxes, classes.astype(np.longlong)
    else:
        b, c = boxes, classes.astype(np.int32)
    assert np.array_equal(pv.render(b, c, grid, 3), ref)
    assert ref.sum() > 0
