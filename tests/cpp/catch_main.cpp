// The one Catch2 main for planview's C++ tests.
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>
