#!/usr/bin/env bash
# Installs what .ci/run needs and is missing: first the test suite's dependencies
# (tools/install-test-deps.sh, torch first among them), then the tools of CI's other checks:
#   Debian packages (apt-get, as root): clang-14 and libclang-rt-14-dev (libFuzzer and clang's
#     sanitizer runtimes, tools/fuzz.sh), clang-format-14 (the C++ format check),
#     g++-aarch64-linux-gnu and qemu-user (tools/cross-arm64.sh), libbenchmark-dev (bench_raster);
#   pip: ruff (lint and format check), mypy (stubtest of the type stubs), mkdocs, mkdocs-material
#     and mkdocstrings[python] (the documentation site), and the peers and chart of
#     benchmarks/compare.py: opencv-python-headless, scikit-image, matplotlib.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

bash tools/install-test-deps.sh

need_apt=()
command -v clang++-14 >/dev/null 2>&1 || need_apt+=(clang-14)
[ -d /usr/lib/llvm-14/lib/clang/14.0.6/lib/linux ] || need_apt+=(libclang-rt-14-dev)
command -v clang-format-14 >/dev/null 2>&1 || need_apt+=(clang-format-14)
command -v aarch64-linux-gnu-g++ >/dev/null 2>&1 || need_apt+=(g++-aarch64-linux-gnu)
command -v qemu-aarch64 >/dev/null 2>&1 || need_apt+=(qemu-user)
command -v file >/dev/null 2>&1 || need_apt+=(file)
[ -f /usr/include/benchmark/benchmark.h ] || need_apt+=(libbenchmark-dev)
if [ ${#need_apt[@]} -gt 0 ]; then
  if [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null 2>&1; then
    echo "install-ci-deps: apt-get install ${need_apt[*]}"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need_apt[@]}" >/dev/null
  else
    echo "install-ci-deps: missing ${need_apt[*]}; install them (Debian: apt-get install ${need_apt[*]})" >&2
    exit 1
  fi
fi

need_pip=$(python - <<'PY'
import importlib.util

packages = {"ruff": "ruff", "mypy": "mypy", "mkdocs": "mkdocs", "material": "mkdocs-material",
            "mkdocstrings_handlers.python": "mkdocstrings[python]", "cv2": "opencv-python-headless",
            "skimage": "scikit-image", "matplotlib": "matplotlib"}


def missing(module: str) -> bool:
    try:
        return importlib.util.find_spec(module) is None
    except ModuleNotFoundError:  # a parent package is missing
        return True


print(" ".join(spec for module, spec in packages.items() if missing(module)))
PY
)
if [ -n "$need_pip" ]; then
  echo "install-ci-deps: pip install $need_pip"
  # shellcheck disable=SC2086  # one word per requirement
  pip install -q $need_pip
fi
