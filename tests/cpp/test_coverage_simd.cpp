// The SIMD coverage kernels (kernels/coverage_avx2.hpp) against the scalar ones
// (coverage_box.hpp), bit for bit, on thousands of random scenes (raster_helpers.hpp:
// slivers, sub-pixel boxes, boxes on pixel centres and grid edges, boxes larger than
// the grid, axis-aligned and nearly aligned yaws): through render_coverage under every
// supported backend (set_simd_backend), and the AVX2 and AVX-512 kernels directly for
// float and double outputs too (which the dispatcher leaves to the scalar kernels).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "planview/raster/coverage.hpp"
#include "raster_helpers.hpp"

using namespace pvtest;

namespace {

/// Restores the backend on scope exit.
struct BackendGuard {
  planview::SimdBackend saved = planview::simd_backend();
  ~BackendGuard() { planview::set_simd_backend(saved); }
};

template <typename Out>
bool same_bytes(const std::vector<Out>& a, const std::vector<Out>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Out)) == 0;
}

struct RandomScene {
  planview::PlanGridd grid;
  std::vector<double> flat;
  std::vector<std::int32_t> classes;
};

RandomScene random_scene(std::mt19937_64& rng) {
  RandomScene s{random_grid<double>(rng, 96), {}, {}};
  const int n = int(rng() % 40);
  for (int i = 0; i < n; ++i) {
    const planview::Boxd b = random_box<double>(rng, s.grid);
    s.flat.insert(s.flat.end(), {b.x, b.y, b.yaw, b.length, b.width});
    s.classes.push_back(std::int32_t(rng() % 2));
  }
  return s;
}

template <typename Out>
void check_backends_match_scalar(std::uint64_t seed, int scenes) {
  BackendGuard guard;
  std::mt19937_64 rng(seed);
  int differing = 0;
  for (int t = 0; t < scenes; ++t) {
    const RandomScene s = random_scene(rng);
    const auto combine = t % 2 ? planview::CoverageCombine::max : planview::CoverageCombine::sum;
    const std::size_t size = static_cast<std::size_t>(2 * s.grid.num_pixels());
    planview::set_simd_backend(planview::SimdBackend::scalar);
    std::vector<Out> expected(size, Out(3));
    planview::render_coverage(s.flat.data(), s.classes.data(), s.classes.size(), s.grid, 2, expected.data(), combine);
    for (planview::SimdBackend b : planview::supported_simd_backends()) {
      planview::set_simd_backend(b);
      std::vector<Out> got(size, Out(5));
      planview::render_coverage(s.flat.data(), s.classes.data(), s.classes.size(), s.grid, 2, got.data(), combine);
      if (!same_bytes(got, expected)) {
        ++differing;
        UNSCOPED_INFO("scene " << t << " backend " << planview::simd_backend_name(b) << " " << describe(s.grid));
      }
    }
  }
  CHECK(differing == 0);
}

#if PLANVIEW_X86_SIMD
/// A SIMD kernel set called directly (every output type), against the scalar kernels;
/// `needs` is the backend the CPU must support.
template <typename Out, typename Kernels>
void check_kernels_match_scalar(planview::SimdBackend needs, std::uint64_t seed, int scenes) {
  if (!planview::simd_backend_supported(needs)) return;
  std::mt19937_64 rng(seed);
  int differing = 0;
  for (int t = 0; t < scenes; ++t) {
    const RandomScene s = random_scene(rng);
    const std::size_t size = static_cast<std::size_t>(2 * s.grid.num_pixels());
    std::vector<Out> expected(size, Out(3)), got(size, Out(5));
    auto draw = [&](auto kernels, auto op, std::vector<Out>& out) {
      using K = decltype(kernels);
      if constexpr (std::is_same<Out, std::uint8_t>::value)
        planview::detail::render_coverage_u8<K>(s.flat.data(), s.classes.data(), nullptr, s.classes.size(), s.grid, 2,
                                                out.data(), op);
      else
        planview::detail::render_coverage_direct<K>(s.flat.data(), s.classes.data(), nullptr, s.classes.size(), s.grid,
                                                    2, out.data(), op);
    };
    if (t % 2) {
      draw(planview::detail::ScalarCoverageKernels{}, planview::detail::CombineMax{}, expected);
      draw(Kernels{}, planview::detail::CombineMax{}, got);
    } else {
      draw(planview::detail::ScalarCoverageKernels{}, planview::detail::CombineSum{}, expected);
      draw(Kernels{}, planview::detail::CombineSum{}, got);
    }
    if (!same_bytes(got, expected)) {
      ++differing;
      UNSCOPED_INFO("scene " << t << " " << describe(s.grid));
    }
  }
  CHECK(differing == 0);
}
#endif

}  // namespace

TEMPLATE_TEST_CASE("render_coverage: every SIMD backend writes the scalar kernels' bytes", "[coverage][simd]",
                   std::uint8_t, float, double) {
  check_backends_match_scalar<TestType>(777, 1500);
}

#if PLANVIEW_X86_SIMD
TEMPLATE_TEST_CASE("coverage: the AVX2 kernels match the scalar kernels bit for bit", "[coverage][simd]", std::uint8_t,
                   float, double) {
  check_kernels_match_scalar<TestType, planview::detail::Avx2CoverageKernels>(planview::SimdBackend::avx2, 991, 3000);
}

TEST_CASE("coverage: the AVX2 box setup gives the scalar setup's quads bit for bit", "[coverage][simd]") {
  if (!planview::simd_backend_supported(planview::SimdBackend::avx2)) return;
  std::mt19937_64 rng(1213);
  int differing = 0, drawn = 0;
  for (int t = 0; t < 4000; ++t) {
    const planview::PlanGridd grid = random_grid<double>(rng, 96);
    const planview::detail::CoverageGrid g(grid);
    const planview::Boxd b = random_box<double>(rng, grid);
    const planview::detail::CoverageQuad want = planview::detail::setup_coverage_quad(b, g);
    const planview::detail::CoverageQuad got = planview::detail::avx2::setup_coverage_quad(b, g);
    drawn += !want.empty();
    if (std::memcmp(&want, &got, sizeof want) != 0) {
      ++differing;
      UNSCOPED_INFO("box " << t << " " << describe(grid));
    }
  }
  CHECK(differing == 0);
  CHECK(drawn > 2000);  // most boxes reach their grids
}

TEMPLATE_TEST_CASE("coverage: the four-box AVX2 setup gives the scalar setup's quads bit for bit", "[coverage][simd]",
                   float, double) {
  if (!planview::simd_backend_supported(planview::SimdBackend::avx2)) return;
  using T = TestType;
  std::mt19937_64 rng(20261213);
  int differing = 0, drawn = 0, total = 0;
  for (int t = 0; t < 1500; ++t) {
    const planview::PlanGrid<T> grid = random_grid<T>(rng, 96);
    const planview::detail::CoverageGrid g(grid);
    T flat[4][5];
    for (auto& row : flat) {
      const planview::Box<T> b = random_box<T>(rng, grid);
      T box[5] = {b.x, b.y, b.yaw, b.length, b.width};
      switch (rng() % 8) {
        case 0:  // |yaw| beyond fast_sincos's range: the lane is redone by the scalar setup
          box[2] = T(rng() % 2 ? 3e6 : -1e7);
          break;
        case 1:  // far outside the grid
          box[0] = T(grid.x1 + 1e3 * (grid.x1 - grid.x0));
          break;
        default:
          break;
      }
      std::copy(box, box + 5, row);
    }
    const T* rows[4] = {flat[0], flat[1], flat[2], flat[3]};
    planview::detail::CoverageQuad got[4];
    for (auto& q : got) std::memset(static_cast<void*>(&q), 0x5A, sizeof q);  // no field left unset
    planview::detail::avx2::setup_coverage_quads4(rows, g, got);
    for (int i = 0; i < 4; ++i) {
      const planview::detail::CoverageQuad want = planview::detail::setup_coverage_quad(
          planview::Box<T>{flat[i][0], flat[i][1], flat[i][2], flat[i][3], flat[i][4]}, g);
      ++total;
      drawn += !want.empty();
      if (std::memcmp(&want, &got[i], sizeof want) != 0) {
        ++differing;
        UNSCOPED_INFO("group " << t << " lane " << i << " " << describe(grid));
      }
    }
  }
  CHECK(differing == 0);
  CHECK(drawn > total / 2);  // most boxes reach their grids
}

TEST_CASE("coverage: the AVX-512 rows_meet8 gives rows_meet's answer for every row", "[coverage][simd]") {
  if (!planview::simd_backend_supported(planview::SimdBackend::avx512)) return;
  std::mt19937_64 rng(31337);
  int differing = 0, meeting = 0, total = 0, apart = 0;
  for (int t = 0; t < 3000; ++t) {
    const planview::PlanGridd grid = random_grid<double>(rng, 96);
    const planview::detail::CoverageGrid g(grid);
    // Pairs near each other (the second box around a corner of the first) and random
    // ones, slivers included (random_box).
    const planview::Boxd a = random_box<double>(rng, grid);
    planview::Boxd b = random_box<double>(rng, grid);
    if (t % 2 == 0) {
      b.x = a.x + (double(rng() % 1000) / 1000.0 - 0.5) * a.length;
      b.y = a.y + (double(rng() % 1000) / 1000.0 - 0.5) * a.length;
    }
    const planview::detail::CoverageQuad qa = planview::detail::setup_coverage_quad(a, g);
    const planview::detail::CoverageQuad qb = planview::detail::setup_coverage_quad(b, g);
    if (qa.empty() || qb.empty()) continue;
    for (std::int64_t r = std::min(qa.row_begin, qb.row_begin) - 3; r < std::max(qa.row_end, qb.row_end) + 3; r += 5) {
      const unsigned want = planview::detail::rows_meet8(qa, qb, r);
      const unsigned got = planview::detail::avx512::rows_meet8(qa, qb, r);
      ++total;
      meeting += want != 0;
      for (int i = 0; i < 8; ++i) apart += !(want >> i & 1);  // rows both reach where they do not meet
      if (want != got) {
        ++differing;
        UNSCOPED_INFO("pair " << t << " rows from " << r << ": " << want << " vs " << got << " " << describe(grid));
      }
    }
  }
  CHECK(differing == 0);
  CHECK(meeting > total / 10);  // the near pairs meet in many rows
  CHECK(apart > 1000);          // and both answers occur often
}

TEMPLATE_TEST_CASE("coverage: the AVX-512 kernels match the scalar kernels bit for bit", "[coverage][simd]",
                   std::uint8_t, float, double) {
  check_kernels_match_scalar<TestType, planview::detail::Avx512CoverageKernels>(planview::SimdBackend::avx512, 993,
                                                                                3000);
}
#endif

TEST_CASE("render_coverage uint8: boxes beyond the first 128 and isolated boxes match the scalar kernels",
          "[coverage][simd]") {
  // 200 boxes of two classes: past the set-up head (128), so every box of a class with
  // one there is accumulated; a third class holds only isolated boxes, written directly
  // by the kernels that can.
  BackendGuard guard;
  std::mt19937_64 rng(4242);
  const planview::PlanGridd grid(80, 96, -12.0, 12.0, 0.0, 20.0);
  std::vector<double> flat;
  std::vector<std::int32_t> classes;
  for (int i = 0; i < 200; ++i) {
    const planview::Boxd b = random_box<double>(rng, grid);
    flat.insert(flat.end(), {b.x, b.y, b.yaw, b.length, b.width});
    classes.push_back(std::int32_t(rng() % 2));
  }
  for (int i = 0; i < 6; ++i) {  // far apart: centres 4 m apart on a row, 1 m boxes
    flat.insert(flat.end(), {-10.0 + 4.0 * i, 10.3, 0.3 * i, 1.0, 0.7});
    classes.push_back(2);
  }
  const std::size_t n = classes.size(), size = static_cast<std::size_t>(3 * grid.num_pixels());
  for (auto combine : {planview::CoverageCombine::sum, planview::CoverageCombine::max}) {
    planview::set_simd_backend(planview::SimdBackend::scalar);
    std::vector<std::uint8_t> expected(size, 7);
    planview::render_coverage(flat.data(), classes.data(), n, grid, 3, expected.data(), combine);
    std::size_t lit = 0;
    for (std::size_t k = static_cast<std::size_t>(2 * grid.num_pixels()); k < size; ++k) lit += expected[k] > 0;
    CHECK(lit > 50);  // the isolated boxes drew
    for (planview::SimdBackend b : planview::supported_simd_backends()) {
      planview::set_simd_backend(b);
      std::vector<std::uint8_t> got(size, 9);
      planview::render_coverage(flat.data(), classes.data(), n, grid, 3, got.data(), combine);
      INFO("backend " << planview::simd_backend_name(b));
      CHECK(same_bytes(got, expected));
    }
  }
}

TEST_CASE("render_coverage uint8: coarse grids whose boxes crowd the same rows match the scalar kernels and the areas",
          "[coverage][simd]") {
  // 64 m x 64 m in 1 to 8 pixels per side: every box shares rows with most others of its
  // class, the case where the shared-row search skips pairs whose rows are already shared
  // within one group. The scalar kernels accumulate every box instead (no search).
  BackendGuard guard;
  std::mt19937_64 rng(777);
  std::uniform_real_distribution<double> ux(-28.0, 28.0), uy(4.0, 60.0), uyaw(0.0, 6.283185307179586);
  for (int side : {1, 2, 3, 8}) {
    const planview::PlanGridd grid(side, side, -32.0, 32.0, 0.0, 64.0);
    for (int t = 0; t < 100; ++t) {
      std::vector<double> flat;
      std::vector<std::int32_t> classes;
      for (int i = 0; i < 50; ++i) {  // wholly inside the grid: radius < 2.5 m, centres 4 m in
        const bool vehicle = i < 30;
        flat.insert(flat.end(), {ux(rng), uy(rng), uyaw(rng), vehicle ? 4.5 : 3.0, vehicle ? 1.9 : 2.0});
        classes.push_back(vehicle ? 0 : 1);
      }
      const std::size_t size = static_cast<std::size_t>(2 * grid.num_pixels());
      planview::set_simd_backend(planview::SimdBackend::scalar);
      std::vector<std::uint8_t> expected(size, 7);
      planview::render_coverage(flat.data(), classes.data(), classes.size(), grid, 2, expected.data());
      if (side == 1) {
        // One pixel of 4096 m^2: round(255 min(1, sum of the areas / 4096)), by hand.
        CHECK(int(expected[0]) == int(std::lround(255.0 * 30 * 4.5 * 1.9 / 4096.0)));  // 16
        CHECK(int(expected[1]) == int(std::lround(255.0 * 20 * 3.0 * 2.0 / 4096.0)));  // 7
      }
      for (planview::SimdBackend b : planview::supported_simd_backends()) {
        planview::set_simd_backend(b);
        std::vector<std::uint8_t> got(size, 9);
        planview::render_coverage(flat.data(), classes.data(), classes.size(), grid, 2, got.data());
        INFO("side " << side << " scene " << t << " backend " << planview::simd_backend_name(b));
        CHECK(same_bytes(got, expected));
      }
    }
  }
}

TEST_CASE(
    "render_coverage uint8 on the paper grid: overlapping boxes, in small and large groups, match the scalar "
    "kernels",
    "[coverage][simd]") {
  // Kernels that write uint8 directly accumulate only the rows where boxes of a class
  // may share pixels: a group of such boxes in one region of the accumulator when it
  // fits (rows <= 64, pixels <= 4096), else by tiles. Scenes with both: crowds of
  // vehicles, pairs of long overlapping boxes (> 64 rows), boxes over the grid's edges.
  BackendGuard guard;
  const planview::PlanGridd grid;  // 512 x 512 px over 64 m x 64 m
  std::mt19937_64 rng(2027);
  std::uniform_real_distribution<double> ux(grid.x0, grid.x1), uy(grid.y0, grid.y1), yaw(0, 6.283185307179586);
  for (int scene = 0; scene < 24; ++scene) {
    std::vector<double> flat;
    std::vector<std::int32_t> classes;
    for (int i = 0; i < 90; ++i) {
      flat.insert(flat.end(), {ux(rng), uy(rng), yaw(rng), 4.5, 1.9});
      classes.push_back(std::int32_t(i % 2));
    }
    for (int c = 0; c < 2; ++c) {  // two long boxes crossing at one centre per class: > 64 rows
      const double x = ux(rng) * 0.8, y = 0.5 * (grid.y0 + grid.y1) + (uy(rng) - grid.y0) * 0.2;
      const double a = 0.25 * yaw(rng);
      for (double turn : {0.0, 0.6}) {
        flat.insert(flat.end(), {x, y, a + turn, 12.0, 1.0});
        classes.push_back(c);
      }
    }
    flat.insert(flat.end(), {grid.x0, 30.0, 0.5, 6.0, 3.0});  // over the left edge
    classes.push_back(0);
    const std::size_t n = classes.size(), size = static_cast<std::size_t>(2 * grid.num_pixels());
    const auto combine = scene % 2 ? planview::CoverageCombine::max : planview::CoverageCombine::sum;
    planview::set_simd_backend(planview::SimdBackend::scalar);
    std::vector<std::uint8_t> expected(size, 7);
    planview::render_coverage(flat.data(), classes.data(), n, grid, 2, expected.data(), combine);
    for (planview::SimdBackend b : planview::supported_simd_backends()) {
      planview::set_simd_backend(b);
      std::vector<std::uint8_t> got(size, 9);
      planview::render_coverage(flat.data(), classes.data(), n, grid, 2, got.data(), combine);
      INFO("scene " << scene << " backend " << planview::simd_backend_name(b));
      CHECK(same_bytes(got, expected));
    }
  }
}

TEST_CASE("render_coverage uint8: a zero-area sliver across a box does not overwrite it (fuzzer regression)",
          "[coverage][simd]") {
  // Found by fuzz_render: a 35 m x 5.6e-241 m sliver over a box of its class. Its
  // near-horizontal edges have slopes of ~1e243, which the shared-row search must
  // not trust; before the fix the AVX-512 path drew both boxes straight into the
  // output and the sliver's zero bytes erased four of the box's pixels.
  BackendGuard guard;
  const planview::PlanGridd grid(65, 64, 0.0, 56.0, 0.21875, 464.21875);
  const std::vector<double> flat = {
      37.109375,   7.2907847825455236e-304, 47.0,       35.0, 2.63671875, 35.13671875, 15.13671875,
      0.013671875, 5.6341464741141804e-241, 35.13671875};
  const std::vector<std::int32_t> classes = {2, 2};
  const std::size_t size = static_cast<std::size_t>(3 * grid.num_pixels());
  planview::set_simd_backend(planview::SimdBackend::scalar);
  std::vector<std::uint8_t> expected(size, 7);
  planview::render_coverage(flat.data(), classes.data(), 2, grid, 3, expected.data());
  std::size_t lit = 0;
  for (std::uint8_t v : expected) lit += v > 0;
  CHECK(lit > 4);  // the box reaches the grid's bottom rows (13 pixels)
  for (planview::SimdBackend b : planview::supported_simd_backends()) {
    planview::set_simd_backend(b);
    std::vector<std::uint8_t> got(size, 9);
    planview::render_coverage(flat.data(), classes.data(), 2, grid, 3, got.data());
    INFO("backend " << planview::simd_backend_name(b));
    CHECK(same_bytes(got, expected));
  }
}
