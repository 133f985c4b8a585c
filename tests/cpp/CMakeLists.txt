# planview's C++ tests: Catch2 v2 unit and property tests, plus ctest checks that an
# outside CMake project can use the package (installed, via add_subdirectory, and from
# the pip install).
find_package(Catch2 2 CONFIG QUIET)
if(NOT Catch2_FOUND)
  message(FATAL_ERROR "planview's C++ tests need Catch2 v2 (Debian: apt-get install catch2); "
                      "or configure with -DPLANVIEW_BUILD_TESTS=OFF")
endif()
include(Catch)

# The one Catch2 main, compiled once.
add_library(planview_catch_main OBJECT catch_main.cpp)
target_link_libraries(planview_catch_main PUBLIC Catch2::Catch2)
planview_warnings(planview_catch_main)

add_executable(planview_tests
               test_angles.cpp
               test_camera.cpp
               test_box.cpp
               test_grid.cpp
               test_raster_reference.cpp
               test_raster_rules.cpp
               test_raster_errors.cpp
               test_raster_batch.cpp
               test_front_depth.cpp
               test_metrics.cpp
               test_coverage.cpp
               test_values.cpp
               test_layers.cpp
               test_coverage_grad.cpp
               test_coverage_batch.cpp
               test_coverage_simd.cpp
               test_rank_sort.cpp
               test_size_limits.cpp)
target_link_libraries(planview_tests PRIVATE planview_catch_main planview::planview Catch2::Catch2)
planview_warnings(planview_tests)
catch_discover_tests(planview_tests TEST_PREFIX "cpp/" PROPERTIES LABELS cpp)
# Views and PlanGrid::ego_heading (views.hpp), its own executable so it builds quickly.
add_executable(planview_views_tests test_views.cpp)
target_link_libraries(planview_views_tests PRIVATE planview_catch_main planview::planview Catch2::Catch2)
planview_warnings(planview_views_tests)
catch_discover_tests(planview_views_tests TEST_PREFIX "cpp/" PROPERTIES LABELS cpp)
# Whole map layers in one call (raster/layers.hpp), its own executable so it builds quickly.
add_executable(planview_layers_tests test_layers_ragged.cpp)
target_link_libraries(planview_layers_tests PRIVATE planview_catch_main planview::planview Catch2::Catch2)
planview_warnings(planview_layers_tests)
catch_discover_tests(planview_layers_tests TEST_PREFIX "cpp/" PROPERTIES LABELS cpp)
# The PLANVIEW_ISA environment variable, read once per process.
foreach(_pv_isa scalar sse2 avx2 avx512 neon bogus)
  add_test(NAME "cpp/PLANVIEW_ISA=${_pv_isa}" COMMAND planview_tests "PLANVIEW_ISA selects the backend")
  set_tests_properties("cpp/PLANVIEW_ISA=${_pv_isa}" PROPERTIES ENVIRONMENT "PLANVIEW_ISA=${_pv_isa}" LABELS cpp)
endforeach()

# The allocation counters replace the global operator new, which AddressSanitizer
# owns: the sanitizer build (tools/sanitizers.sh) turns them off.
option(PLANVIEW_ALLOCATION_TESTS "Build the tests that count heap allocations" ON)
if(PLANVIEW_ALLOCATION_TESTS)
  # The counting operator new (allocation_counter.cpp), compiled once for both executables.
  add_library(planview_allocation_counter OBJECT allocation_counter.cpp)
  planview_warnings(planview_allocation_counter)
  add_executable(planview_alloc_tests test_raster_alloc.cpp $<TARGET_OBJECTS:planview_allocation_counter>)
  target_link_libraries(planview_alloc_tests PRIVATE planview_catch_main planview::planview Catch2::Catch2)
  planview_warnings(planview_alloc_tests)
  catch_discover_tests(planview_alloc_tests TEST_PREFIX "cpp/" PROPERTIES LABELS cpp)

  # The map layers' allocation test, its own executable for the same reason.
  add_executable(planview_layers_alloc_tests test_layers_alloc.cpp $<TARGET_OBJECTS:planview_allocation_counter>)
  target_link_libraries(planview_layers_alloc_tests PRIVATE planview_catch_main planview::planview Catch2::Catch2)
  planview_warnings(planview_layers_alloc_tests)
  catch_discover_tests(planview_layers_alloc_tests TEST_PREFIX "cpp/" PROPERTIES LABELS cpp)
endif()

# --- Consumers: examples/cpp_consumer built three ways, with identical output -------------
# A cross build (tools/cross-arm64.sh) runs the unit tests under an emulator only.
if(CMAKE_CROSSCOMPILING)
  return()
endif()
set(_pv_consumer_work "${CMAKE_CURRENT_BINARY_DIR}/consumers")
set(_pv_consumer_script "${CMAKE_CURRENT_SOURCE_DIR}/cmake/run_consumer.cmake")
set(_pv_consumer_flags "-Wall -Wextra -Wpedantic")
if(PLANVIEW_WERROR)
  string(APPEND _pv_consumer_flags " -Werror")
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set(_pv_consumer_flags "")
endif()
set(_pv_consumer_common
    -DPV_GENERATOR=${CMAKE_GENERATOR}
    -DPV_GENERATOR_PLATFORM=${CMAKE_GENERATOR_PLATFORM}
    -DPV_GENERATOR_TOOLSET=${CMAKE_GENERATOR_TOOLSET}
    -DPV_MAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}
    -DPV_CXX_COMPILER=${CMAKE_CXX_COMPILER}
    "-DPV_CXX_FLAGS=${_pv_consumer_flags}")

# (a) cmake --install into a temporary prefix, then find_package(planview) from there.
if(PLANVIEW_INSTALL)
  add_test(NAME "consumer: install to a prefix"
           COMMAND ${CMAKE_COMMAND} -DPV_BUILD_DIR=${planview_BINARY_DIR} -DPV_PREFIX=${_pv_consumer_work}/prefix
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/install_prefix.cmake)
  set_tests_properties("consumer: install to a prefix" PROPERTIES FIXTURES_SETUP pv_installed LABELS consumer)
  add_test(NAME "consumer: find_package from the installed prefix"
           COMMAND ${CMAKE_COMMAND} ${_pv_consumer_common} -DPV_MODE=installed
                   -DPV_SOURCE_DIR=${planview_SOURCE_DIR}/examples/cpp_consumer -DPV_WORK_DIR=${_pv_consumer_work}/installed
                   -DPV_CONFIGURE_ARGS=-DCMAKE_PREFIX_PATH=${_pv_consumer_work}/prefix -P ${_pv_consumer_script})
  set_tests_properties("consumer: find_package from the installed prefix"
                       PROPERTIES FIXTURES_REQUIRED pv_installed FIXTURES_SETUP pv_consumer_outputs LABELS consumer)
endif()

# (b) add_subdirectory(<planview source> planview) from an outside project.
add_test(NAME "consumer: add_subdirectory"
         COMMAND ${CMAKE_COMMAND} ${_pv_consumer_common} -DPV_MODE=add_subdirectory
                 -DPV_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/add_subdirectory_consumer
                 -DPV_WORK_DIR=${_pv_consumer_work}/add_subdirectory
                 -DPV_CONFIGURE_ARGS=-DPLANVIEW_SOURCE_DIR=${planview_SOURCE_DIR} -P ${_pv_consumer_script})
set_tests_properties("consumer: add_subdirectory" PROPERTIES FIXTURES_SETUP pv_consumer_outputs LABELS consumer)

# (c) The pip-installed package: planview_DIR from `python -m planview --cmakedir`, Eigen
# from the cmeel-eigen copy beside it. Skipped when no Python with planview is found.
find_package(Python3 COMPONENTS Interpreter QUIET)
add_test(NAME "consumer: find_package from the pip install"
         COMMAND ${CMAKE_COMMAND} ${_pv_consumer_common} -DPV_MODE=pip -DPV_PYTHON=${Python3_EXECUTABLE}
                 -DPV_SOURCE_DIR=${planview_SOURCE_DIR}/examples/cpp_consumer -DPV_WORK_DIR=${_pv_consumer_work}/pip
                 -P ${_pv_consumer_script})
set_tests_properties("consumer: find_package from the pip install"
                     PROPERTIES FIXTURES_SETUP pv_consumer_outputs SKIP_REGULAR_EXPRESSION "PLANVIEW_CONSUMER_SKIPPED"
                                LABELS consumer)

# All three print the same pixel counts and checksum.
add_test(NAME "consumer: outputs agree"
         COMMAND ${CMAKE_COMMAND} -DPV_WORK_DIR=${_pv_consumer_work} -DPV_EXPECT_INSTALLED=${PLANVIEW_INSTALL}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/compare_consumers.cmake)
set_tests_properties("consumer: outputs agree" PROPERTIES FIXTURES_REQUIRED pv_consumer_outputs LABELS consumer)
