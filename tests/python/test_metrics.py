"""planview.metrics: values worked out by hand, a plain numpy transcription of the definitions (written
here, independent of the C++) on random inputs, every bad input with its exception type and argument
name, the stubs, and the GIL."""

from __future__ import annotations

import ast
import inspect
import math
import time
from pathlib import Path

import numpy as np
import planview as pv
import pytest
from _helpers import main_thread_progress
from planview import _core, metrics

# --- numpy transcriptions of the definitions -------------------------------------------------------


def np_depth_errors(pred, gt):
    p = np.asarray(pred, np.float64).ravel()
    g = np.asarray(gt, np.float64).ravel()
    ratio = np.maximum(p / g, g / p)
    return {
        "abs_rel": np.mean(np.abs(p - g) / g),
        "sq_rel": np.mean((p - g) ** 2 / g),
        "rmse": np.sqrt(np.mean((p - g) ** 2)),
        "rmse_log": np.sqrt(np.mean((np.log(p) - np.log(g)) ** 2)),
        "a1": np.mean(ratio < 1.25),
        "a2": np.mean(ratio < 1.25**2),
        "a3": np.mean(ratio < 1.25**3),
    }


def np_orientation_score(pred_yaw, gt_yaw):
    return np.mean((1.0 + np.cos(np.asarray(pred_yaw, float) - np.asarray(gt_yaw, float))) / 2.0)


def np_dimension_score(pred_lwh, gt_lwh):
    vp = np.prod(np.asarray(pred_lwh, float), axis=1)
    vg = np.prod(np.asarray(gt_lwh, float), axis=1)
    return np.mean(np.minimum(vp / vg, vg / vp))


def np_perplexity(logits, targets):
    """Straight from the definition: -log softmax(logits)[target], for moderate logits (no overflow)."""
    z = np.exp(np.asarray(logits, float))
    prob = z / z.sum(axis=1, keepdims=True)
    return np.mean(-np.log(prob[np.arange(len(targets)), targets]))


KEYS = ["abs_rel", "sq_rel", "rmse", "rmse_log", "a1", "a2", "a3"]


# --- the module --------------------------------------------------------------------------------


def test_module_exports_the_core_functions():
    assert sorted(metrics.__all__) == ["depth_errors", "dimension_score", "orientation_score", "perplexity"]
    for name in metrics.__all__:
        assert getattr(metrics, name) is getattr(_core, name)
    import planview.metrics as m2

    assert m2 is metrics


def _user_doc(fn) -> str:
    # pybind11 puts the signature on the first line, then a blank line
    lines = (fn.__doc__ or "").split("\n")
    assert lines[0].startswith(fn.__name__ + "(")
    return inspect.cleandoc("\n".join(lines[1:]))


def test_stub_docstrings_match_the_bindings():
    stub = Path(pv.__file__).parent / "_core.pyi"
    tree = ast.parse(stub.read_text())
    docs = {n.name: ast.get_docstring(n) for n in tree.body if isinstance(n, ast.FunctionDef)}
    for name in metrics.__all__:
        assert name in docs, f"{name} is not in _core.pyi"
        assert docs[name] == _user_doc(getattr(_core, name)), name
        assert len(docs[name]) > 50


# --- depth_errors ------------------------------------------------------------------------------


def test_depth_errors_hand_values():
    # pairs (p, g):   d = p - g   |d|/g   d^2/g   d^2   (ln p - ln g)^2   max(p/g, g/p)
    #   (2, 1)          1           1       1       1     (ln 2)^2          2
    #   (3, 3)          0           0       0       0     0                 1
    #   (8, 4)          4           1       4      16     (ln 2)^2          2
    #   (1, 2)         -1         1/2     1/2       1     (ln 2)^2          2
    # abs_rel = 2.5/4 = 0.625, sq_rel = 5.5/4 = 1.375, rmse = sqrt(18/4) = 3/sqrt(2),
    # rmse_log = sqrt(3 (ln 2)^2 / 4) = ln(2) sqrt(3)/2; only (3, 3) is below 1.25^3 = 1.953125.
    e = metrics.depth_errors([2.0, 3.0, 8.0, 1.0], [1.0, 3.0, 4.0, 2.0])
    assert list(e) == KEYS
    assert all(type(v) is float for v in e.values())
    assert e["abs_rel"] == pytest.approx(0.625, rel=1e-15)
    assert e["sq_rel"] == pytest.approx(1.375, rel=1e-15)
    assert e["rmse"] == pytest.approx(3.0 / math.sqrt(2.0), rel=1e-15)
    assert e["rmse_log"] == pytest.approx(math.log(2.0) * math.sqrt(3.0) / 2.0, rel=1e-15)
    assert (e["a1"], e["a2"], e["a3"]) == (0.25, 0.25, 0.25)


def test_depth_errors_thresholds_are_strict_and_symmetric():
    # With g = 64 the ratios are exact binary fractions: 80/64 = 1.25, 100/64 = 1.5625 = 1.25^2,
    # 125/64 = 1.953125 = 1.25^3; (64, 80) gives g/p = 1.25. Equal to a threshold is not below it:
    #   (80, 64): a2, a3   (100, 64): a3   (125, 64): none   (64, 80): a2, a3   (64, 64): a1, a2, a3
    # so a1 = 1/5, a2 = 3/5, a3 = 4/5. |d|/g is 16/64, 36/64, 61/64, 16/80 and 0:
    #   abs_rel = (0.25 + 0.5625 + 0.953125 + 0.2 + 0) / 5 = 1.965625 / 5 = 0.393125
    e = metrics.depth_errors([80, 100, 125, 64, 64], [64, 64, 64, 80, 64])
    assert (e["a1"], e["a2"], e["a3"]) == (0.2, 0.6, 0.8)
    assert e["abs_rel"] == pytest.approx(0.393125, rel=1e-15)
    # a hair inside the first threshold counts
    assert metrics.depth_errors([np.nextafter(80.0, 0.0)], [64.0])["a1"] == 1.0


def test_depth_errors_perfect_prediction_and_scalars():
    d = np.array([[0.5, 7.25], [80.0, 3.0]])
    e = metrics.depth_errors(d, d)
    assert e == {"abs_rel": 0.0, "sq_rel": 0.0, "rmse": 0.0, "rmse_log": 0.0, "a1": 1.0, "a2": 1.0, "a3": 1.0}
    # 0-d input is one pair: p = 3, g = 2: |d|/g = 1/2, d^2/g = 1/2, rmse = 1, rmse_log = ln(3/2), ratio 1.5
    e = metrics.depth_errors(3.0, 2)
    assert e["abs_rel"] == 0.5 and e["sq_rel"] == 0.5 and e["rmse"] == 1.0
    assert e["rmse_log"] == pytest.approx(math.log(1.5), rel=1e-15)
    assert (e["a1"], e["a2"], e["a3"]) == (0.0, 1.0, 1.0)


@pytest.mark.parametrize("shape", [(1,), (17,), (3, 5), (48, 64)])
@pytest.mark.parametrize("dtype", [np.float64, np.float32, np.int32])
def test_depth_errors_random_against_numpy(shape, dtype):
    rng = np.random.default_rng([*shape, np.dtype(dtype).num])
    gt = rng.uniform(0.5, 80.0, shape)
    pred = gt * np.exp(rng.normal(0.0, 0.3, shape))
    if dtype is np.int32:
        gt, pred = np.ceil(gt), np.ceil(pred)
    gt, pred = gt.astype(dtype), pred.astype(dtype)
    got = metrics.depth_errors(pred, gt)
    want = np_depth_errors(pred, gt)
    for k in KEYS:
        assert got[k] == pytest.approx(want[k], rel=1e-12, abs=1e-15), k


def test_depth_errors_non_contiguous_views():
    rng = np.random.default_rng(5)
    gt = rng.uniform(1.0, 50.0, (20, 30))
    pred = gt + rng.normal(0.0, 2.0, gt.shape).clip(-0.9, None)
    got = metrics.depth_errors(pred[::2, ::3].T, gt[::2, ::3].T)
    want = np_depth_errors(pred[::2, ::3].T, gt[::2, ::3].T)
    for k in KEYS:
        assert got[k] == pytest.approx(want[k], rel=1e-12), k


# --- orientation_score -------------------------------------------------------------------------


def test_orientation_score_hand_values():
    # d = 0 -> (1 + 1)/2 = 1; pi/2 -> 1/2; pi -> 0; pi/3 -> (1 + 1/2)/2 = 3/4; mean = 2.25/4 = 0.5625
    pi = math.pi
    assert metrics.orientation_score([0.0, pi / 2, pi, pi / 3], [0, 0, 0, 0]) == pytest.approx(
        0.5625, abs=1e-15
    )
    # periodic: 2 pi apart is perfect; -pi/2 against pi/2 is opposite; order does not matter
    assert metrics.orientation_score(2 * pi + 0.25, 0.25) == pytest.approx(1.0, abs=1e-15)
    assert metrics.orientation_score([-pi / 2], [pi / 2]) == pytest.approx(0.0, abs=1e-15)
    assert metrics.orientation_score([0, 0, 0, 0], [0.0, pi / 2, pi, pi / 3]) == pytest.approx(
        0.5625, abs=1e-15
    )
    assert type(metrics.orientation_score([1.0], [2.0])) is float


def test_orientation_score_of_yaws_whose_difference_overflows():
    # Finite yaws near the largest double, of opposite signs (the fuzzer's find): pred - gt
    # overflows to -inf in double. Reference: the exact difference in 700-digit arithmetic.
    import mpmath  # a test dependency (pyproject's test extra): missing, the test fails

    pred = [-1.7976931348623155e308, 1.7976931348623157e308, 0.5]
    gt = [5.8966000241352426e299, -1.5e308, 0.5]
    with mpmath.workdps(700):
        want = [float((1 + mpmath.cos(mpmath.mpf(p) - mpmath.mpf(g))) / 2) for p, g in zip(pred, gt)]
    for p, g, w in zip(pred, gt, want):
        assert metrics.orientation_score([p], [g]) == pytest.approx(w, abs=1e-12)
    got = metrics.orientation_score(pred, gt)
    assert 0.0 <= got <= 1.0
    assert got == pytest.approx(sum(want) / 3, abs=1e-12)


@pytest.mark.parametrize("shape", [(1,), (9,), (1000,), (4, 6)])
def test_orientation_score_random_against_numpy(shape):
    rng = np.random.default_rng(shape[0])
    p, g = rng.uniform(-10.0, 10.0, shape), rng.uniform(-10.0, 10.0, shape)
    assert metrics.orientation_score(p, g) == pytest.approx(np_orientation_score(p, g), rel=1e-12, abs=1e-15)
    # float32 input is read as float64 values
    p32, g32 = p.astype(np.float32), g.astype(np.float32)
    assert metrics.orientation_score(p32, g32) == pytest.approx(np_orientation_score(p32, g32), rel=1e-12)


# --- dimension_score ---------------------------------------------------------------------------


def test_dimension_score_hand_values():
    # pred (2, 1, 1) V = 2 vs gt (1, 1, 1) V = 1 -> 1/2; pred (1, 2, 3) V = 6 vs gt (3, 2, 1) V = 6 -> 1
    # (only the volume counts); pred (1, 1, 1) V = 1 vs gt (2, 2, 2) V = 8 -> 1/8. Mean = (13/8)/3 = 13/24.
    pred = [[2, 1, 1], [1, 2, 3], [1, 1, 1]]
    gt = [[1, 1, 1], [3, 2, 1], [2, 2, 2]]
    assert metrics.dimension_score(pred, gt) == pytest.approx(13 / 24, rel=1e-15)
    assert metrics.dimension_score(gt, pred) == pytest.approx(13 / 24, rel=1e-15)
    assert metrics.dimension_score(pred, pred) == 1.0
    # car 4.5 x 1.9 x 1.5 (V = 12.825) estimated as 4.0 x 1.8 x 1.5 (V = 10.8): 10.8/12.825 = 0.8421...
    assert metrics.dimension_score([[4.0, 1.8, 1.5]], [[4.5, 1.9, 1.5]]) == pytest.approx(
        10.8 / 12.825, rel=1e-14
    )


def test_dimension_score_extreme_volumes():
    # (1e200)^3 overflows float64 and (1e-110)^3 underflows it; doubling one side still halves the volume.
    for s in (1e200, 1e-110):
        assert metrics.dimension_score([[2 * s, s, s]], [[s, s, s]]) == pytest.approx(0.5, rel=1e-12)
    got = metrics.dimension_score([[1e200] * 3], [[1e-110] * 3])
    assert 0.0 <= got < 1e-300


@pytest.mark.parametrize("n", [1, 4, 500])
def test_dimension_score_random_against_numpy(n):
    rng = np.random.default_rng(n + 100)
    p, g = rng.uniform(0.3, 5.0, (n, 3)), rng.uniform(0.3, 5.0, (n, 3))
    assert metrics.dimension_score(p, g) == pytest.approx(np_dimension_score(p, g), rel=1e-12)
    # a column slice (not C-contiguous) of a wider array
    wide = np.concatenate([p, g], axis=1)
    assert metrics.dimension_score(wide[:, :3], wide[:, 3:]) == pytest.approx(
        np_dimension_score(p, g), rel=1e-12
    )


# --- perplexity --------------------------------------------------------------------------------


def test_perplexity_hand_values():
    # Row [ln 3, 0]: softmax (3/4, 1/4); target 0 -> ln(4/3), target 1 -> ln 4. Row [0, 0]: target 1 -> ln 2.
    # Mean = (ln(4/3) + ln 4 + ln 2)/3 = ln(32/3)/3.
    l3 = math.log(3.0)
    got = metrics.perplexity([[l3, 0.0], [l3, 0.0], [0.0, 0.0]], [0, 1, 1])
    assert got == pytest.approx(math.log(32 / 3) / 3, rel=1e-15)
    assert type(got) is float
    # 9 equal logits (the paper's 9 actions): ln 9 for any target; the textbook perplexity exp(.) = 9.
    assert math.exp(metrics.perplexity(np.full((2, 9), 0.7), [0, 8])) == pytest.approx(9.0, rel=1e-14)
    # one class: probability 1
    assert metrics.perplexity([[-5.0], [12.0]], [0, 0]) == 0.0


def test_perplexity_is_stable():
    # exp(1000) overflows float64: target 1 of [1000, 0] is 1000 + ln(1 + e^-1000) = 1000, target 0 is 0.
    assert metrics.perplexity([[1000.0, 0.0]], [1]) == 1000.0
    assert metrics.perplexity([[1000.0, 0.0]], [0]) == 0.0
    # exp(-1000) underflows: equal logits give ln 2
    assert metrics.perplexity([[-1000.0, -1000.0]], [0]) == pytest.approx(math.log(2), rel=1e-15)
    # the target is the maximum of huge logits: no cancellation
    assert metrics.perplexity([[1e15, 1e15]], [1]) == pytest.approx(math.log(2), rel=1e-15)


@pytest.mark.parametrize("k", [1, 2, 9])
@pytest.mark.parametrize("n", [1, 64])
@pytest.mark.parametrize("tdtype", [np.int64, np.int32, np.uint8, np.uint64])
def test_perplexity_random_against_numpy(n, k, tdtype):
    rng = np.random.default_rng(1000 * n + k)
    logits = rng.normal(0.0, 3.0, (n, k))
    targets = rng.integers(0, k, n).astype(tdtype)
    assert metrics.perplexity(logits, targets) == pytest.approx(np_perplexity(logits, targets), rel=1e-12)
    # also from float32 logits and a Python list of targets
    l32 = logits.astype(np.float32)
    assert metrics.perplexity(l32, targets.tolist()) == pytest.approx(np_perplexity(l32, targets), rel=1e-12)


# --- bad input ---------------------------------------------------------------------------------


def check_rejected(exc, name, fn, *args):
    with pytest.raises(exc) as info:
        fn(*args)
    assert str(info.value).startswith(name + ":"), f"message does not start with {name!r}: {info.value}"


GOOD_D = np.array([1.0, 2.0, 3.0])
GOOD_LWH = np.array([[4.0, 1.8, 1.5], [0.8, 0.6, 1.7]])
GOOD_LOGITS = np.zeros((2, 3))
GOOD_T = np.array([0, 2])
NAN, INF = float("nan"), float("inf")
# strings, bool, object, None (a 0-d object array to numpy) and complex: TypeError
NOT_NUMERIC = [
    ["a", "b", "c"],
    np.array([True, False, True]),
    np.array([1, 2, 3], dtype=object),
    None,
    np.array([1 + 1j, 2, 3]),
]


@pytest.mark.parametrize("fn", [metrics.depth_errors, metrics.orientation_score])
def test_elementwise_metrics_reject_empty_mismatched_and_non_finite(fn):
    a, b = ("pred", "gt") if fn is metrics.depth_errors else ("pred_yaw", "gt_yaw")
    check_rejected(ValueError, a, fn, [], [])
    check_rejected(ValueError, a, fn, np.zeros((0, 4)), np.zeros((0, 4)))
    check_rejected(ValueError, b, fn, GOOD_D, GOOD_D[:2])
    check_rejected(ValueError, b, fn, GOOD_D[:2], GOOD_D)
    check_rejected(ValueError, b, fn, GOOD_D, GOOD_D[:, None])  # (3,) vs (3, 1): no broadcasting
    check_rejected(ValueError, b, fn, np.ones((2, 3)), np.ones((3, 2)))
    for bad in (NAN, INF, -INF):
        check_rejected(ValueError, a, fn, [1.0, bad, 3.0], GOOD_D)
        check_rejected(ValueError, b, fn, GOOD_D, [1.0, 2.0, bad])


@pytest.mark.parametrize("bad", [0.0, -1.0, -0.0, -1e-300])
def test_depth_errors_rejects_non_positive_depths(bad):
    for args, name in (([1.0, bad, 3.0], GOOD_D), "pred"), ((GOOD_D, [bad, 2.0, 3.0]), "gt"):
        with pytest.raises(ValueError) as info:
            metrics.depth_errors(*args)
        assert str(info.value).startswith(name + ":") and "not > 0" in str(info.value)


@pytest.mark.parametrize("fn", [metrics.depth_errors, metrics.orientation_score])
def test_elementwise_metrics_reject_wrong_dtypes(fn):
    a, b = ("pred", "gt") if fn is metrics.depth_errors else ("pred_yaw", "gt_yaw")
    for bad in NOT_NUMERIC:
        check_rejected(TypeError, a, fn, bad, GOOD_D)
        check_rejected(TypeError, b, fn, GOOD_D, bad)


def test_dimension_score_rejects_bad_input():
    fn = metrics.dimension_score
    check_rejected(ValueError, "pred_lwh", fn, np.zeros((0, 3)), np.zeros((0, 3)))
    check_rejected(ValueError, "pred_lwh", fn, [], [])  # shape (0,), not (N, 3)
    check_rejected(ValueError, "pred_lwh", fn, [4.0, 1.8, 1.5], [4.0, 1.8, 1.5])  # (3,), not (1, 3)
    check_rejected(ValueError, "pred_lwh", fn, GOOD_LWH[:, :2], GOOD_LWH)
    check_rejected(ValueError, "gt_lwh", fn, GOOD_LWH, GOOD_LWH.T)
    check_rejected(ValueError, "gt_lwh", fn, GOOD_LWH, GOOD_LWH[:1])
    check_rejected(ValueError, "gt_lwh", fn, GOOD_LWH, GOOD_LWH[None])
    for bad in (NAN, INF, -INF, 0.0, -1.0):
        p = GOOD_LWH.copy()
        p[1, 2] = bad
        check_rejected(ValueError, "pred_lwh", fn, p, GOOD_LWH)
        check_rejected(ValueError, "gt_lwh", fn, GOOD_LWH, p)
    for bad in (np.ones((2, 3), bool), np.full((2, 3), "x"), None):
        check_rejected(TypeError, "pred_lwh", fn, bad, GOOD_LWH)
        check_rejected(TypeError, "gt_lwh", fn, GOOD_LWH, bad)
    with pytest.raises(ValueError, match="not > 0"):
        fn(GOOD_LWH, [[4.0, 0.0, 1.5], [0.8, 0.6, 1.7]])


def test_perplexity_rejects_bad_input():
    fn = metrics.perplexity
    check_rejected(ValueError, "logits", fn, np.zeros((0, 3)), np.zeros(0, int))
    check_rejected(ValueError, "logits", fn, np.zeros((2, 0)), GOOD_T)
    check_rejected(ValueError, "logits", fn, np.zeros(3), [0])  # 1-D logits
    check_rejected(ValueError, "logits", fn, np.zeros((1, 2, 3)), [0])
    check_rejected(ValueError, "targets", fn, GOOD_LOGITS, [0])  # N mismatch
    check_rejected(ValueError, "targets", fn, GOOD_LOGITS, [0, 1, 2])
    check_rejected(ValueError, "targets", fn, GOOD_LOGITS, [[0, 1]])  # 2-D targets
    check_rejected(ValueError, "targets", fn, GOOD_LOGITS, 0)  # 0-d targets
    for bad in (NAN, INF, -INF):
        lg = GOOD_LOGITS.copy()
        lg[1, 1] = bad
        check_rejected(ValueError, "logits", fn, lg, GOOD_T)
    for t in ([0, 3], [-1, 0], np.array([0, 2**64 - 1], np.uint64), np.array([0, -(2**63)], np.int64)):
        with pytest.raises(ValueError) as info:
            fn(GOOD_LOGITS, t)
        assert str(info.value).startswith("targets:") and "outside [0, 3)" in str(info.value)
    for t in ([0.0, 1.0], np.array([True, False]), ["0", "1"], None, np.array([0, 1], object)):
        check_rejected(TypeError, "targets", fn, GOOD_LOGITS, t)
    for lg in (np.zeros((2, 3), bool), np.full((2, 3), "x"), None):
        check_rejected(TypeError, "logits", fn, lg, GOOD_T)


def test_rejection_leaves_inputs_untouched():
    pred = np.array([1.0, NAN, 3.0])
    before = pred.copy()
    with pytest.raises(ValueError):
        metrics.depth_errors(pred, GOOD_D)
    assert np.array_equal(pred, before, equal_nan=True)


# --- the GIL -----------------------------------------------------------------------------------


def test_gil_is_released():
    """Main-thread Python iterations during the middle half of a long perplexity call (as in
    test_package); its value is checked against numpy above, here only that threads do not change it."""
    k, n = 9, 1 << 16
    rng = np.random.default_rng(0)
    while True:
        logits = rng.normal(size=(n, k))
        targets = rng.integers(0, k, n)
        t = time.perf_counter()
        expected = metrics.perplexity(logits, targets)
        if time.perf_counter() - t >= 0.1 or n >= 1 << 21:
            break
        n *= 2
    value, elapsed, during = main_thread_progress(lambda: metrics.perplexity(logits, targets))
    assert value == expected
    print(f"perplexity of {n} x {k} logits took {elapsed:.3f} s; main-thread iterations: {during}")
    assert during >= 5
