#!/usr/bin/env bash
# Installs what the test suite needs, only what is missing: Debian's catch2, libeigen3-dev
# and libbenchmark-dev (C++ tests and benchmarks), and the Python test packages. torch is
# pinned to the CPU build that is on this machine's disk; it must come first, so that no
# later package pulls an unpinned (multi-GB CUDA) torch.
set -euo pipefail

need_apt=()
[ -f /usr/include/catch2/catch.hpp ] || need_apt+=(catch2)
[ -f /usr/include/eigen3/Eigen/Core ] || need_apt+=(libeigen3-dev)
[ -f /usr/include/benchmark/benchmark.h ] || need_apt+=(libbenchmark-dev)
command -v ninja >/dev/null 2>&1 || need_apt+=(ninja-build)
# clang with libFuzzer and its sanitizer runtimes, for tools/fuzz.sh
command -v clang++-14 >/dev/null 2>&1 || need_apt+=(clang-14)
[ -d /usr/lib/llvm-14/lib/clang/14.0.6/lib/linux ] || need_apt+=(libclang-rt-14-dev)
# the C++ format check of .ci/run
command -v clang-format-14 >/dev/null 2>&1 || need_apt+=(clang-format-14)
# the AArch64 cross build of tools/cross-arm64.sh (NEON kernel under qemu-user)
command -v aarch64-linux-gnu-g++ >/dev/null 2>&1 || need_apt+=(g++-aarch64-linux-gnu)
command -v qemu-aarch64 >/dev/null 2>&1 || need_apt+=(qemu-user)
if [ ${#need_apt[@]} -gt 0 ]; then
  if [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null 2>&1; then
    echo "install-test-deps: apt-get install ${need_apt[*]}"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need_apt[@]}" >/dev/null
  else
    echo "install-test-deps: missing ${need_apt[*]}; install them (Debian: apt-get install ${need_apt[*]})" >&2
    exit 1
  fi
fi

python -c "import torch" 2>/dev/null || pip install -q torch==2.13.0
pip install -q "pytest>=7" "shapely>=2" pillow hypothesis mpmath opencv-python-headless scikit-image matplotlib ruff mypy pyarrow
