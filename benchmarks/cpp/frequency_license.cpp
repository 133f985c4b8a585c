// Which work slows the core down afterwards (BENCHMARKS.md, uint8 coverage):
//   ./frequency_license [rounds]
// Many x86 CPUs lower their clock while they run "heavy" 512-bit instructions (the AVX-512
// frequency license) and keep it low for about 2 ms after the last one. A plain memset of
// 512 KiB (in L2, clock-bound) measures that clock: each probe runs 3 ms after the core has
// been idle (scalar spin), then twelve times in turn with a timed memset after it; the last
// six memsets count. Probes: nothing, single instruction kinds (256- and 512-bit), and the
// paper-scene renders in binary and coverage mode (uint8, the process's backend; PLANVIEW_ISA
// selects another). Prints, per probe, the memset's median and its ratio to the idle one, and
// the probe's own time in its first, second and last six calls (what a transition costs).
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "planview/planview.hpp"
#include "scenes.hpp"

#if PLANVIEW_X86_SIMD
#include <immintrin.h>
#endif

namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

/// Repetitions of each instruction probe: a few microseconds of work.
constexpr int probe_iterations = 3000;

double no_probe() { return 0.0; }

/// The probes' start value, read at run time so that the compiler cannot fold their loops.
volatile double g_seed = 1.0;

#if PLANVIEW_X86_SIMD
// Four independent chains of one instruction each, so the probe runs at its throughput.
PLANVIEW_TARGET("avx2") double ymm_mul() {
  __m256d a = _mm256_set1_pd(g_seed), b = a, c = a, d = a;
  const __m256d m = _mm256_set1_pd(1.0000001);
  for (int i = 0; i < probe_iterations; ++i) {
    a = _mm256_mul_pd(a, m), b = _mm256_mul_pd(b, m), c = _mm256_mul_pd(c, m), d = _mm256_mul_pd(d, m);
  }
  alignas(32) double lanes[4];
  _mm256_store_pd(lanes, _mm256_add_pd(_mm256_add_pd(a, b), _mm256_add_pd(c, d)));
  return lanes[0];
}

PLANVIEW_AVX512_WARNINGS_BEGIN

PLANVIEW_TARGET("avx512f") double zmm_add() {
  __m512d a = _mm512_set1_pd(g_seed), b = a, c = a, d = a;
  const __m512d m = _mm512_set1_pd(g_seed * 1e-30);
  for (int i = 0; i < probe_iterations; ++i) {
    a = _mm512_add_pd(a, m), b = _mm512_add_pd(b, m), c = _mm512_add_pd(c, m), d = _mm512_add_pd(d, m);
  }
  return _mm512_reduce_add_pd(_mm512_add_pd(_mm512_add_pd(a, b), _mm512_add_pd(c, d)));
}

PLANVIEW_TARGET("avx512f") double zmm_integer_add() {
  __m512i a = _mm512_set1_epi64(static_cast<long long>(g_seed)), b = a, c = a, d = a;
  const __m512i m = _mm512_set1_epi64(static_cast<long long>(g_seed) + 2);
  for (int i = 0; i < probe_iterations; ++i) {
    a = _mm512_add_epi64(a, m), b = _mm512_add_epi64(b, m), c = _mm512_add_epi64(c, m), d = _mm512_add_epi64(d, m);
  }
  return double(_mm512_reduce_add_epi64(_mm512_add_epi64(_mm512_add_epi64(a, b), _mm512_add_epi64(c, d))));
}

PLANVIEW_TARGET("avx512f") double zmm_mul() {
  __m512d a = _mm512_set1_pd(g_seed), b = a, c = a, d = a;
  const __m512d m = _mm512_set1_pd(1.0000001);
  for (int i = 0; i < probe_iterations; ++i) {
    a = _mm512_mul_pd(a, m), b = _mm512_mul_pd(b, m), c = _mm512_mul_pd(c, m), d = _mm512_mul_pd(d, m);
  }
  return _mm512_reduce_add_pd(_mm512_add_pd(_mm512_add_pd(a, b), _mm512_add_pd(c, d)));
}

PLANVIEW_TARGET("avx512f") double zmm_min() {
  __m512d a = _mm512_set1_pd(g_seed), b = a, c = a, d = a;
  const __m512d m = _mm512_set1_pd(g_seed * 1e30);
  for (int i = 0; i < probe_iterations; ++i) {
    a = _mm512_min_pd(a, m), b = _mm512_min_pd(b, m), c = _mm512_min_pd(c, m), d = _mm512_min_pd(d, m);
  }
  return _mm512_reduce_add_pd(_mm512_add_pd(_mm512_add_pd(a, b), _mm512_add_pd(c, d)));
}

PLANVIEW_TARGET("avx512f") double zmm_round() {
  __m512d a = _mm512_set1_pd(g_seed), b = a, c = a, d = a;
  for (int i = 0; i < probe_iterations; ++i) {
    a = _mm512_roundscale_pd(a, 1), b = _mm512_roundscale_pd(b, 1);
    c = _mm512_roundscale_pd(c, 1), d = _mm512_roundscale_pd(d, 1);
  }
  return _mm512_reduce_add_pd(_mm512_add_pd(_mm512_add_pd(a, b), _mm512_add_pd(c, d)));
}

PLANVIEW_AVX512_WARNINGS_END
#endif

struct Probe {
  const char* name;
  double (*run)();
};

const std::vector<planview::bench::Scene>* g_scenes = nullptr;
std::vector<std::uint8_t>* g_render_out = nullptr;
std::size_t g_next_scene = 0;

const planview::bench::Scene& next_scene() {
  const planview::bench::Scene& s = (*g_scenes)[g_next_scene];
  g_next_scene = (g_next_scene + 1) % g_scenes->size();
  return s;
}

double render_binary() {
  const planview::bench::Scene& s = next_scene();
  planview::render_boxes(s.boxes.data(), s.classes.data(), s.size(), s.grid, s.num_classes, g_render_out->data());
  return (*g_render_out)[0];
}

double render_coverage() {
  const planview::bench::Scene& s = next_scene();
  planview::render_coverage(s.boxes.data(), s.classes.data(), s.size(), s.grid, s.num_classes, g_render_out->data());
  return (*g_render_out)[0];
}

}  // namespace

int main(int argc, char** argv) {
  const int rounds = argc > 1 ? std::max(1, std::atoi(argv[1])) : 60;
  const std::vector<planview::bench::Scene> scenes = planview::bench::make_scenes(planview::bench::paper_scene);
  std::vector<std::uint8_t> render_out(static_cast<std::size_t>(scenes[0].grid.num_pixels() * scenes[0].num_classes));
  g_scenes = &scenes;
  g_render_out = &render_out;

  std::vector<Probe> probes = {{"nothing (idle)", no_probe}};
#if PLANVIEW_X86_SIMD
  const bool avx2 = __builtin_cpu_supports("avx2"), avx512 = __builtin_cpu_supports("avx512f");
  if (avx2) probes.push_back({"256-bit multiply", ymm_mul});
  if (avx512) {
    probes.push_back({"512-bit add", zmm_add});
    probes.push_back({"512-bit integer add", zmm_integer_add});
    probes.push_back({"512-bit multiply", zmm_mul});
    probes.push_back({"512-bit min", zmm_min});
    probes.push_back({"512-bit round", zmm_round});
  }
#endif
  probes.push_back({"render, binary", render_binary});
  probes.push_back({"render, coverage", render_coverage});

  constexpr int calls = 12, counted_from = 6;
  std::vector<char> target(512 * 1024);
  // memset_time[p]: the memsets after calls counted_from.. of probe p; probe_time[p][k]: its call k.
  std::vector<std::vector<double>> memset_time(probes.size());
  std::vector<std::vector<std::vector<double>>> probe_time(probes.size(), std::vector<std::vector<double>>(calls));
  volatile double sink = 0;
  for (int r = 0; r < rounds; ++r)
    for (std::size_t p = 0; p < probes.size(); ++p) {
      planview::bench::idle(3000.0);
      for (int k = 0; k < calls; ++k) {
        const auto t0 = Clock::now();
        sink = sink + probes[p].run();
        const auto t1 = Clock::now();
        std::memset(target.data(), k + 1, target.size());
        const auto t2 = Clock::now();
        sink = sink + target[static_cast<std::size_t>(k) * 4096];
        probe_time[p][static_cast<std::size_t>(k)].push_back(
            std::chrono::duration<double, std::micro>(t1 - t0).count());
        if (k >= counted_from) memset_time[p].push_back(std::chrono::duration<double, std::micro>(t2 - t1).count());
      }
    }
  std::printf("backend %s, %d rounds of 12 calls per probe after 3 ms idle; us\n",
              planview::simd_backend_name(planview::simd_backend()), rounds);
  std::printf("%-22s %12s %14s | %14s %10s %12s\n", "probe", "memset after", "x after idle", "probe: call 1", "call 2",
              "calls 7-12");
  const double idle_us = median(memset_time[0]);
  for (std::size_t p = 0; p < probes.size(); ++p) {
    std::vector<double> late;
    for (int k = counted_from; k < calls; ++k)
      late.insert(late.end(), probe_time[p][static_cast<std::size_t>(k)].begin(),
                  probe_time[p][static_cast<std::size_t>(k)].end());
    std::printf("%-22s %12.2f %14.2f | %14.2f %10.2f %12.2f\n", probes[p].name, median(memset_time[p]),
                median(memset_time[p]) / idle_us, median(probe_time[p][0]), median(probe_time[p][1]), median(late));
  }
  return 0;
}
