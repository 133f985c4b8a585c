// Bindings of metrics.hpp: depth errors, orientation and dimension scores, perplexity.
// The arrays are converted and their shapes checked with the GIL held; the values are
// checked (empty, NaN, non-positive, targets out of range: std::invalid_argument, which pybind11
// raises as ValueError) and reduced by metrics.hpp without it.
#include <cstdint>
#include <string>
#include <vector>

#include "common.hpp"
#include "planview/metrics.hpp"

namespace planview::bindings {

namespace {

using ArrayD = py::array_t<double, py::array::c_style>;

std::string shape_string(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

/// `b` must have the shape of `a`; ValueError naming `b_name` otherwise.
void require_same_shape(const py::array& a, const py::array& b, const char* a_name, const char* b_name) {
  bool same = a.ndim() == b.ndim();
  for (py::ssize_t i = 0; same && i < a.ndim(); ++i) same = a.shape(i) == b.shape(i);
  if (!same)
    throw py::value_error(std::string(b_name) + ": shape " + shape_string(b) + " does not match " + a_name +
                          "'s shape " + shape_string(a));
}

/// An (N, 3) float64 array of (length, width, height) rows.
ArrayD as_lwh(const py::handle& obj, const char* name) {
  ArrayD a = as_float64(obj, name);
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw py::value_error(std::string(name) + ": expected shape (N, 3) of (length, width, height), got " +
                          shape_string(a));
  return a;
}

py::dict depth_errors_impl(py::handle pred_obj, py::handle gt_obj) {
  ArrayD pred = as_float64(pred_obj, "pred");
  ArrayD gt = as_float64(gt_obj, "gt");
  require_same_shape(pred, gt, "pred", "gt");
  DepthErrors<double> e{};
  {
    py::gil_scoped_release release;
    e = depth_errors(pred.data(), gt.data(), static_cast<std::size_t>(pred.size()));
  }
  py::dict d;
  d["abs_rel"] = e.abs_rel;
  d["sq_rel"] = e.sq_rel;
  d["rmse"] = e.rmse;
  d["rmse_log"] = e.rmse_log;
  d["a1"] = e.a1;
  d["a2"] = e.a2;
  d["a3"] = e.a3;
  return d;
}

double orientation_score_impl(py::handle pred_obj, py::handle gt_obj) {
  ArrayD pred = as_float64(pred_obj, "pred_yaw");
  ArrayD gt = as_float64(gt_obj, "gt_yaw");
  require_same_shape(pred, gt, "pred_yaw", "gt_yaw");
  py::gil_scoped_release release;
  return orientation_score(pred.data(), gt.data(), static_cast<std::size_t>(pred.size()));
}

double dimension_score_impl(py::handle pred_obj, py::handle gt_obj) {
  ArrayD pred = as_lwh(pred_obj, "pred_lwh");
  ArrayD gt = as_lwh(gt_obj, "gt_lwh");
  require_same_shape(pred, gt, "pred_lwh", "gt_lwh");
  py::gil_scoped_release release;
  return dimension_score(pred.data(), gt.data(), static_cast<std::size_t>(pred.shape(0)));
}

double perplexity_impl(py::handle logits_obj, py::handle targets_obj) {
  ArrayD logits = as_float64(logits_obj, "logits");
  if (logits.ndim() != 2) throw py::value_error("logits: expected shape (N, K), got " + shape_string(logits));
  py::array t = py::array::ensure(targets_obj);
  if (!t) {
    PyErr_Clear();
    throw py::type_error("targets: expected an integer array");
  }
  const char kind = t.dtype().kind();
  if (kind != 'i' && kind != 'u')
    throw py::type_error("targets: expected an integer array, got dtype " + std::string(py::str(t.dtype())));
  if (t.ndim() != 1 || t.shape(0) != logits.shape(0))
    throw py::value_error("targets: shape " + shape_string(t) + " does not match logits' shape " +
                          shape_string(logits) + " (expected (N,))");
  const auto n = static_cast<std::size_t>(logits.shape(0));
  const auto k = static_cast<std::size_t>(logits.shape(1));
  // Unsigned targets stay unsigned (a uint64 above 2^63 must not wrap to a valid index).
  if (kind == 'u') {
    auto tu = py::array_t<std::uint64_t, py::array::c_style | py::array::forcecast>::ensure(t);
    py::gil_scoped_release release;
    return perplexity(logits.data(), n, k, tu.data());
  }
  auto ti = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(t);
  py::gil_scoped_release release;
  return perplexity(logits.data(), n, k, ti.data());
}

}  // namespace

void bind_metrics(py::module_& m) {
  m.def("depth_errors", &depth_errors_impl, py::arg("pred"), py::arg("gt"),
        "Depth errors of Eigen et al. (2014) between predicted and ground-truth depths (arrays of one shape,\n"
        "every value finite and > 0; mask invalid ground truth first): a dict of floats\n"
        "  abs_rel = mean |p - g| / g,  sq_rel = mean (p - g)**2 / g,  rmse = sqrt(mean (p - g)**2),\n"
        "  rmse_log = sqrt(mean (ln p - ln g)**2),  a1, a2, a3 = the fraction with\n"
        "  max(p / g, g / p) < 1.25, 1.25**2, 1.25**3.\n"
        "Raises ValueError or TypeError naming the argument for empty, mismatched, non-numeric, NaN,\n"
        "infinite or non-positive input.");
  m.def("orientation_score", &orientation_score_impl, py::arg("pred_yaw"), py::arg("gt_yaw"),
        "KITTI's orientation score of predicted against ground-truth yaws (radians, arrays of one shape):\n"
        "mean (1 + cos(pred_yaw - gt_yaw)) / 2, in [0, 1]. Raises ValueError or TypeError naming the\n"
        "argument for empty, mismatched, non-numeric, NaN or infinite input.");
  m.def("dimension_score", &dimension_score_impl, py::arg("pred_lwh"), py::arg("gt_lwh"),
        "Dimension score of predicted against ground-truth box sizes, (N, 3) arrays of (length, width,\n"
        "height) > 0: mean min(V_pred / V_gt, V_gt / V_pred) with V = l * w * h, in (0, 1]. Raises\n"
        "ValueError or TypeError naming the argument for empty, mismatched, non-numeric, NaN, infinite or\n"
        "non-positive input.");
  m.def("perplexity", &perplexity_impl, py::arg("logits"), py::arg("targets"),
        "The paper's off-policy measure: the mean negative log-likelihood, in nats, of targets (N,) integers\n"
        "in [0, K) under softmax(logits) for logits (N, K), computed stably with log-sum-exp. This is the\n"
        "cross-entropy; the textbook perplexity is its exponential, math.exp(perplexity(logits, targets)).\n"
        "Raises ValueError or TypeError naming the argument for empty, mismatched, non-numeric, NaN or\n"
        "infinite logits, non-integer targets or targets outside [0, K).");
}

}  // namespace planview::bindings
