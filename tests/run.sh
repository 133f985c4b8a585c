#!/usr/bin/env bash
# The whole test suite, C++ and Python, from a fresh clone:  bash tests/run.sh
#   1. installs missing test dependencies (tools/install-test-deps.sh)
#   2. installs the Python package (pip install .), warnings as errors
#   3. builds and runs the C++ tests (Catch2, ctest; they include building an outside
#      project against the pip install), warnings as errors
#   4. runs pytest, whose rasterizer tests run once per SIMD backend this CPU supports
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
jobs=${PLANVIEW_JOBS:-2}

bash tools/install-test-deps.sh

echo "== Python package"
pip install -q . -Ccmake.define.PLANVIEW_WERROR=ON

echo "== C++ tests"
cmake -S . -B build/tests -G Ninja -DCMAKE_BUILD_TYPE=Release -DPLANVIEW_WERROR=ON >/dev/null
cmake --build build/tests -j "$jobs"
ctest --test-dir build/tests --output-on-failure -j "$jobs"

echo "== Python tests"
python -m pytest tests/python -q
