#!/usr/bin/env bash
# The C++ unit tests cross-compiled for AArch64 and run under qemu-user, so the NEON
# kernel (include/planview/raster/kernels/neon.hpp) is built and checked bit for bit
# against the scalar kernel on an x86-64 machine. Needs Debian's g++-aarch64-linux-gnu
# and qemu-user (tools/install-ci-deps.sh installs them). Writes only under build/arm64/.
#   bash tools/cross-arm64.sh            # all C++ unit tests
#   bash tools/cross-arm64.sh '[raster]' # a Catch2 test spec
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
jobs=${PLANVIEW_JOBS:-2}
spec=${1:-}

if ! command -v aarch64-linux-gnu-g++ >/dev/null || ! command -v qemu-aarch64 >/dev/null; then
  echo "cross-arm64: needs g++-aarch64-linux-gnu and qemu-user (bash tools/install-ci-deps.sh," \
    "or apt-get install g++-aarch64-linux-gnu qemu-user)" >&2
  exit 1
fi

echo "== C++ tests for aarch64 (NEON) under qemu"
build=build/arm64
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DPLANVIEW_WERROR=ON -DPLANVIEW_INSTALL=OFF \
  -DPLANVIEW_BUILD_BENCHMARKS=OFF -DPLANVIEW_ALLOCATION_TESTS=OFF \
  -DCMAKE_TOOLCHAIN_FILE="$root/tools/toolchains/aarch64-linux-gnu.cmake" >/dev/null
cmake --build "$build" -j "$jobs" --target planview_tests
run=(qemu-aarch64 -L /usr/aarch64-linux-gnu "$build/tests/cpp/planview_tests")
file "$build/tests/cpp/planview_tests" | grep -q aarch64
# The backends this build has: scalar and neon, both exercised by the tests below.
"${run[@]}" "SIMD backend names, support and selection"
for isa in scalar neon; do
  PLANVIEW_ISA=$isa "${run[@]}" "PLANVIEW_ISA selects the backend"
done
if [ -n "$spec" ]; then "${run[@]}" "$spec"; else "${run[@]}"; fi
