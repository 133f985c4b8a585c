// planview version: the single source of truth (CMake and pyproject.toml read it).
#pragma once

#define PLANVIEW_VERSION_MAJOR 0
#define PLANVIEW_VERSION_MINOR 1
#define PLANVIEW_VERSION_PATCH 0
#define PLANVIEW_VERSION_STRING "0.1.0"
