#include "dmoc/planner/transcription/solve_profile.hpp"

namespace dmoc::planner {

const char* to_string(ProfileCategory category) {
  switch (category) {
    case ProfileCategory::dynamics_values:
      return "dynamics values";
    case ProfileCategory::dynamics_jacobian:
      return "dynamics Jacobian";
    case ProfileCategory::dynamics_hessian:
      return "dynamics and cost Hessian";
    case ProfileCategory::terrain_rows:
      return "terrain rows";
    case ProfileCategory::other_rows:
      return "other inequality rows";
    case ProfileCategory::cost:
      return "cost and gradient";
    case ProfileCategory::assembly:
      return "KKT assembly";
    case ProfileCategory::factorization:
      return "factorization";
    case ProfileCategory::solves:
      return "solves and refinement";
    case ProfileCategory::line_search:
      return "line search";
    case ProfileCategory::count:
      break;
  }
  return "unknown";
}

}  // namespace dmoc::planner
