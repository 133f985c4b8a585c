# A small outside project that uses the installed planview CMake package.
#
#   After `cmake --install <planview build> --prefix <prefix>`:
#     cmake -S examples/cpp_consumer -B build-consumer -DCMAKE_PREFIX_PATH=<prefix>
#   After `pip install .`:
#     cmake -S examples/cpp_consumer -B build-consumer -Dplanview_DIR="$(python -m planview --cmakedir)"
#   then
#     cmake --build build-consumer && ./build-consumer/planview_consumer
#
# tests/cpp/add_subdirectory_consumer builds the same main.cpp with add_subdirectory.
cmake_minimum_required(VERSION 3.15)
project(planview_cpp_consumer LANGUAGES CXX)

find_package(planview CONFIG REQUIRED)

add_executable(planview_consumer main.cpp)
# planview::planview brings the headers, Eigen and C++17.
target_link_libraries(planview_consumer PRIVATE planview::planview)
