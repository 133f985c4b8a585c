// render_coverage (exact anti-aliased coverage) against a brute-force reference:
// Sutherland-Hodgman clipping, in long double, of the box (corners from the
// documented formula [x, y] + R(yaw) [+-w/2, +-l/2]) against every pixel square,
// then the shoelace area. Random grids and boxes from raster_helpers.hpp (slivers,
// sub-pixel boxes, boxes on pixel centres and grid edges, boxes larger than the grid,
// all yaws), float and double boxes, float, double and uint8 outputs; hand-computed
// combine semantics; area sums; preconditions.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include <catch2/catch.hpp>

#include "planview/raster/coverage.hpp"
#include "raster_helpers.hpp"

using namespace pvtest;

namespace {

struct Pt {
  long double u, v;
};

/// The box's corners in pixel units u = (X - x0) / sx, v = (y1 - Y) / sy (pixel (r, c) = [c, c+1] x [r, r+1]).
template <typename T>
std::vector<Pt> pixel_corners(const planview::Box<T>& b, const planview::PlanGrid<T>& g) {
  const long double x = b.x, y = b.y, yaw = b.yaw, hw = static_cast<long double>(b.width) / 2,
                    hl = static_cast<long double>(b.length) / 2;
  const long double c = std::cos(yaw), s = std::sin(yaw);
  const long double x0 = g.x0, y1 = g.y1;
  const long double sx = (static_cast<long double>(g.x1) - x0) / static_cast<long double>(g.width);
  const long double sy = (y1 - static_cast<long double>(g.y0)) / static_cast<long double>(g.height);
  const long double a[4] = {hw, -hw, -hw, hw}, bb[4] = {hl, hl, -hl, -hl};
  std::vector<Pt> p;
  for (int k = 0; k < 4; ++k)
    p.push_back({(x + c * a[k] - s * bb[k] - x0) / sx, (y1 - (y + s * a[k] + c * bb[k])) / sy});
  return p;
}

/// Keeps the part of polygon `in` with sign * (coordinate - limit) >= 0 (axis 0: u, 1: v).
std::vector<Pt> clip_half_plane(const std::vector<Pt>& in, int axis, long double limit, long double sign) {
  std::vector<Pt> out;
  const std::size_t n = in.size();
  auto val = [&](const Pt& p) { return sign * ((axis == 0 ? p.u : p.v) - limit); };
  for (std::size_t i = 0; i < n; ++i) {
    const Pt& a = in[i];
    const Pt& b = in[(i + 1) % n];
    const long double da = val(a), db = val(b);
    if (da >= 0) out.push_back(a);
    if ((da >= 0) != (db >= 0)) {
      const long double t = da / (da - db);
      out.push_back({a.u + t * (b.u - a.u), a.v + t * (b.v - a.v)});
    }
  }
  return out;
}

long double polygon_area(const std::vector<Pt>& p) {
  long double twice = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Pt& a = p[i];
    const Pt& b = p[(i + 1) % p.size()];
    twice += a.u * b.v - b.u * a.v;
  }
  return std::fabs(twice) / 2;
}

/// The exact coverage of every pixel of the H x W grid by one box, in long double.
template <typename T>
std::vector<long double> reference_coverage(const planview::Box<T>& b, const planview::PlanGrid<T>& g) {
  std::vector<long double> cov(static_cast<std::size_t>(g.num_pixels()), 0.0L);
  const std::vector<Pt> quad = pixel_corners(b, g);
  long double umin = quad[0].u, umax = quad[0].u, vmin = quad[0].v, vmax = quad[0].v;
  for (const Pt& p : quad) {
    umin = std::min(umin, p.u);
    umax = std::max(umax, p.u);
    vmin = std::min(vmin, p.v);
    vmax = std::max(vmax, p.v);
  }
  auto clamp_to = [](long double v, std::int64_t hi) {
    return static_cast<std::int64_t>(std::min(static_cast<long double>(hi), std::max(0.0L, v)));
  };
  const std::int64_t r0 = clamp_to(std::floor(vmin) - 1, g.height), r1 = clamp_to(std::ceil(vmax) + 1, g.height);
  const std::int64_t c0 = clamp_to(std::floor(umin) - 1, g.width), c1 = clamp_to(std::ceil(umax) + 1, g.width);
  for (std::int64_t r = r0; r < r1; ++r) {
    // Clip to the row strip once, then to each column.
    const std::vector<Pt> strip = clip_half_plane(clip_half_plane(quad, 1, static_cast<long double>(r), 1), 1,
                                                  static_cast<long double>(r + 1), -1);
    if (strip.size() < 3) continue;
    for (std::int64_t c = c0; c < c1; ++c) {
      const std::vector<Pt> cell = clip_half_plane(clip_half_plane(strip, 0, static_cast<long double>(c), 1), 0,
                                                   static_cast<long double>(c + 1), -1);
      if (cell.size() >= 3) cov[static_cast<std::size_t>(r * g.width + c)] = polygon_area(cell);
    }
  }
  return cov;
}

template <typename Out>
long double as_ld(Out v) {
  return static_cast<long double>(v);
}

/// The tolerance on one pixel for output type Out: float rounding, or double's.
template <typename Out>
long double tolerance() {
  return std::is_same<Out, float>::value ? 1e-5L : 1e-9L;
}

template <typename T, typename Out>
void check_random_boxes(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  long double worst = 0;
  std::string worst_what;
  std::int64_t partial = 0, full = 0, compared = 0;
  for (int gi = 0; gi < 400; ++gi) {
    const planview::PlanGrid<T> g = random_grid<T>(rng, 48);
    for (int bi = 0; bi < 5; ++bi) {
      const planview::Box<T> b = random_box<T>(rng, g);
      const T flat[5] = {b.x, b.y, b.yaw, b.length, b.width};
      const std::int32_t cls = 0;
      const std::vector<long double> ref = reference_coverage(b, g);
      std::vector<Out> out(static_cast<std::size_t>(g.num_pixels()), Out(7));
      planview::render_coverage(flat, &cls, 1, g, 1, out.data());
      for (std::size_t i = 0; i < ref.size(); ++i) {
        const long double got = as_ld(out[i]);
        const long double err = std::fabs(got - ref[i]);
        ++compared;
        partial += ref[i] > 1e-6L && ref[i] < 1 - 1e-6L;
        full += ref[i] >= 1 - 1e-6L;
        if (!(err <= worst)) {
          worst = std::isnan(static_cast<double>(err)) ? 1e9L : err;
          worst_what = describe(g) + " " + describe(b) + " pixel " + std::to_string(i) + " got " +
                       std::to_string(static_cast<double>(got)) + " expected " +
                       std::to_string(static_cast<double>(ref[i]));
        }
      }
    }
  }
  if (std::getenv("PVTEST_STATS"))
    WARN("worst error " << static_cast<double>(worst) << " of " << compared << " pixels");
  INFO("worst error " << static_cast<double>(worst) << " at " << worst_what);
  CHECK(worst <= tolerance<Out>());
  // The comparison was meaningful: many partial and many full pixels.
  CHECK(partial > compared / 100);
  CHECK(full > compared / 100);
}

}  // namespace

TEMPLATE_TEST_CASE("render_coverage matches exact polygon clipping on random boxes", "[coverage]", float, double) {
  using T = TestType;
  const std::uint64_t seed = std::is_same<T, float>::value ? 5005 : 6006;
  SECTION("float output") { check_random_boxes<T, float>(seed); }
  SECTION("double output") { check_random_boxes<T, double>(seed + 1); }
}

TEMPLATE_TEST_CASE("render_coverage to uint8 is round(255 * coverage)", "[coverage]", float, double) {
  using T = TestType;
  std::mt19937_64 rng(7007);
  std::int64_t compared = 0, ties = 0, mismatches = 0, nonzero = 0;
  for (int gi = 0; gi < 300; ++gi) {
    const planview::PlanGrid<T> g = random_grid<T>(rng, 100);
    const planview::Box<T> b = random_box<T>(rng, g);
    const T flat[5] = {b.x, b.y, b.yaw, b.length, b.width};
    const std::int32_t cls = 1;
    const std::vector<long double> ref = reference_coverage(b, g);
    const std::size_t plane = ref.size();
    std::vector<std::uint8_t> out(2 * plane, std::uint8_t(7));
    planview::render_coverage(flat, &cls, 1, g, 2, out.data());
    for (std::size_t i = 0; i < plane; ++i) {
      ++compared;
      CHECK(out[i] == 0);  // channel 0 has no boxes
      const long double scaled = 255 * ref[i];
      if (std::fabs(scaled - std::floor(scaled) - 0.5L) < 1e-6L) {
        ++ties;  // round-half cases depend on the last bit
        continue;
      }
      const long double expected = std::floor(scaled + 0.5L);
      nonzero += expected > 0;
      mismatches += static_cast<long double>(out[plane + i]) != expected;
    }
  }
  CHECK(mismatches == 0);
  CHECK(ties * 1000 < compared);
  CHECK(nonzero > compared / 50);
}

TEST_CASE("render_coverage with many overlapping boxes, beyond the cached chunk and across tiles", "[coverage]") {
  // 300 boxes (more than the 128 set up once) on a grid wider than one 2048-pixel tile.
  std::mt19937_64 rng(8008);
  const planview::PlanGridd g(7, 2500, 0.0, 2500.0, 0.0, 7.0);
  std::uniform_real_distribution<double> ux(-5, 2505), uy(-1, 8), uyaw(0, 7), usize(0.3, 9);
  std::vector<double> flat;
  std::vector<std::int32_t> cls;
  for (int i = 0; i < 300; ++i) {
    flat.insert(flat.end(), {ux(rng), uy(rng), uyaw(rng), usize(rng), usize(rng)});
    cls.push_back(std::int32_t(i % 2));
  }
  for (planview::CoverageCombine combine : {planview::CoverageCombine::sum, planview::CoverageCombine::max}) {
    std::vector<long double> expected(static_cast<std::size_t>(2 * g.num_pixels()), 0.0L);
    for (std::size_t i = 0; i < cls.size(); ++i) {
      const planview::Boxd b{flat[5 * i], flat[5 * i + 1], flat[5 * i + 2], flat[5 * i + 3], flat[5 * i + 4]};
      const std::vector<long double> ref = reference_coverage(b, g);
      long double* ch = expected.data() + g.num_pixels() * cls[i];
      for (std::size_t p = 0; p < ref.size(); ++p)
        ch[p] = combine == planview::CoverageCombine::sum ? std::min(1.0L, ch[p] + ref[p]) : std::max(ch[p], ref[p]);
    }
    std::vector<float> outf(expected.size(), 7.0f);
    std::vector<double> outd(expected.size(), 7.0);
    planview::render_coverage(flat.data(), cls.data(), cls.size(), g, 2, outf.data(), combine);
    planview::render_coverage(flat.data(), cls.data(), cls.size(), g, 2, outd.data(), combine);
    long double worst_f = 0, worst_d = 0;
    for (std::size_t p = 0; p < expected.size(); ++p) {
      worst_f = std::max(worst_f, std::fabs(outf[p] - expected[p]));
      worst_d = std::max(worst_d, std::fabs(outd[p] - expected[p]));
    }
    CHECK(worst_f <= 1e-5L);
    CHECK(worst_d <= 1e-9L);
    std::vector<std::uint8_t> out(expected.size(), std::uint8_t(7));
    planview::render_coverage(flat.data(), cls.data(), cls.size(), g, 2, out.data(), combine);
    std::int64_t mismatches = 0, ties = 0;
    for (std::size_t p = 0; p < out.size(); ++p) {
      const long double scaled = 255 * expected[p];
      if (std::fabs(scaled - std::floor(scaled) - 0.5L) < 1e-6L) {
        ++ties;
        continue;
      }
      mismatches += static_cast<long double>(out[p]) != std::floor(scaled + 0.5L);
    }
    CHECK(mismatches == 0);
    CHECK(ties * 1000 < static_cast<std::int64_t>(out.size()));
  }
}

TEMPLATE_TEST_CASE("render_coverage: a box inside the grid sums to its area in pixels", "[coverage]", float, double) {
  using T = TestType;
  std::mt19937_64 rng(9009);
  std::uniform_real_distribution<double> unit(0, 1);
  const planview::PlanGrid<T> g(40, 56, T(-3.5), T(3.5), T(1), T(6));  // 0.125 m pixels
  for (int i = 0; i < 500; ++i) {
    const double length = 0.01 + 2 * unit(rng), width = 0.01 + 2 * unit(rng);
    const double margin = 0.5 * std::hypot(length, width) + 1e-3;
    const T box[5] = {T(-3.5 + margin + (7 - 2 * margin) * unit(rng)), T(1 + margin + (5 - 2 * margin) * unit(rng)),
                      T(7 * unit(rng)), T(length), T(width)};
    const std::int32_t cls = 0;
    std::vector<double> out(static_cast<std::size_t>(g.num_pixels()));
    planview::render_coverage(box, &cls, 1, g, 1, out.data());
    long double sum = 0;
    for (double v : out) sum += v;
    const long double expected = static_cast<long double>(box[3]) * box[4] / (0.125L * 0.125L);
    CHECK(std::fabs(sum - expected) <= 1e-9L * (1 + expected));
  }
}

TEST_CASE("render_coverage combines boxes of one class by saturating sum or max", "[coverage]") {
  // 1 m pixels over [0, 4) x [0, 4); row 0 is Y in [3, 4]. Box A covers X [0.5, 2.5], Y [2, 3]
  // (row 1); box B covers X [1.5, 3.5], Y [2.75, 3] (row 1, a quarter of its height).
  const planview::PlanGridd g(4, 4, 0.0, 4.0, 0.0, 4.0);
  const double boxes[10] = {1.5, 2.5, 0.0, 1.0, 2.0, 2.5, 2.875, 0.0, 0.25, 2.0};
  const std::int32_t same[2] = {0, 0}, split[2] = {0, 1};
  // Row 1 by hand: A = [0.5, 1, 0.5, 0], B = [0, 0.125, 0.25, 0.125]; column 1 saturates under sum.
  const double sum_row[4] = {0.5, 1.0, 0.75, 0.125}, max_row[4] = {0.5, 1.0, 0.5, 0.125};
  const double a_row[4] = {0.5, 1.0, 0.5, 0.0}, b_row[4] = {0.0, 0.125, 0.25, 0.125};
  std::vector<double> out(32, -1.0);
  planview::render_coverage(boxes, same, 2, g, 2, out.data());
  for (int c = 0; c < 4; ++c) CHECK(out[4 + c] == Approx(sum_row[c]).margin(1e-12));
  planview::render_coverage(boxes, same, 2, g, 2, out.data(), planview::CoverageCombine::max);
  for (int c = 0; c < 4; ++c) CHECK(out[4 + c] == Approx(max_row[c]).margin(1e-12));
  planview::render_coverage(boxes, split, 2, g, 2, out.data(), planview::CoverageCombine::max);
  for (int c = 0; c < 4; ++c) {
    CHECK(out[4 + c] == Approx(a_row[c]).margin(1e-12));
    CHECK(out[16 + 4 + c] == Approx(b_row[c]).margin(1e-12));
  }
  for (int i = 0; i < 32; ++i)
    if (i / 4 % 4 != 1) CHECK(out[i] == 0.0);
  // A box covering the whole grid several times over saturates at exactly 1 under sum.
  const double big[15] = {2, 2, 0.3, 50, 50, 2, 2, 1.1, 60, 60, 2, 2, 0, 10, 10};
  const std::int32_t zeros[3] = {0, 0, 0};
  std::vector<float> f(16);
  planview::render_coverage(big, zeros, 3, g, 1, f.data());
  for (float v : f) CHECK(v == 1.0f);
}

TEMPLATE_TEST_CASE("render_coverage is > 0 wherever render_boxes sets a pixel", "[coverage]", float, double) {
  using T = TestType;
  std::mt19937_64 rng(1212);
  std::int64_t set = 0, violations = 0;
  for (int gi = 0; gi < 300; ++gi) {
    const Scene<T> s = random_scene<T>(rng, 6, 48);
    std::vector<std::uint8_t> bin(s.size());
    std::vector<double> cov(s.size());
    planview::render_boxes(s.flat.data(), s.classes.data(), s.boxes.size(), s.grid, s.num_classes, bin.data());
    planview::render_coverage(s.flat.data(), s.classes.data(), s.boxes.size(), s.grid, s.num_classes, cov.data());
    for (std::size_t i = 0; i < bin.size(); ++i) {
      set += bin[i];
      violations += bin[i] && !(cov[i] > 0);
      CHECK((cov[i] >= 0 && cov[i] <= 1));
    }
  }
  CHECK(violations == 0);
  CHECK(set > 1000);
}

TEST_CASE("render_coverage rejects bad input before writing, like render_boxes", "[coverage]") {
  const planview::PlanGridd g(8, 8, 0.0, 8.0, 0.0, 8.0);
  const std::int32_t cls[2] = {0, 1};
  auto rejected = [&](const std::vector<double>& boxes, const std::int32_t* classes, int num_classes,
                      const std::string& needle, planview::CoverageCombine combine = planview::CoverageCombine::sum) {
    std::vector<float> out(static_cast<std::size_t>(64 * std::max(num_classes, 1)), -3.5f);
    std::vector<std::uint8_t> out8(out.size(), 7);
    require_invalid_argument(
        [&] {
          planview::render_coverage(boxes.data(), classes, boxes.size() / 5, g, num_classes, out.data(), combine);
        },
        needle);
    require_invalid_argument(
        [&] {
          planview::render_coverage(boxes.data(), classes, boxes.size() / 5, g, num_classes, out8.data(), combine);
        },
        needle);
    CHECK(std::all_of(out.begin(), out.end(), [](float v) { return v == -3.5f; }));
    CHECK(std::all_of(out8.begin(), out8.end(), [](std::uint8_t v) { return v == 7; }));
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  rejected({1, 1, 0, 1, 1, 2, 2, 0, nan, 1}, cls, 2, "boxes: row 1 is not finite");
  rejected({1, 1, 0, 1, 1, 2, 2, 0, 1, 0}, cls, 2, "boxes: row 1 has a length or width");
  rejected({1, 1, 0, -1, 1}, cls, 2, "boxes: row 0 has a length or width");
  rejected({1, 1, 0, 1, 1, 2, 2, 0, 1, 1}, cls, 1, "classes: id 1 at 1");
  rejected({1, 1, 0, 1, 1}, cls, 0, "num_classes");
  rejected({1, 1, 0, 1, 1}, cls, 2, "combine", static_cast<planview::CoverageCombine>(7));
  std::vector<float> out(64, -3.5f);
  planview::PlanGridd bad = g;
  bad.x1 = bad.x0;
  require_invalid_argument(
      [&] { planview::render_coverage(static_cast<const double*>(nullptr), cls, 0, bad, 1, out.data()); }, "x_range");
  CHECK(std::all_of(out.begin(), out.end(), [](float v) { return v == -3.5f; }));
}
