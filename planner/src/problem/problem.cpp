#include "dmoc/planner/problem/problem.hpp"

#include <cmath>

namespace dmoc::planner {

double Separation::required(int i, double t, double* rate, double* curvature) const {
  const NeighbourPlan& neighbour = (*neighbours)[i];
  return distance + neighbour.radius() + neighbour.allowance(t, now, allowance, rate, curvature) +
         downwash().cwiseProduct(offset[i]).norm() + sweep[i];
}

Vector3 Separation::apart(int i, const Vector3& p, double t) const {
  return downwash().cwiseProduct(p - (*neighbours)[i].position(t) - offset[i]);
}

double AnalyticFloor::height(double x, double y) const {
  return amplitude * std::sin(frequency_x * x) * std::cos(frequency_y * y) + offset;
}

bool is_valid(const ProblemDefinition& P) {
  const BoundaryConditions& b = P.boundary;
  bool finite = b.R_initial.allFinite() && b.p_initial.allFinite() && b.Omega_initial.allFinite() &&
                b.velocity_initial.allFinite() && b.p_final.allFinite() &&
                b.Omega_final.allFinite() && b.velocity_final.allFinite() &&
                b.R_final.allFinite() && std::isfinite(b.yaw_final) && b.u_initial.allFinite() &&
                b.alpha_initial.allFinite() && std::isfinite(P.weights.w_u) &&
                std::isfinite(P.weights.w_alpha) && std::isfinite(P.weights.w_T) &&
                std::isfinite(P.weights.w_Omega) && std::isfinite(P.weights.w_du) &&
                std::isfinite(P.weights.w_sideslip) && std::isfinite(P.Omega_max) &&
                std::isfinite(P.speed_max) && std::isfinite(P.tilt_max) &&
                std::isfinite(P.envelope.Omega_max) && std::isfinite(P.envelope.speed_max) &&
                std::isfinite(P.envelope.tilt_max) && P.envelope.tilt_max < M_PI &&
                std::isfinite(P.envelope.weight) && P.envelope.weight >= 0.0 &&
                std::isfinite(P.reference.weight) && P.reference.weight >= 0.0 &&
                std::isfinite(P.reference.heading_weight) && P.reference.heading_weight >= 0.0;
  for (int k = 0; k <= P.N; ++k) {
    if (P.reference.enabled()) finite = finite && P.reference.p[k].allFinite();
    if (P.reference.heading_enabled()) finite = finite && std::isfinite(P.reference.yaw[k]);
  }
  for (int j = 0; j < P.sphere_count; ++j) {
    finite = finite && P.spheres[j].center.allFinite() && std::isfinite(P.spheres[j].radius);
  }
  for (int i = 0; i < P.guess.waypoint_count; ++i)
    finite = finite && P.guess.waypoints[i].allFinite();
  finite = finite && P.guess.waypoint_count >= 0 && P.guess.waypoint_count <= kMaxGuessWaypoints &&
           P.guess.duration > 0.0 && std::isfinite(P.guess.duration) &&
           P.guess.acceleration >= 0.0 && std::isfinite(P.guess.acceleration);
  const auto& c = P.corridor;
  finite = finite && (!c.enabled ||
                      (std::isfinite(c.x_min) && std::isfinite(c.x_max) && std::isfinite(c.y_min) &&
                       std::isfinite(c.y_max) && c.x_min < c.x_max && c.y_min < c.y_max));
  finite = finite && std::isfinite(P.terrain.safety_distance) &&
           std::isfinite(P.terrain.shortfall) && std::isfinite(P.terrain.recovery_fraction) &&
           !std::isnan(P.ceiling) && !(P.terrain.enabled() && P.terrain.field == nullptr);
  const AnalyticFloor& f = P.floor;
  finite = finite && std::isfinite(f.amplitude) && std::isfinite(f.frequency_x) &&
           std::isfinite(f.frequency_y) && std::isfinite(f.offset) && f.shortfall >= 0.0 &&
           std::isfinite(f.shortfall) && f.recovery_fraction >= 0.0 && f.recovery_fraction <= 1.0;
  finite = finite && std::isfinite(P.duration) && P.duration >= 0.0;
  const bool segments = P.transcription != Transcription::hermite_simpson || P.N % 2 == 0;
  return finite && segments && P.N >= 2 && P.h_min > 0.0 && P.h_min <= P.h_max &&
         std::isfinite(P.h_max) && P.sphere_count >= 0 && P.sphere_count <= kMaxSphereObstacles &&
         validate(P.vehicle) == Status::ok;
}

void Trajectory::assign(const Trajectory& other) {
  N = other.N;
  h = other.h;
  for (int k = 0; k <= N; ++k)
    knots[k] = other.knots[k];
  transcription = other.transcription;
  const int rates = knot_velocities() ? N + 1 : N;
  for (int k = 0; k < rates; ++k)
    Omega[k] = other.Omega[k];
  if (knot_velocities()) {
    for (int k = 0; k <= N; ++k)
      v[k] = other.v[k];
  }
}

const char* to_string(Transcription transcription) {
  switch (transcription) {
    case Transcription::cayley_dmoc:
      return "cayley_dmoc";
    case Transcription::exponential_dmoc:
      return "exponential_dmoc";
    case Transcription::trapezoidal:
      return "trapezoidal";
    case Transcription::hermite_simpson:
      return "hermite_simpson";
  }
  return "unknown";
}

bool transcription_named(std::string_view name, Transcription& transcription) {
  for (Transcription t : {Transcription::cayley_dmoc, Transcription::exponential_dmoc,
                          Transcription::trapezoidal, Transcription::hermite_simpson}) {
    if (name == to_string(t)) {
      transcription = t;
      return true;
    }
  }
  return false;
}

}  // namespace dmoc::planner
