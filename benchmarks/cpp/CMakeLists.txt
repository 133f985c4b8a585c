# Plain programs: the cost of renders that follow other work, call by call (after_gap), and
# which work lowers the clock for what follows (frequency_license).
foreach(program after_gap frequency_license)
  add_executable(${program} ${program}.cpp)
  target_link_libraries(${program} PRIVATE planview::planview)
  planview_warnings(${program})
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    target_compile_options(${program} PRIVATE -O2)
  endif()
endforeach()

# Google Benchmark microbenchmarks of the rasterizer (Debian: libbenchmark-dev).
find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "planview: Google Benchmark not found, skipping benchmarks/cpp")
  return()
endif()
add_executable(bench_raster bench_raster.cpp)
target_link_libraries(bench_raster PRIVATE planview::planview benchmark::benchmark)
planview_warnings(bench_raster)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  target_compile_options(bench_raster PRIVATE -O2)
endif()
