#!/usr/bin/env bash
# Fuzzes every C++ entry point that takes external numbers (fuzz/fuzz_*.cpp), with
# libFuzzer, AddressSanitizer and UndefinedBehaviorSanitizer (clang):
#   1. replays the regression inputs (fuzz/regressions/<target>/: every crash found so far, fixed);
#   2. fuzzes each target for FUZZ_SECONDS (default 60) from the committed seed corpus
#      (fuzz/corpus/<target>/, copied, so the tree is not modified).
# A crash, a sanitizer report or a failed oracle (__builtin_trap) fails the run; the
# crashing input is left in build/fuzz/<target>/ to be added to fuzz/regressions/.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
seconds=${FUZZ_SECONDS:-60}
cxx=${FUZZ_CXX:-$(command -v clang++-14 || command -v clang++ || true)}
if [ -z "$cxx" ]; then
  echo "fuzz: clang++ not found (Debian: apt-get install clang-14 libclang-rt-14-dev)" >&2
  exit 1
fi
eigen=$(python -c "import os, sys; print(next((os.path.join(p, 'cmeel.prefix', 'include', 'eigen3') for p in sys.path if os.path.isdir(os.path.join(p, 'cmeel.prefix', 'include', 'eigen3'))), '/usr/include/eigen3'))")
for src in fuzz/fuzz_*.cpp; do
  target=$(basename "$src" .cpp)
  name=${target#fuzz_}
  work=build/fuzz/$name
  rm -rf "$work" && mkdir -p "$work/corpus"
  echo "== fuzz $name: build"
  "$cxx" -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all \
    -Iinclude -I"$eigen" "$src" -o "$work/$target"
  if [ -d "fuzz/regressions/$name" ] && [ -n "$(ls -A "fuzz/regressions/$name")" ]; then
    echo "== fuzz $name: $(ls "fuzz/regressions/$name" | wc -l) regression inputs"
    "$work/$target" fuzz/regressions/"$name"/* >"$work/regressions.log" 2>&1 || {
      cat "$work/regressions.log" >&2
      echo "fuzz $name: a regression input fails again" >&2
      exit 1
    }
    tail -n 1 "$work/regressions.log"
  fi
  [ -d "fuzz/corpus/$name" ] && cp -r "fuzz/corpus/$name/." "$work/corpus/"
  echo "== fuzz $name: $seconds s"
  (cd "$work" && "./$target" -max_total_time="$seconds" -print_final_stats=1 corpus 2>&1 |
    grep -E "^(stat::number_of_executed_units|stat::new_units_added)|ERROR|SUMMARY" || true)
  # (compgen -G: one glob at a time; `ls a* b* c*` fails as soon as any one matches nothing)
  if compgen -G "$work/crash-*" >/dev/null || compgen -G "$work/timeout-*" >/dev/null ||
    compgen -G "$work/oom-*" >/dev/null; then
    echo "fuzz $name: found a failing input in $work" >&2
    exit 1
  fi
done
