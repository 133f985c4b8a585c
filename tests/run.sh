#!/usr/bin/env bash
# The whole test suite, C++ and Python:  bash tests/run.sh
#   1. installs the missing Debian packages of the tests (tools/install-test-deps.sh system);
#   2. in the background: installs the missing Python test packages (install-test-deps.sh
#      python); tests the installed planview when it was built from this tree's sources, as the
#      README's `pip install .` leaves it (tools/installed-matches-tree.py), or else installs it
#      first, pip install . with warnings as errors; then runs pytest (its rasterizer tests once
#      per SIMD backend this CPU supports);
#   3. meanwhile builds and runs the C++ tests (Catch2, ctest; ctest also builds an outside
#      project against the pip install, so it waits for step 2's install), warnings as errors,
#      at -O1, which builds in half the time of -O3 (PLANVIEW_TEST_OPTIMIZATION=-O3 for the
#      release optimizer; the Python tests run the extension as pip built it, at -O3);
#   4. prints pytest's output, and fails when either suite failed.
# pytest takes longest and runs mostly on one core; the C++ build and tests run beside it, on
# what pytest leaves of the CPU, so that the whole takes little longer than step 2 alone. Writes
# under build/tests/ only, but for step 2's installs (site-packages, build/<wheel tag>/).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
jobs=${PLANVIEW_JOBS:-2}
optimization=${PLANVIEW_TEST_OPTIMIZATION:--O1}

bash tools/install-test-deps.sh system

# An editable install of this tree is the developer's own: never replaced, only reported.
status=0
python tools/installed-matches-tree.py >/dev/null 2>&1 || status=$?
if [ "$status" -eq 2 ]; then
  python tools/installed-matches-tree.py || true
  echo "tests/run.sh: planview is installed editable from this tree; rebuild its extension the way" \
    "you installed it (e.g. pip install --no-build-isolation -e .), then run again" >&2
  exit 1
fi

mkdir -p build/tests
python_log=build/tests/python.log
installed=build/tests/planview-installed
rm -f "$installed"
python_side() {
  bash tools/install-test-deps.sh python
  echo "== Python package"
  if ! python tools/installed-matches-tree.py; then
    echo "pip install . (warnings as errors)"
    pip install -q . -Ccmake.define.PLANVIEW_WERROR=ON
    python tools/installed-matches-tree.py
  fi
  touch "$installed"
  echo "== Python tests"
  # pytest's, Python's and Hypothesis's caches go to build/tests, not into the tree.
  PYTHONPYCACHEPREFIX="$root/build/tests/pycache" HYPOTHESIS_STORAGE_DIRECTORY="$root/build/tests/hypothesis" \
    python -m pytest tests/python -q -o cache_dir="$root/build/tests/pytest-cache"
}
echo "== Python packages and tests: started (their output follows the C++ tests')"
# Its own process group (set -m), so that an interrupted run stops it and all it started.
set -m
python_side >"$python_log" 2>&1 &
python_pid=$!
set +m
trap 'kill -TERM -- "-$python_pid" 2>/dev/null || true' EXIT
trap 'exit 130' INT TERM

echo "== C++ tests"
cpp_status=0
if cmake -S . -B build/tests -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="$optimization -DNDEBUG" \
  -DPLANVIEW_WERROR=ON -DPLANVIEW_BUILD_BENCHMARKS=OFF >/dev/null && cmake --build build/tests -j "$jobs"; then
  while [ ! -e "$installed" ] && kill -0 "$python_pid" 2>/dev/null; do sleep 1; done  # the install, for ctest
  ctest --test-dir build/tests --output-on-failure -j "$jobs" || cpp_status=$?
else
  cpp_status=1
fi

python_status=0
wait "$python_pid" || python_status=$?
cat "$python_log"

if [ "$cpp_status" -ne 0 ] || [ "$python_status" -ne 0 ]; then
  [ "$cpp_status" -eq 0 ] || echo "tests/run.sh: the C++ tests failed" >&2
  [ "$python_status" -eq 0 ] || echo "tests/run.sh: the Python packages or tests failed" >&2
  exit 1
fi
echo "tests/run.sh: C++ and Python tests passed in $SECONDS s"
