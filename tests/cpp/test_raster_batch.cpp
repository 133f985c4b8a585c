// render_batch (many frames, several threads), the SIMD backend dispatch, and the
// accuracy of the span setup's fast sine and cosine.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "raster_helpers.hpp"

using namespace pvtest;

TEMPLATE_TEST_CASE("render_batch: each frame is render_boxes of its own boxes, and matches the reference",
                   "[raster][batch]", float, double) {
  using T = TestType;
  std::mt19937_64 rng(std::is_same<T, float>::value ? 11011 : 12012);
  Stats st;
  for (int trial = 0; trial < 40; ++trial) {
    const Scene<T> s = random_scene<T>(rng, 30, 48);
    const std::int64_t batch = 1 + std::int64_t(rng() % 6);
    std::vector<std::int64_t> frame(s.boxes.size());
    for (auto& f : frame) f = std::int64_t(rng() % std::uint64_t(batch));
    const int threads[] = {1, 2, 0, 16};
    const int nthreads = threads[trial % 4];
    const std::size_t frame_size = s.size();
    std::vector<std::uint8_t> out(frame_size * static_cast<std::size_t>(batch), 9);
    planview::render_batch(s.flat.data(), s.classes.data(), frame.data(), s.boxes.size(), batch, s.grid, s.num_classes,
                           out.data(), nthreads);
    INFO(describe(s.grid) << ", " << s.boxes.size() << " boxes in " << batch << " frames on " << nthreads
                          << " threads");
    for (std::int64_t f = 0; f < batch; ++f) {
      Scene<T> mine;
      mine.grid = s.grid;
      mine.num_classes = s.num_classes;
      for (std::size_t i = 0; i < s.boxes.size(); ++i)
        if (frame[i] == f) mine.boxes.push_back(s.boxes[i]), mine.classes.push_back(s.classes[i]);
      mine.flat = flatten(mine.boxes);
      std::vector<std::uint8_t> want(frame_size, 5);
      planview::render_boxes(mine.flat.data(), mine.classes.data(), mine.boxes.size(), mine.grid, mine.num_classes,
                             want.data());
      const auto first = out.begin() + std::ptrdiff_t(frame_size) * f;
      CHECK(std::equal(want.begin(), want.end(), first));
      const auto ref = mine.reference();
      for (int k = 0; k < s.num_classes; ++k)
        compare_channel(out.data() + frame_size * std::size_t(f) + std::size_t(s.grid.num_pixels()) * std::size_t(k),
                        ref[k], s.grid.width, st, "frame " + std::to_string(f) + " channel " + std::to_string(k));
    }
  }
  report(st, "render_batch");
}

TEST_CASE("render_batch accepts frame indices of any integer type", "[raster][batch]") {
  std::mt19937_64 rng(13013);
  const Scene<double> s = random_scene<double>(rng, 20, 32);
  std::vector<std::int32_t> f32(s.boxes.size());
  for (auto& f : f32) f = std::int32_t(rng() % 3);
  const std::vector<std::int64_t> f64(f32.begin(), f32.end());
  const std::vector<std::uint16_t> fu16(f32.begin(), f32.end());
  std::vector<std::uint8_t> a(s.size() * 3), b(s.size() * 3), c(s.size() * 3);
  planview::render_batch(s.flat.data(), s.classes.data(), f32.data(), s.boxes.size(), 3, s.grid, s.num_classes,
                         a.data(), 2);
  planview::render_batch(s.flat.data(), s.classes.data(), f64.data(), s.boxes.size(), 3, s.grid, s.num_classes,
                         b.data(), 1);
  planview::render_batch(s.flat.data(), s.classes.data(), fu16.data(), s.boxes.size(), 3, s.grid, s.num_classes,
                         c.data(), 3);
  CHECK(a == b);
  CHECK(a == c);
}

TEST_CASE("render_batch rejects bad frame indices and batch sizes and writes nothing", "[raster][batch][errors]") {
  const planview::PlanGridd g(4, 4, 0, 4, 0, 4);
  const std::vector<double> boxes{1, 1, 0, 1, 1, 2, 2, 0, 1, 1};
  const std::vector<std::int32_t> cls{0, 0};
  auto rejected = [&](const std::int64_t* frames, std::int64_t batch, const std::string& needle) {
    Buffer<float> out(64, sentinel<float>());
    require_invalid_argument(
        [&] { planview::render_batch(boxes.data(), cls.data(), frames, 2, batch, g, 1, out.begin(), 2); }, needle);
    CHECK(all_sentinel(out));
    require_invalid_argument(
        [&] { planview::check_render_batch_args(boxes.data(), cls.data(), frames, 2, batch, g, 1); }, needle);
  };
  const std::int64_t ok[2] = {0, 1}, neg[2] = {0, -1}, high[2] = {2, 0};
  rejected(ok, 0, "batch_size");
  rejected(ok, -3, "batch_size");
  rejected(ok, std::numeric_limits<std::int64_t>::max(), "batch_size");
  rejected(neg, 2, "frame_index");
  rejected(high, 2, "frame_index");
  rejected(nullptr, 2, "frame_index");
  // A uint64 index above INT64_MAX is out of range too (it used to pass as negative, and was written
  // far outside the batch).
  const std::uint64_t beyond[2] = {0, (std::uint64_t(1) << 63) + 1};
  Buffer<float> untouched(64, sentinel<float>());
  require_invalid_argument(
      [&] { planview::render_batch(boxes.data(), cls.data(), beyond, 2, 2, g, 1, untouched.begin(), 2); },
      "frame_index");
  CHECK(all_sentinel(untouched));
  // n == 0 needs no pointers; every frame is zeroed.
  std::vector<double> out(32, 4.0);
  planview::render_batch(static_cast<const double*>(nullptr), static_cast<const std::int32_t*>(nullptr),
                         static_cast<const std::int64_t*>(nullptr), 0, 2, g, 1, out.data());
  CHECK(std::count(out.begin(), out.end(), 0.0) == 32);
}

TEST_CASE("SIMD backend names, support and selection", "[raster][simd]") {
  using planview::SimdBackend;
  for (SimdBackend b : planview::all_simd_backends)
    CHECK(planview::parse_simd_backend(planview::simd_backend_name(b)) == b);
  CHECK(std::string(planview::simd_backend_name(SimdBackend::scalar)) == "scalar");
  CHECK(std::string(planview::simd_backend_name(SimdBackend::avx512)) == "avx512");
  CHECK(std::string(planview::simd_backend_name(SimdBackend::neon)) == "neon");
  CHECK(std::string(planview::simd_backend_name(SimdBackend(99))) == "unknown");
  require_invalid_argument([] { planview::parse_simd_backend("altivec"); }, "backend");
  require_invalid_argument([] { planview::parse_simd_backend(""); }, "backend");

  // Which backends exist depends only on the architecture (and, on x86-64, the CPU).
  const auto all = planview::supported_simd_backends();
  REQUIRE(!all.empty());
  CHECK(all.front() == SimdBackend::scalar);
  CHECK(all.back() == planview::best_simd_backend());
#if defined(__aarch64__)
  CHECK(all == std::vector<SimdBackend>{SimdBackend::scalar, SimdBackend::neon});
#elif defined(__x86_64__)
  for (std::size_t i = 0; i < all.size(); ++i) CHECK(int(all[i]) == int(i));  // scalar, sse2, ... up to the best
  CHECK(all.size() >= 2);                                                     // SSE2 is part of x86-64
  CHECK(!planview::simd_backend_supported(SimdBackend::neon));
#endif
  for (SimdBackend b : planview::all_simd_backends)
    CHECK(planview::simd_backend_supported(b) == (std::find(all.begin(), all.end(), b) != all.end()));

  const SimdBackend before = planview::simd_backend();
  for (SimdBackend b : all) {
    const SimdBackend prev = planview::set_simd_backend(b);
    (void)prev;
    CHECK(planview::simd_backend() == b);
  }
  CHECK(planview::set_simd_backend(before) == all.back());
  CHECK(planview::simd_backend() == before);
  require_invalid_argument([] { planview::set_simd_backend(SimdBackend(99)); }, "backend");
  CHECK(planview::simd_backend() == before);
}

TEST_CASE("PLANVIEW_ISA selects the backend", "[raster][simd][env]") {
  // ctest also runs this case with PLANVIEW_ISA set (see CMakeLists.txt). Without it
  // the default is the best supported backend; a supported name selects that
  // backend; unknown or unsupported names are ignored.
  const char* env = std::getenv("PLANVIEW_ISA");
  const planview::SimdBackend best = planview::best_simd_backend();
  planview::SimdBackend want = best;
  CHECK(planview::default_simd_backend() == want);
  const std::pair<const char*, planview::SimdBackend> names[] = {{"scalar", planview::SimdBackend::scalar},
                                                                 {"sse2", planview::SimdBackend::sse2},
                                                                 {"avx2", planview::SimdBackend::avx2},
                                                                 {"avx512", planview::SimdBackend::avx512},
                                                                 {"neon", planview::SimdBackend::neon}};
  for (const auto& [name, backend] : names)
    if (env && std::string(env) == name && planview::simd_backend_supported(backend)) want = backend;
  INFO("PLANVIEW_ISA=" << (env ? env : "(unset)"));
  CHECK(planview::simd_backend() == want);
}

TEST_CASE("the setup's fast sin and cos are accurate in absolute terms", "[raster][detail]") {
  // The rasterizer's geometry needs absolute accuracy: within one ulp of 1 (2^-52) of
  // the long double values, over the Cody-Waite range, near multiples of pi/2 (where the
  // values themselves are tiny), and on the libm fallback beyond it.
  std::mt19937_64 rng(14014);
  const long double tol = std::ldexp(1.0L, -52);
  long double worst = 0, worst_x = 0;
  auto check = [&](double x) {
    double s = 0, c = 0;
    planview::detail::fast_sincos(x, s, c);
    const long double lx = x;
    const long double e = std::max(std::fabs(s - std::sin(lx)), std::fabs(c - std::cos(lx)));
    if (e > worst) worst = e, worst_x = lx;
  };
  std::uniform_real_distribution<double> small(-8, 8), mid(-823549, 823549), big(-1e9, 1e9);
  for (int i = 0; i < 100000; ++i) {
    check(small(rng));
    check(mid(rng));
    check(big(rng));
    const double k = double(std::int64_t(rng() % 1000001) - 500000);
    check(std::nextafter(k * 1.5707963267948966, (rng() % 2) ? 1e9 : -1e9));
    check(std::ldexp(small(rng), -int(rng() % 80)));
  }
  for (double x : {0.0, -0.0, 1e-300, 3.141592653589793, 1.5707963267948966, -1.5707963267948966, 4.71238898038469,
                   6.283185307179586, 823549.5, 823549.7, -823549.7})
    check(x);
  INFO("worst absolute error " << double(worst) << " at x = " << double(worst_x));
  CHECK(worst <= tol);
  // Exact at 0; NaN and infinities give NaN.
  double s = 1, c = 0;
  planview::detail::fast_sincos(0.0, s, c);
  CHECK(s == 0.0);
  CHECK(c == 1.0);
  planview::detail::fast_sincos(std::numeric_limits<double>::infinity(), s, c);
  CHECK(std::isnan(s));
  CHECK(std::isnan(c));
  planview::detail::fast_sincos(std::numeric_limits<double>::quiet_NaN(), s, c);
  CHECK(std::isnan(s));
  CHECK(std::isnan(c));
}
