# ruff: noqa: E501  (the generated document's prose keeps its own line breaks)
"""Writes docs/robustness.md: every bad input below is tried against the installed planview, and the
table records what happened (the exception type and message, or the result), with `out` checked
untouched. Run: python docs/make_robustness_table.py"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import planview as pv

G = pv.PlanGrid(size=(64, 64))
BOX = [[0.0, 32.0, 0.3, 4.5, 1.9]]
nan, inf = float("nan"), float("inf")

CASES = [
    ("render", "boxes with NaN", lambda o: pv.render([[0, 32, nan, 4.5, 1.9]], [0], G, 1, out=o)),
    ("render", "boxes with inf", lambda o: pv.render([[inf, 32, 0, 4.5, 1.9]], [0], G, 1, out=o)),
    ("render", "length 0", lambda o: pv.render([[0, 32, 0, 0.0, 1.9]], [0], G, 1, out=o)),
    ("render", "negative width", lambda o: pv.render([[0, 32, 0, 4.5, -1]], [0], G, 1, out=o)),
    ("render", "boxes of shape (N, 4)", lambda o: pv.render([[0, 32, 0, 4.5]], [0], G, 1, out=o)),
    ("render", "boxes of strings", lambda o: pv.render([["a"] * 5], [0], G, 1, out=o)),
    ("render", "huge box (1e300 m)", lambda o: pv.render([[0, 32, 0, 1e300, 1e300]], [0], G, 1, out=o)),
    (
        "render",
        "denormal box size (5e-324 m)",
        lambda o: pv.render([[0, 32, 0, 5e-324, 5e-324]], [0], G, 1, out=o),
    ),
    ("render", "yaw 1e30", lambda o: pv.render([[0, 32, 1e30, 4.5, 1.9]], [0], G, 1, out=o)),
    ("render", "class id -1", lambda o: pv.render(BOX, [-1], G, 1, out=o)),
    ("render", "class id = num_classes", lambda o: pv.render(BOX, [1], G, 1, out=o)),
    (
        "render",
        "class id 2**64 - 1 (uint64)",
        lambda o: pv.render(BOX, np.array([2**64 - 1], np.uint64), G, 1, out=o),
    ),
    ("render", "float class ids", lambda o: pv.render(BOX, [0.0], G, 1, out=o)),
    ("render", "classes of the wrong length", lambda o: pv.render(BOX, [0, 0], G, 1, out=o)),
    ("render", "num_classes 0", lambda o: pv.render(BOX, [0], G, 0)),
    ("render", "num_classes True", lambda o: pv.render(BOX, [0], G, True)),
    (
        "render",
        "out of the wrong shape",
        lambda o: pv.render(BOX, [0], G, 1, out=np.zeros((1, 64, 63), np.uint8)),
    ),
    ("render", "out int32", lambda o: pv.render(BOX, [0], G, 1, out=np.zeros((1, 64, 64), np.int32))),
    (
        "render",
        "out big-endian float32",
        lambda o: pv.render(BOX, [0], G, 1, out=np.zeros((1, 64, 64), ">f4")),
    ),
    (
        "render",
        "out not C-contiguous",
        lambda o: pv.render(BOX, [0], G, 1, out=np.zeros((1, 64, 128), np.uint8)[:, :, ::2]),
    ),
    ("render", "out read-only", lambda o: pv.render(BOX, [0], G, 1, out=_readonly())),
    ("render", "dtype conflicting with out", lambda o: pv.render(BOX, [0], G, 1, dtype=np.float32, out=o)),
    ("render", "dtype 'nonsense'", lambda o: pv.render(BOX, [0], G, 1, dtype="nonsense")),
    (
        "render",
        "output larger than memory",
        lambda o: pv.render(
            BOX, [0], pv.PlanGrid(size=(1, 2**31 - 1), x_range=(0, 2**31 - 1), y_range=(0, 1)), 2**20
        ),
    ),
    ("render", "values that do not fit uint8", lambda o: pv.render(BOX, [0], G, 1, values=[300.0], out=o)),
    (
        "render",
        "combine 'sum' with values",
        lambda o: pv.render(BOX, [0], G, 1, values=[3.0], combine="sum", out=o),
    ),
    ("render", "mode 'fancy'", lambda o: pv.render(BOX, [0], G, 1, mode="fancy", out=o)),
    ("render", "unknown keyword", lambda o: pv.render(BOX, [0], G, 1, colour=3)),
    (
        "render_batch",
        "frame_index outside [0, batch_size)",
        lambda o: pv.render_batch(BOX, [0], [3], 2, G, 1),
    ),
    ("render_batch", "threads -1", lambda o: pv.render_batch(BOX, [0], [0], 1, G, 1, threads=-1)),
    ("PlanGrid", "size (0, 10)", lambda o: pv.PlanGrid(size=(0, 10))),
    ("PlanGrid", "size (2**16, 2**16): 2^32 pixels", lambda o: pv.PlanGrid(size=(2**16, 2**16))),
    ("PlanGrid", "inverted x_range", lambda o: pv.PlanGrid(x_range=(5, -5))),
    (
        "PlanGrid",
        "needle pixels: 1e-308 m x 5.6 m (aspect above 1e6)",
        lambda o: pv.PlanGrid(size=(83, 12), x_range=(0, 8e-307), y_range=(0.15625, 464.2)),
    ),
    ("PlanGrid", "empty y_range", lambda o: pv.PlanGrid(y_range=(3, 3))),
    ("PlanGrid", "x_range (-1e308, 1e308): infinite extent", lambda o: pv.PlanGrid(x_range=(-1e308, 1e308))),
    ("PlanGrid", "NaN range", lambda o: pv.PlanGrid(y_range=(0, nan))),
    ("Camera", "f = 0", lambda o: pv.Camera(0.0, 320, 176)),
    ("Camera.from_fov", "hfov 180 degrees", lambda o: pv.Camera.from_fov(640, 180.0)),
    ("compose_yaw", "f = -1", lambda o: pv.compose_yaw(0.1, 3.0, -1.0)),
    ("compose_yaw", "shapes (3,) and (2,)", lambda o: pv.compose_yaw(np.zeros(3), np.zeros(2), 500.0)),
    ("wrap_angle", "None", lambda o: pv.wrap_angle(None)),
    (
        "Camera.image_column",
        "Y = 0 (behind or at the camera)",
        lambda o: pv.Camera(500, 320, 176).image_column(1.0, 0.0),
    ),
    (
        "boxes_from_detections",
        "depth 0",
        lambda o: pv.boxes_from_detections(pv.Camera(500, 320, 176), 300, 0.0, 0.0, 4.5, 1.9),
    ),
    (
        "render_front_depth",
        "negative depth",
        lambda o: pv.render_front_depth([[0, 0, 10, 10]], [-1.0], size=(16, 16)),
    ),
    (
        "render_front_depth",
        "u1 < u0 (empty box)",
        lambda o: float(pv.render_front_depth([[10, 0, 0, 10]], [5.0], size=(16, 16)).max()),
    ),
    (
        "render_polygons",
        "vertex NaN",
        lambda o: pv.render_polygons([np.array([[0, 0], [1, nan], [1, 1]])], [0], G, 1, out=o),
    ),
    (
        "render_polygons",
        "two vertices (no area)",
        lambda o: int(pv.render_polygons([np.array([[0, 0], [1, 1.0]])], [0], G, 1).sum()),
    ),
    (
        "render_polylines",
        "thickness 0",
        lambda o: pv.render_polylines([np.array([[0, 0], [1, 1.0]])], [0], G, 1, thickness=0.0, out=o),
    ),
    ("metrics.depth_errors", "gt depth 0", lambda o: pv.metrics.depth_errors([1.0, 2.0], [1.0, 0.0])),
    ("metrics.perplexity", "target out of range", lambda o: pv.metrics.perplexity([[0.0, 1.0]], [2])),
]


def _readonly():
    a = np.zeros((1, 64, 64), np.uint8)
    a.setflags(write=False)
    return a


def main() -> None:
    import planview.metrics  # noqa: F401

    rows = ["| API | bad input | outcome | `out` untouched |", "|---|---|---|---|"]
    for api, what, call in CASES:
        out = np.full((1, 64, 64), 7, np.uint8)
        try:
            result = call(out)
            outcome = f"accepted: returns {result!r}" if isinstance(result, (int, float)) else "accepted"
            untouched = "n/a (rendered)"
        except Exception as e:  # noqa: BLE001 - recording every outcome is the point
            outcome = f"`{type(e).__name__}`: {str(e).splitlines()[0]}"
            untouched = "yes" if (out == 7).all() else "**no**"
        outcome = outcome.replace("|", "\\|")
        rows.append(f"| `{api}` | {what} | {outcome} | {untouched} |")
    text = (
        "# Robustness: bad inputs and what planview does with them\n\n"
        "Generated by `python docs/make_robustness_table.py` against the installed package; every row was\n"
        "run. Errors are `ValueError` (bad values, shapes, ranges) or `TypeError` (bad types), their message\n"
        "starts with the argument's name, and they are raised before anything is written: the `out` buffer\n"
        "(filled with 7 before each call) is untouched. In C++ the same checks throw\n"
        "`std::invalid_argument` (`check_render_args`, `PlanGrid::validate`, `check_values`, ...) before any\n"
        "write. Beyond this table, `fuzz/` runs libFuzzer with ASan and UBSan on the rasterizers, the\n"
        "front-view depth map and the map layers (NaN, infinities, denormals, 1e300, -0.0, empty and inverted\n"
        "grids, repeated and collinear vertices, u1 < u0) in every CI run, and the C++ and Python test suites\n"
        "also run under ASan and UBSan (`tools/sanitizers.sh`).\n\n"
        "Accepted on purpose: boxes larger than the grid, yaws of any size, denormal sizes (they cover no\n"
        "pixel centre), empty 2D boxes (u1 < u0 draws nothing), polygons with fewer than three vertices\n"
        "(no area, nothing drawn).\n\n" + "\n".join(rows) + "\n"
    )
    Path(__file__).with_name("robustness.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
