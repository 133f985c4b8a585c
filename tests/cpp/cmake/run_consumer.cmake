# ctest helper: configures, builds and runs an outside consumer project in a fresh
# directory, and saves what it prints to <PV_WORK_DIR>/output.txt.
#   cmake -DPV_MODE=installed|add_subdirectory|pip -DPV_SOURCE_DIR=<project> -DPV_WORK_DIR=<dir>
#         [-DPV_CONFIGURE_ARGS=<-D...;...>] [-DPV_PYTHON=<python>] [-DPV_GENERATOR=...]
#         [-DPV_GENERATOR_PLATFORM=...] [-DPV_GENERATOR_TOOLSET=...] [-DPV_MAKE_PROGRAM=...]
#         [-DPV_CXX_COMPILER=...] [-DPV_CXX_FLAGS=...] -P run_consumer.cmake
# In pip mode it prints PLANVIEW_CONSUMER_SKIPPED (the test's skip pattern) and stops
# when there is no Python with planview installed.
cmake_minimum_required(VERSION 3.15)

file(REMOVE_RECURSE "${PV_WORK_DIR}")
file(MAKE_DIRECTORY "${PV_WORK_DIR}")
set(_build "${PV_WORK_DIR}/build")
set(_args ${PV_CONFIGURE_ARGS})

if(PV_MODE STREQUAL "pip")
  if(NOT PV_PYTHON)
    message("PLANVIEW_CONSUMER_SKIPPED: no Python interpreter was found at configure time")
    return()
  endif()
  execute_process(COMMAND "${PV_PYTHON}" -m planview --cmakedir RESULT_VARIABLE _rc OUTPUT_VARIABLE _cmakedir
                  ERROR_VARIABLE _err OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(NOT _rc EQUAL 0 OR NOT EXISTS "${_cmakedir}/planview-config.cmake")
    message("PLANVIEW_CONSUMER_SKIPPED: `${PV_PYTHON} -m planview --cmakedir` failed (${_rc}): ${_err}"
            " -- pip install . to enable this test")
    return()
  endif()
  message(STATUS "python -m planview --cmakedir: ${_cmakedir}")
  list(APPEND _args "-Dplanview_DIR=${_cmakedir}")
  # Prove that the package config finds the cmeel-eigen copy by itself: hide the usual
  # system prefixes (where Debian's libeigen3-dev lives) from find_package.
  # (An initial cache file, since the list's semicolon would split a -D argument.)
  if(NOT CMAKE_VERSION VERSION_LESS 3.23)
    file(WRITE "${PV_WORK_DIR}/hide-system-eigen.cmake"
         "set(CMAKE_IGNORE_PREFIX_PATH \"/usr;/usr/local\" CACHE STRING \"\")\n"
         "set(CMAKE_FIND_USE_PACKAGE_REGISTRY OFF CACHE BOOL \"\")\n")
    list(APPEND _args -C "${PV_WORK_DIR}/hide-system-eigen.cmake")
    set(_expect_cmeel ON)
  endif()
endif()

set(_gen_args -G "${PV_GENERATOR}")
if(PV_GENERATOR_PLATFORM)
  list(APPEND _gen_args -A "${PV_GENERATOR_PLATFORM}")
endif()
if(PV_GENERATOR_TOOLSET)
  list(APPEND _gen_args -T "${PV_GENERATOR_TOOLSET}")
endif()
if(PV_MAKE_PROGRAM)
  list(APPEND _gen_args "-DCMAKE_MAKE_PROGRAM=${PV_MAKE_PROGRAM}")
endif()
if(PV_CXX_COMPILER)
  list(APPEND _gen_args "-DCMAKE_CXX_COMPILER=${PV_CXX_COMPILER}")
endif()

execute_process(COMMAND "${CMAKE_COMMAND}" -S "${PV_SOURCE_DIR}" -B "${_build}" ${_gen_args}
                        -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS=${PV_CXX_FLAGS}" ${_args}
                RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _out)
message("${_out}")
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "configuring ${PV_SOURCE_DIR} (${PV_MODE}) failed")
endif()

if(_expect_cmeel)
  file(STRINGS "${_build}/CMakeCache.txt" _eigen_dir REGEX "^Eigen3_DIR:")
  message(STATUS "consumer's ${_eigen_dir}")
  if(NOT _eigen_dir MATCHES "cmeel\\.prefix")
    message(FATAL_ERROR "the pip-installed planview config did not use the cmeel-eigen copy: ${_eigen_dir}")
  endif()
endif()

execute_process(COMMAND "${CMAKE_COMMAND}" --build "${_build}" --config Release RESULT_VARIABLE _rc
                OUTPUT_VARIABLE _out ERROR_VARIABLE _out)
message("${_out}")
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "building ${PV_SOURCE_DIR} (${PV_MODE}) failed")
endif()
if(_out MATCHES "warning:")
  message(FATAL_ERROR "building ${PV_SOURCE_DIR} (${PV_MODE}) gave warnings")
endif()

set(_exe "")
foreach(_candidate "${_build}/planview_consumer" "${_build}/planview_consumer.exe"
                   "${_build}/Release/planview_consumer" "${_build}/Release/planview_consumer.exe")
  if(NOT _exe AND EXISTS "${_candidate}")
    set(_exe "${_candidate}")
  endif()
endforeach()
if(NOT _exe)
  message(FATAL_ERROR "no planview_consumer executable under ${_build}")
endif()
execute_process(COMMAND "${_exe}" RESULT_VARIABLE _rc OUTPUT_VARIABLE _stdout ERROR_VARIABLE _stderr)
message("${_stdout}${_stderr}")
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "${_exe} exited with ${_rc}")
endif()
file(WRITE "${PV_WORK_DIR}/output.txt" "${_stdout}")
