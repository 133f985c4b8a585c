# The consumer example, using planview through add_subdirectory instead of find_package.
#   cmake -S tests/cpp/add_subdirectory_consumer -B build-sub [-DPLANVIEW_SOURCE_DIR=<planview checkout>]
cmake_minimum_required(VERSION 3.15)
project(planview_add_subdirectory_consumer LANGUAGES CXX)

get_filename_component(_pv_default_source "${CMAKE_CURRENT_LIST_DIR}/../../.." ABSOLUTE)
set(PLANVIEW_SOURCE_DIR "${_pv_default_source}" CACHE PATH "The planview source tree")
add_subdirectory("${PLANVIEW_SOURCE_DIR}" planview)

# The same program as examples/cpp_consumer, so that the outputs can be compared.
add_executable(planview_consumer "${PLANVIEW_SOURCE_DIR}/examples/cpp_consumer/main.cpp")
target_link_libraries(planview_consumer PRIVATE planview::planview)
