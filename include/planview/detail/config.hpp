// Compiler switches shared by the headers.
#pragma once

// Floating-point contraction (a * b + c into one fused multiply-add) changes
// rounding, and it would make the SIMD kernels differ from the scalar reference
// where a user's flags enable FMA. The rasterizer's arithmetic is written between
// these two macros, which turn contraction off for it alone.
#if defined(__clang__)
#define PLANVIEW_FP_EXACT_BEGIN _Pragma("float_control(push)") _Pragma("clang fp contract(off)")
#define PLANVIEW_FP_EXACT_END _Pragma("float_control(pop)")
#elif defined(__GNUC__)
#define PLANVIEW_FP_EXACT_BEGIN _Pragma("GCC push_options") _Pragma("GCC optimize(\"fp-contract=off\")")
#define PLANVIEW_FP_EXACT_END _Pragma("GCC pop_options")
#else
#define PLANVIEW_FP_EXACT_BEGIN
#define PLANVIEW_FP_EXACT_END
#endif

// x86-64 SIMD kernels need GCC or Clang target attributes.
#if (defined(__x86_64__) || defined(_M_X64)) && (defined(__GNUC__) || defined(__clang__)) && !defined(PLANVIEW_NO_SIMD)
#define PLANVIEW_X86_SIMD 1
#define PLANVIEW_TARGET(isa) __attribute__((target(isa)))
#else
#define PLANVIEW_X86_SIMD 0
#define PLANVIEW_TARGET(isa)
#endif

// GCC 12's 512-bit intrinsics read an undefined placeholder (harmless), which
// -Wmaybe-uninitialized reports at every instantiation: the AVX-512 kernels sit
// between these two macros.
#if defined(__GNUC__) && !defined(__clang__)
#define PLANVIEW_AVX512_WARNINGS_BEGIN                                                       \
  _Pragma("GCC diagnostic push") _Pragma("GCC diagnostic ignored \"-Wmaybe-uninitialized\"") \
      _Pragma("GCC diagnostic ignored \"-Wuninitialized\"")
#define PLANVIEW_AVX512_WARNINGS_END _Pragma("GCC diagnostic pop")
#else
#define PLANVIEW_AVX512_WARNINGS_BEGIN
#define PLANVIEW_AVX512_WARNINGS_END
#endif

// NEON (Advanced SIMD) is part of every AArch64 CPU: its kernel needs no CPUID check
// and no target attribute.
#if defined(__aarch64__) && defined(__ARM_NEON) && (defined(__GNUC__) || defined(__clang__)) && \
    !defined(PLANVIEW_NO_SIMD)
#define PLANVIEW_ARM_NEON 1
#else
#define PLANVIEW_ARM_NEON 0
#endif

#if defined(__GNUC__) || defined(__clang__)
#define PLANVIEW_NOINLINE __attribute__((noinline))
#define PLANVIEW_ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define PLANVIEW_NOINLINE
#define PLANVIEW_ALWAYS_INLINE inline
#endif
