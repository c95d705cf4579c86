// Counts heap allocations (operator new, and malloc/calloc/realloc where the build is
// not sanitized) so tests can assert that hot paths allocate nothing. Two
// implementations: allocation_counter.cpp counts, allocation_counter_off.cpp does not;
// each executable links one of them.
#pragma once

namespace dmoc::diagnostics {

/// Allocations made by the calling thread since it started (monotonic); 0 in a build
/// that does not count (counting() false).
long allocation_count();

/// True when this executable links the counter (tests, benchmarks, and dmoc-planner built
/// with -DDMOC_COUNT_ALLOCATIONS=ON); the shipped daemon does not interpose malloc.
bool counting();

/// True when malloc itself is counted (not under AddressSanitizer, which owns malloc).
bool counts_malloc();

}  // namespace dmoc::diagnostics
