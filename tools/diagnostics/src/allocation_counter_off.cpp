// The allocation counter's interface without counting: malloc and operator new stay
// glibc's own (the shipped dmoc-planner).
#include "dmoc/diagnostics/allocation_counter.hpp"

namespace dmoc::diagnostics {
long allocation_count() {
  return 0;
}
bool counting() {
  return false;
}
bool counts_malloc() {
  return false;
}
}  // namespace dmoc::diagnostics
