// Status values returned by every core routine; the core never throws.
#pragma once

namespace dmoc {

enum class Status {
  ok = 0,
  non_finite_input,      ///< NaN or inf in an argument.
  invalid_time_step,     ///< h <= 0.
  invalid_parameters,    ///< Vehicle parameters fail validation (see validate()).
  singular_rotation,     ///< A relative rotation reached the edge of tau^-1's domain.
  newton_not_converged,  ///< The implicit solve of eq. (16) hit its iteration cap.
  non_finite_result,     ///< The computation overflowed.
  invalid_size,          ///< Output spans too small for the requested trajectory.
};

/// A short, stable, lower-case description ("ok", "non-finite input", ...).
const char* to_string(Status status);

}  // namespace dmoc
