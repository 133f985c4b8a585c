# Finds Eigen 3 as the target Eigen3::Eigen: a system or user Eigen first, then
# the copy that the PyPI package cmeel-eigen puts into the Python environment
# (how `pip install .` builds without any apt step).
if(NOT TARGET Eigen3::Eigen)
  find_package(Eigen3 3.3 CONFIG QUIET)
endif()
if(NOT TARGET Eigen3::Eigen)
  find_package(Python COMPONENTS Interpreter QUIET)
  if(Python_EXECUTABLE)
    execute_process(
      COMMAND "${Python_EXECUTABLE}" -c
              "import os, sys; print(next((os.path.join(p, 'cmeel.prefix') for p in sys.path if os.path.isdir(os.path.join(p, 'cmeel.prefix', 'include', 'eigen3'))), ''))"
      OUTPUT_VARIABLE _pv_cmeel_prefix OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(_pv_cmeel_prefix)
      find_package(Eigen3 3.3 CONFIG QUIET PATHS "${_pv_cmeel_prefix}" NO_DEFAULT_PATH)
    endif()
  endif()
endif()
if(NOT TARGET Eigen3::Eigen)
  message(FATAL_ERROR "planview needs Eigen 3.3 or newer: install libeigen3-dev, or `pip install cmeel-eigen`, "
                      "or set Eigen3_DIR")
endif()
