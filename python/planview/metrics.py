"""Evaluation metrics for monocular 3D estimates and driving policies (C++: planview/metrics.hpp).

- depth_errors(pred, gt) -> dict: Eigen et al.'s abs_rel, sq_rel, rmse, rmse_log and the accuracies
  a1, a2, a3 (the fraction with max(pred/gt, gt/pred) < 1.25, 1.25**2, 1.25**3).
- orientation_score(pred_yaw, gt_yaw) -> float: KITTI's mean (1 + cos(pred_yaw - gt_yaw)) / 2.
- dimension_score(pred_lwh, gt_lwh) -> float: mean min(V_pred/V_gt, V_gt/V_pred), V = l*w*h, for
  (N, 3) arrays.
- perplexity(logits, targets) -> float: the mean negative log-likelihood (nats) of the integer targets
  (N,) under softmax(logits) for (N, K) logits; the textbook perplexity is its exponential.

All reduce in C++ with the GIL released. Bad input raises ValueError or TypeError whose message starts
with the argument's name.
"""

from ._core import depth_errors, dimension_score, orientation_score, perplexity

__all__ = ["depth_errors", "dimension_score", "orientation_score", "perplexity"]
