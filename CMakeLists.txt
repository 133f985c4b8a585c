cmake_minimum_required(VERSION 3.15...3.31)

# The version lives in include/planview/version.hpp; CMake, the wheel and
# planview.__version__ all read it from there.
file(STRINGS include/planview/version.hpp _pv_version_line REGEX "PLANVIEW_VERSION_STRING")
string(REGEX MATCH "[0-9]+\\.[0-9]+\\.[0-9]+" PLANVIEW_VERSION "${_pv_version_line}")
project(planview VERSION ${PLANVIEW_VERSION} LANGUAGES CXX)

if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(PLANVIEW_TOP_LEVEL ON)
else()
  set(PLANVIEW_TOP_LEVEL OFF)
endif()

option(PLANVIEW_INSTALL "Install the headers and the CMake package" ${PLANVIEW_TOP_LEVEL})
if(SKBUILD)
  set(_pv_default_python ON)
  set(_pv_default_tests OFF)
else()
  set(_pv_default_python OFF)
  set(_pv_default_tests ${PLANVIEW_TOP_LEVEL})
endif()
option(PLANVIEW_BUILD_PYTHON "Build the Python extension (on under scikit-build-core)" ${_pv_default_python})
option(PLANVIEW_BUILD_TESTS "Build the C++ tests" ${_pv_default_tests})
option(PLANVIEW_BUILD_BENCHMARKS "Build the C++ benchmarks" ${_pv_default_tests})
option(PLANVIEW_BUILD_FUZZERS "Build the libFuzzer targets fuzz/ (clang only; tools/fuzz.sh)" OFF)
option(PLANVIEW_WERROR "Treat warnings in planview's own targets as errors" OFF)

include(cmake/FindEigenForPlanview.cmake)

add_library(planview INTERFACE)
add_library(planview::planview ALIAS planview)
target_compile_features(planview INTERFACE cxx_std_17)
target_include_directories(planview INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>)
target_link_libraries(planview INTERFACE Eigen3::Eigen)

# Warnings for planview's own targets only, never for consumers.
function(planview_warnings target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
    if(PLANVIEW_WERROR)
      target_compile_options(${target} PRIVATE -Werror)
    endif()
  endif()
endfunction()

if(PLANVIEW_BUILD_PYTHON)
  add_subdirectory(bindings)
  # The digest of the sources this package is built from, installed beside the extension:
  # tests/run.sh reuses an installed package whose digest is the tree's.
  set(_pv_stamp "${PROJECT_BINARY_DIR}/source-stamp.txt")
  add_custom_target(
    planview_source_stamp ALL
    COMMAND "${CMAKE_COMMAND}" "-DPV_SOURCE_DIR=${PROJECT_SOURCE_DIR}" "-DPV_OUTPUT=${_pv_stamp}" -P
            "${PROJECT_SOURCE_DIR}/cmake/planview_source_stamp.cmake"
    BYPRODUCTS "${_pv_stamp}"
    VERBATIM)
  install(FILES "${_pv_stamp}" DESTINATION planview)
endif()

if(PLANVIEW_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()

if(PLANVIEW_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks/cpp)
endif()

if(PLANVIEW_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

if(PLANVIEW_INSTALL)
  include(GNUInstallDirs)
  include(CMakePackageConfigHelpers)
  if(SKBUILD)
    # Inside the wheel everything sits in the planview package directory, where
    # `python -m planview --cmakedir` finds it.
    set(PLANVIEW_INSTALL_INCLUDEDIR planview/include)
    set(PLANVIEW_INSTALL_CMAKEDIR planview/share/cmake/planview)
  else()
    set(PLANVIEW_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR})
    set(PLANVIEW_INSTALL_CMAKEDIR ${CMAKE_INSTALL_DATADIR}/cmake/planview)
  endif()
  target_include_directories(planview INTERFACE $<INSTALL_INTERFACE:${PLANVIEW_INSTALL_INCLUDEDIR}>)
  install(TARGETS planview EXPORT planview-targets)
  install(DIRECTORY include/planview DESTINATION ${PLANVIEW_INSTALL_INCLUDEDIR})
  install(EXPORT planview-targets NAMESPACE planview:: DESTINATION ${PLANVIEW_INSTALL_CMAKEDIR})
  configure_package_config_file(cmake/planview-config.cmake.in
                                ${PROJECT_BINARY_DIR}/planview-config.cmake
                                INSTALL_DESTINATION ${PLANVIEW_INSTALL_CMAKEDIR})
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/planview-config-version.cmake
                                   COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
  install(FILES ${PROJECT_BINARY_DIR}/planview-config.cmake ${PROJECT_BINARY_DIR}/planview-config-version.cmake
          DESTINATION ${PLANVIEW_INSTALL_CMAKEDIR})
endif()
