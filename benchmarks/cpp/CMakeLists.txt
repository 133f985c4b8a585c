# Google Benchmark microbenchmarks of the rasterizer (Debian: libbenchmark-dev).
find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "planview: Google Benchmark not found, skipping benchmarks/cpp")
  return()
endif()
