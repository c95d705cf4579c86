// Counts heap allocations (operator new, and malloc/calloc/realloc where the build is
// not sanitized) so tests can assert that hot paths allocate nothing.
#pragma once

namespace dmoc::diagnostics {

/// Allocations made by the calling thread since it started (monotonic).
long allocation_count();

/// True when malloc itself is counted (not under AddressSanitizer, which owns malloc).
bool counts_malloc();

}  // namespace dmoc::diagnostics
