# libFuzzer targets fuzz_<name>, one per fuzz_<name>.cpp, with AddressSanitizer and
# UndefinedBehaviorSanitizer (tools/fuzz.sh builds and runs them). Each also has a
# --seeds=DIR mode that writes its seed corpus (seeds.cpp).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "PLANVIEW_BUILD_FUZZERS needs clang's libFuzzer; this compiler is ${CMAKE_CXX_COMPILER_ID} "
                      "(configure with -DCMAKE_CXX_COMPILER=clang++)")
endif()
set(_pv_fuzz_sanitizers -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
foreach(name batch_grad front_depth layers metrics_geometry render)
  add_executable(fuzz_${name} fuzz_${name}.cpp seeds.cpp)
  target_link_libraries(fuzz_${name} PRIVATE planview::planview)
  # -O1: fast enough to fuzz, close enough to the source for the sanitizers' reports.
  target_compile_options(fuzz_${name} PRIVATE -O1 -g ${_pv_fuzz_sanitizers})
  target_link_options(fuzz_${name} PRIVATE ${_pv_fuzz_sanitizers})
  planview_warnings(fuzz_${name})
endforeach()
