// render_coverage_batch: every frame equals render_coverage of that frame's boxes
// (gathered by hand, input order kept), for float, double and uint8 outputs, both
// combines and several thread counts; preconditions leave the output untouched.
#include <cstdint>
#include <random>
#include <stdexcept>
#include <vector>

#include <catch2/catch.hpp>

#include "planview/raster/coverage_batch.hpp"

namespace {

struct BatchScene {
  std::vector<double> boxes;
  std::vector<std::int32_t> classes;
  std::vector<std::int64_t> frames;
};

BatchScene random_batch_scene(std::mt19937_64& rng, std::size_t n, std::int64_t batch_size) {
  std::uniform_real_distribution<double> ux(-9, 9), uy(-1, 13), uyaw(-7, 7), ulen(0.05, 6), uwid(0.05, 3);
  std::uniform_int_distribution<int> ucls(0, 2);
  std::uniform_int_distribution<std::int64_t> uframe(0, batch_size - 1);
  BatchScene s;
  for (std::size_t i = 0; i < n; ++i) {
    s.boxes.insert(s.boxes.end(), {ux(rng), uy(rng), uyaw(rng), ulen(rng), uwid(rng)});
    s.classes.push_back(ucls(rng));
    s.frames.push_back(uframe(rng));
  }
  return s;
}

template <typename Out>
void check_frames_equal_render_coverage(planview::CoverageCombine combine) {
  std::mt19937_64 rng(4242);
  const planview::PlanGridd grid(48, 64, -8.0, 8.0, 0.0, 12.0);
  const std::int64_t frame_elems = 3 * grid.num_pixels();
  for (const auto& [batch_size, n] : std::vector<std::pair<std::int64_t, std::size_t>>{{1, 0}, {4, 30}, {7, 600}}) {
    const BatchScene s = random_batch_scene(rng, n, batch_size);
    for (int threads : {1, 2, 0}) {
      std::vector<Out> got(static_cast<std::size_t>(batch_size * frame_elems), Out(7));
      planview::render_coverage_batch(s.boxes.data(), s.classes.data(), s.frames.data(), n, batch_size, grid, 3,
                                      got.data(), combine, threads);
      for (std::int64_t f = 0; f < batch_size; ++f) {
        std::vector<double> fb;
        std::vector<std::int32_t> fc;
        for (std::size_t i = 0; i < n; ++i)
          if (s.frames[i] == f) {
            fb.insert(fb.end(), s.boxes.begin() + 5 * i, s.boxes.begin() + 5 * i + 5);
            fc.push_back(s.classes[i]);
          }
        std::vector<Out> expected(static_cast<std::size_t>(frame_elems), Out(9));
        planview::render_coverage(fb.data(), fc.data(), fc.size(), grid, 3, expected.data(), combine);
        const std::vector<Out> frame(got.begin() + f * frame_elems, got.begin() + (f + 1) * frame_elems);
        CHECK(frame == expected);
      }
    }
  }
}

}  // namespace

TEMPLATE_TEST_CASE("render_coverage_batch frames equal render_coverage of their boxes", "[coverage][batch]", float,
                   double, std::uint8_t) {
  check_frames_equal_render_coverage<TestType>(planview::CoverageCombine::sum);
  check_frames_equal_render_coverage<TestType>(planview::CoverageCombine::max);
}

TEST_CASE("render_coverage_batch rejects bad input before writing", "[coverage][batch]") {
  const planview::PlanGridd grid(8, 8, -4.0, 4.0, 0.0, 8.0);
  const std::vector<double> boxes = {0, 4, 0, 2, 1, 0, 4, 0, -1, 1};
  const std::vector<std::int32_t> classes = {0, 0};
  const std::vector<std::int64_t> frames = {0, 1}, bad_frames = {0, 2};
  std::vector<float> out(static_cast<std::size_t>(2 * grid.num_pixels()), 0.25f);
  const std::vector<float> before = out;
  CHECK_THROWS_AS(
      planview::render_coverage_batch(boxes.data(), classes.data(), frames.data(), 2, 2, grid, 1, out.data()),
      std::invalid_argument);  // the second box has a negative length
  const std::vector<double> good = {0, 4, 0, 2, 1, 1, 4, 0.5, 2, 1};
  CHECK_THROWS_AS(
      planview::render_coverage_batch(good.data(), classes.data(), bad_frames.data(), 2, 2, grid, 1, out.data()),
      std::invalid_argument);  // frame 2 is outside [0, batch_size)
  CHECK_THROWS_AS(
      planview::render_coverage_batch(boxes.data(), classes.data(), frames.data(), 1, 0, grid, 1, out.data()),
      std::invalid_argument);  // batch_size 0
  CHECK_THROWS_AS(planview::render_coverage_batch(boxes.data(), classes.data(), frames.data(), 1, 2, grid, 1,
                                                  out.data(), static_cast<planview::CoverageCombine>(7)),
                  std::invalid_argument);
  CHECK(out == before);
}
