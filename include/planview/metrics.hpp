// Evaluation metrics for monocular 3D estimates and driving policies: the depth errors of
// Eigen et al., KITTI's orientation score, a volume-ratio dimension score, and the paper's
// off-policy measure (the mean negative log-likelihood of the expert's actions).
//
// Every function takes flat arrays (pointer + count, row-major) or std::vector overloads,
// is templated on the scalar type T, accumulates in at least double precision, allocates
// nothing, and checks its preconditions first: bad input throws std::invalid_argument whose
// message starts with the argument's name.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "planview/detail/ids.hpp"

namespace planview {

/// The accumulator type of the metrics for scalar type T: double for float and double,
/// long double for long double.
template <typename T>
using metric_accumulator_t = decltype(T() + double());

/// The depth errors of Eigen, Puhrsch and Fergus (NIPS 2014) over n pairs of a predicted depth
/// p_i and a ground-truth depth g_i (both > 0):
///   abs_rel  = mean |p - g| / g               sq_rel   = mean (p - g)^2 / g
///   rmse     = sqrt(mean (p - g)^2)           rmse_log = sqrt(mean (ln p - ln g)^2)
///   a1, a2, a3 = the fraction of pairs with max(p / g, g / p) < 1.25, 1.25^2, 1.25^3 (strictly).
template <typename T>
struct DepthErrors {
  T abs_rel;   ///< Mean absolute relative error, mean |p - g| / g.
  T sq_rel;    ///< Mean squared relative error, mean (p - g)^2 / g (units of depth).
  T rmse;      ///< Root mean squared error, sqrt(mean (p - g)^2) (units of depth).
  T rmse_log;  ///< Root mean squared error of the natural logarithms, sqrt(mean (ln p - ln g)^2).
  T a1;        ///< Fraction of pairs with max(p / g, g / p) < 1.25.
  T a2;        ///< Fraction of pairs with max(p / g, g / p) < 1.25^2 = 1.5625.
  T a3;        ///< Fraction of pairs with max(p / g, g / p) < 1.25^3 = 1.953125.
};

namespace detail {

/// Throws std::invalid_argument "<name>: <what>".
[[noreturn]] inline void metric_error(const char* name, const std::string& what) {
  throw std::invalid_argument(std::string(name) + ": " + what);
}

/// Requires n > 0 and a non-null pointer.
template <typename T>
void require_values(const T* p, std::size_t n, const char* name) {
  if (n == 0) metric_error(name, "empty input (need at least one value)");
  if (p == nullptr) metric_error(name, "null pointer");
}

/// Requires p[0, n) to be finite; with `positive`, also > 0.
template <typename T>
void require_finite_values(const T* p, std::size_t n, const char* name, bool positive, const char* what_positive) {
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(p[i])) metric_error(name, "element " + std::to_string(i) + " is not finite");
    if (positive && !(p[i] > T(0)))
      metric_error(name, "element " + std::to_string(i) + " is not > 0 (" + what_positive + ")");
  }
}

/// The checks of a pair of arrays, in this order: each non-empty and non-null (n entries),
/// then each of its values_per_entry * n values finite (and > 0 with `positive`).
template <typename T>
void require_finite_pair(const T* a, const T* b, std::size_t n, std::size_t values_per_entry, const char* a_name,
                         const char* b_name, bool positive = false, const char* what_positive = "") {
  require_values(a, n, a_name);
  require_values(b, n, b_name);
  require_finite_values(a, values_per_entry * n, a_name, positive, what_positive);
  require_finite_values(b, values_per_entry * n, b_name, positive, what_positive);
}

/// Requires two std::vector arguments to have the same size.
template <typename T>
void require_same_size(const std::vector<T>& a, const std::vector<T>& b, const char* a_name, const char* b_name) {
  if (a.size() != b.size())
    metric_error(b_name, std::to_string(b.size()) + " values, but " + a_name + " has " + std::to_string(a.size()));
}

}  // namespace detail

/// Depth errors (see DepthErrors) of n predicted depths `pred` against n ground-truth depths `gt`.
/// Mask invalid ground truth (e.g. gt == 0 in sparse LiDAR maps) before calling.
/// Throws std::invalid_argument naming the argument if n == 0, a pointer is null, or a depth is
/// NaN, infinite or not > 0.
template <typename T>
DepthErrors<T> depth_errors(const T* pred, const T* gt, std::size_t n) {
  static_assert(std::is_floating_point_v<T>, "depth_errors: T must be a floating-point type");
  using A = metric_accumulator_t<T>;
  detail::require_finite_pair(pred, gt, n, 1, "pred", "gt", true, "depths must be positive");
  const A t1 = A(1.25), t2 = t1 * t1, t3 = t2 * t1;  // exact: 5/4, 25/16, 125/64
  A abs_rel = 0, sq_rel = 0, sq = 0, sq_log = 0;
  std::size_t c1 = 0, c2 = 0, c3 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const A p = A(pred[i]), g = A(gt[i]);
    const A d = p - g;
    abs_rel += std::abs(d) / g;
    sq_rel += d * d / g;
    sq += d * d;
    const A dl = std::log(p) - std::log(g);
    sq_log += dl * dl;
    const A ratio = std::max(p / g, g / p);
    c1 += ratio < t1;
    c2 += ratio < t2;
    c3 += ratio < t3;
  }
  const A count = A(n);
  return {T(abs_rel / count), T(sq_rel / count), T(std::sqrt(sq / count)), T(std::sqrt(sq_log / count)),
          T(A(c1) / count),   T(A(c2) / count),  T(A(c3) / count)};
}

/// depth_errors of two equally long vectors; throws std::invalid_argument naming `gt` if the sizes differ.
template <typename T>
DepthErrors<T> depth_errors(const std::vector<T>& pred, const std::vector<T>& gt) {
  detail::require_same_size(pred, gt, "pred", "gt");
  return depth_errors(pred.data(), gt.data(), pred.size());
}

/// KITTI's orientation score of n predicted yaws against n ground-truth yaws (radians):
/// OS = mean (1 + cos(pred - gt)) / 2, in [0, 1]; 1 when every yaw is right (modulo 2 pi),
/// 0 when every one is off by pi. Throws std::invalid_argument naming the argument if n == 0,
/// a pointer is null, or a yaw is NaN or infinite.
template <typename T>
T orientation_score(const T* pred_yaw, const T* gt_yaw, std::size_t n) {
  static_assert(std::is_floating_point_v<T>, "orientation_score: T must be a floating-point type");
  using A = metric_accumulator_t<T>;
  detail::require_finite_pair(pred_yaw, gt_yaw, n, 1, "pred_yaw", "gt_yaw");
  A sum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const A p = A(pred_yaw[i]), g = A(gt_yaw[i]);
    A c = std::cos(p - g);
    // Yaws near the largest doubles, of opposite signs: p - g overflows. Then cos(p - g) is
    // cos p cos g + sin p sin g, each reduced exactly by the library, clamped against rounding past 1.
    if (!std::isfinite(p - g)) c = std::clamp(std::cos(p) * std::cos(g) + std::sin(p) * std::sin(g), A(-1), A(1));
    sum += (A(1) + c) / A(2);
  }
  return T(sum / A(n));
}

/// orientation_score of two equally long vectors; throws std::invalid_argument naming `gt_yaw` if the
/// sizes differ.
template <typename T>
T orientation_score(const std::vector<T>& pred_yaw, const std::vector<T>& gt_yaw) {
  detail::require_same_size(pred_yaw, gt_yaw, "pred_yaw", "gt_yaw");
  return orientation_score(pred_yaw.data(), gt_yaw.data(), pred_yaw.size());
}

/// The dimension score of n predicted box sizes against n ground-truth sizes, each row-major n x 3
/// of (length, width, height) > 0: Dim = mean min(V_pred / V_gt, V_gt / V_pred) with V = l * w * h,
/// in (0, 1]; 1 when every volume is right. Volumes that overflow or underflow the accumulator are
/// compared through logarithms instead. Throws std::invalid_argument naming the argument if n == 0,
/// a pointer is null, or a dimension is NaN, infinite or not > 0.
template <typename T>
T dimension_score(const T* pred_lwh, const T* gt_lwh, std::size_t n) {
  static_assert(std::is_floating_point_v<T>, "dimension_score: T must be a floating-point type");
  using A = metric_accumulator_t<T>;
  detail::require_finite_pair(pred_lwh, gt_lwh, n, 3, "pred_lwh", "gt_lwh", true, "dimensions must be positive");
  A sum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const T* p = pred_lwh + 3 * i;
    const T* g = gt_lwh + 3 * i;
    const A vp = A(p[0]) * A(p[1]) * A(p[2]);
    const A vg = A(g[0]) * A(g[1]) * A(g[2]);
    if (std::isnormal(vp) && std::isnormal(vg)) {  // finite, > 0 and not subnormal
      sum += std::min(vp / vg, vg / vp);
    } else {
      A log_ratio = 0;
      for (int j = 0; j < 3; ++j) log_ratio += std::log(A(p[j])) - std::log(A(g[j]));
      sum += std::exp(-std::abs(log_ratio));
    }
  }
  return T(sum / A(n));
}

/// dimension_score of two vectors of 3 * n values each; throws std::invalid_argument naming the
/// argument if a size is not a multiple of 3, or naming `gt_lwh` if the sizes differ.
template <typename T>
T dimension_score(const std::vector<T>& pred_lwh, const std::vector<T>& gt_lwh) {
  if (pred_lwh.size() % 3 != 0) detail::metric_error("pred_lwh", "size is not a multiple of 3 (rows of l, w, h)");
  if (gt_lwh.size() % 3 != 0) detail::metric_error("gt_lwh", "size is not a multiple of 3 (rows of l, w, h)");
  detail::require_same_size(pred_lwh, gt_lwh, "pred_lwh", "gt_lwh");
  return dimension_score(pred_lwh.data(), gt_lwh.data(), pred_lwh.size() / 3);
}

/// The paper's off-policy measure over n samples: the mean negative log-likelihood, in nats, of the
/// target actions targets[i] in [0, k) under softmax(logits[i]), for row-major n x k logits:
///   (1/n) sum_i [ log sum_j exp(logits[i][j]) - logits[i][targets[i]] ]
/// computed stably (log-sum-exp around each row's maximum), >= 0. Despite the name this is the
/// cross-entropy; the textbook perplexity is its exponential, exp(perplexity(...)). Logits near
/// the largest finite values still give the finite mean when it is representable (+inf only when
/// the mean itself exceeds T's range).
/// Throws std::invalid_argument naming the argument if n == 0 or k == 0, a pointer is null, a logit
/// is NaN or infinite, or a target lies outside [0, k).
template <typename T, typename Index>
T perplexity(const T* logits, std::size_t n, std::size_t k, const Index* targets) {
  static_assert(std::is_floating_point_v<T>, "perplexity: T must be a floating-point type");
  static_assert(std::is_integral_v<Index> && !std::is_same_v<Index, bool>, "perplexity: targets must be integers");
  using A = metric_accumulator_t<T>;
  if (k == 0) detail::metric_error("logits", "no classes (k == 0)");
  detail::require_values(logits, n, "logits");
  detail::require_values(targets, n, "targets");
  detail::require_finite_values(logits, n * k, "logits", false, "");
  for (std::size_t i = 0; i < n; ++i) {
    if (!detail::id_in_range(targets[i], std::uint64_t(k)))
      detail::metric_error("targets", "element " + std::to_string(i) + " = " + std::to_string(targets[i]) +
                                          " is outside [0, " + std::to_string(k) + ")");
  }
  // Row i's maximum m and sum s of exp(logit - m): s >= 1 (the maximum contributes exp(0)).
  auto row_terms = [&](std::size_t i, A& m, A& s) {
    const T* row = logits + i * k;
    m = A(row[0]);
    for (std::size_t j = 1; j < k; ++j) m = std::max(m, A(row[j]));
    s = 0;
    for (std::size_t j = 0; j < k; ++j) s += std::exp(A(row[j]) - m);
  };
  auto target_logit = [&](std::size_t i) { return A(logits[i * k + static_cast<std::size_t>(targets[i])]); };
  A sum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    A m, s;
    row_terms(i, m, s);
    // log-sum-exp minus the target's logit, as (m - logit) + log(s): no cancellation when the
    // target is the maximum of large logits.
    sum += (m - target_logit(i)) + std::log(s);
  }
  const T mean = T(sum / A(n));
  if (std::isfinite(mean)) return mean;
  // A difference m - logit or the sum overflowed (logits of opposite signs near the largest
  // finite values): the same mean from halved terms, each divided by n first, overflows only
  // if the mean itself is beyond T's range.
  A half_mean = 0;
  for (std::size_t i = 0; i < n; ++i) {
    A m, s;
    row_terms(i, m, s);
    half_mean += ((m / 2 - target_logit(i) / 2) + std::log(s) / 2) / A(n);
  }
  return T(A(2) * half_mean);
}

/// perplexity of n x k logits (row-major, logits.size() == n * k) and n targets, n = targets.size();
/// throws std::invalid_argument naming `logits` if its size is not targets.size() * k.
template <typename T, typename Index>
T perplexity(const std::vector<T>& logits, std::size_t k, const std::vector<Index>& targets) {
  if (k == 0) detail::metric_error("logits", "no classes (k == 0)");
  // Divided, not multiplied: targets.size() * k may wrap around size_t for a huge k.
  if (logits.size() % k != 0 || logits.size() / k != targets.size())
    detail::metric_error("logits", std::to_string(logits.size()) + " values, but targets has " +
                                       std::to_string(targets.size()) + " entries of " + std::to_string(k) +
                                       " classes");
  return perplexity(logits.data(), targets.size(), k, targets.data());
}

}  // namespace planview
