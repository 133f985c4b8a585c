// The rasterizer pixel for pixel against the brute-force reference of
// reference_raster.hpp, on thousands of random boxes and grids, for every output
// type and every way to render (each SIMD backend, the default dispatch, the plain
// reference), for float and double boxes.
#include <algorithm>
#include <cstdint>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include <catch2/catch.hpp>

#include "raster_helpers.hpp"

using namespace pvtest;

TEMPLATE_TEST_CASE("render_boxes matches the brute-force reference, one box at a time", "[raster][reference]", float,
                   double) {
  using T = TestType;
  std::mt19937_64 rng(std::is_same<T, float>::value ? 1001 : 2002);
  const int ways = num_render_ways();
  std::vector<Stats> st(static_cast<std::size_t>(ways));
  std::vector<std::uint8_t> out;
  int boxes = 0;
  for (int gi = 0; gi < 600; ++gi) {
    const planview::PlanGrid<T> g = random_grid<T>(rng);
    for (int bi = 0; bi < 6; ++bi) {
      const planview::Box<T> b = random_box<T>(rng, g);
      const std::vector<planview::Box<T>> one{b};
      const std::vector<T> flat = flatten(one);
      const std::int32_t cls = 0;
      const auto ref = reference_channel(one, g, band_floor<T>());
      ++boxes;
      for (int way = 0; way < ways; ++way) {
        out.assign(static_cast<std::size_t>(g.num_pixels()), std::uint8_t(9));
        render_way(way, flat.data(), &cls, 1, g, 1, out.data());
        compare_channel(out.data(), ref, g.width, st[way],
                        render_way_name(way) + " " + describe(g) + " " + describe(b));
      }
    }
  }
  INFO(boxes << " boxes");
  for (int way = 0; way < ways; ++way) report(st[way], render_way_name(way));
}

namespace {
template <typename T, typename Out>
void check_scene_all_ways(const Scene<T>& s, const std::vector<std::vector<Hit>>& ref, std::vector<Stats>& st,
                          const std::string& what) {
  const std::size_t plane = static_cast<std::size_t>(s.grid.num_pixels()), guard = 64;
  for (int way = 0; way < num_render_ways(); ++way) {
    Buffer<Out> buf(guard + s.size() + guard, sentinel<Out>());
    render_way(way, s.flat.data(), s.classes.data(), s.boxes.size(), s.grid, s.num_classes, buf.begin() + guard);
    const std::string name = render_way_name(way) + " " + what;
    // Nothing outside the C x H x W buffer is touched.
    bool guards_ok = true;
    for (std::size_t i = 0; i < guard; ++i)
      guards_ok = guards_ok && is_sentinel(buf[i]) && is_sentinel(buf[guard + s.size() + i]);
    if (!guards_ok && st[way].mismatches++ == 0) st[way].first = name + ": wrote outside the output buffer";
    for (int k = 0; k < s.num_classes; ++k)
      compare_channel(buf.begin() + guard + plane * k, ref[k], s.grid.width, st[way],
                      name + " channel " + std::to_string(k));
  }
}
}  // namespace

TEMPLATE_TEST_CASE("render_boxes matches the reference on multi-class scenes, for every output type",
                   "[raster][reference]", float, double) {
  using T = TestType;
  std::mt19937_64 rng(std::is_same<T, float>::value ? 3003 : 4004);
  const std::size_t ways = static_cast<std::size_t>(num_render_ways());
  std::vector<Stats> st8(ways), stb(ways), stf(ways), std_(ways);
  for (int gi = 0; gi < 250; ++gi) {
    const Scene<T> s = random_scene<T>(rng, 12);
    const auto ref = s.reference();
    const std::string what = describe(s.grid) + " with " + std::to_string(s.boxes.size()) + " boxes";
    check_scene_all_ways<T, std::uint8_t>(s, ref, st8, what + " (uint8)");
    check_scene_all_ways<T, bool>(s, ref, stb, what + " (bool)");
    check_scene_all_ways<T, float>(s, ref, stf, what + " (float)");
    check_scene_all_ways<T, double>(s, ref, std_, what + " (double)");
  }
  for (std::size_t w = 0; w < ways; ++w) {
    const std::string name = render_way_name(int(w));
    report(st8[w], name + ", uint8 scenes");
    report(stb[w], name + ", bool scenes");
    report(stf[w], name + ", float scenes");
    report(std_[w], name + ", double scenes");
  }
}

TEMPLATE_TEST_CASE("render_boxes matches the reference on scenes of hundreds of boxes", "[raster][reference]", float,
                   double) {
  // More boxes than one setup chunk of the fused path (256), many per class.
  using T = TestType;
  std::mt19937_64 rng(std::is_same<T, float>::value ? 7007 : 8008);
  const std::size_t ways = static_cast<std::size_t>(num_render_ways());
  std::vector<Stats> st(ways);
  for (int gi = 0; gi < 12; ++gi) {
    Scene<T> s;
    do s = random_scene<T>(rng, 0, 64);
    while (s.grid.height < 8 || s.grid.width < 8);
    const int n = 200 + int(rng() % 500);
    for (int i = 0; i < n; ++i) {
      planview::Box<T> b = random_box<T>(rng, s.grid);
      // Mostly small boxes, so that the channels are not simply full.
      const long double px = std::min(s.grid.pixel_width(), s.grid.pixel_height());
      if (rng() % 8 != 0) b.length = T(px * log_uniform(rng, 0.3L, 6)), b.width = T(px * log_uniform(rng, 0.3L, 6));
      s.boxes.push_back(b);
      s.classes.push_back(std::int32_t(rng() % std::uint64_t(s.num_classes)));
    }
    s.flat = flatten(s.boxes);
    const auto ref = s.reference();
    check_scene_all_ways<T, std::uint8_t>(s, ref, st, describe(s.grid) + " with " + std::to_string(n) + " boxes");
  }
  for (std::size_t w = 0; w < ways; ++w) report(st[w], render_way_name(int(w)) + ", large scenes");
}

TEMPLATE_TEST_CASE("render_boxes: short and tall boxes at every place relative to the zeroing tiles",
                   "[raster][reference]", float, double) {
  // Grids wider than the small random ones, so that a channel spans many zeroing tiles
  // (16 KB of rows each): boxes from one row to several tiles tall, axis-aligned ones
  // (whose slab parallel to the rows admits whole rows, so a row drawn outside the box
  // shows) and rotated ones, alone or among others, drawn whole or tile by tile.
  using T = TestType;
  std::mt19937_64 rng(std::is_same<T, float>::value ? 13013 : 14014);
  const std::size_t ways = static_cast<std::size_t>(num_render_ways());
  std::vector<Stats> st8(ways), stf(ways);
  const std::int64_t widths[] = {512, 300, 1024, 129};
  for (int gi = 0; gi < 200; ++gi) {
    Scene<T> s;
    const std::int64_t w = widths[gi % 4], h = 64 + std::int64_t(rng() % 400);
    s.grid = planview::PlanGrid<T>(h, w, T(-0.5) * T(w), T(0.5) * T(w), T(0), T(h));  // 1 m pixels
    s.num_classes = 1 + gi % 2;
    const int n = 2 + int(rng() % 12);
    const UniformReal unit(0, 1);
    for (int i = 0; i < n; ++i) {
      // Heights in rows up to five tiles of uint8 output; centres anywhere along the rows.
      const long double rows = 1 + unit(rng) * (gi % 3 == 0 ? 8 : 5 * 16384.0L / static_cast<long double>(w));
      const long double yaw = rng() % 2 ? kPi / 2 * static_cast<long double>(rng() % 4) : unit(rng) * 2 * kPi;
      const bool along = rng() % 2;  // the long side along the rows or across them
      const T length = T(along ? rows : 1 + unit(rng) * 30), width = T(along ? 1 + unit(rng) * 30 : rows);
      s.boxes.push_back({T((unit(rng) - 0.5L) * w), T(unit(rng) * h), T(yaw), length, width});
      s.classes.push_back(std::int32_t(rng() % std::uint64_t(s.num_classes)));
    }
    s.flat = flatten(s.boxes);
    const auto ref = s.reference();
    const std::string what = describe(s.grid) + " with " + std::to_string(n) + " boxes";
    check_scene_all_ways<T, std::uint8_t>(s, ref, st8, what + " (uint8)");
    check_scene_all_ways<T, float>(s, ref, stf, what + " (float)");
  }
  for (std::size_t w = 0; w < ways; ++w) {
    report(st8[w], render_way_name(int(w)) + ", tiled uint8 scenes");
    report(stf[w], render_way_name(int(w)) + ", tiled float scenes");
  }
}

TEST_CASE("every SIMD backend gives bit-identical output", "[raster][simd]") {
  std::mt19937_64 rng(9009);
  const int ways = num_render_ways();
  std::int64_t differing = 0, set = 0;
  for (int gi = 0; gi < 300; ++gi) {
    const Scene<double> s = random_scene<double>(rng, 20, 100);
    std::vector<std::uint8_t> first(s.size()), other(s.size());
    render_way(ways - 1, s.flat.data(), s.classes.data(), s.boxes.size(), s.grid, s.num_classes, first.data());
    set += std::count(first.begin(), first.end(), std::uint8_t(1));
    for (int way = 0; way < ways - 1; ++way) {
      std::fill(other.begin(), other.end(), std::uint8_t(3));
      render_way(way, s.flat.data(), s.classes.data(), s.boxes.size(), s.grid, s.num_classes, other.data());
      if (other != first) {
        ++differing;
        INFO(render_way_name(way) << " differs from render_boxes_reference on " << describe(s.grid));
        CHECK(other == first);
      }
    }
  }
  CHECK(differing == 0);
  CHECK(set > 10000);
}

TEST_CASE("render_boxes accepts class ids of any integer type", "[raster]") {
  std::mt19937_64 rng(10010);
  for (int gi = 0; gi < 30; ++gi) {
    const Scene<double> s = random_scene<double>(rng, 10, 40);
    std::vector<std::uint8_t> want(s.size()), got(s.size());
    planview::render_boxes(s.flat.data(), s.classes.data(), s.boxes.size(), s.grid, s.num_classes, want.data());
    const std::vector<std::int64_t> c64(s.classes.begin(), s.classes.end());
    const std::vector<std::int16_t> c16(s.classes.begin(), s.classes.end());
    const std::vector<std::uint8_t> cu8(s.classes.begin(), s.classes.end());
    const std::vector<std::uint32_t> cu32(s.classes.begin(), s.classes.end());
    planview::render_boxes(s.flat.data(), c64.data(), s.boxes.size(), s.grid, s.num_classes, got.data());
    CHECK(got == want);
    planview::render_boxes(s.flat.data(), c16.data(), s.boxes.size(), s.grid, s.num_classes, got.data());
    CHECK(got == want);
    planview::render_boxes(s.flat.data(), cu8.data(), s.boxes.size(), s.grid, s.num_classes, got.data());
    CHECK(got == want);
    planview::render_boxes(s.flat.data(), cu32.data(), s.boxes.size(), s.grid, s.num_classes, got.data());
    CHECK(got == want);
    planview::render_boxes(s.boxes, c64, s.grid, s.num_classes, got.data());
    CHECK(got == want);
  }
  // Ids that do not fit num_classes are rejected whatever their type.
  const planview::PlanGridd g(4, 4, 0, 4, 0, 4);
  const double box[5] = {1, 1, 0, 1, 1};
  std::vector<std::uint8_t> out(8, 7);
  const std::int64_t big = std::int64_t(1) << 40;
  const std::uint32_t huge = 0xFFFFFFFFu;
  const std::int8_t neg = -1;
  pvtest::require_invalid_argument([&] { planview::render_boxes(box, &big, 1, g, 2, out.data()); }, "classes");
  pvtest::require_invalid_argument([&] { planview::render_boxes(box, &huge, 1, g, 2, out.data()); }, "classes");
  pvtest::require_invalid_argument([&] { planview::render_boxes(box, &neg, 1, g, 2, out.data()); }, "classes");
  // A uint64 id above INT64_MAX: it used to pass as negative and was drawn far outside the output.
  const std::uint64_t beyond = (std::uint64_t(1) << 63) + 1;
  pvtest::require_invalid_argument([&] { planview::render_boxes(box, &beyond, 1, g, 2, out.data()); }, "classes");
  CHECK(std::count(out.begin(), out.end(), 7) == 8);
}
