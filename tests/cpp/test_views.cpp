// Views (views.hpp) and PlanGrid::ego_heading: the transforms against hand-derived
// numbers, every renderer with a turned grid against the same renderer given boxes
// (points) turned by the test itself on a heading-0 grid, a quarter turn of a square
// centred grid against a rotation of the image by 90 degrees, gradients against
// central differences, and the ego_heading precondition. float and double.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <type_traits>
#include <vector>

#include <catch2/catch.hpp>

#include "planview/planview.hpp"
#include "test_support.hpp"

using pvtest::require_invalid_argument;

namespace {

constexpr long double kPi = pvtest::kPi;

/// Boxes turned by psi the way a user would (numpy's formula, in T): centre
/// (c x - s y, s x + c y), yaw wrapped to [0, 2 pi) after adding psi.
template <typename T>
std::vector<T> turn_boxes(const std::vector<T>& boxes, T psi) {
  std::vector<T> out(boxes);
  const T c = std::cos(psi), s = std::sin(psi);
  for (std::size_t i = 0; i < boxes.size() / 5; ++i) {
    const T x = boxes[5 * i], y = boxes[5 * i + 1];
    out[5 * i] = c * x - s * y;
    out[5 * i + 1] = s * x + c * y;
    out[5 * i + 2] = planview::wrap_angle(boxes[5 * i + 2] + psi);
  }
  return out;
}

template <typename T>
std::vector<T> turn_points(const std::vector<T>& xy, T psi) {
  std::vector<T> out(xy);
  const T c = std::cos(psi), s = std::sin(psi);
  for (std::size_t i = 0; i < xy.size() / 2; ++i) {
    out[2 * i] = c * xy[2 * i] - s * xy[2 * i + 1];
    out[2 * i + 1] = s * xy[2 * i] + c * xy[2 * i + 1];
  }
  return out;
}

/// n random boxes around the ego (within 20 m), sizes 0.5 .. 5 m.
template <typename T>
std::vector<T> random_boxes(std::mt19937& rng, std::size_t n) {
  std::uniform_real_distribution<double> pos(-20, 20), yaw(0, 6.283), size(0.5, 5);
  std::vector<T> b;
  for (std::size_t i = 0; i < n; ++i)
    b.insert(b.end(), {T(pos(rng)), T(pos(rng)), T(yaw(rng)), T(size(rng)), T(size(rng))});
  return b;
}

}  // namespace

TEMPLATE_TEST_CASE("views: transforms against hand-derived numbers", "[views]", float, double) {
  using T = TestType;
  const T tol = T(8) * std::numeric_limits<T>::epsilon() * T(16);
  // (1, 0) turned by a quarter turn is (0, 1); (2, 0) by 30 degrees is (sqrt 3, 1).
  const std::vector<T> pts = {T(1), T(0), T(2), T(0)};
  const T quarter = T(kPi / 2), sixth = T(kPi / 6);
  std::vector<T> out(4);
  planview::rotate_points(pts.data(), 1, quarter, out.data());
  CHECK(std::abs(out[0]) <= tol);
  CHECK(std::abs(out[1] - T(1)) <= tol);
  planview::rotate_points(pts.data() + 2, 1, sixth, out.data());
  CHECK(std::abs(out[0] - T(std::sqrt(3.0L))) <= tol);
  CHECK(std::abs(out[1] - T(1)) <= tol);

  // A box turned by a quarter turn: centre (3, 4) -> (-4, 3), yaw 0.5 -> 0.5 + pi/2, sizes kept.
  const planview::Box<T> turned = planview::rotate_box(planview::Box<T>{T(3), T(4), T(0.5), T(4.5), T(1.9)}, quarter);
  CHECK(std::abs(turned.x + T(4)) <= tol);
  CHECK(std::abs(turned.y - T(3)) <= tol);
  CHECK(std::abs(turned.yaw - T(0.5L + kPi / 2)) <= tol);
  CHECK(turned.length == T(4.5));
  CHECK(turned.width == T(1.9));
  // The yaw is wrapped: 6 + pi/2 > 2 pi becomes 6 + pi/2 - 2 pi.
  const planview::Box<T> wrapped = planview::rotate_box(planview::Box<T>{T(0), T(0), T(6), T(1), T(1)}, quarter);
  CHECK(std::abs(wrapped.yaw - T(6.0L + kPi / 2 - 2 * kPi)) <= tol);

  // An ego at (10, 5) heading pi/2 (towards the world's -X) sees a box at world (7, 5)
  // with yaw pi/2 straight ahead at (0, 3) with yaw 0.
  const planview::EgoPose<T> pose{T(10), T(5), quarter};
  const planview::Box<T> ahead =
      planview::world_box_to_ego(planview::Box<T>{T(7), T(5), quarter, T(4.5), T(1.9)}, pose);
  CHECK(std::abs(ahead.x) <= tol * T(8));
  CHECK(std::abs(ahead.y - T(3)) <= tol * T(8));
  CHECK(std::min(std::abs(ahead.yaw), std::abs(ahead.yaw - T(2 * kPi))) <= tol);
  // An ego at (1, 2) heading 30 degrees: world (1 + sqrt 3, 3) is at (sqrt 3, 1) from it,
  // R(-30 deg) (sqrt 3, 1) = (3/2 + 1/2, -sqrt 3/2 + sqrt 3/2) = (2, 0).
  const planview::EgoPose<T> pose2{T(1), T(2), sixth};
  const std::vector<T> world = {T(1 + std::sqrt(3.0L)), T(3)};
  planview::world_points_to_ego(world.data(), 1, pose2, out.data());
  CHECK(std::abs(out[0] - T(2)) <= tol * T(4));
  CHECK(std::abs(out[1]) <= tol * T(4));
  // world_to_ego undoes the turn and the shift: ego-frame boxes turned and shifted come back.
  std::mt19937 rng(7);
  const std::vector<T> ego = random_boxes<T>(rng, 20);
  std::vector<T> w = turn_boxes(ego, pose2.heading), back(ego.size());
  for (std::size_t i = 0; i < 20; ++i) {
    w[5 * i] += pose2.x;
    w[5 * i + 1] += pose2.y;
  }
  planview::world_to_ego(w.data(), 20, pose2, back.data());
  for (std::size_t i = 0; i < 20; ++i) {
    CHECK(std::abs(back[5 * i] - ego[5 * i]) <= T(1e-4) * (std::is_same<T, float>::value ? 1 : T(1e-8)));
    CHECK(std::abs(back[5 * i + 1] - ego[5 * i + 1]) <= T(1e-4) * (std::is_same<T, float>::value ? 1 : T(1e-8)));
    const T dyaw = std::abs(back[5 * i + 2] - ego[5 * i + 2]);
    CHECK(std::min(dyaw, T(2 * kPi) - dyaw) <= T(1e-5));
  }
  // unrotate_box_gradients applies R(psi)^T to (d/dx, d/dy): (0, 1) at a quarter turn -> (1, 0).
  T g[5] = {T(0), T(1), T(2), T(3), T(4)};
  planview::unrotate_box_gradients(g, 1, quarter);
  CHECK(std::abs(g[0] - T(1)) <= tol);
  CHECK(std::abs(g[1]) <= tol);
  CHECK((g[2] == T(2) && g[3] == T(3) && g[4] == T(4)));
}

TEMPLATE_TEST_CASE("views: every renderer honours ego_heading", "[views]", float, double) {
  using T = TestType;
  std::mt19937 rng(2024);
  const std::size_t n = 40;
  const int C = 3;
  const std::vector<T> boxes = random_boxes<T>(rng, n);
  std::vector<std::int32_t> classes(n), frames(n);
  for (std::size_t i = 0; i < n; ++i) {
    classes[i] = std::int32_t(i % C);
    frames[i] = std::int32_t(i % 2);
  }
  std::vector<double> values(n);
  for (std::size_t i = 0; i < n; ++i) values[i] = double(1 + (i * 37) % 200);

  for (const T psi : {T(0.7), T(-2.1), T(3.0)}) {
    INFO("psi " << psi);
    const planview::PlanGrid<T> turned_grid(96, 80, T(-24), T(24), T(-20), T(30), psi);
    const planview::PlanGrid<T> flat(96, 80, T(-24), T(24), T(-20), T(30));
    CHECK(turned_grid.ego_heading == psi);
    const std::vector<T> rot = turn_boxes(boxes, psi);
    const std::size_t plane = std::size_t(flat.num_pixels());

    std::vector<std::uint8_t> a(C * plane), b(C * plane, 9);
    planview::render_boxes(boxes.data(), classes.data(), n, turned_grid, C, a.data());
    planview::render_boxes(rot.data(), classes.data(), n, flat, C, b.data());
    CHECK(a == b);
    CHECK(std::count(a.begin(), a.end(), 1) > 300);  // the scene is not empty
    // Every backend, and the reference.
    for (planview::SimdBackend be : planview::supported_simd_backends()) {
      std::vector<std::uint8_t> k(C * plane, 9);
      planview::render_boxes(be, boxes.data(), classes.data(), n, turned_grid, C, k.data());
      CHECK(k == b);
    }
    std::vector<std::uint8_t> r(C * plane, 9);
    planview::render_boxes_reference(boxes.data(), classes.data(), n, turned_grid, C, r.data());
    CHECK(r == b);

    // Batch: two frames.
    std::vector<float> ba(2 * C * plane), bb(2 * C * plane);
    planview::render_batch(boxes.data(), classes.data(), frames.data(), n, 2, turned_grid, C, ba.data(), 2);
    planview::render_batch(rot.data(), classes.data(), frames.data(), n, 2, flat, C, bb.data(), 2);
    CHECK(ba == bb);

    // Per-box values, both combines.
    for (auto combine : {planview::ValueCombine::max, planview::ValueCombine::overwrite}) {
      std::vector<float> va(C * plane), vb(C * plane);
      planview::render_box_values(boxes.data(), classes.data(), values.data(), n, turned_grid, C, va.data(), combine);
      planview::render_box_values(rot.data(), classes.data(), values.data(), n, flat, C, vb.data(), combine);
      CHECK(va == vb);
    }

    // Coverage (float and uint8 outputs): the same geometry up to rounding of the turn.
    std::vector<double> ca(C * plane), cb(C * plane);
    planview::render_coverage(boxes.data(), classes.data(), n, turned_grid, C, ca.data());
    planview::render_coverage(rot.data(), classes.data(), n, flat, C, cb.data());
    double worst = 0;
    for (std::size_t i = 0; i < ca.size(); ++i) worst = std::max(worst, std::abs(ca[i] - cb[i]));
    CHECK(worst <= (std::is_same<T, float>::value ? 1e-6 : 1e-12));
    std::vector<std::uint8_t> ua(C * plane), ub(C * plane);
    planview::render_coverage(boxes.data(), classes.data(), n, turned_grid, C, ua.data());
    planview::render_coverage(rot.data(), classes.data(), n, flat, C, ub.data());
    std::size_t differ = 0;  // round(255 c) may flip where 255 c sits on a half
    for (std::size_t i = 0; i < ua.size(); ++i) differ += std::abs(int(ua[i]) - int(ub[i])) > 1 ? 100 : ua[i] != ub[i];
    CHECK(differ <= 2);

    // Soft render.
    std::vector<double> sa(C * plane), sb(C * plane);
    planview::render_soft(boxes.data(), classes.data(), n, turned_grid, C, 0.3, sa.data());
    planview::render_soft(rot.data(), classes.data(), n, flat, C, 0.3, sb.data());
    worst = 0;
    for (std::size_t i = 0; i < sa.size(); ++i) worst = std::max(worst, std::abs(sa[i] - sb[i]));
    CHECK(worst <= (std::is_same<T, float>::value ? 1e-5 : 1e-12));

    // Layers: a concave polygon, a polyline, binary and coverage.
    const std::vector<T> poly = {T(-10), T(-5), T(12), T(-4), T(11), T(9), T(2), T(1.3), T(-9), T(14)};
    const std::vector<T> line = {T(-15), T(-12), T(-3), T(-2), T(4), T(-9), T(16), T(18)};
    const std::vector<T> rpoly = turn_points(poly, psi), rline = turn_points(line, psi);
    const std::size_t hw = plane;
    std::vector<std::uint8_t> la(hw), lb(hw);
    planview::fill_polygon(poly.data(), 5, turned_grid, std::uint8_t(1), la.data());
    planview::fill_polygon(rpoly.data(), 5, flat, std::uint8_t(1), lb.data());
    planview::draw_polyline(line.data(), 4, T(0.9), turned_grid, std::uint8_t(2), la.data());
    planview::draw_polyline(rline.data(), 4, T(0.9), flat, std::uint8_t(2), lb.data());
    const std::vector<std::uint8_t> lv = {1, 2, 3, 4};
    planview::draw_polyline(line.data(), lv.data(), 4, T(0.5), turned_grid, la.data());
    planview::draw_polyline(rline.data(), lv.data(), 4, T(0.5), flat, lb.data());
    CHECK(la == lb);
    CHECK(std::count(la.begin(), la.end(), 1) > 100);
    std::vector<double> pa(hw), pb(hw);
    planview::fill_polygon_coverage(poly.data(), 5, turned_grid, 1.0, pa.data());
    planview::fill_polygon_coverage(rpoly.data(), 5, flat, 1.0, pb.data());
    planview::PolygonScratch scratch;
    const std::vector<double> dv = {0.25, 0.5, 0.75, 1.0};
    planview::draw_polyline_coverage(line.data(), dv.data(), 4, T(0.9), turned_grid, 1.0, pa.data(), scratch);
    planview::draw_polyline_coverage(rline.data(), dv.data(), 4, T(0.9), flat, 1.0, pb.data(), scratch);
    worst = 0;
    for (std::size_t i = 0; i < hw; ++i) worst = std::max(worst, std::abs(pa[i] - pb[i]));
    CHECK(worst <= (std::is_same<T, float>::value ? 1e-5 : 1e-11));
  }
}

TEMPLATE_TEST_CASE("views: a quarter turn of a centred square grid is the image turned by 90 degrees", "[views]", float,
                   double) {
  using T = TestType;
  const std::int64_t W = 64;
  const planview::PlanGrid<T> flat(W, W, T(-8), T(8), T(-8), T(8));
  const planview::PlanGrid<T> quarter(W, W, T(-8), T(8), T(-8), T(8), T(kPi / 2));
  // Generic boxes and a polygon: no pixel centre within 1e-4 m of an edge (checked
  // below), so the rounding of cos(pi/2) != 0 decides no pixel.
  const std::vector<T> boxes = {T(2.31),  T(5.07),  T(0.41), T(3.3), T(1.7),   //
                                T(-4.44), T(1.93),  T(2.2),  T(2.6), T(0.93),  //
                                T(0.61),  T(-3.38), T(1.1),  T(5.3), T(2.1)};
  const std::vector<std::int32_t> classes = {0, 1, 0};
  for (std::size_t i = 0; i < 3; ++i) {
    const planview::Box<T> b{boxes[5 * i], boxes[5 * i + 1], boxes[5 * i + 2], boxes[5 * i + 3], boxes[5 * i + 4]};
    for (std::int64_t r = 0; r < W; ++r)
      for (std::int64_t c = 0; c < W; ++c) {
        const auto p = flat.pixel_to_plan(T(r), T(c));
        const long double dx = p.x() - b.x, dy = p.y() - b.y, cs = std::cos((long double)b.yaw),
                          sn = std::sin((long double)b.yaw);
        const long double s = cs * dx + sn * dy, t = -sn * dx + cs * dy;
        const long double d = std::min(std::abs(std::abs(s) - b.width / 2), std::abs(std::abs(t) - b.length / 2));
        REQUIRE(d > 1e-4L);
      }
  }
  std::vector<std::uint8_t> img0(2 * W * W), img1(2 * W * W);
  planview::render_boxes(boxes.data(), classes.data(), 3, flat, 2, img0.data());
  planview::render_boxes(boxes.data(), classes.data(), 3, quarter, 2, img1.data());
  // np.rot90 (counter-clockwise): out[r][c] = in[c][W - 1 - r].
  std::size_t mismatches = 0;
  for (int ch = 0; ch < 2; ++ch)
    for (std::int64_t r = 0; r < W; ++r)
      for (std::int64_t c = 0; c < W; ++c)
        mismatches += img1[ch * W * W + r * W + c] != img0[ch * W * W + c * W + (W - 1 - r)];
  CHECK(mismatches == 0);
  CHECK(std::count(img0.begin(), img0.end(), 1) > 300);
}

TEMPLATE_TEST_CASE("views: gradients with ego_heading match central differences", "[views]", float, double) {
  using T = TestType;
  // Both the renders and the differences run on double boxes; T only sets the grid type
  // of the gradient call, so the float instantiation of render_grad is built too.
  const double psi = 0.9;
  const planview::PlanGrid<double> grid(40, 40, -10, 10, -10, 10, psi);
  std::vector<double> boxes = {3.1, 2.2, 0.3, 4.0, 1.8, -3.3, -2.4, 1.9, 2.5, 2.9};
  const std::vector<std::int32_t> classes = {0, 1};
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<double> G(2 * 40 * 40);
  for (double& g : G) g = u(rng);
  for (const double softness : {0.0, 0.4}) {
    INFO("softness " << softness);
    auto loss = [&](const std::vector<double>& b) {
      std::vector<double> img(G.size());
      if (softness > 0)
        planview::render_soft(b.data(), classes.data(), 2, grid, 2, softness, img.data());
      else
        planview::render_coverage(b.data(), classes.data(), 2, grid, 2, img.data());
      double l = 0;
      for (std::size_t i = 0; i < G.size(); ++i) l += G[i] * img[i];
      return l;
    };
    std::vector<double> grad(10);
    planview::render_grad(boxes.data(), classes.data(), 2, grid, 2, G.data(), softness, grad.data());
    for (std::size_t k = 0; k < 10; ++k) {
      const double h = 1e-5;
      std::vector<double> bp = boxes, bm = boxes;
      bp[k] += h;
      bm[k] -= h;
      const double fd = (loss(bp) - loss(bm)) / (2 * h);
      INFO("parameter " << k);
      CHECK(grad[k] == Approx(fd).epsilon(1e-4).margin(1e-5));
    }
  }
  // The float instantiation: the same gradient up to float rounding of the boxes.
  const std::vector<T> bt(boxes.begin(), boxes.end());
  const planview::PlanGrid<T> gt(40, 40, T(-10), T(10), T(-10), T(10), T(psi));
  std::vector<double> g_t(10), g_d(10);
  planview::render_grad(bt.data(), classes.data(), 2, gt, 2, G.data(), 0.4, g_t.data());
  planview::render_grad(boxes.data(), classes.data(), 2, grid, 2, G.data(), 0.4, g_d.data());
  for (std::size_t k = 0; k < 10; ++k) CHECK(g_t[k] == Approx(g_d[k]).epsilon(1e-3).margin(1e-3));
}

TEMPLATE_TEST_CASE("views: ego_heading must be finite", "[views]", float, double) {
  using T = TestType;
  for (const T bad :
       {std::numeric_limits<T>::quiet_NaN(), std::numeric_limits<T>::infinity(), -std::numeric_limits<T>::infinity()}) {
    require_invalid_argument([&] { planview::PlanGrid<T>(8, 8, T(0), T(8), T(0), T(8), bad); }, "ego_heading");
    planview::PlanGrid<T> g(8, 8, T(0), T(8), T(0), T(8));
    g.ego_heading = bad;
    require_invalid_argument([&] { g.validate(); }, "ego_heading");
    const std::vector<T> box = {T(4), T(4), T(0), T(2), T(2)};
    const std::vector<std::int32_t> cls = {0};
    std::vector<std::uint8_t> out(64, 7);
    require_invalid_argument([&] { planview::render_boxes(box.data(), cls.data(), 1, g, 1, out.data()); },
                             "ego_heading");
    require_invalid_argument([&] { planview::fill_polygon(box.data(), 2, g, std::uint8_t(1), out.data()); },
                             "ego_heading");
    CHECK(std::count(out.begin(), out.end(), 7) == 64);  // untouched
  }
}
