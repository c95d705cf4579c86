// Helpers shared by the solver's files (solver.cpp, solver_steps.cpp, solver_rti.cpp).
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <span>

namespace dmoc::planner::detail {

inline double max_abs(std::span<const double> v) {
  double m = 0.0;
  for (double x : v)
    m = std::max(m, std::abs(x));
  return m;
}

inline double sum_abs(std::span<const double> v) {
  double s = 0.0;
  for (double x : v)
    s += std::abs(x);
  return s;
}

inline double milliseconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

// Filter line search constants (Waechter and Biegler 2006).
inline constexpr double kGammaTheta = 1e-5, kGammaPhi = 1e-5, kEta = 1e-4;
inline constexpr double kSwitchDelta = 1.0, kSwitchSTheta = 1.1, kSwitchSPhi = 2.3;
inline constexpr double kScaleMax = 100.0;   // s_max of the scaled dual error
inline constexpr double kKappaSigma = 1e10;  // bound multiplier safeguard

}  // namespace dmoc::planner::detail
