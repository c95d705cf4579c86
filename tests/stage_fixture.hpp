// A random stage (knots k-1, k, k+1, Omega_{k-1}, Omega_k, h) and its variables, shared
// by the derivative tests.
#pragma once

#include <array>
#include <random>

#include "dmoc/core/discrete_dynamics.hpp"

namespace dmoc::testing {

using dmoc::Knot;
using dmoc::Matrix3;
using dmoc::Vector2;
using dmoc::Vector3;

struct Stage {
  dmoc::HelicopterParameters vehicle;
  std::array<Knot, 3> knots;  // k-1, k, k+1
  Vector3 Omega_previous, Omega;
  double h = 0.05;
};

inline Stage random_stage(std::mt19937& random) {
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  auto vector3 = [&] { return Vector3(uniform(random), uniform(random), uniform(random)); };
  Stage s;
  s.vehicle.inertia << 0.05, 0.004, -0.002, 0.004, 0.07, 0.003, -0.002, 0.003, 0.06;
  s.h = 0.02 + 0.24 * (1.0 + uniform(random));
  s.Omega_previous = 2.0 * vector3();
  s.Omega = 2.0 * vector3();
  s.knots[0].R = dmoc::so3::cay(2.0 * vector3());
  s.knots[1].R = s.knots[0].R * dmoc::so3::cay(s.h * s.Omega_previous + 0.1 * vector3());
  s.knots[2].R = s.knots[1].R * dmoc::so3::cay(s.h * s.Omega + 0.1 * vector3());
  for (Knot& knot : s.knots) {
    knot.p = 5.0 * vector3();
    knot.u = Vector2(10.0 + 8.0 * uniform(random), 2.0 * uniform(random));
    knot.alpha = 0.5 * Vector2(uniform(random), uniform(random));
  }
  return s;
}

// Variables of a stage, in the order of the blocks.
enum Variable { R0, R1, R2, p0, p1, p2, u0, u1, u2, a0, a1, a2, Omega_previous, Omega, h };
constexpr int kVariables = 15;
inline const char* names[kVariables] = {"R_k-1",   "R_k",       "R_k+1",     "p_k-1",   "p_k",
                                        "p_k+1",   "u_k-1",     "u_k",       "u_k+1",   "alpha_k-1",
                                        "alpha_k", "alpha_k+1", "Omega_k-1", "Omega_k", "h"};
inline int dimension(int v) {
  return v >= u0 && v <= a2 ? 2 : v == h ? 1 : 3;
}

inline Stage perturbed(const Stage& s, int v, int i, double e) {
  Stage out = s;
  if (v <= R2) {
    out.knots[v - R0].R = s.knots[v - R0].R * dmoc::so3::cay(e * Vector3::Unit(i));
  } else if (v <= p2) {
    out.knots[v - p0].p[i] += e;
  } else if (v <= u2) {
    out.knots[v - u0].u[i] += e;
  } else if (v <= a2) {
    out.knots[v - a0].alpha[i] += e;
  } else if (v == Omega_previous) {
    out.Omega_previous[i] += e;
  } else if (v == Omega) {
    out.Omega[i] += e;
  } else {
    out.h += e;
  }
  return out;
}

}  // namespace dmoc::testing
