// An outside consumer of planview: renders a fixed scene of a few boxes on the paper's
// default grid (512 x 512 px over X [-32, 32) m, Y [0, 64) m), then prints the number
// of set pixels per class channel and an FNV-1a checksum of the whole buffer.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <vector>

#include <Eigen/Core>
#include <planview/planview.hpp>

namespace {

/// 64-bit FNV-1a of a byte buffer.
std::uint64_t fnv1a64(const std::uint8_t* data, std::size_t n) {
  std::uint64_t h = 14695981039346656037ull;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= data[i];
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace

int main() {
  try {
    const planview::PlanGridd grid;  // the paper's default
    // KITTI's left colour camera (P2 of its calibration files).
    const planview::Camerad camera(721.5377, 609.5593, 172.854);
    const char* const names[] = {"car", "pedestrian", "cyclist"};
    const int num_classes = 3;

    std::vector<planview::Boxd> boxes;
    std::vector<std::int32_t> classes;
    // Two cars heading straight ahead (x, y, yaw, length, width).
    boxes.push_back({2.0, 10.0, 0.0, 4.5, 1.8});
    classes.push_back(0);
    boxes.push_back({-3.5, 20.0, 0.0, 4.0, 2.0});
    classes.push_back(0);
    // A pedestrian and a cyclist from monocular detections: image column, depth, local yaw, size.
    boxes.push_back(planview::box_from_detection(camera, 450.0, 15.0, 0.3, 0.9, 0.7));
    classes.push_back(1);
    boxes.push_back(planview::box_from_detection(camera, 800.0, 25.0, 1.2, 1.8, 0.6));
    classes.push_back(2);
    // A cyclist turned 30 degrees, and one partly off the left edge of the grid.
    boxes.push_back({8.0, 40.0, planview::pi_v<double> / 6, 1.8, 0.6});
    classes.push_back(2);
    boxes.push_back({-31.5, 30.0, 2.0, 1.8, 0.6});
    classes.push_back(2);

    std::vector<std::uint8_t> out(static_cast<std::size_t>(num_classes * grid.num_pixels()));
    planview::render_boxes(boxes, classes, grid, num_classes, out.data());

    std::printf("planview %s (Eigen %d.%d.%d): %zu boxes on a %lldx%lld grid\n", PLANVIEW_VERSION_STRING,
                EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION, boxes.size(),
                static_cast<long long>(grid.height), static_cast<long long>(grid.width));
    const std::size_t plane = static_cast<std::size_t>(grid.num_pixels());
    for (int k = 0; k < num_classes; ++k) {
      std::size_t set = 0;
      for (std::size_t i = 0; i < plane; ++i) set += out[k * plane + i] != 0;
      std::printf("channel %d (%s): %zu pixels\n", k, names[k], set);
    }
    std::printf("fnv1a64: %016llx\n", static_cast<unsigned long long>(fnv1a64(out.data(), out.size())));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "planview_consumer: %s\n", e.what());
    return 1;
  }
}
