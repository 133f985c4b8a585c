// render_grad and render_soft (coverage_grad.hpp): the gradient of exact coverage
// against central differences of render_coverage (an independent forward), the
// hand-derived area derivatives, the soft forward against its formula written out
// per pixel, and the preconditions.
#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <vector>

#include <catch2/catch.hpp>

#include "planview/raster/coverage.hpp"
#include "planview/raster/coverage_grad.hpp"

using planview::PlanGrid;

namespace {

const PlanGrid<double> grid(12, 14, -3.0, 4.0, 0.0, 9.0);  // 0.5 m x 0.75 m pixels
const std::vector<double> boxes = {0.31, 2.13, 0.41, 2.33, 1.07, 2.23, 4.37, 2.03, 1.41, 0.73};
const std::vector<std::int64_t> classes = {0, 1};

double loss(const std::vector<double>& b, const std::vector<double>& G, double softness) {
  std::vector<double> img(G.size());
  if (softness == 0)
    planview::render_coverage(b.data(), classes.data(), 2, grid, 2, img.data());
  else
    planview::render_soft(b.data(), classes.data(), 2, grid, 2, softness, img.data());
  double s = 0;
  for (std::size_t i = 0; i < G.size(); ++i) s += G[i] * img[i];
  return s;
}

double sigmoid(double z) { return 1 / (1 + std::exp(-z)); }

}  // namespace

TEST_CASE("render_grad matches central differences", "[coverage_grad]") {
  std::mt19937 rng(5);
  std::normal_distribution<double> normal;
  std::vector<double> G(2 * 12 * 14);
  for (double& g : G) g = normal(rng);
  for (double softness : {0.0, 0.3}) {
    std::vector<double> grad(10);
    planview::render_grad(boxes.data(), classes.data(), 2, grid, 2, G.data(), softness, grad.data());
    for (int j = 0; j < 10; ++j) {
      std::vector<double> up = boxes, down = boxes;
      up[j] += 1e-6;
      down[j] -= 1e-6;
      const double fd = (loss(up, G, softness) - loss(down, G, softness)) / 2e-6;
      CHECK(grad[j] == Approx(fd).margin(1e-6));
    }
  }
}

TEST_CASE("render_grad of the total area: dA/dl = w / (sx sy), dA/dw = l / (sx sy)", "[coverage_grad]") {
  std::vector<double> G(2 * 12 * 14, 1.0), grad(10);
  planview::render_grad(boxes.data(), classes.data(), 2, grid, 2, G.data(), 0.0, grad.data());
  const double a = 1 / (0.5 * 0.75);
  for (int i = 0; i < 2; ++i) {
    for (int k = 0; k < 3; ++k) CHECK(grad[5 * i + k] == Approx(0).margin(1e-11));
    CHECK(grad[5 * i + 3] == Approx(boxes[5 * i + 4] * a).epsilon(1e-12));
    CHECK(grad[5 * i + 4] == Approx(boxes[5 * i + 3] * a).epsilon(1e-12));
  }
}

TEST_CASE("render_soft is the product of four sigmoids", "[coverage_grad]") {
  const double tau = 0.2;
  std::vector<double> img(2 * 12 * 14);
  planview::render_soft(boxes.data(), classes.data(), 2, grid, 2, tau, img.data());
  for (int c = 0; c < 2; ++c)
    for (int r = 0; r < 12; ++r)
      for (int k = 0; k < 14; ++k) {
        const double X = -3.0 + (k + 0.5) * 0.5, Y = 9.0 - (r + 0.5) * 0.75;
        const double* b = boxes.data() + 5 * c;
        const double s = std::cos(b[2]) * (X - b[0]) + std::sin(b[2]) * (Y - b[1]);
        const double t = -std::sin(b[2]) * (X - b[0]) + std::cos(b[2]) * (Y - b[1]);
        const double v = sigmoid((b[4] / 2 - s) / tau) * sigmoid((b[4] / 2 + s) / tau) * sigmoid((b[3] / 2 - t) / tau) *
                         sigmoid((b[3] / 2 + t) / tau);
        CHECK(img[(c * 12 + r) * 14 + k] == Approx(v).margin(2e-7));
      }
}

TEST_CASE("render_grad and render_soft preconditions", "[coverage_grad]") {
  std::vector<double> G(2 * 12 * 14), grad(10), img(2 * 12 * 14);
  CHECK_THROWS_AS(planview::render_grad(boxes.data(), classes.data(), 2, grid, 2, G.data(), -1.0, grad.data()),
                  std::invalid_argument);
  CHECK_THROWS_AS(planview::render_soft(boxes.data(), classes.data(), 2, grid, 2, 0.0, img.data()),
                  std::invalid_argument);
  const std::vector<std::int64_t> bad = {0, 2};
  CHECK_THROWS_AS(planview::render_grad(boxes.data(), bad.data(), 2, grid, 2, G.data(), 0.0, grad.data()),
                  std::invalid_argument);
}

TEST_CASE("render_grad of overlapping boxes: saturated pixels pass no gradient", "[coverage_grad]") {
  // Box 1 lies wholly inside box 0 (one class), more than a pixel from its edges, so every
  // pixel it touches is wholly covered by box 0: the image is box 0's alone, so box 1's
  // gradient is 0 and box 0's equals its gradient without box 1; box 2 crosses box 0, and
  // its gradient matches central differences of the saturated render.
  const std::vector<double> three = {1.13, 4.62, -0.61, 4.17, 3.41, 1.21, 4.55, 0.29,
                                     0.93, 0.57, 0.37,  4.11, 0.43, 3.71, 1.93};
  const std::vector<std::int64_t> one_class = {0, 0, 0};
  std::mt19937 rng(11);
  std::normal_distribution<double> normal;
  std::vector<double> G(static_cast<std::size_t>(grid.num_pixels()));
  for (double& v : G) v = normal(rng);
  for (double softness : {0.0, 0.3}) {
    std::vector<double> grad(15), alone(5);
    planview::render_grad(three.data(), one_class.data(), 2, grid, 1, G.data(), softness, grad.data());
    planview::render_grad(three.data(), one_class.data(), 1, grid, 1, G.data(), softness, alone.data());
    if (softness == 0)
      for (int k = 0; k < 5; ++k) {
        CHECK(std::abs(grad[5 + k]) < 1e-12);
        CHECK(grad[k] == Approx(alone[k]).margin(1e-12));
      }
    planview::render_grad(three.data(), one_class.data(), 3, grid, 1, G.data(), softness, grad.data());
    auto loss3 = [&](const std::vector<double>& b) {
      std::vector<double> img(G.size());
      if (softness == 0)
        planview::render_coverage(b.data(), one_class.data(), 3, grid, 1, img.data());
      else
        planview::render_soft(b.data(), one_class.data(), 3, grid, 1, softness, img.data());
      double s = 0;
      for (std::size_t i = 0; i < G.size(); ++i) s += G[i] * img[i];
      return s;
    };
    for (int k = 0; k < 15; ++k) {
      std::vector<double> up = three, down = three;
      up[k] += 1e-6;
      down[k] -= 1e-6;
      CHECK(grad[k] == Approx((loss3(up) - loss3(down)) / 2e-6).margin(1e-5));
    }
  }
}

TEST_CASE("render_grad reads a float upstream gradient as the same values in double", "[coverage_grad]") {
  // Overlapping boxes of one class (the masked path) and a box of another: a float G and
  // the double G holding exactly its values give the same gradient, bit for bit.
  const std::vector<double> three = {1.13, 4.62, -0.61, 4.17, 3.41, 0.37, 4.11, 0.43,
                                     3.71, 1.93, 0.31,  2.13, 0.41, 2.33, 1.07};
  const std::vector<std::int64_t> ids = {0, 0, 1};
  std::mt19937 rng(5);
  std::normal_distribution<float> normal;
  std::vector<float> Gf(static_cast<std::size_t>(2 * grid.num_pixels()));
  for (float& v : Gf) v = normal(rng);
  const std::vector<double> Gd(Gf.begin(), Gf.end());
  for (double softness : {0.0, 0.3}) {
    std::vector<double> from_float(15), from_double(15);
    planview::render_grad(three.data(), ids.data(), 3, grid, 2, Gf.data(), softness, from_float.data());
    planview::render_grad(three.data(), ids.data(), 3, grid, 2, Gd.data(), softness, from_double.data());
    CHECK(from_float == from_double);
    PlanGrid<float> grid_f(12, 14, -3.0f, 4.0f, 0.0f, 9.0f);
    const std::vector<float> three_f(three.begin(), three.end());
    std::vector<double> float_boxes(15);
    planview::render_grad(three_f.data(), ids.data(), 3, grid_f, 2, Gf.data(), softness, float_boxes.data());
    for (double v : float_boxes) CHECK(std::isfinite(v));
  }
}
