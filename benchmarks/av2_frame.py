"""A whole Argoverse 2 frame: planview's spec against the OpenCV idiom, in one process.

    python benchmarks/av2_frame.py                 # full run, writes benchmarks/av2_results.md
    python benchmarks/av2_frame.py --quick         # smoke run (CI): a few repetitions, nothing written

The frame is step 49 (the last observed step) of the Argoverse 2 motion-forecasting scenario in
tests/data/av2/ read with ``planview.av2.read_scenario``: the agents, the ego, the drivable areas,
the pedestrian crossings, the lane boundaries and 5 s of the ego's history, all in the city frame with
the ego's pose, on ``planview.av2.spec``'s 7 x 512 x 512 grid. Every method writes into a reused
output buffer and starts from the sample dict, as a data loader's ``__getitem__`` would give it:

  zero                out.fill(0) of the 7 x 512 x 512 output
  zero + boxes        pv.render of the boxes and the ego's box (it zeroes the output first)
  spec                spec(sample, out=out): boxes, every map layer and the history, taken to the ego
                      frame in C++ inside the render calls (one call per layer)
  OpenCV              numpy world-to-ego on all vertices stacked, box corners in numpy, then
                      cv2.fillPoly (boxes, drivable areas, crosswalks) and cv2.polylines (lane
                      boundaries, history) with 4 fractional bits
  per-shape calls     the public calls composed per shape from Python (world_points_to_ego and a
                      render call per polygon and polyline): what composing by hand costs
  render_batch        spec.render_batch of 10 consecutive steps into one (10, 7, 512, 512) array,
                      per frame: a log's sequence (frames with layers are drawn one by one, so
                      this is the loop's per-frame cost)

Methods run interleaved, round by round, on one core (the renderer is single-threaded per call);
the table reports medians over rounds and ratios within this run.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from pathlib import Path

import numpy as np
import planview as pv
import planview.av2 as av2

HERE = Path(__file__).resolve().parent
SCENARIO = (
    HERE.parent / "tests" / "data" / "av2" / "motion_forecasting" / "0a1e6f0a-1817-4a98-b02e-db8c9327d151"
)
STEP = 49


def cpu_model() -> str:
    """The CPU's model name (Linux), else the platform's processor string."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def split(layer: dict) -> list[np.ndarray]:
    """A ragged layer's shapes as a list of (M_i, 2) arrays."""
    return np.split(layer["vertices"], layer["offsets"][1:-1])


def opencv_method(spec: pv.PlanView, sample: dict, out: np.ndarray):
    """The OpenCV idiom: everything to the ego frame with numpy at once, then fillPoly / polylines."""
    import cv2

    grid = spec.grid
    (x0, x1), (y0, y1) = grid.x_range, grid.y_range
    h, w = grid.size
    sx, sy = (x1 - x0) / w, (y1 - y0) / h
    shift = 4
    scale = float(1 << shift)
    x, y, psi = sample["ego_pose"]
    c, s = np.cos(psi), np.sin(psi)
    boxes = sample["boxes"]
    ego = np.array([[x, y, psi, 4.5, 1.9]])
    all_boxes = np.concatenate([boxes, ego])
    names = {"drivable_area": 3, "crosswalk": 4, "lane_boundary": 5}
    layers = [sample[k] for k in names]
    history = sample["history"]

    def to_pixels(xy: np.ndarray) -> np.ndarray:
        dx, dy = xy[:, 0] - x, xy[:, 1] - y
        ex, ey = c * dx + s * dy, -s * dx + c * dy  # R(-psi)
        col = (ex - x0) / sx - 0.5
        row = (y1 - ey) / sy - 0.5
        return np.round(np.column_stack([col, row]) * scale).astype(np.int32)

    # Box corners in the world frame, then every vertex of the frame to pixels in one call.
    yaw = all_boxes[:, 2]
    hl, hw = all_boxes[:, 3] / 2, all_boxes[:, 4] / 2
    local = np.stack(
        [np.stack([hw, hl], 1), np.stack([-hw, hl], 1), np.stack([-hw, -hl], 1), np.stack([hw, -hl], 1)], 1
    )
    cy, sy_ = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
    corners = np.stack(
        [
            all_boxes[:, None, 0] + cy * local[..., 0] - sy_ * local[..., 1],
            all_boxes[:, None, 1] + sy_ * local[..., 0] + cy * local[..., 1],
        ],
        -1,
    ).reshape(-1, 2)
    stacked = np.concatenate([corners, *(lay["vertices"] for lay in layers), history[:, :2]])
    px = to_pixels(stacked)
    out.fill(0)
    n = len(all_boxes)
    box_px = px[: 4 * n].reshape(n, 4, 2)
    classes = sample["classes"]
    channel = {"vehicle": 0, "pedestrian": 1, "cyclist": 1}
    for k in range(n - 1):
        cv2.fillPoly(out[channel[classes[k]]], [box_px[k]], 1, lineType=cv2.LINE_8, shift=shift)
    cv2.fillPoly(out[2], [box_px[n - 1]], 1, lineType=cv2.LINE_8, shift=shift)
    start = 4 * n
    for (name, ch), lay in zip(names.items(), layers):
        m = len(lay["vertices"])
        pieces = np.split(px[start : start + m], lay["offsets"][1:-1])
        start += m
        if name == "lane_boundary":
            cv2.polylines(
                out[ch], pieces, False, 1, thickness=max(1, round(0.2 / sx)), lineType=cv2.LINE_8, shift=shift
            )
        else:
            cv2.fillPoly(out[ch], pieces, 1, lineType=cv2.LINE_8, shift=shift)
    cv2.polylines(
        out[6], [px[start:]], False, 1, thickness=max(1, round(0.5 / sx)), lineType=cv2.LINE_8, shift=shift
    )


def per_shape_method(spec: pv.PlanView, sample: dict, out: np.ndarray):
    """The public calls composed shape by shape from Python."""
    grid, c = spec.grid, spec.num_channels
    pose = sample["ego_pose"]
    boxes = pv.world_to_ego(sample["boxes"], pose)
    channel = {"vehicle": 0, "pedestrian": 1, "cyclist": 1}
    ids = [channel[k] for k in sample["classes"]]
    pv.render(np.concatenate([boxes, pv.ego_box()]), [*ids, 2], grid, c, out=out)
    for name, ch in (("drivable_area", 3), ("crosswalk", 4)):
        for poly in split(sample[name]):
            pv.render_polygons([pv.world_points_to_ego(poly, pose)], [ch], grid, c, out=out)
    for line in split(sample["lane_boundary"]):
        pv.render_polylines([pv.world_points_to_ego(line, pose)], [5], grid, c, 0.2, out=out)
    pv.render_history(pv.world_points_to_ego(sample["history"], pose), grid, 6, c, 0.5, False, out=out)


def measure(methods: dict, rounds: int, calls: int) -> dict[str, float]:
    """Median microseconds per call of each method, run interleaved round by round."""
    times: dict[str, list[float]] = {k: [] for k in methods}
    for fn in methods.values():  # warm up
        fn()
    for _ in range(rounds):
        for name, fn in methods.items():
            t0 = time.perf_counter_ns()
            for _ in range(calls):
                fn()
            times[name].append((time.perf_counter_ns() - t0) / calls / 1e3)
    return {k: statistics.median(v) for k, v in times.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a few repetitions, nothing written")
    parser.add_argument("--out", type=Path, default=HERE / "av2_results.md", help="the results file")
    args = parser.parse_args()
    rounds, calls = (3, 3) if args.quick else (25, 40)
    scenario = av2.read_scenario(next(SCENARIO.glob("scenario_*.parquet")))
    sample = scenario.sample(STEP)
    binary = av2.spec(mode="binary", dtype=np.uint8)
    binary_f32 = av2.spec(mode="binary", dtype=np.float32)
    coverage = av2.spec(mode="coverage", dtype=np.float32)
    coverage_u8 = av2.spec(mode="coverage", dtype=np.uint8)
    out_u8 = np.zeros(binary.shape, np.uint8)
    sequence = [scenario.sample(t) for t in range(STEP - 9, STEP + 1)]  # a log's consecutive frames
    batch_u8 = np.zeros((len(sequence), *binary.shape), np.uint8)
    out_f32 = np.zeros(binary.shape, np.float32)
    ego_boxes = np.concatenate([sample["boxes"], [[*sample["ego_pose"], 4.5, 1.9]]])
    channel = {"vehicle": 0, "pedestrian": 1, "cyclist": 1}
    ego_ids = np.array([channel[k] for k in sample["classes"]] + [2], np.int64)
    grid, c = binary.grid, binary.num_channels
    methods = {
        "zero": lambda: out_u8.fill(0),
        "zero + boxes": lambda: pv.render(
            ego_boxes, ego_ids, grid, c, out=out_u8, ego_pose=sample["ego_pose"]
        ),
        "spec, binary uint8": lambda: binary(sample, out=out_u8),
        "spec, binary float32": lambda: binary_f32(sample, out=out_f32),
        "spec, coverage float32": lambda: coverage(sample, out=out_f32),
        "spec, coverage uint8": lambda: coverage_u8(sample, out=out_u8),
        "sample(t)": lambda: scenario.sample(STEP),
        "render_batch of 10 steps, per frame": lambda: binary.render_batch(sequence, out=batch_u8),
    }
    try:
        import cv2  # noqa: F401

        methods["OpenCV idiom, binary uint8"] = lambda: opencv_method(binary, sample, out_u8)
    except ImportError:
        print("opencv-python-headless is not installed: its row is left out")
    methods["per-shape calls, binary uint8"] = lambda: per_shape_method(binary, sample, out_u8)
    result = measure(methods, rounds, calls)
    result["render_batch of 10 steps, per frame"] /= len(sequence)
    map_layers = ("drivable_area", "crosswalk", "lane_boundary")
    map_vertices = sum(len(sample[k]["vertices"]) for k in map_layers)
    counts = (
        f"{len(sample['boxes'])} agents and the ego, "
        + ", ".join(f"{len(sample[k]['offsets']) - 1} {k.replace('_', ' ')}" for k in map_layers)
        + f" ({map_vertices} map vertices), {len(sample['history'])} history poses"
    )
    base = result["spec, binary uint8"]
    lines = [
        "# A whole Argoverse 2 frame",
        "",
        f"Machine: {cpu_model()}, {os.cpu_count()} logical CPUs, planview's {pv.simd_backend()} kernels "
        f"(PLANVIEW_ISA={os.environ.get('PLANVIEW_ISA', 'unset')}), numpy {np.__version__}.",
        f"Command: `python benchmarks/av2_frame.py`. Frame: {counts}; "
        f"output {' x '.join(map(str, binary.shape))}.",
        "Medians over rounds of interleaved calls; ratios within this run.",
        "",
        "| method | us per frame | / spec binary uint8 |",
        "|---|---:|---:|",
    ]
    for name, us in result.items():
        lines.append(f"| {name} | {us:.1f} | {us / base:.2f}x |")
    targets = []
    if "OpenCV idiom, binary uint8" in result:
        targets.append(
            ("OpenCV idiom / spec, binary uint8 (target >= 5)", result["OpenCV idiom, binary uint8"] / base)
        )
    targets.append(("spec, binary uint8 / (zero + boxes) (target <= 2)", base / result["zero + boxes"]))
    targets.append(
        ("spec, coverage float32 / spec, binary uint8 (target <= 3)", result["spec, coverage float32"] / base)
    )
    targets.append(
        (
            "spec, coverage float32 / spec, binary float32",
            result["spec, coverage float32"] / result["spec, binary float32"],
        )
    )
    lines += ["", "| ratio | value |", "|---|---:|"] + [f"| {k} | {v:.2f} |" for k, v in targets]
    text = "\n".join(lines) + "\n"
    print(text)
    if not args.quick:
        args.out.write_text(text)
        print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
