// A Markdown table of where solver time goes (SolveProfile), one row per measured case:
// milliseconds per unit (an SQP iteration, a QP iteration) by category, and the share of
// the solver's own bookkeeping (the summary's time less the categories').
#pragma once

#include <algorithm>
#include <cstdio>
#include <string>

#include "dmoc/planner/transcription/solve_profile.hpp"

namespace dmoc::bench {

inline void print_profile_header(const char* first_columns, const char* first_rule) {
  std::printf("| %s |", first_columns);
  for (int c = 0; c < planner::kProfileCategories; ++c)
    std::printf(" %s |", planner::to_string(static_cast<planner::ProfileCategory>(c)));
  std::printf(" solver bookkeeping | total |\n|%s", first_rule);
  for (int c = 0; c <= planner::kProfileCategories + 1; ++c)
    std::printf("---:|");
  std::printf("\n");
}

/// `profile` and `total_seconds` summed over `units` (SQP or QP iterations): each
/// category's milliseconds per unit and its percentage of the total.
inline void print_profile_row(const std::string& first_cells, const planner::SolveProfile& profile,
                              double total_seconds, int units) {
  const double per = 1e3 / std::max(1, units);
  const double total = std::max(total_seconds, 1e-12);
  std::printf("| %s |", first_cells.c_str());
  for (double s : profile.seconds)
    std::printf(" %.3f (%.0f %%) |", s * per, 100.0 * s / total);
  const double rest = std::max(total_seconds - profile.sum(), 0.0);
  std::printf(" %.3f (%.0f %%) | %.3f |\n", rest * per, 100.0 * rest / total, total_seconds * per);
}

}  // namespace dmoc::bench
