#!/usr/bin/env bash
# The C++ tests and the Python tests under AddressSanitizer and UndefinedBehaviorSanitizer (GCC).
#   C++:    a separate Debug build of tests/cpp with -fsanitize=address,undefined; every unit test
#           except the allocation counters (they replace operator new, which ASan owns).
#   Python: the extension built with the sanitizers into build/asan-site, the pytest suite run
#           against it with the ASan runtime preloaded (leak checks off: CPython's own allocations
#           at exit are not ours).
# Any sanitizer report fails the run (-fno-sanitize-recover, abort_on_error).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
jobs=${PLANVIEW_JOBS:-2}
flags="-O1 -g -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all"

echo "== C++ tests under ASan + UBSan"
# GCC 12 reports false -Wmaybe-uninitialized inside libstdc++ under the sanitizers: not -Werror here.
cmake -S . -B build/asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DPLANVIEW_BUILD_BENCHMARKS=OFF -DPLANVIEW_ALLOCATION_TESTS=OFF \
  -DCMAKE_CXX_FLAGS="$flags -Wno-maybe-uninitialized" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" >/dev/null
cmake --build build/asan -j "$jobs"
ctest --test-dir build/asan -L cpp --output-on-failure -j "$jobs"

echo "== Python tests against an ASan + UBSan extension"
rm -rf build/asan-site
pip install -q . --no-deps --target build/asan-site -Ccmake.build-type=Debug \
  -Ccmake.define.CMAKE_CXX_FLAGS="$flags" -Ccmake.define.CMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" \
  -Cbuild-dir=build/asan-py
site=$(pwd)/build/asan-site
LD_PRELOAD="$(gcc -print-file-name=libasan.so):$(gcc -print-file-name=libubsan.so)" \
  ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
  PYTHONPATH="$site" python -c "import planview, sys; assert planview.__file__.startswith('$site'), planview.__file__"
LD_PRELOAD="$(gcc -print-file-name=libasan.so):$(gcc -print-file-name=libubsan.so)" \
  ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
  PYTHONPATH="$site" python -m pytest -q tests/python -p no:cacheprovider
