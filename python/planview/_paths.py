"""Where the installed package keeps its C++ headers and CMake package."""

from __future__ import annotations

from pathlib import Path

_HERE = Path(__file__).resolve().parent


def cmake_dir() -> str:
    """The directory holding planview-config.cmake, for CMake's planview_DIR or CMAKE_PREFIX_PATH."""
    return str(_HERE / "share" / "cmake" / "planview")


def include_dir() -> str:
    """The directory to add to the include path for ``#include <planview/planview.hpp>``."""
    return str(_HERE / "include")
