// Run-time choice of the SIMD kernel, in the simdjson style: the best kernel the
// CPU supports (default_simd_backend), chosen once by CPUID; the environment
// variable PLANVIEW_ISA (scalar, sse2, avx2, avx512, neon) selects another supported
// one; set_simd_backend overrides it for tests and benchmarks. The scalar kernel is
// always present. A build that defines __AVX2__ (or __AVX512F__) compiles those
// kernels in statically and takes them without CPUID; on AArch64 the NEON kernel is
// always supported.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "planview/detail/config.hpp"
#include "planview/raster/kernels/neon.hpp"
#include "planview/raster/kernels/rank_sort.hpp"
#include "planview/raster/kernels/scalar.hpp"
#include "planview/raster/kernels/setup_avx2.hpp"
#include "planview/raster/kernels/x86.hpp"

namespace planview {

/// The rasterizer's kernels: scalar, then the x86-64 ones lowest first, then AArch64's.
enum class SimdBackend : int { scalar = 0, sse2 = 1, avx2 = 2, avx512 = 3, neon = 4 };

/// Every backend there is, in enum order (supported here or not).
inline constexpr SimdBackend all_simd_backends[] = {SimdBackend::scalar, SimdBackend::sse2, SimdBackend::avx2,
                                                    SimdBackend::avx512, SimdBackend::neon};

/// The backend's name: "scalar", "sse2", "avx2", "avx512" or "neon" ("unknown" for
/// a value outside the enum).
inline const char* simd_backend_name(SimdBackend b) {
  switch (b) {
    case SimdBackend::scalar:
      return "scalar";
    case SimdBackend::sse2:
      return "sse2";
    case SimdBackend::avx2:
      return "avx2";
    case SimdBackend::avx512:
      return "avx512";
    case SimdBackend::neon:
      return "neon";
  }
  return "unknown";
}

/// The backend called name; throws std::invalid_argument for an unknown name.
inline SimdBackend parse_simd_backend(const std::string& name) {
  for (SimdBackend b : all_simd_backends)
    if (name == simd_backend_name(b)) return b;
  throw std::invalid_argument("backend: unknown SIMD backend '" + name + "' (scalar, sse2, avx2, avx512, neon)");
}

/// The best backend this CPU (and this build) supports.
inline SimdBackend best_simd_backend() {
#if PLANVIEW_ARM_NEON
  return SimdBackend::neon;
#elif PLANVIEW_X86_SIMD
#if defined(__AVX512F__) && defined(__AVX512BW__) && defined(__AVX512VL__) && defined(__BMI2__)
  return SimdBackend::avx512;
#else
  __builtin_cpu_init();
  // The AVX-512 kernels' masked byte stores need AVX-512BW, their 16-byte ones AVX-512VL
  // (every CPU with BW has it), and BZHI is from BMI2.
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl") &&
      __builtin_cpu_supports("bmi2"))
    return SimdBackend::avx512;
#if defined(__AVX2__)
  return SimdBackend::avx2;
#else
  if (__builtin_cpu_supports("avx2")) return SimdBackend::avx2;
  return SimdBackend::sse2;  // part of x86-64
#endif
#endif
#else
  return SimdBackend::scalar;
#endif
}

/// The backend used unless PLANVIEW_ISA or set_simd_backend choose another: the
/// best supported. (On the paper scene the AVX-512 kernel, with its masked stores,
/// measured faster than the AVX2 one; BENCHMARKS.md.)
inline SimdBackend default_simd_backend() { return best_simd_backend(); }

/// Whether this CPU and build can run backend b: scalar always; on x86-64 every
/// x86 backend up to the best; on AArch64 neon.
inline bool simd_backend_supported(SimdBackend b) {
  if (b == SimdBackend::scalar) return true;
  const SimdBackend best = best_simd_backend();
  if (best == SimdBackend::neon) return b == SimdBackend::neon;
  return int(b) > 0 && int(b) <= int(best) && int(best) <= int(SimdBackend::avx512);
}

/// Every backend usable here, lowest first (scalar first, best_simd_backend() last).
inline std::vector<SimdBackend> supported_simd_backends() {
  std::vector<SimdBackend> all;
  for (SimdBackend b : all_simd_backends)
    if (simd_backend_supported(b)) all.push_back(b);
  return all;
}

namespace detail {

/// The chosen backend: default_simd_backend(), or the one PLANVIEW_ISA names if this
/// CPU supports it (an unknown or unsupported name is ignored here; the Python
/// module refuses it at import).
inline std::atomic<int>& simd_backend_state() {
  static std::atomic<int> state{[] {
    int chosen = int(default_simd_backend());
    if (const char* env = std::getenv("PLANVIEW_ISA")) {
      try {
        const SimdBackend wanted = parse_simd_backend(env);
        if (simd_backend_supported(wanted)) chosen = int(wanted);
      } catch (const std::invalid_argument&) {
      }
    }
    return chosen;
  }()};
  return state;
}

}  // namespace detail

/// The backend that render_boxes uses now.
inline SimdBackend simd_backend() { return SimdBackend(detail::simd_backend_state().load(std::memory_order_relaxed)); }

/// Selects the backend for later calls (all threads) and returns the previous one.
/// Throws std::invalid_argument if this CPU or build does not support it.
inline SimdBackend set_simd_backend(SimdBackend b) {
  if (!simd_backend_supported(b))
    throw std::invalid_argument(std::string("backend: ") + simd_backend_name(b) + " is not supported on this CPU");
  return SimdBackend(detail::simd_backend_state().exchange(int(b)));
}

namespace detail {

/// A kernel: fills rows [row_begin, row_end) of one set-up box into an H x W
/// channel (of width columns) with the block's value.
template <typename T, typename Out>
using FillBoxKernel = void (*)(const BoxSpans<T>& box, std::int64_t row_begin, std::int64_t row_end, Out* channel,
                               std::int64_t width, const ConstantBlock<Out>& block);

/// The chosen backend's kernel for double boxes.
template <typename Out>
FillBoxKernel<double, Out> fill_box_kernel(SimdBackend backend, const double*) {
  switch (backend) {
#if PLANVIEW_X86_SIMD
    case SimdBackend::avx512:
      return &avx512::fill_box<Out>;
    case SimdBackend::avx2:
      return &avx2::fill_box<Out>;
    case SimdBackend::sse2:
      return &sse2::fill_box<Out>;
#endif
#if PLANVIEW_ARM_NEON
    case SimdBackend::neon:
      return &neon::fill_box<Out>;
#endif
    default:
      return &scalar::fill_box<double, Out>;
  }
}

/// Other scalar types have the scalar kernel only.
template <typename Out, typename T>
FillBoxKernel<T, Out> fill_box_kernel(SimdBackend, const T*) {
  return &scalar::fill_box<T, Out>;
}

/// Stage 1 for many boxes: order[0, n) (or 0..n when null) of boxes_n5 into out[0, n).
template <typename T>
using SetupKernel = void (*)(const T* boxes_n5, const std::size_t* order, std::size_t n, const GridSetup<T>& g,
                             BoxSpans<T>* out);

/// The chosen backend's stage 1 for double boxes (AVX-512 CPUs run the AVX2 setup).
inline SetupKernel<double> setup_kernel(SimdBackend backend, const double*) {
#if PLANVIEW_X86_SIMD
  if (backend == SimdBackend::avx2 || backend == SimdBackend::avx512) return &avx2::setup_boxes;
#endif
  (void)backend;
  return &scalar::setup_boxes<double>;
}

/// Other scalar types have the scalar stage 1 only.
template <typename T>
SetupKernel<T> setup_kernel(SimdBackend, const T*) {
  return &scalar::setup_boxes<T>;
}

/// Sorts the distinct keys[0, n) (each below 2^63) ascending: by rank with the AVX-512
/// or AVX2 backend (rank_sort.hpp) up to rank_sort_max keys, else with std::sort. The
/// order is the same either way.
inline void sort_keys(SimdBackend backend, std::uint64_t* keys, std::size_t n) {
#if PLANVIEW_X86_SIMD
  if (n > 1 && n <= rank_sort_max) {
    if (backend == SimdBackend::avx512) return avx512::rank_sort(keys, n);
    if (backend == SimdBackend::avx2) return avx2::rank_sort(keys, n);
  }
#endif
  (void)backend;
  std::sort(keys, keys + n);
}

}  // namespace detail
}  // namespace planview
