# The digest of the sources that a planview package is compiled from: the headers, the
# bindings and the build files (this script included). The Python build installs it as
# planview/source-stamp.txt beside the extension, so that tests/run.sh can tell whether the
# installed package is current with a tree (tools/installed-matches-tree.py) and reuse it
# instead of building again. Python files are not digested: an editable install runs them
# from the tree, so the check compares them file by file.
#   cmake -DPV_SOURCE_DIR=<tree> -DPV_OUTPUT=<file> -P planview_source_stamp.cmake
# writes "version=<x.y.z>" and "sources=<sha256>" lines to PV_OUTPUT, only when they change.
cmake_minimum_required(VERSION 3.15)
if(NOT PV_SOURCE_DIR OR NOT PV_OUTPUT)
  message(FATAL_ERROR "usage: cmake -DPV_SOURCE_DIR=<tree> -DPV_OUTPUT=<file> -P planview_source_stamp.cmake")
endif()

file(GLOB_RECURSE _pv_files RELATIVE "${PV_SOURCE_DIR}" "${PV_SOURCE_DIR}/include/*" "${PV_SOURCE_DIR}/bindings/*"
     "${PV_SOURCE_DIR}/cmake/*")
list(APPEND _pv_files CMakeLists.txt pyproject.toml)
list(SORT _pv_files)
set(_pv_lines "")
foreach(_pv_file IN LISTS _pv_files)
  file(SHA256 "${PV_SOURCE_DIR}/${_pv_file}" _pv_hash)
  string(APPEND _pv_lines "${_pv_hash}  ${_pv_file}\n")
endforeach()
string(SHA256 _pv_digest "${_pv_lines}")

file(STRINGS "${PV_SOURCE_DIR}/include/planview/version.hpp" _pv_version_line REGEX "PLANVIEW_VERSION_STRING")
string(REGEX MATCH "[0-9]+\\.[0-9]+\\.[0-9]+" _pv_version "${_pv_version_line}")

set(_pv_stamp "version=${_pv_version}\nsources=${_pv_digest}\n")
set(_pv_old "")
if(EXISTS "${PV_OUTPUT}")
  file(READ "${PV_OUTPUT}" _pv_old)
endif()
if(NOT _pv_old STREQUAL _pv_stamp)
  file(WRITE "${PV_OUTPUT}" "${_pv_stamp}")
endif()
