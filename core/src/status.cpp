#include "dmoc/core/status.hpp"

namespace dmoc {

const char* to_string(Status status) {
  switch (status) {
    case Status::ok:
      return "ok";
    case Status::non_finite_input:
      return "non-finite input";
    case Status::invalid_time_step:
      return "time step h must be positive";
    case Status::invalid_parameters:
      return "invalid vehicle parameters";
    case Status::singular_rotation:
      return "relative rotation outside the map's domain";
    case Status::newton_not_converged:
      return "Newton solve of eq. (16) did not converge";
    case Status::non_finite_result:
      return "non-finite result";
    case Status::invalid_size:
      return "output too small";
  }
  return "unknown status";
}

}  // namespace dmoc
