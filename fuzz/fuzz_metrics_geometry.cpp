// libFuzzer target: the metrics (metrics.hpp) and the monocular geometry (angles.hpp,
// camera.hpp, box.hpp) on arbitrary doubles: NaN, infinities, denormals, 1e300, -0.0.
// Oracles: no crash, no sanitizer report; inputs refused with std::invalid_argument
// only; accepted metrics in their ranges (accuracies, orientation and dimension scores
// in [0, 1], perplexity >= 0 and finite unless the mean is beyond double's range); wrapped angles in [0, 2 pi) for
// finite input.
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

#include "fuzz_input.hpp"
#include "planview/planview.hpp"
#include "seeds.hpp"

namespace {

bool in_unit(double v) { return v >= 0.0 && v <= 1.0; }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  planview_fuzz::Input in(data, size);
  const std::size_t n = static_cast<std::size_t>(in.in_range(0, 12));
  std::vector<double> a(3 * n), b(3 * n);
  for (std::size_t i = 0; i < 3 * n; ++i) {
    a[i] = in.any_double(40);
    b[i] = in.any_double(40);
  }

  try {
    const auto e = planview::depth_errors(a.data(), b.data(), n);
    if (!(in_unit(e.a1) && in_unit(e.a2) && in_unit(e.a3))) __builtin_trap();
    if (!(e.a1 <= e.a2 && e.a2 <= e.a3)) __builtin_trap();  // thresholds 1.25 < 1.25^2 < 1.25^3
    if (!(e.abs_rel >= 0 && e.sq_rel >= 0 && e.rmse >= 0 && e.rmse_log >= 0)) __builtin_trap();
  } catch (const std::invalid_argument&) {
  }
  try {
    if (!in_unit(planview::orientation_score(a.data(), b.data(), n))) __builtin_trap();
  } catch (const std::invalid_argument&) {
  }
  try {
    if (!in_unit(planview::dimension_score(a.data(), b.data(), n))) __builtin_trap();
  } catch (const std::invalid_argument&) {
  }
  {
    const std::size_t k = static_cast<std::size_t>(in.in_range(0, 4));
    std::vector<double> logits(n * k);
    for (double& v : logits) v = in.any_double(200);
    std::vector<std::int64_t> targets(n);
    for (std::int64_t& t : targets) t = (in.byte() & 7) == 0 ? std::int64_t(in.raw_int32()) : in.in_range(0, 3);
    try {
      const double p = planview::perplexity(logits.data(), n, k, targets.data());
      if (!(p >= 0)) __builtin_trap();
      // The mean is at most the largest row's spread plus log k: finite while every spread is
      // at most 1e308 (halves compared, so that the spread itself cannot overflow).
      bool representable = true;
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = 0; j < k; ++j)
          for (std::size_t l = 0; l < k; ++l)
            representable = representable && logits[i * k + j] / 2 - logits[i * k + l] / 2 <= 0.5e308;
      if (representable && !std::isfinite(p)) __builtin_trap();
    } catch (const std::invalid_argument&) {
    }
  }

  // Geometry: pure functions of their arguments (NaN in, NaN out), no preconditions.
  const double yaw = in.any_double(8), x = in.any_double(40), f = in.any_double(40), depth = in.any_double(40);
  const double wrapped = planview::wrap_angle(yaw);
  if (std::isfinite(yaw) && !(wrapped >= 0 && wrapped < planview::two_pi_v<double>)) __builtin_trap();
  if (!std::isfinite(yaw) && !std::isnan(wrapped)) __builtin_trap();
  const double composed = planview::compose_yaw(yaw, x, f);
  if (std::isfinite(yaw) && std::isfinite(x) && std::isfinite(f) && f > 0 &&
      !(composed >= 0 && composed < planview::two_pi_v<double>))
    __builtin_trap();
  const double d = planview::angle_difference(yaw, x);
  if (std::isfinite(yaw - x) && !(d > -planview::pi_v<double> - 1e-12 && d <= planview::pi_v<double>)) __builtin_trap();
  try {  // a Camera refuses f that is not finite and > 0, and a non-finite principal point
    const planview::Camera<double> cam(f, x, 0.0);
    const auto p = cam.plan_position(yaw, depth);
    if (std::isfinite(yaw) && std::isfinite(depth) && std::isfinite(depth * (yaw - x) / f) && !std::isfinite(p.x()))
      __builtin_trap();
    if (!(std::isfinite(f) && f > 0 && std::isfinite(x))) __builtin_trap();  // accepted only when valid
  } catch (const std::invalid_argument&) {
    if (std::isfinite(f) && f > 0 && std::isfinite(x)) __builtin_trap();  // refused only when invalid
  }
  const planview::Box<double> box{x, depth, yaw, std::fabs(f), std::fabs(x)};
  const auto corners = box.corners();
  (void)corners;
  return 0;
}

// Seeds: metrics arrays (a perfect estimate, KITTI-like depths, yaws and sizes with
// errors, zeros, negatives, NaN, infinities and values near the largest doubles) with
// logits and targets of every kind, and the monocular geometry at KITTI's focal length,
// at the image's edge, on invalid cameras and on huge yaws.
void planview_fuzz_seeds(planview_fuzz::Seeds& seeds) {
  using planview_fuzz::inf;
  using planview_fuzz::nan;
  struct Arrays {
    std::vector<double> a, b;  // 3 n each, read pairwise
  };
  const Arrays arrays[] = {
      {{}, {}},
      {{12.5, 1.2, 4.1}, {12.5, 1.2, 4.1}},  // a perfect estimate
      {{8.1, 15.9, 33.0, 3.1, -1.2, 0.4, 1.5, 1.6, 3.9}, {7.6, 17.2, 29.5, 2.9, -0.9, 0.2, 1.6, 1.7, 4.2}},
      {{0.0, 5.0, -2.0, 1.0, 1.0, 1.0}, {5.0, 0.0, 3.0, 1.0, 1.0, 1.0}},  // refused depths
      {{nan, 2.0, 3.0}, {1.0, inf, 3.0}},
      {{1e308, -1.7e308, 1.0, 4e-320, 2.0, 3.0}, {-1.7e308, 1.7e308, 1.0, 1.0, 2.0, -0.0}},  // near the limits
      {std::vector<double>(36, 20.0), std::vector<double>(36, 21.0)},                        // twelve objects
  };
  struct Logits {
    std::int64_t k;
    std::vector<double> values;  // n k of them, cycled
    std::vector<std::int32_t> targets;
  };
  const Logits logits[] = {
      {3, {0.1, 2.0, -1.0}, {0, 1, 2}},
      {4, {-1.0e308, 1.46e308, 0.0, 3.0}, {0, 3}},
      {1, {5.0}, {0}},
      {0, {}, {0}},  // no classes: refused
      {2, {nan, 1.0}, {-1, 2, std::numeric_limits<std::int32_t>::max()}},
  };
  struct Geometry {
    double yaw, x, f, depth;
  };
  const Geometry geometry[] = {
      {0.3, 120.0, 721.5377, 25.0}, {-2.9, -600.0, 721.5377, 4.0}, {6.283185307179586, 0.0, 1.0, 0.0},
      {1e300, 3.0, 0.0, 10.0},      {nan, -0.0, -500.0, inf},      {-1e300, inf, nan, -7.0},
  };
  std::size_t k = 0;
  for (const Arrays& arr : arrays)
    for (const Logits& lg : logits) {
      const std::size_t n = arr.a.size() / 3;
      planview_fuzz::Seed seed;
      seed.in_range(std::int64_t(n), 0, 12);
      for (std::size_t i = 0; i < 3 * n; ++i) seed.any_double(arr.a[i], 40).any_double(arr.b[i], 40);
      seed.in_range(lg.k, 0, 4);
      for (std::size_t i = 0; i < n * std::size_t(lg.k); ++i) seed.any_double(lg.values[i % lg.values.size()], 200);
      for (std::size_t i = 0; i < n; ++i) seed.gated_int32(lg.targets[i % lg.targets.size()], 0, 3);
      const Geometry& g = geometry[k++ % 6];
      seed.any_double(g.yaw, 8).any_double(g.x, 40).any_double(g.f, 40).any_double(g.depth, 40);
      seeds.push_back(seed);
    }
}
