// The reference scenes of BENCHMARKS.md, shared by the C++ benchmarks (benchmarks/compare.py
// builds the same scenes in numpy).
#pragma once

#include <chrono>
#include <cstdint>
#include <random>
#include <vector>

#include "planview/grid.hpp"

namespace planview::bench {

struct Scene {
  PlanGrid<double> grid;
  int num_classes = 1;
  std::vector<double> boxes;  // N x 5
  std::vector<std::int32_t> classes;
  std::size_t size() const { return classes.size(); }
};

inline void add_boxes(Scene& s, std::mt19937_64& rng, int count, double length, double width, int cls) {
  std::uniform_real_distribution<double> ux(s.grid.x0, s.grid.x1), uy(s.grid.y0, s.grid.y1),
      uyaw(0.0, 6.283185307179586);
  for (int i = 0; i < count; ++i) {
    s.boxes.insert(s.boxes.end(), {ux(rng), uy(rng), uyaw(rng), length, width});
    s.classes.push_back(cls);
  }
}

/// The paper scene: 512 x 512 px over 64 m x 64 m, 30 vehicles (4.5 x 1.9 m), 20 pedestrians (0.6 x 0.6 m).
inline Scene paper_scene(std::uint64_t seed = 1) {
  Scene s;
  s.num_classes = 2;
  std::mt19937_64 rng(seed);
  add_boxes(s, rng, 30, 4.5, 1.9, 0);
  add_boxes(s, rng, 20, 0.6, 0.6, 1);
  return s;
}

/// The paper scene's boxes on a coarse grid: 4 x 4 px of 16 m, where most boxes of a class
/// share rows with most others (the worst case of the coverage kernels' shared-row search).
inline Scene coarse_scene(std::uint64_t seed = 1) {
  Scene s = paper_scene(seed);
  s.grid = PlanGrid<double>(4, 4, -32, 32, 0, 64);
  return s;
}

/// The dense scene: 1024 x 1024 px over 64 m x 64 m, 4 classes, 200 boxes of mixed sizes.
inline Scene dense_scene(std::uint64_t seed = 2) {
  Scene s;
  s.grid = PlanGrid<double>(1024, 1024, -32, 32, 0, 64);
  s.num_classes = 4;
  std::mt19937_64 rng(seed);
  add_boxes(s, rng, 80, 4.5, 1.9, 0);   // cars
  add_boxes(s, rng, 60, 0.6, 0.6, 1);   // pedestrians
  add_boxes(s, rng, 40, 1.8, 0.7, 2);   // cyclists
  add_boxes(s, rng, 20, 12.0, 2.6, 3);  // trucks
  return s;
}

/// The large scene: 4096 x 4096 px, 1 class, 64 boxes each covering about 1% of the grid.
inline Scene large_scene(std::uint64_t seed = 3) {
  Scene s;
  s.grid = PlanGrid<double>(4096, 4096, -32, 32, 0, 64);
  s.num_classes = 1;
  std::mt19937_64 rng(seed);
  add_boxes(s, rng, 64, 6.4, 6.4, 0);  // 6.4 m squared = 1% of 64 m x 64 m
  return s;
}

/// Scenes of different random boxes (seeds 1 to 16), cycled through call by call: a data
/// loader never renders the same boxes twice, and one repeated scene would let the branch
/// predictor learn it.
constexpr std::uint64_t scenes_per_benchmark = 16;

inline std::vector<Scene> make_scenes(Scene (*make)(std::uint64_t)) {
  std::vector<Scene> scenes;
  for (std::uint64_t seed = 1; seed <= scenes_per_benchmark; ++seed) scenes.push_back(make(seed));
  return scenes;
}

/// Waits `micros` doing light scalar work (what a data loader's Python does between
/// renders).
inline void idle(double micros) {
  const auto t0 = std::chrono::steady_clock::now();
  volatile std::uint64_t x = 1;
  while (std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() < micros)
    x = x * 3 + 1;
}

}  // namespace planview::bench
