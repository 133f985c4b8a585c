find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

pybind11_add_module(_core module.cpp geometry.cpp raster.cpp metrics.cpp front_depth.cpp layers.cpp diff.cpp)
target_link_libraries(_core PRIVATE planview::planview)
planview_warnings(_core)
install(TARGETS _core LIBRARY DESTINATION planview)
