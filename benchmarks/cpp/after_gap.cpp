// The cost of a render that follows other work, call by call (BENCHMARKS.md, uint8 coverage):
//   ./after_gap [streaks]
// Streaks of 16 renders of the paper scene (the 16 scenes of bench_raster), each call timed,
// after a gap of scalar work of 0 (the streak follows one of the same mode), 1 or 3 ms, and
// (on AVX-512 CPUs) 3 ms followed by 1 ms of dense 512-bit FMAs, which holds the AVX-512
// frequency license into the streak (benchmarks/cpp/frequency_license); binary and coverage
// modes, uint8, the process's backend (PLANVIEW_ISA selects another). The gaps and modes are
// interleaved streak by streak, so the host's noise falls on all of them alike.
// Prints, per mode and gap, the medians of calls 1 to 4 and the mean of the 16 medians.
// Then the clock through longer coverage streaks (40 calls, no gap or 3 ms): before one call
// per streak (call 0, 4, ..., 36 in turn, so the probe disturbs each streak once), a chain of
// 20000 dependent scalar steps is timed, whose time follows the core clock; printed beside the
// coverage call's own time, and the chain's time with no AVX-512 work before it.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "planview/planview.hpp"
#include "scenes.hpp"

#if PLANVIEW_X86_SIMD
#include <immintrin.h>
#endif

namespace {

using Clock = std::chrono::steady_clock;

double micros_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

/// ns for 20000 dependent scalar steps (x = 3 x + 1): no memory, so its time follows the clock.
PLANVIEW_NOINLINE double clock_probe() {
  const auto t0 = Clock::now();
  std::uint64_t x = 1;
  for (int i = 0; i < 20000; ++i) {
    x = x * 3 + 1;
#if defined(__GNUC__) || defined(__clang__)
    asm volatile("" : "+r"(x));  // keeps the chain: one step per iteration, not folded
#endif
  }
  return std::chrono::duration<double, std::nano>(Clock::now() - t0).count();
}

#if PLANVIEW_X86_SIMD
PLANVIEW_AVX512_WARNINGS_BEGIN

/// The FMAs' start value, read at run time so that the compiler cannot fold them.
volatile double g_seed = 1.0;

/// Eight chains of 512-bit FMAs for `micros`.
PLANVIEW_TARGET("avx512f") double fma_burst(double micros) {
  __m512d a = _mm512_set1_pd(g_seed), b = a, c = a, d = a, e = a, f = a, g = a, h = a;
  const __m512d m = _mm512_set1_pd(0.9999999), k = _mm512_set1_pd(1e-9);
  const auto t0 = Clock::now();
  while (std::chrono::duration<double, std::micro>(Clock::now() - t0).count() < micros)
    for (int i = 0; i < 100; ++i) {
      a = _mm512_fmadd_pd(a, m, k), b = _mm512_fmadd_pd(b, m, k), c = _mm512_fmadd_pd(c, m, k);
      d = _mm512_fmadd_pd(d, m, k), e = _mm512_fmadd_pd(e, m, k), f = _mm512_fmadd_pd(f, m, k);
      g = _mm512_fmadd_pd(g, m, k), h = _mm512_fmadd_pd(h, m, k);
    }
  return _mm512_reduce_add_pd(_mm512_add_pd(_mm512_add_pd(_mm512_add_pd(a, b), _mm512_add_pd(c, d)),
                                            _mm512_add_pd(_mm512_add_pd(e, f), _mm512_add_pd(g, h))));
}

PLANVIEW_AVX512_WARNINGS_END
#endif

/// One uint8 render of scene sc into out: coverage (mode 1) or binary (mode 0).
void render(const planview::bench::Scene& sc, int mode, std::uint8_t* out) {
  if (mode == 1)
    planview::render_coverage(sc.boxes.data(), sc.classes.data(), sc.size(), sc.grid, sc.num_classes, out);
  else
    planview::render_boxes(sc.boxes.data(), sc.classes.data(), sc.size(), sc.grid, sc.num_classes, out);
}

}  // namespace

int main(int argc, char** argv) {
  const int streaks = argc > 1 ? std::max(1, std::atoi(argv[1])) : 200;
  constexpr int calls = int(planview::bench::scenes_per_benchmark);  // one streak: each scene once
  const double gaps[] = {0.0, 1000.0, 3000.0, 3000.0};
  const double fma_after[] = {0.0, 0.0, 0.0, 1000.0};  // us of 512-bit FMAs after the gap's spin
  constexpr int num_gaps = 4;
#if PLANVIEW_X86_SIMD
  const int gaps_run = __builtin_cpu_supports("avx512f") ? num_gaps : num_gaps - 1;
#else
  const int gaps_run = num_gaps - 1;
#endif
  volatile double sink = 0;
  const std::vector<planview::bench::Scene> scenes = planview::bench::make_scenes(planview::bench::paper_scene);
  const planview::bench::Scene& first = scenes[0];
  std::vector<std::uint8_t> out(static_cast<std::size_t>(first.grid.num_pixels() * first.num_classes));
  // times[mode][gap][call]: one sample per streak.
  std::vector<double> times[2][num_gaps][calls];
  for (int s = 0; s < streaks; ++s)
    for (int mode = 0; mode < 2; ++mode)
      for (int g = 0; g < gaps_run; ++g) {
        // No gap: right after an untimed streak of the same mode. A gap: the spin after
        // the previous streak, which is of the same mode.
        for (int pass = g == 0 ? 0 : 1; pass < 2; ++pass) {
          if (pass == 1) planview::bench::idle(gaps[g]);
#if PLANVIEW_X86_SIMD
          if (pass == 1 && fma_after[g] > 0) sink = sink + fma_burst(fma_after[g]);
#endif
          for (int k = 0; k < calls; ++k) {
            const planview::bench::Scene& sc = scenes[static_cast<std::size_t>(k)];
            const auto t0 = Clock::now();
            render(sc, mode, out.data());
            if (pass == 1) times[mode][g][k].push_back(micros_since(t0));
          }
        }
      }
  std::printf("backend %s, %d streaks of %d calls (paper scene, uint8), us per call\n",
              planview::simd_backend_name(planview::simd_backend()), streaks, calls);
  std::printf("%-9s %-22s %8s %8s %8s %8s %12s\n", "mode", "gap", "call 1", "call 2", "call 3", "call 4", "mean of 16");
  for (int mode = 0; mode < 2; ++mode)
    for (int g = 0; g < gaps_run; ++g) {
      double mean = 0;
      for (int k = 0; k < calls; ++k) mean += median(times[mode][g][k]) / calls;
      char gap[32] = "none";
      if (g > 0 && fma_after[g] > 0)
        std::snprintf(gap, sizeof gap, "%.0f ms + %.0f ms FMA", gaps[g] / 1000, fma_after[g] / 1000);
      else if (g > 0)
        std::snprintf(gap, sizeof gap, "%.0f ms", gaps[g] / 1000);
      std::printf("%-9s %-22s %8.1f %8.1f %8.1f %8.1f %12.1f\n", mode ? "coverage" : "binary", gap,
                  median(times[mode][g][0]), median(times[mode][g][1]), median(times[mode][g][2]),
                  median(times[mode][g][3]), mean);
    }

  // The clock through longer coverage streaks.
  constexpr int long_calls = 40, probe_every = 4;
  std::vector<double> probe_ns[2][long_calls], call_us[2][long_calls];
  for (int s = 0; s < streaks; ++s)
    for (int g = 0; g < 2; ++g) {
      for (int k = 0; k < calls; ++k) {  // the streak before: no gap within
        const planview::bench::Scene& sc = scenes[static_cast<std::size_t>(k)];
        render(sc, 1, out.data());
      }
      if (g == 1) planview::bench::idle(3000.0);
      const int probed = (s % (long_calls / probe_every)) * probe_every;
      for (int k = 0; k < long_calls; ++k) {
        const planview::bench::Scene& sc = scenes[static_cast<std::size_t>(k % calls)];
        if (k == probed) probe_ns[g][k].push_back(clock_probe());
        const auto t0 = Clock::now();
        render(sc, 1, out.data());
        call_us[g][k].push_back(micros_since(t0));
      }
    }
  std::vector<double> idle_ns;
  planview::bench::idle(3000.0);
  for (int i = 0; i < 50; ++i) idle_ns.push_back(clock_probe());
  std::printf(
      "\ncoverage streaks of %d calls: the clock probe (ns, %.0f with no AVX-512 work before it) and the call\n",
      long_calls, median(idle_ns));
  std::printf("%-6s %14s %14s %14s %14s\n", "call", "probe, no gap", "probe, 3 ms", "us, no gap", "us, 3 ms");
  for (int k = 0; k < long_calls; k += probe_every)
    if (!probe_ns[0][k].empty() && !probe_ns[1][k].empty())
      std::printf("%-6d %14.0f %14.0f %14.1f %14.1f\n", k, median(probe_ns[0][k]), median(probe_ns[1][k]),
                  median(call_us[0][k]), median(call_us[1][k]));
  return 0;
}
