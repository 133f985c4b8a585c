# ctest helper: installs the planview build tree PV_BUILD_DIR into a fresh prefix PV_PREFIX.
#   cmake -DPV_BUILD_DIR=<build> -DPV_PREFIX=<dir> -P install_prefix.cmake
file(REMOVE_RECURSE "${PV_PREFIX}")
execute_process(COMMAND "${CMAKE_COMMAND}" --install "${PV_BUILD_DIR}" --prefix "${PV_PREFIX}"
                RESULT_VARIABLE _rc OUTPUT_VARIABLE _out ERROR_VARIABLE _out)
message("${_out}")
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "cmake --install ${PV_BUILD_DIR} --prefix ${PV_PREFIX} failed (${_rc})")
endif()
file(GLOB_RECURSE _configs "${PV_PREFIX}/*/planview-config.cmake")
file(GLOB_RECURSE _headers "${PV_PREFIX}/*/planview/planview.hpp")
if(NOT _configs OR NOT _headers)
  message(FATAL_ERROR "the install into ${PV_PREFIX} lacks planview-config.cmake or planview/planview.hpp")
endif()
message(STATUS "installed: ${_configs}")
