#!/usr/bin/env bash
# Installs what tests/run.sh needs and is missing, and nothing else:
#   system: Debian packages (apt-get, as root): catch2 and libeigen3-dev for the C++ tests, and
#     cmake and ninja-build when there is no cmake or ninja on PATH (pip's copies will do);
#   python: pip: torch==2.13.0 first, unless a torch is installed (the CPU build on this
#     machine's disk; first, so that no later package pulls an unpinned, multi-GB CUDA torch),
#     then pytest, shapely, pillow, hypothesis, mpmath, pyarrow, imageio and pyquaternion.
#   bash tools/install-test-deps.sh [system|python]     # both without an argument
# The tools of the CI's other checks (sanitizers, cross build, fuzzing, linters, benchmarks,
# docs) are installed by tools/install-ci-deps.sh.
set -euo pipefail
what=${1:-both}

install_system() {
  local need=()
  [ -f /usr/include/catch2/catch.hpp ] || need+=(catch2)
  [ -f /usr/include/eigen3/Eigen/Core ] || need+=(libeigen3-dev)
  command -v cmake >/dev/null 2>&1 || need+=(cmake)
  command -v ninja >/dev/null 2>&1 || need+=(ninja-build)
  [ ${#need[@]} -gt 0 ] || return 0
  if [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null 2>&1; then
    echo "install-test-deps: apt-get install ${need[*]}"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need[@]}" >/dev/null
  else
    echo "install-test-deps: missing ${need[*]}; install them (Debian: apt-get install ${need[*]})" >&2
    return 1
  fi
}

install_python() {
  if ! python -c "import torch" 2>/dev/null; then
    echo "install-test-deps: pip install torch==2.13.0"
    pip install -q torch==2.13.0
  fi
  # Each test package by its import name, and what pip installs it from.
  local need
  need=$(
    python - <<'EOF'
import importlib.util

packages = {"pytest": "pytest>=7", "shapely": "shapely>=2", "PIL": "pillow", "hypothesis": "hypothesis",
            "mpmath": "mpmath", "pyarrow": "pyarrow", "imageio": "imageio", "pyquaternion": "pyquaternion"}
print(" ".join(spec for module, spec in packages.items() if importlib.util.find_spec(module) is None))
EOF
  )
  [ -n "$need" ] || return 0
  echo "install-test-deps: pip install $need"
  # shellcheck disable=SC2086  # one word per requirement
  pip install -q $need
}

case $what in
  system) install_system ;;
  python) install_python ;;
  both)
    install_system
    install_python
    ;;
  *)
    echo "usage: bash tools/install-test-deps.sh [system|python]" >&2
    exit 2
    ;;
esac
