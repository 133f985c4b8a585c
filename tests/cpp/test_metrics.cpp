// metrics.hpp: depth_errors, orientation_score, dimension_score, perplexity.
// Expected values are worked out by hand (derivations in the comments) or computed by a
// long double transcription of the definitions written here, independent of metrics.hpp.
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <catch2/catch.hpp>

#include "planview/metrics.hpp"

namespace {

using LD = long double;

/// Runs f and requires std::invalid_argument whose message starts with "<name>:" and contains `needle`.
template <typename F>
void require_rejected(F&& f, const std::string& name, const std::string& needle = "") {
  bool threw = false;
  try {
    f();
  } catch (const std::invalid_argument& e) {
    threw = true;
    const std::string msg = e.what();
    INFO("message: " << msg);
    CHECK(msg.rfind(name + ":", 0) == 0);
    CHECK(msg.find(needle) != std::string::npos);
  }
  INFO("expected std::invalid_argument naming '" << name << "'");
  CHECK(threw);
}

/// Relative tolerance of a metric computed from T inputs: the final rounding to T plus the
/// accumulation in double (n terms, a few operations each).
template <typename T>
double rel_tol(std::size_t n) {
  return 8.0 * std::numeric_limits<T>::epsilon() + 16.0 * double(n) * std::numeric_limits<double>::epsilon();
}

// --- long double transcriptions of the definitions ------------------------------------

struct RefDepth {
  LD abs_rel, sq_rel, rmse, rmse_log, a1, a2, a3;
};

template <typename T>
RefDepth ref_depth(const std::vector<T>& pred, const std::vector<T>& gt) {
  LD s_abs = 0, s_sq = 0, s_se = 0, s_log = 0, n1 = 0, n2 = 0, n3 = 0;
  for (std::size_t i = 0; i < pred.size(); ++i) {
    const LD p = pred[i], g = gt[i];
    s_abs += std::fabs(p - g) / g;
    s_sq += (p - g) * (p - g) / g;
    s_se += (p - g) * (p - g);
    s_log += (std::log(p) - std::log(g)) * (std::log(p) - std::log(g));
    const LD r = p / g > g / p ? p / g : g / p;
    n1 += r < 1.25L ? 1 : 0;
    n2 += r < 1.25L * 1.25L ? 1 : 0;
    n3 += r < 1.25L * 1.25L * 1.25L ? 1 : 0;
  }
  const LD n = pred.size();
  return {s_abs / n, s_sq / n, std::sqrt(s_se / n), std::sqrt(s_log / n), n1 / n, n2 / n, n3 / n};
}

template <typename T>
LD ref_orientation(const std::vector<T>& p, const std::vector<T>& g) {
  LD s = 0;
  for (std::size_t i = 0; i < p.size(); ++i) s += (1 + std::cos(LD(p[i]) - LD(g[i]))) / 2;
  return s / p.size();
}

template <typename T>
LD ref_dimension(const std::vector<T>& p, const std::vector<T>& g) {
  LD s = 0;
  for (std::size_t i = 0; i < p.size() / 3; ++i) {
    const LD vp = LD(p[3 * i]) * p[3 * i + 1] * p[3 * i + 2];
    const LD vg = LD(g[3 * i]) * g[3 * i + 1] * g[3 * i + 2];
    s += vp < vg ? vp / vg : vg / vp;
  }
  return s / (p.size() / 3);
}

template <typename T>
LD ref_nll(const std::vector<T>& logits, std::size_t k, const std::vector<int>& targets) {
  LD s = 0;
  for (std::size_t i = 0; i < targets.size(); ++i) {
    // softmax probability of the target, directly (the logits here are moderate: no overflow in long double)
    LD z = 0;
    for (std::size_t j = 0; j < k; ++j) z += std::exp(LD(logits[i * k + j]));
    s += -std::log(std::exp(LD(logits[i * k + targets[i]])) / z);
  }
  return s / targets.size();
}

}  // namespace

// --- depth_errors -----------------------------------------------------------------------

TEMPLATE_TEST_CASE("metrics: depth_errors hand values", "[metrics]", float, double) {
  using T = TestType;
  // pairs (p, g):   d = p - g   |d|/g   d^2/g   d^2   (ln p - ln g)^2   max(p/g, g/p)
  //   (2, 1)          1           1       1       1     (ln 2)^2          2
  //   (3, 3)          0           0       0       0     0                 1
  //   (8, 4)          4           1       4      16     (ln 2)^2          2
  //   (1, 2)         -1         1/2     1/2       1     (ln 2)^2          2
  // abs_rel = 2.5 / 4 = 0.625, sq_rel = 5.5 / 4 = 1.375, rmse = sqrt(18 / 4) = 3 / sqrt(2),
  // rmse_log = sqrt(3 (ln 2)^2 / 4) = ln 2 * sqrt(3) / 2; only (3, 3) has a ratio below 1.25^3 = 1.953125,
  // so a1 = a2 = a3 = 1/4.
  const std::vector<T> pred = {2, 3, 8, 1}, gt = {1, 3, 4, 2};
  const planview::DepthErrors<T> e = planview::depth_errors(pred, gt);
  static_assert(std::is_same_v<decltype(e.abs_rel), T>);
  const double tol = rel_tol<T>(4);
  CHECK(e.abs_rel == Approx(0.625).epsilon(tol));
  CHECK(e.sq_rel == Approx(1.375).epsilon(tol));
  CHECK(e.rmse == Approx(3.0 / std::sqrt(2.0)).epsilon(tol));
  CHECK(e.rmse_log == Approx(std::log(2.0) * std::sqrt(3.0) / 2.0).epsilon(tol));
  CHECK(e.a1 == T(0.25));
  CHECK(e.a2 == T(0.25));
  CHECK(e.a3 == T(0.25));
}

TEMPLATE_TEST_CASE("metrics: depth_errors thresholds are strict and symmetric", "[metrics]", float, double) {
  using T = TestType;
  // With g = 64 the ratios are exact: 80/64 = 1.25, 100/64 = 1.5625 = 1.25^2, 125/64 = 1.953125 = 1.25^3,
  // and (64, 80) gives g/p = 1.25. A ratio equal to a threshold is not below it:
  //   (80, 64)  ratio 1.25      a1 no   a2 yes  a3 yes
  //   (100, 64) ratio 1.5625    a1 no   a2 no   a3 yes
  //   (125, 64) ratio 1.953125  a1 no   a2 no   a3 no
  //   (64, 80)  ratio 1.25      a1 no   a2 yes  a3 yes
  //   (64, 64)  ratio 1         a1 yes  a2 yes  a3 yes
  // a1 = 1/5, a2 = 3/5, a3 = 4/5.
  const std::vector<T> pred = {80, 100, 125, 64, 64}, gt = {64, 64, 64, 80, 64};
  const auto e = planview::depth_errors(pred, gt);
  CHECK(e.a1 == T(0.2));
  CHECK(e.a2 == T(0.6));
  CHECK(e.a3 == T(0.8));
  // Just inside each threshold counts.
  const T below = std::nextafter(T(80), T(0));
  const std::vector<T> p2 = {below}, g2 = {64};
  CHECK(planview::depth_errors(p2, g2).a1 == T(1));
}

TEMPLATE_TEST_CASE("metrics: depth_errors of a perfect prediction", "[metrics]", float, double) {
  using T = TestType;
  const std::vector<T> d = {T(0.5), T(7.25), T(80)};
  const auto e = planview::depth_errors(d, d);
  CHECK(e.abs_rel == T(0));
  CHECK(e.sq_rel == T(0));
  CHECK(e.rmse == T(0));
  CHECK(e.rmse_log == T(0));
  CHECK(e.a1 == T(1));
  CHECK(e.a2 == T(1));
  CHECK(e.a3 == T(1));
}

TEMPLATE_TEST_CASE("metrics: depth_errors on random depths against a long double transcription", "[metrics]", float,
                   double) {
  using T = TestType;
  std::mt19937_64 rng(20261213);
  std::uniform_real_distribution<double> depth(0.5, 80.0);
  std::normal_distribution<double> noise(0.0, 0.3);
  for (std::size_t n : {1u, 7u, 1000u}) {
    std::vector<T> pred, gt;
    for (std::size_t i = 0; i < n; ++i) {
      const double g = depth(rng);
      gt.push_back(T(g));
      pred.push_back(T(g * std::exp(noise(rng))));
    }
    const auto e = planview::depth_errors(pred.data(), gt.data(), n);
    const RefDepth r = ref_depth(pred, gt);
    const double tol = rel_tol<T>(n);
    INFO("n = " << n);
    CHECK(e.abs_rel == Approx(double(r.abs_rel)).epsilon(tol));
    CHECK(e.sq_rel == Approx(double(r.sq_rel)).epsilon(tol));
    CHECK(e.rmse == Approx(double(r.rmse)).epsilon(tol));
    CHECK(e.rmse_log == Approx(double(r.rmse_log)).epsilon(tol));
    CHECK(e.a1 == Approx(double(r.a1)).epsilon(tol));
    CHECK(e.a2 == Approx(double(r.a2)).epsilon(tol));
    CHECK(e.a3 == Approx(double(r.a3)).epsilon(tol));
  }
}

TEMPLATE_TEST_CASE("metrics: depth_errors rejects bad input naming the argument", "[metrics][errors]", float, double) {
  using T = TestType;
  const T nan = std::numeric_limits<T>::quiet_NaN(), inf = std::numeric_limits<T>::infinity();
  const std::vector<T> good = {1, 2, 3};
  const std::vector<T> empty;
  require_rejected([&] { planview::depth_errors(empty, empty); }, "pred", "empty");
  require_rejected([&] { planview::depth_errors(good.data(), good.data(), 0); }, "pred", "empty");
  require_rejected([&] { planview::depth_errors(good, std::vector<T>{1, 2}); }, "gt", "2 values, but pred has 3");
  require_rejected([&] { planview::depth_errors(std::vector<T>{1, 2}, good); }, "gt", "3 values, but pred has 2");
  require_rejected([&] { planview::depth_errors<T>(nullptr, good.data(), 3); }, "pred", "null");
  require_rejected([&] { planview::depth_errors<T>(good.data(), nullptr, 3); }, "gt", "null");
  for (T bad : {nan, inf, -inf, T(0), T(-1), T(-0.0)}) {
    INFO("bad value " << bad);
    require_rejected([&] { planview::depth_errors(std::vector<T>{1, bad, 3}, good); }, "pred", "element 1");
    require_rejected([&] { planview::depth_errors(good, std::vector<T>{1, 2, bad}); }, "gt", "element 2");
  }
  // Sizes are checked before values.
  require_rejected([&] { planview::depth_errors(std::vector<T>{0}, good); }, "gt", "pred has 1");
  require_rejected([&] { planview::depth_errors(good, std::vector<T>{1, 0, 3}); }, "gt", "depths must be positive");
}

// --- orientation_score ------------------------------------------------------------------

TEMPLATE_TEST_CASE("metrics: orientation_score hand values", "[metrics]", float, double) {
  using T = TestType;
  const T pi = T(3.14159265358979323846L);
  // d = pred - gt:  0 -> (1 + 1)/2 = 1;  pi/2 -> (1 + 0)/2 = 1/2;  pi -> (1 - 1)/2 = 0;  pi/3 -> (1 + 1/2)/2 = 3/4;
  // mean = (1 + 1/2 + 0 + 3/4) / 4 = 9/16 = 0.5625.
  const std::vector<T> pred = {T(0), pi / 2, pi, pi / 3}, gt = {0, 0, 0, 0};
  const T os = planview::orientation_score(pred, gt);
  static_assert(std::is_same_v<decltype(os), const T>);
  CHECK(os == Approx(0.5625).epsilon(rel_tol<T>(4)).margin(1e-7));
  // Periodic: 2 pi apart is a perfect match, -pi/2 against pi/2 is opposite.
  CHECK(planview::orientation_score(std::vector<T>{2 * pi + T(0.25)}, std::vector<T>{T(0.25)}) ==
        Approx(1.0).epsilon(rel_tol<T>(1)));
  CHECK(planview::orientation_score(std::vector<T>{-pi / 2}, std::vector<T>{pi / 2}) == Approx(0.0).margin(1e-7));
  // Symmetric in its arguments.
  CHECK(planview::orientation_score(gt, pred) == os);
}

TEMPLATE_TEST_CASE("metrics: orientation_score on random yaws against a long double transcription", "[metrics]", float,
                   double) {
  using T = TestType;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> yaw(-10.0, 10.0);
  for (std::size_t n : {1u, 5u, 1000u}) {
    std::vector<T> p, g;
    for (std::size_t i = 0; i < n; ++i) {
      p.push_back(T(yaw(rng)));
      g.push_back(T(yaw(rng)));
    }
    INFO("n = " << n);
    CHECK(planview::orientation_score(p.data(), g.data(), n) ==
          Approx(double(ref_orientation(p, g))).epsilon(rel_tol<T>(n)).margin(1e-12));
  }
}

TEMPLATE_TEST_CASE("metrics: orientation_score rejects bad input naming the argument", "[metrics][errors]", float,
                   double) {
  using T = TestType;
  const T nan = std::numeric_limits<T>::quiet_NaN(), inf = std::numeric_limits<T>::infinity();
  const std::vector<T> good = {0, 1}, empty;
  require_rejected([&] { planview::orientation_score(empty, empty); }, "pred_yaw", "empty");
  require_rejected([&] { planview::orientation_score(good, std::vector<T>{0}); }, "gt_yaw", "pred_yaw has 2");
  require_rejected([&] { planview::orientation_score<T>(good.data(), nullptr, 2); }, "gt_yaw", "null");
  for (T bad : {nan, inf, -inf}) {
    require_rejected([&] { planview::orientation_score(std::vector<T>{bad, 0}, good); }, "pred_yaw", "element 0");
    require_rejected([&] { planview::orientation_score(good, std::vector<T>{0, bad}); }, "gt_yaw", "element 1");
  }
  // Negative yaws are fine.
  CHECK(planview::orientation_score(std::vector<T>{-1}, std::vector<T>{-1}) == T(1));
}

// --- dimension_score --------------------------------------------------------------------

TEMPLATE_TEST_CASE("metrics: dimension_score hand values", "[metrics]", float, double) {
  using T = TestType;
  // rows (l, w, h):  pred (2, 1, 1) V = 2 vs gt (1, 1, 1) V = 1  -> min(2, 1/2) = 1/2
  //                  pred (1, 2, 3) V = 6 vs gt (3, 2, 1) V = 6  -> 1 (only the volume counts)
  //                  pred (1, 1, 1) V = 1 vs gt (2, 2, 2) V = 8  -> 1/8
  // mean = (1/2 + 1 + 1/8) / 3 = (13/8) / 3 = 13/24.
  const std::vector<T> pred = {2, 1, 1, 1, 2, 3, 1, 1, 1}, gt = {1, 1, 1, 3, 2, 1, 2, 2, 2};
  const T dim = planview::dimension_score(pred, gt);
  static_assert(std::is_same_v<decltype(dim), const T>);
  CHECK(dim == Approx(13.0 / 24.0).epsilon(rel_tol<T>(3)));
  CHECK(planview::dimension_score(gt, pred) == dim);  // symmetric
  CHECK(planview::dimension_score(pred.data(), pred.data(), 3) == T(1));
}

TEMPLATE_TEST_CASE("metrics: dimension_score of extreme sizes", "[metrics]", float, double) {
  using T = TestType;
  // Volumes whose product leaves T's range (float: (1e30)^3 = 1e90; double: (1e200)^3 overflows even
  // double, (1e-110)^3 underflows it): pred doubles one side, so the ratio is exactly 1/2.
  const T big = std::is_same_v<T, float> ? T(1e30) : T(1e200);
  const T small = std::is_same_v<T, float> ? T(1e-30) : T(1e-110);
  for (T s : {big, small}) {
    INFO("side " << s);
    const std::vector<T> pred = {2 * s, s, s}, gt = {s, s, s};
    CHECK(planview::dimension_score(pred, gt) == Approx(0.5).epsilon(rel_tol<T>(1)));
    CHECK(planview::dimension_score(gt, pred) == Approx(0.5).epsilon(rel_tol<T>(1)));
  }
  // Mixed: a huge box against a tiny one scores (essentially) 0 and never NaN.
  const std::vector<T> huge = {big, big, big}, tiny = {small, small, small};
  const T d = planview::dimension_score(huge, tiny);
  CHECK(d >= T(0));
  CHECK(d < T(1e-30));
}

TEMPLATE_TEST_CASE("metrics: dimension_score on random sizes against a long double transcription", "[metrics]", float,
                   double) {
  using T = TestType;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> side(0.3, 5.0);
  for (std::size_t n : {1u, 4u, 500u}) {
    std::vector<T> p, g;
    for (std::size_t i = 0; i < 3 * n; ++i) {
      p.push_back(T(side(rng)));
      g.push_back(T(side(rng)));
    }
    INFO("n = " << n);
    CHECK(planview::dimension_score(p.data(), g.data(), n) ==
          Approx(double(ref_dimension(p, g))).epsilon(rel_tol<T>(n)));
  }
}

TEMPLATE_TEST_CASE("metrics: dimension_score rejects bad input naming the argument", "[metrics][errors]", float,
                   double) {
  using T = TestType;
  const T nan = std::numeric_limits<T>::quiet_NaN(), inf = std::numeric_limits<T>::infinity();
  const std::vector<T> good = {1, 2, 3, 4, 5, 6}, empty;
  require_rejected([&] { planview::dimension_score(empty, empty); }, "pred_lwh", "empty");
  require_rejected([&] { planview::dimension_score(std::vector<T>{1, 2}, good); }, "pred_lwh", "multiple of 3");
  require_rejected([&] { planview::dimension_score(good, std::vector<T>{1, 2, 3, 4}); }, "gt_lwh", "multiple of 3");
  require_rejected([&] { planview::dimension_score(good, std::vector<T>{1, 2, 3}); }, "gt_lwh", "pred_lwh has 6");
  require_rejected([&] { planview::dimension_score<T>(nullptr, good.data(), 2); }, "pred_lwh", "null");
  for (T bad : {nan, inf, -inf, T(0), T(-2)}) {
    INFO("bad value " << bad);
    require_rejected(
        [&] {
          planview::dimension_score(std::vector<T>{1, 2, 3, 4, bad, 6}, good);
        },
        "pred_lwh", "element 4");
    require_rejected(
        [&] {
          planview::dimension_score(good, std::vector<T>{bad, 2, 3, 4, 5, 6});
        },
        "gt_lwh", "element 0");
  }
  require_rejected(
      [&] {
        planview::dimension_score(good, std::vector<T>{1, 2, 3, 4, 0, 6});
      },
      "gt_lwh", "dimensions must be positive");
}

// --- perplexity -------------------------------------------------------------------------

TEMPLATE_TEST_CASE("metrics: perplexity hand values", "[metrics]", float, double) {
  using T = TestType;
  // K = 2. Row [ln 3, 0]: softmax = (3/4, 1/4); target 0 -> -ln(3/4) = ln(4/3); target 1 -> ln 4.
  // Row [0, 0]: softmax = (1/2, 1/2); target 1 -> ln 2.
  // mean = (ln(4/3) + ln 4 + ln 2) / 3 = ln(32/3) / 3.
  const T l3 = T(std::log(3.0L));
  const std::vector<T> logits = {l3, 0, l3, 0, 0, 0};
  const std::vector<int> targets = {0, 1, 1};
  const T nll = planview::perplexity(logits, 2, targets);
  static_assert(std::is_same_v<decltype(nll), const T>);
  CHECK(nll == Approx(double(std::log(32.0L / 3.0L) / 3.0L)).epsilon(rel_tol<T>(3)));
  // K = 4, all logits equal: -ln(1/4) = ln 4 for any target; textbook perplexity exp(ln 4) = 4 choices.
  const std::vector<T> flat = {T(0.7), T(0.7), T(0.7), T(0.7)};
  CHECK(std::exp(double(planview::perplexity(flat, 4, std::vector<int>{3}))) == Approx(4.0).epsilon(rel_tol<T>(1)));
  // K = 1: the only action has probability 1.
  CHECK(planview::perplexity(std::vector<T>{T(-5), T(12)}, 1, std::vector<int>{0, 0}) == T(0));
  // Adding a constant to a row changes nothing: [ln 3 + 100, 100] target 1 -> ln 4.
  const std::vector<T> shifted = {l3 + T(100), T(100)};
  CHECK(planview::perplexity(shifted, 2, std::vector<int>{1}) == Approx(double(std::log(4.0L))).epsilon(1e-5));
}

TEST_CASE("metrics: perplexity of logits near the largest doubles", "[metrics]") {
  // Found by fuzz_metrics_geometry: row [-1.0046742964537992e308, 1.4606258664315222e308, 0] with
  // target 0 has the term m - logit = 2.4652...e308, beyond double, though the mean over two rows is
  // not. Hand value: ((1.4606258664315222e308 + 1.0046742964537992e308) + ln(1 + 2 e^-1.46e308)
  // + ln 3) / 2, where ln(1 + ...) and ln 3 vanish next to 1e308.
  const std::vector<double> logits = {-1.0046742964537992e308, 1.4606258664315222e308, 0, 0, 0, 0};
  const double mean = planview::perplexity(logits, 3, std::vector<int>{0, 0});
  const long double want = (1.4606258664315222e308L + 1.0046742964537992e308L) / 2;
  CHECK(std::isfinite(mean));
  CHECK(mean == Approx(double(want)).epsilon(1e-15));
  // Twelve rows, every other one with that term and the rest [0, 0] (ln 2): the plain sum overflows,
  // the mean, half the term, does not.
  std::vector<double> twelve;
  for (int i = 0; i < 6; ++i) twelve.insert(twelve.end(), {-1.0046742964537992e308, 1.4606258664315222e308, 0, 0});
  const double mean12 = planview::perplexity(twelve, 2, std::vector<int>(12, 0));
  CHECK(std::isfinite(mean12));
  CHECK(mean12 == Approx(double(want)).epsilon(1e-15));
  // A mean beyond double's range is +inf: one row [-1.7e308, 1.7e308], target 0, mean 3.4e308.
  CHECK(planview::perplexity(std::vector<double>{-1.7e308, 1.7e308}, 2, std::vector<int>{0}) ==
        std::numeric_limits<double>::infinity());
  // float logits accumulate in double: [-3e38, 3e38] (spread 6e38 > FLT_MAX) has mean 6e38, +inf in float.
  CHECK(planview::perplexity(std::vector<float>{-3e38f, 3e38f}, 2, std::vector<int>{0}) ==
        std::numeric_limits<float>::infinity());
}

TEMPLATE_TEST_CASE("metrics: perplexity is computed stably", "[metrics]", float, double) {
  using T = TestType;
  // [1000, 0]: exp(1000) overflows even double. Target 1: -ln(e^0 / (e^1000 + 1)) = 1000 + ln(1 + e^-1000),
  // which is 1000 in T; target 0: ln(1 + e^-1000) = 0 in T.
  const std::vector<T> big = {1000, 0};
  CHECK(planview::perplexity(big, 2, std::vector<int>{1}) == T(1000));
  CHECK(planview::perplexity(big, 2, std::vector<int>{0}) == T(0));
  // [-1000, -1000]: exp underflows to 0 naively; the answer is ln 2.
  CHECK(planview::perplexity(std::vector<T>{-1000, -1000}, 2, std::vector<int>{0}) ==
        Approx(std::log(2.0)).epsilon(rel_tol<T>(1)));
  // [1e6, 1e6]: the target is the maximum; ln 2 exactly up to rounding, no cancellation against 1e6
  // (in float, 1e6 + ln 2 - 1e6 would be 0.6875).
  CHECK(planview::perplexity(std::vector<T>{T(1e6), T(1e6)}, 2, std::vector<int>{1}) ==
        Approx(std::log(2.0)).epsilon(rel_tol<T>(1)));
  // Huge logits, finite in T: [1e30, 0] target 1 -> 1e30.
  CHECK(planview::perplexity(std::vector<T>{T(1e30), 0}, 2, std::vector<int>{1}) == T(1e30));
}

TEMPLATE_TEST_CASE("metrics: perplexity on random logits against a long double transcription", "[metrics]", float,
                   double) {
  using T = TestType;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> logit(0.0, 3.0);
  for (std::size_t k : {1u, 2u, 9u}) {
    for (std::size_t n : {1u, 64u}) {
      std::vector<T> logits;
      std::vector<int> targets;
      std::uniform_int_distribution<int> pick(0, int(k) - 1);
      for (std::size_t i = 0; i < n * k; ++i) logits.push_back(T(logit(rng)));
      for (std::size_t i = 0; i < n; ++i) targets.push_back(pick(rng));
      INFO("n = " << n << ", k = " << k);
      CHECK(planview::perplexity(logits.data(), n, k, targets.data()) ==
            Approx(double(ref_nll(logits, k, targets))).epsilon(rel_tol<T>(n * k)).margin(1e-12));
    }
  }
}

TEMPLATE_TEST_CASE("metrics: perplexity takes any integer target type", "[metrics]", float, double) {
  using T = TestType;
  // Row [ln 3, 0] target 0 -> ln(4/3) (see the hand values above).
  const std::vector<T> logits = {T(std::log(3.0L)), 0};
  const double expected = double(std::log(4.0L / 3.0L));
  const std::int8_t t8 = 0;
  const std::uint16_t t16 = 0;
  const std::int64_t t64 = 0;
  const std::uint64_t tu64 = 0;
  CHECK(planview::perplexity(logits.data(), 1, 2, &t8) == Approx(expected).epsilon(rel_tol<T>(2)));
  CHECK(planview::perplexity(logits.data(), 1, 2, &t16) == Approx(expected).epsilon(rel_tol<T>(2)));
  CHECK(planview::perplexity(logits.data(), 1, 2, &t64) == Approx(expected).epsilon(rel_tol<T>(2)));
  CHECK(planview::perplexity(logits.data(), 1, 2, &tu64) == Approx(expected).epsilon(rel_tol<T>(2)));
}

TEMPLATE_TEST_CASE("metrics: perplexity rejects bad input naming the argument", "[metrics][errors]", float, double) {
  using T = TestType;
  const T nan = std::numeric_limits<T>::quiet_NaN(), inf = std::numeric_limits<T>::infinity();
  const std::vector<T> logits = {0, 1, 2, 3, 4, 5};  // 2 x 3
  const std::vector<int> good = {0, 2}, empty_t;
  const std::vector<T> empty_l;
  require_rejected([&] { planview::perplexity(empty_l, 3, empty_t); }, "logits", "empty");
  require_rejected([&] { planview::perplexity(empty_l, 0, good); }, "logits", "k == 0");
  require_rejected([&] { planview::perplexity(logits.data(), 2, 0, good.data()); }, "logits", "k == 0");
  require_rejected([&] { planview::perplexity(logits, 3, std::vector<int>{0}); }, "logits", "targets has 1");
  require_rejected([&] { planview::perplexity(logits, 2, good); }, "logits", "6 values");
  require_rejected([&] { planview::perplexity<T, int>(logits.data(), 2, 3, nullptr); }, "targets", "null");
  require_rejected([&] { planview::perplexity<T, int>(nullptr, 2, 3, good.data()); }, "logits", "null");
  for (T bad : {nan, inf, -inf}) {
    std::vector<T> l = logits;
    l[4] = bad;
    require_rejected([&] { planview::perplexity(l, 3, good); }, "logits", "element 4");
  }
  require_rejected([&] { planview::perplexity(logits, 3, std::vector<int>{0, 3}); }, "targets", "element 1 = 3");
  require_rejected([&] { planview::perplexity(logits, 3, std::vector<int>{-1, 0}); }, "targets", "element 0 = -1");
  const std::uint64_t huge[2] = {0, std::numeric_limits<std::uint64_t>::max()};
  require_rejected([&] { planview::perplexity(logits.data(), 2, 3, huge); }, "targets", "outside [0, 3)");
}
