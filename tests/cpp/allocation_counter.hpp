// Heap-allocation counting for the allocation tests: allocation_counter.cpp replaces the
// global operator new (every form) with counting versions. Link it only into executables that
// count allocations (PLANVIEW_ALLOCATION_TESTS), never into the AddressSanitizer build, whose
// runtime owns operator new.
#pragma once

namespace pvtest {

/// The number of calls of any global operator new since the program started.
long allocation_count();

}  // namespace pvtest
