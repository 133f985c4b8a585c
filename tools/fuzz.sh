#!/usr/bin/env bash
# Fuzzes every C++ entry point that takes external numbers (fuzz/fuzz_<name>.cpp), with
# libFuzzer, AddressSanitizer and UndefinedBehaviorSanitizer (clang):
#   1. builds the targets through CMake (-DPLANVIEW_BUILD_FUZZERS=ON) in build/fuzz/cmake;
#   2. replays the regression inputs (fuzz/regressions/<name>/: every crash found so far, fixed);
#   3. writes the target's seed corpus (fuzz_<name> --seeds=DIR) to build/fuzz/<name>/corpus
#      and fuzzes from it for FUZZ_SECONDS (default 60).
# A crash, a sanitizer report or a failed oracle (__builtin_trap) fails the run; the
# crashing input is left in build/fuzz/<name>/, to be added to fuzz/regressions/<name>/.
# Writes only under build/fuzz/.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
seconds=${FUZZ_SECONDS:-60}
jobs=${PLANVIEW_JOBS:-2}
cxx=${FUZZ_CXX:-$(command -v clang++-14 || command -v clang++ || true)}
if [ -z "$cxx" ]; then
  echo "fuzz: clang++ not found (Debian: apt-get install clang-14 libclang-rt-14-dev)" >&2
  exit 1
fi

echo "== fuzz: build ($cxx)"
cmake -S . -B build/fuzz/cmake -G Ninja -DCMAKE_CXX_COMPILER="$cxx" -DPLANVIEW_BUILD_FUZZERS=ON -DPLANVIEW_WERROR=ON \
  -DPLANVIEW_BUILD_TESTS=OFF -DPLANVIEW_BUILD_BENCHMARKS=OFF -DPLANVIEW_INSTALL=OFF >/dev/null
cmake --build build/fuzz/cmake -j "$jobs"

for src in fuzz/fuzz_*.cpp; do
  target=$(basename "$src" .cpp)
  name=${target#fuzz_}
  binary=$(pwd)/build/fuzz/cmake/fuzz/$target
  work=build/fuzz/$name
  rm -rf "$work" && mkdir -p "$work/corpus"
  if [ -d "fuzz/regressions/$name" ] && [ -n "$(ls -A "fuzz/regressions/$name")" ]; then
    "$binary" fuzz/regressions/"$name"/* >"$work/regressions.log" 2>&1 || {
      cat "$work/regressions.log" >&2
      echo "fuzz $name: a regression input fails again" >&2
      exit 1
    }
    echo "== fuzz $name: $(ls "fuzz/regressions/$name" | wc -l) regression inputs pass"
  fi
  seeded=$("$binary" --seeds="$work/corpus")
  echo "== fuzz $name: $seeded, then $seconds s"
  (cd "$work" && "$binary" -max_total_time="$seconds" -print_final_stats=1 corpus 2>&1 |
    grep -E "^(stat::number_of_executed_units|stat::new_units_added)|ERROR|SUMMARY" || true)
  # (compgen -G: one glob at a time; `ls a* b* c*` fails as soon as any one matches nothing)
  if compgen -G "$work/crash-*" >/dev/null || compgen -G "$work/timeout-*" >/dev/null ||
    compgen -G "$work/oom-*" >/dev/null; then
    echo "fuzz $name: found a failing input in $work" >&2
    exit 1
  fi
done
