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
    # Size and offset edges (tests/python/test_limits.py, tests/cpp/test_size_limits.cpp).
    (
        "PlanGrid",
        "size (1, 2**31 - 1): the largest channel",
        lambda o: pv.PlanGrid(size=(1, 2**31 - 1), x_range=(0, 2**31 - 1), y_range=(0, 1)).width,
    ),
    ("PlanGrid", "size (1, 2**31): one pixel more", lambda o: pv.PlanGrid(size=(1, 2**31))),
    (
        "PlanGrid",
        "size (2**63 - 1, 2**63 - 1): product beyond int64",
        lambda o: pv.PlanGrid(size=(2**63 - 1, 2**63 - 1)),
    ),
    ("PlanGrid", "size (2**63, 1): beyond int64", lambda o: pv.PlanGrid(size=(2**63, 1))),
    (
        "PlanGrid",
        "pixels 6e-309 m wide on a 404 m tall grid (pixel units overflow; found by fuzzing)",
        lambda o: pv.PlanGrid(
            size=(51, 12), x_range=(0.0, 7.2467007546494243e-308), y_range=(59.984375, 464.21875)
        ),
    ),
    ("render", "num_classes 2**20 + 1", lambda o: pv.render(BOX, [0], G, 2**20 + 1, out=o)),
    ("render", "num_classes 2**64", lambda o: pv.render(BOX, [0], G, 2**64, out=o)),
    (
        "render_batch",
        "B x C x H x W = 2^62 x 2^20 x (2^31 - 1), beyond int64",
        lambda o: pv.render_batch(
            BOX,
            [0],
            [0],
            2**62,
            pv.PlanGrid(size=(1, 2**31 - 1), x_range=(0, 2**31 - 1), y_range=(0, 1)),
            2**20,
        ),
    ),
    ("render_batch", "batch_size 2**63", lambda o: pv.render_batch(BOX, [0], [0], 2**63, G, 1)),
    (
        "render_batch",
        "out of shape (B - 1, C, H, W): too small",
        lambda o: pv.render_batch(BOX, [0], [0], 2, G, 1, out=np.zeros((1, 1, 64, 64), np.uint8)),
    ),
    ("render", "out flat (C * H * W,)", lambda o: pv.render(BOX, [0], G, 1, out=o.reshape(-1))),
    (
        "render",
        "grid 1 x 1 (box over the centre)",
        lambda o: int(pv.render(BOX, [0], pv.PlanGrid(size=(1, 1)), 1).sum()),
    ),
    (
        "render",
        "grid 1 x 512, 1 m wide strip: pixels set",
        lambda o: int(pv.render([[0.0, 32, 0, 64, 1]], [0], pv.PlanGrid(size=(1, 512)), 1).sum()),
    ),
    (
        "render",
        "grid 512 x 1, 1 m high strip: pixels set",
        lambda o: int(pv.render([[0.0, 32, 0, 1, 64]], [0], pv.PlanGrid(size=(512, 1)), 1).sum()),
    ),
    (
        "render",
        "box 1e30 m away (pixel coordinates beyond int64): pixels set",
        lambda o: int(pv.render([[1e30, 1e30, 0.3, 4.5, 1.9]], [0], G, 1).sum()),
    ),
    (
        "render",
        "1 m wide strip 1e300 m long across the 64 x 64 grid: pixels set",
        lambda o: int(pv.render([[0.5, 32, 0, 1e300, 1]], [0], G, 1).sum()),
    ),
    (
        "render",
        "the same strip, mode='coverage': sum of coverages",
        lambda o: float(
            pv.render([[0.5, 32, 0, 1e300, 1]], [0], G, 1, mode="coverage", dtype=np.float64).sum()
        ),
    ),
    (
        "render_front_depth",
        "size (1, 2**31)",
        lambda o: pv.render_front_depth(np.zeros((0, 4)), [], size=(1, 2**31)),
    ),
    (
        "render_front_depth",
        "size (2**62, 2**62): product beyond int64",
        lambda o: pv.render_front_depth(np.zeros((0, 4)), [], size=(2**62, 2**62)),
    ),
]

# Edges of the C++ API, which the Python bindings cannot reach (their buffers could not exist);
# each row is an assertion of tests/cpp/test_size_limits.cpp.
CPP_EDGES = [
    (
        "check_render_args",
        "1 x (2^31 - 1), (2^31 - 1) x 1, 46340 x 46340 grids with 2^20 classes",
        "accepted (C x H x W < 2^51, no overflow)",
    ),
    (
        "check_render_args",
        "1 x 2^31, 2^31 x 1, 46341 x 46341, 2^32 x 2^32, (2^63 - 1) x 2 grids",
        "`std::invalid_argument` naming `size` (checked by division)",
    ),
    (
        "check_render_batch_args",
        "2^29 frames of 1 x (2^31 - 1), one class (2^60 - 2^29 elements)",
        "accepted",
    ),
    (
        "check_render_batch_args",
        "2^29 + 1 frames of 1 x (2^31 - 1); 2^30 frames of 2^20 x 1 x 1024 (2^60)",
        "`std::invalid_argument` naming `batch_size` (above `max_batch_elements` = 2^60 - 1)",
    ),
    (
        "render_batch",
        "(2^31 - 1) frames of 2^20 x 1 x (2^31 - 1), about 2^82 elements, out = nullptr",
        "`std::invalid_argument` naming `batch_size`, nothing allocated or written (before the fix: accepted, frame offsets overflowed int64)",
    ),
    (
        "check_front_depth_args",
        "1 x (2^31 - 1) and (2^31 - 1) x 1 / 1 x 2^31, 46341 x 46341, (2^63 - 1)^2",
        "accepted / `std::invalid_argument` naming `size`",
    ),
    (
        "render_boxes, render_coverage",
        "class 2^20 - 1 of 2^20 on a 2 x 1 grid (top bits of the sort key)",
        "exactly the hand-derived pixels, every SIMD backend",
    ),
    (
        "render_boxes, render_coverage",
        "300 boxes, one per column of a 1 x 300 grid (every slot of the 256- and 128-box chunks)",
        "exactly the hand-derived pixels",
    ),
    (
        "render_boxes, render_coverage, render_box_values",
        "grids 1 x 16, 16 x 1, 1 x 1 (top-left rule at the only row or column)",
        "the hand-derived pixels and coverages",
    ),
    (
        "render_boxes, render_coverage, render_box_values",
        "boxes 1e30 m (float) / 1e300 m (double) away or long, and of the largest finite size",
        "the hand-derived pixels (no conversion overflows)",
    ),
    (
        "PlanGrid::validate",
        "12 columns over 7.2e-308 m, 51 rows over 404 m (found by the campaign below); 4 x 4 over 1e-305 m x 1000 m / over 0.01 m x 1000 m",
        "`std::invalid_argument` naming `size` (pixels more than 1e6 times longer than wide; before: accepted, and coverage lost covered pixels) / accepted, exact coverage",
    ),
    (
        "perplexity (vector overload)",
        "k = 2^62 + 1 with 4 targets and 4 logits (4 k wraps to 4)",
        "`std::invalid_argument` naming `logits` (before the fix: accepted, read far outside the logits)",
    ),
]


# A longer fuzz campaign than CI's (CI fuzzes each target for 60 s: tools/fuzz.sh).
FUZZ_CAMPAIGN = """## Fuzz campaign

CI fuzzes each target for 60 s (`FUZZ_SECONDS`, `tools/fuzz.sh`). Once, on 2026-12-13, each target ran
for about 10 minutes instead (libFuzzer with ASan and UBSan, clang 14, `-O1`, one target at a time at
`nice -n 15` on a shared 2-core machine, from the committed corpus):

| target | time | executions | result |
|---|---|---|---|
| `fuzz_render` | 60 s + 540 s | 26,800 + 830,218 | one failure: on a grid of 12 columns over 7.2e-308 m (pixels 6e-309 m wide) and 51 rows over 404 m, `render_coverage` gave 0 to pixels whose centre a box contains, because the grid is ~7e310 pixel widths tall and the pixel units overflowed. Fixed in `PlanGrid::validate` (the same bug was found in parallel on main, whose fix, refusing pixels more than 1e6 times longer than wide, is the one kept); the input is `fuzz/regressions/render/subnormal-pixel-width-coverage`, tested in `tests/cpp/test_size_limits.cpp` and `tests/python/test_limits.py`. The 540 s after the fix found nothing. |
| `fuzz_front_depth` | 600 s | 5,170,078 | no failure |
| `fuzz_layers` | 600 s | 1,947,791 | no failure |
| `fuzz_metrics_geometry` (added after the campaign: `depth_errors`, `orientation_score`, `dimension_score`, `perplexity`, `wrap_angle`, `compose_yaw`, `angle_difference`, `Camera`, `Box::corners`) | 30 s + 45 s | 4,352 + 352,263 | no failure of the library (the first run stopped at the harness's own uncaught `Camera` exception for a NaN principal point, which the harness now expects) |
| `fuzz_batch_grad` (added after the campaign: `render_batch`, `render_coverage_batch`, `PlanGrid` headings, `render_soft`, `render_grad`) | 60 s + 60 s | 29,270 + 442,165 | one failure: a softness of 3e-319 m (denormal) made 1 / softness infinite and every gradient NaN. Fixed: softness must be 0 or at least 1e-9 m (`min_softness`), checked by `render_soft`, `render_grad` and `planview.torch.render`; the input is `fuzz/regressions/batch_grad/denormal-softness`, tested in `tests/python/test_diff_render.py`. The 60 s after the fix found nothing. |

New corpus entries, minimized with `-merge=1` against the committed corpus and kept because they are
small: 117 inputs (62 KB, 21 new coverage edges) for `render`, 34 (4.6 KB, 5 edges) for `layers`,
none for `front_depth` (no new features).
"""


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
    cpp_rows = ["| C++ API | input | outcome |", "|---|---|---|"]
    cpp_rows += [f"| `{api}` | {what} | {outcome} |" for api, what, outcome in CPP_EDGES]
    text = (
        "# Robustness: bad inputs and what planview does with them\n\n"
        "Generated by `python docs/make_robustness_table.py` against the installed package; every row was\n"
        "run. Errors are `ValueError` (bad values, shapes, ranges) or `TypeError` (bad types), their message\n"
        "starts with the argument's name, and they are raised before anything is written: the `out` buffer\n"
        "(filled with 7 before each call) is untouched. In C++ the same checks throw\n"
        "`std::invalid_argument` (`check_render_args`, `PlanGrid::validate`, `check_values`, ...) before any\n"
        "write. Beyond this table, `fuzz/` runs libFuzzer with ASan and UBSan on the rasterizers, the\n"
        "batch renderers, grid headings, the differentiable render and its gradient, the metrics and the\n"
        "monocular geometry, the\n"
        "front-view depth map and the map layers (NaN, infinities, denormals, 1e300, -0.0, empty and inverted\n"
        "grids, repeated and collinear vertices, u1 < u0) in every CI run, and the C++ and Python test suites\n"
        "also run under ASan and UBSan (`tools/sanitizers.sh`).\n\n"
        "Accepted on purpose: boxes larger than the grid, yaws of any size, denormal sizes (they cover no\n"
        "pixel centre), empty 2D boxes (u1 < u0 draws nothing), polygons with fewer than three vertices\n"
        "(no area, nothing drawn).\n\n" + "\n".join(rows) + "\n\n"
        "## Size and offset edges in C++\n\n"
        "No size or offset can overflow by construction: at most 2^31 - 1 pixels per channel and 2^20\n"
        "channels (C x H x W < 2^51), `render_batch` at most `max_batch_elements` = 2^60 - 1 elements, every\n"
        "product checked by division before it is formed, and the sort keys' bit fields (class << 40 | row\n"
        "<< 9 | slot) fixed by `static_assert`s. These edges, tested by `tests/cpp/test_size_limits.cpp`\n"
        "without allocating the outputs, are out of the bindings' reach:\n\n"
        + "\n".join(cpp_rows)
        + "\n\n"
        + FUZZ_CAMPAIGN
    )
    Path(__file__).with_name("robustness.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
