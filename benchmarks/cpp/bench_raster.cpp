// Microbenchmarks of the rasterizer, per scene, kernel and backend:
//   ./bench_raster --benchmark_filter=paper
// Reports boxes/s (items) and output bytes/s.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "planview/planview.hpp"
#include "scenes.hpp"

namespace {

using planview::SimdBackend;
using planview::bench::idle;
using planview::bench::make_scenes;
using planview::bench::Scene;

template <typename Out>
void bm_render(benchmark::State& state, Scene (*make)(std::uint64_t), SimdBackend backend) {
  const std::vector<Scene> scenes = make_scenes(make);
  const Scene& first = scenes[0];
  std::vector<Out> out(static_cast<std::size_t>(first.grid.num_pixels() * first.num_classes));
  std::size_t k = 0;
  for (auto _ : state) {
    const Scene& s = scenes[k++ % scenes.size()];
    planview::render_boxes(backend, s.boxes.data(), s.classes.data(), s.size(), s.grid, s.num_classes, out.data());
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(first.size()));
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(out.size() * sizeof(Out)));
}

template <typename Out>
void bm_memset(benchmark::State& state, Scene (*make)(std::uint64_t)) {
  const Scene s = make(1);
  std::vector<Out> out(static_cast<std::size_t>(s.grid.num_pixels() * s.num_classes));
  for (auto _ : state) {
    std::memset(static_cast<void*>(out.data()), 0, out.size() * sizeof(Out));
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(out.size() * sizeof(Out)));
}

template <typename Out>
void bm_coverage(benchmark::State& state, Scene (*make)(std::uint64_t), SimdBackend backend) {
  const std::vector<Scene> scenes = make_scenes(make);
  const Scene& first = scenes[0];
  std::vector<Out> out(static_cast<std::size_t>(first.grid.num_pixels() * first.num_classes));
  std::size_t k = 0;
  const SimdBackend before = planview::set_simd_backend(backend);  // render_coverage takes the process's backend
  for (auto _ : state) {
    const Scene& s = scenes[k++ % scenes.size()];
    planview::render_coverage(s.boxes.data(), s.classes.data(), s.size(), s.grid, s.num_classes, out.data());
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  planview::set_simd_backend(before);
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(first.size()));
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(out.size() * sizeof(Out)));
}

/// One call per iteration after 2 ms of idle(), only the call timed (400 iterations,
/// about a second of idling), with `backend`: the cost of a render that does not
/// follow another one, which the AVX-512 coverage kernels pay more than the others
/// (BENCHMARKS.md).
template <typename Out>
void bm_after_idle(benchmark::State& state, bool coverage, SimdBackend backend) {
  const std::vector<Scene> scenes = make_scenes(planview::bench::paper_scene);
  const Scene& first = scenes[0];
  std::vector<Out> out(static_cast<std::size_t>(first.grid.num_pixels() * first.num_classes));
  std::size_t k = 0;
  const SimdBackend before = planview::set_simd_backend(backend);  // render_coverage takes the process's backend
  for (auto _ : state) {
    idle(2000);
    const Scene& s = scenes[k++ % scenes.size()];
    const auto t0 = std::chrono::steady_clock::now();
    if (coverage)
      planview::render_coverage(s.boxes.data(), s.classes.data(), s.size(), s.grid, s.num_classes, out.data());
    else
      planview::render_boxes(s.boxes.data(), s.classes.data(), s.size(), s.grid, s.num_classes, out.data());
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
    state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  planview::set_simd_backend(before);
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(first.size()));
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(out.size() * sizeof(Out)));
}

// Stage 1 alone: the per-box setup (sin, cos, slabs, row range).
void bm_setup(benchmark::State& state) {
  const Scene s = planview::bench::paper_scene(1);
  for (auto _ : state) {
    for (std::size_t i = 0; i < s.size(); ++i) {
      const double* b = s.boxes.data() + 5 * i;
      auto spans = planview::detail::setup_box_spans(planview::Box<double>{b[0], b[1], b[2], b[3], b[4]}, s.grid);
      benchmark::DoNotOptimize(spans);
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(s.size()));
}

void register_all() {
  struct Named {
    const char* name;
    Scene (*make)(std::uint64_t);
  } scenes[] = {{"paper", planview::bench::paper_scene},
                {"dense", planview::bench::dense_scene},
                {"large", planview::bench::large_scene}};
  for (const Named& sc : scenes) {
    benchmark::RegisterBenchmark((std::string(sc.name) + "/memset_u8").c_str(), bm_memset<std::uint8_t>, sc.make);
    for (SimdBackend b : planview::supported_simd_backends()) {
      const std::string tag = std::string(sc.name) + "/" + planview::simd_backend_name(b);
      benchmark::RegisterBenchmark((tag + "/u8").c_str(), bm_render<std::uint8_t>, sc.make, b);
    }
    if (sc.make == planview::bench::paper_scene) {
      benchmark::RegisterBenchmark("paper/memset_f32", bm_memset<float>, sc.make);
      for (SimdBackend b : planview::supported_simd_backends())
        benchmark::RegisterBenchmark((std::string("paper/") + planview::simd_backend_name(b) + "/f32").c_str(),
                                     bm_render<float>, sc.make, b);
    }
  }
  benchmark::RegisterBenchmark("paper/setup_only", bm_setup);
  // Exact coverage (raster/coverage.hpp, the default backend), float32 and uint8 outputs.
  benchmark::RegisterBenchmark("paper/coverage/f32", bm_coverage<float>, planview::bench::paper_scene,
                               planview::simd_backend());
  benchmark::RegisterBenchmark("paper/coverage/u8", bm_coverage<std::uint8_t>, planview::bench::paper_scene,
                               planview::simd_backend());
  benchmark::RegisterBenchmark("coarse/coverage/u8", bm_coverage<std::uint8_t>, planview::bench::coarse_scene,
                               planview::simd_backend());
  // Single calls after 2 ms of other work, binary and coverage, with the process's
  // backend; where that is AVX-512, coverage with AVX2 too (after idle and back to back).
  const SimdBackend best = planview::simd_backend();  // PLANVIEW_ISA may lower it
  auto after = [](const std::string& name, bool coverage, SimdBackend backend) {
    benchmark::RegisterBenchmark(name.c_str(), bm_after_idle<std::uint8_t>, coverage, backend)
        ->UseManualTime()
        ->Iterations(400);
  };
  after("paper/after_idle/u8", false, best);
  after("paper/after_idle/coverage/u8", true, best);
  if (best == SimdBackend::avx512) {
    after("paper/after_idle/coverage/u8/avx2", true, SimdBackend::avx2);
    benchmark::RegisterBenchmark("paper/coverage/u8/avx2", bm_coverage<std::uint8_t>, planview::bench::paper_scene,
                                 SimdBackend::avx2);
  }
}

}  // namespace

int main(int argc, char** argv) {
  register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
