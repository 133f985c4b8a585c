"""examples/mpv_policy: the expert on hand-made scenes, the MPV built by the DataLoader against direct
rendering, the monocular estimates and their metrics, and the ablation in the smoke setting, single
process and under torchrun with 2 gloo processes."""

from __future__ import annotations

import math
import pathlib
import re
import subprocess
import sys

import numpy as np
import planview as pv
import pytest

torch = pytest.importorskip("torch")

ROOT = pathlib.Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from planview import metrics  # noqa: E402

from examples.mpv_policy import camera_view, data, estimates, scenes, train  # noqa: E402

CAR = (4.5, 1.9)


def _act(name: str) -> int:
    return scenes.ACTIONS.index(name)


def _expert(route, lane_x, ego, objects=()):
    """The expert's action name; objects are (x, y, yaw, length, width, class) in the canonical frame."""
    objects = np.array(objects, float).reshape(-1, 6)
    return scenes.ACTIONS[
        scenes.expert_action(scenes.route_path(route, lane_x), ego, objects[:, :5], objects[:, 5].astype(int))
    ]


def test_expert_on_hand_made_scenes():
    """Hand-derived expected actions (ego 4.5 m long, route in the outer lane x = 5.25 unless said)."""
    ego = (5.25, -40.0, 0.0)
    assert _expert("straight", 5.25, ego) == "straight-fast"  # nothing ahead, far from the turn
    # A stopped car whose rear is 3 m ahead of the ego's nose: y = -40 + 2.25 + 3 + 2.25.
    assert _expert("straight", 5.25, ego, [(5.25, -32.5, 0.0, *CAR, 0)]) == "straight-stop"
    # 12 m of gap: between STOP_GAP (6) and SLOW_GAP (18).
    assert _expert("straight", 5.25, ego, [(5.25, -23.5, 0.0, *CAR, 0)]) == "straight-slow"
    # 25 m of gap, and a car 3 m ahead in the other lane (3.5 m to the side): not in the way.
    assert _expert("straight", 5.25, ego, [(5.25, -10.5, 0.0, *CAR, 0)]) == "straight-fast"
    assert _expert("straight", 5.25, ego, [(1.75, -35.0, 0.0, *CAR, 0)]) == "straight-fast"
    # A pedestrian crossing 8 m ahead (gap 8 - 2.25 - 0.3 < 10 m) stops the ego, 15 m ahead slows it.
    assert _expert("straight", 5.25, ego, [(5.0, -32.0, -math.pi / 2, 0.6, 0.6, 1)]) == "straight-stop"
    assert _expert("straight", 5.25, ego, [(5.0, -25.0, -math.pi / 2, 0.6, 0.6, 1)]) == "straight-slow"
    # Pure pursuit: 1 m right of the lane, the point 7 m ahead is atan(1/7) = 0.14 rad > 0.06 to the left.
    assert _expert("straight", 5.25, (6.25, -40.0, 0.0)) == "left-fast"
    assert _expert("straight", 5.25, (4.25, -40.0, 0.0)) == "right-fast"
    # Turned 0.1 rad to the left on the lane centre: steer back right.
    assert _expert("straight", 5.25, (5.25, -40.0, 0.1)) == "right-fast"
    # At the start of the left turn's 9 m arc (from y = -7.25), the point 7 m ahead is 0.31 rad left,
    # and the curve is within 8 m: left, slow. The right turn's 7 m arc starts at y = -12.25.
    assert _expert("left", 1.75, (1.75, -8.0, 0.0)) == "left-slow"
    assert _expert("right", 5.25, (5.25, -13.0, 0.0)) == "right-slow"


def test_route_paths_join_the_right_lanes():
    """The left turn ends westbound (heading pi/2) in the lane y = 1.75, the right turn eastbound
    (heading -pi/2) in y = -5.25; headings follow the path's direction of travel."""
    for route, y_end, heading in (("left", 1.75, math.pi / 2), ("right", -5.25, -math.pi / 2)):
        path = scenes.route_path(route, 0.0)
        assert np.isclose(path[-1, 1], y_end) and np.isclose(path[-1, 2], heading)
        step = np.diff(path[:, :2], axis=0)
        direction = np.stack([-np.sin(path[:-1, 2]), np.cos(path[:-1, 2])], 1)
        assert (np.einsum("ij,ij->i", step, direction) > 0.2).all()  # moving forward, 0.25 m steps
        assert np.hypot(*step.T).max() < 0.26


def test_episodes_are_deterministic():
    a, b = scenes.generate_episodes(5, 3, 4), scenes.generate_episodes(5, 3, 4)
    assert [f.action for f in a] == [f.action for f in b]
    assert all(np.array_equal(x.boxes, y.boxes) for x, y in zip(a, b))
    assert not all(np.array_equal(x.boxes, y.boxes) for x, y in zip(a, scenes.generate_episodes(6, 3, 4)))


def _samples(view: str, n: int = 24):
    frames = scenes.generate_episodes(1, n // 4, 4)
    cam = camera_view.front_camera(64, 36)
    rng = np.random.default_rng(0)
    est = [estimates.estimate(f.boxes, f.heights, f.classes, cam, 64, estimates.NOISY, rng) for f in frames]
    front = np.stack(
        [camera_view.render_front(f.boxes, f.heights, f.classes, f.ego_canonical, 64, 36) for f in frames]
    )
    return frames, est, data.DrivingFrames(frames, est, front), data.mpv_spec(view, 32, 24.0)


@pytest.mark.parametrize("view", ["travel", "north"])
def test_mpv_batches_equal_direct_rendering(view):
    """The loader's (B, C, H, W) MPV (2 workers, planview.torch.loader) equals pv.render of each
    frame's estimated boxes plus the ego's 4.5 x 1.9 m box in channel 2, turned by hand for north-up:
    (x, y) -> R(psi)(x, y), yaw + psi."""
    frames, est, dataset, spec = _samples(view)
    loader = data.make_loader(dataset, spec, batch_size=8, num_workers=2)
    plans = torch.cat([b["plan_view"] for b in loader]).numpy()
    assert loader.batches_rendered == 3
    assert plans.shape == (len(frames), 3, 32, 32) and plans.dtype == np.float32
    drawn = 0
    for i, (f, e) in enumerate(zip(frames, est)):
        boxes = np.vstack([e.boxes, [[0.0, 0.0, 0.0, 4.5, 1.9]]])
        classes = np.append(e.classes, 2)
        if view == "north":
            c, s = math.cos(f.ego_heading), math.sin(f.ego_heading)
            x, y = boxes[:, 0].copy(), boxes[:, 1].copy()
            boxes[:, 0], boxes[:, 1] = c * x - s * y, s * x + c * y
            boxes[:, 2] = np.mod(boxes[:, 2] + f.ego_heading, 2 * math.pi)
        expected = pv.render(boxes, classes, spec.grid, 3, mode="coverage")
        np.testing.assert_allclose(plans[i], expected, atol=1e-5)
        drawn += len(e.boxes)
    assert drawn > 10 and plans[:, :2].sum() > 0  # the scenes are not empty


def test_zero_noise_estimates_are_the_visible_ground_truth():
    """Without noise the paper's path (u, depth -> plan_position; local yaw, u -> compose_yaw) gives
    back exactly the boxes whose centre projects into the image (f X / Y + cx in [0, W)) at 1-60 m."""
    frames = scenes.generate_episodes(2, 10, 4)
    cam = camera_view.front_camera(96, 54)
    f_px = 48 / math.tan(math.radians(30))
    rng = np.random.default_rng(0)
    total = 0
    for fr in frames:
        e = estimates.estimate(fr.boxes, fr.heights, fr.classes, cam, 96, estimates.EXACT, rng)
        X, Y = fr.boxes[:, 0], fr.boxes[:, 1]
        with np.errstate(divide="ignore", invalid="ignore"):
            u = f_px * X / Y + 48
        visible = np.flatnonzero((Y >= 1) & (Y <= 60) & (u >= 0) & (u < 96))
        assert list(e.detected) == list(visible)
        np.testing.assert_allclose(e.boxes[:, :2], fr.boxes[visible, :2], atol=1e-9)
        dyaw = np.angle(np.exp(1j * (e.boxes[:, 2] - fr.boxes[visible, 2])))
        assert np.abs(dyaw).max(initial=0) < 1e-9
        np.testing.assert_allclose(e.boxes[:, 3:], fr.boxes[visible, 3:])
        total += len(visible)
    assert total > 50


def test_estimate_metrics_worsen_with_noise():
    """planview.metrics of the estimates: perfect at zero noise, then depth errors grow and the
    orientation score, dimension score and detected fraction fall as the noise is scaled up."""
    frames = scenes.generate_episodes(3, 40, 4)
    cam = camera_view.front_camera(96, 54)
    results = []
    for k in (0.0, 0.5, 1.0, 2.0):
        rng = np.random.default_rng(7)
        est = [
            estimates.estimate(f.boxes, f.heights, f.classes, cam, 96, estimates.NOISY.scale(k), rng)
            for f in frames
        ]
        results.append(estimates.score(frames, est))
    zero = results[0]
    assert (
        zero["abs_rel"] < 1e-12 and zero["a1"] == 1.0 and zero["os"] > 1 - 1e-12 and zero["dim"] > 1 - 1e-12
    )
    for a, b in zip(results, results[1:]):
        assert b["abs_rel"] > a["abs_rel"] and b["rmse"] > a["rmse"]
        assert b["os"] < a["os"] and b["dim"] < a["dim"] and b["detected"] < a["detected"]
    # The default noise's yaw std 0.35 rad gives OS near (1 + exp(-0.35^2 / 2)) / 2 = 0.970.
    assert abs(results[2]["os"] - (1 + math.exp(-(0.35**2) / 2)) / 2) < 0.01


def test_uniform_policy_perplexity_is_ln9():
    assert math.isclose(metrics.perplexity(np.zeros((5, 9)), np.arange(5)), math.log(9), rel_tol=1e-12)


ROW_NAMES = [v.name for v in train.VARIANTS]


def _check_table(table: str, names=ROW_NAMES):
    rows = {}
    for line in table.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 5 and re.fullmatch(r"[0-9.]+", cells[4]):
            rows[cells[0]] = float(cells[4])
    assert set(names) <= set(rows), table
    assert all(math.isfinite(v) and v > 0 for v in rows.values())
    assert rows["uniform over the 9 actions"] == round(math.log(9), 3)
    return rows


def test_smoke_run_in_process(tmp_path, capsys):
    out = tmp_path / "table.md"
    result = train.main(["--smoke", "--num-workers", "2", "--out", str(out)])
    printed = capsys.readouterr().out
    _check_table(result["table"])
    assert out.read_text().startswith(result["table"])
    assert [name for name, _ in result["rows"]] == ROW_NAMES
    for _, r in result["rows"]:
        assert math.isfinite(r["perplexity"]) and r["render_ms"] > 0 and r["step_ms"] > 0
    assert re.search(
        r"MPV render \+ collate [0-9.]+ ms \(on the loader's render thread, during the steps\), "
        r"model step [0-9.]+ ms",
        printed,
    )
    assert 0 < result["estimates"]["os"] < 1 and 0 < result["estimates"]["dim"] < 1
    assert "rank 0 of 1: done" in printed


def test_smoke_run_under_torchrun(tmp_path):
    """torchrun --standalone --nproc_per_node=2 (gloo, DistributedSampler, DDP): both ranks finish and
    rank 0 writes the table. One variant, the one with both branches: each variant starts its own
    DataLoader workers, about 4 s apiece here, and the in-process smoke run covers all nine."""
    import torch.distributed as dist

    if not dist.is_available():
        pytest.skip("torch.distributed is not available")
    out = tmp_path / "table.md"
    variant = ROW_NAMES.index("front + MPV, travel, ground truth") + 1
    cmd = [sys.executable, "-m", "torch.distributed.run", "--standalone", "--nproc_per_node=2"]
    cmd += ["-m", "examples.mpv_policy", "--smoke", "--num-workers", "1", "--variants", str(variant)]
    cmd += ["--out", str(out)]
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=480)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert "rank 0 of 2: done" in proc.stdout and "rank 1 of 2: done" in proc.stdout
    assert "2 process(es)" in proc.stdout
    _check_table(out.read_text(), [ROW_NAMES[variant - 1]])


@pytest.mark.parametrize(
    ("argv", "message"),
    [(["--epochs", "0"], "--epochs"), (["--variants", "0,3"], "--variants"), (["--lr", "-1"], "--lr > 0")],
)
def test_bad_arguments_are_named(argv, message, capsys):
    with pytest.raises(SystemExit):
        train.parse_args(argv)
    assert message in capsys.readouterr().err


def test_policy_needs_a_branch():
    from examples.mpv_policy.policy import Policy

    with pytest.raises(ValueError, match="use_front, use_mpv"):
        Policy(False, False)
    logits = Policy(True, True, 3, 8)(torch.zeros(2, 3, 36, 64, dtype=torch.uint8), torch.zeros(2, 3, 32, 32))
    assert logits.shape == (2, 9)
