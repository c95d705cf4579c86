#include "dmoc/fleet/fleet_reference.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "dmoc/planner/solver/reference/reference_solvers.hpp"

namespace dmoc::fleet {

double control_cost(std::span<const ControlSample> samples, const planner::CostWeights& weights) {
  if (samples.size() < 2) return 0.0;
  double effort = 0.0, blades = 0.0;
  for (std::size_t i = 0; i + 1 < samples.size(); ++i) {
    const ControlSample &a = samples[i], &b = samples[i + 1];
    const double dt = b.t - a.t;
    if (!(dt > 0.0)) continue;
    effort += 0.5 * dt * (a.u.squaredNorm() + b.u.squaredNorm());
    blades += (b.alpha - a.alpha).squaredNorm() / dt;
  }
  return weights.w_u * effort + weights.w_alpha * blades +
         weights.w_T * (samples.back().t - samples.front().t);
}

planner::CostWeights paper_weights(const planner::CostWeights& weights) {
  planner::CostWeights paper;
  paper.w_u = weights.w_u;
  paper.w_alpha = weights.w_alpha;
  paper.w_T = weights.w_T;
  paper.w_Omega = paper.w_du = paper.w_sideslip = 0.0;
  return paper;
}

std::vector<ControlSample> plan_controls(const planner::Trajectory& x) {
  std::vector<ControlSample> samples;
  for (int k = 0; k <= x.N; ++k)
    samples.push_back({k * x.h, x.knots[static_cast<std::size_t>(k)].u,
                       x.knots[static_cast<std::size_t>(k)].alpha});
  return samples;
}

std::vector<ControlSample> flown_controls(const VehicleRecord& record, double from, double to) {
  std::vector<ControlSample> samples;
  for (const FlownSample& s : record.flown)
    if (s.t >= from && s.t <= to) samples.push_back({s.t, s.u, s.alpha});
  return samples;
}

namespace {

planner::ProblemDefinition vehicle_problem(const planner::ProblemDefinition& base,
                                           const config::FleetVehicle& vehicle, int N) {
  planner::ProblemDefinition P = base;
  P.N = N;
  P.transcription = planner::Transcription::cayley_dmoc;
  P.duration = 0.0;
  P.weights = paper_weights(base.weights);
  P.reference = {};
  P.separation = {};
  planner::BoundaryConditions& b = P.boundary;
  b = {};
  b.R_initial = Eigen::AngleAxisd(vehicle.yaw, Vector3::UnitZ()).toRotationMatrix();
  b.p_initial = vehicle.start;
  b.p_final = vehicle.goals.back().p;
  b.terminal_rotation = planner::TerminalRotation::yaw_only;
  b.yaw_final = vehicle.goals.back().yaw;
  P.guess = {};
  P.guess.duration = std::max(2.0, (b.p_final - b.p_initial).norm() / 4.0);
  return P;
}

// The path moved to its right by up to `offset` (negative: left), most at mid-flight.
void deflect(planner::Trajectory& t, double offset) {
  const Vector3 along = t.knots[static_cast<std::size_t>(t.N)].p - t.knots[0].p;
  const Vector3 right = Vector3(along.y(), -along.x(), 0.0).normalized();
  for (int k = 0; k <= t.N; ++k)
    t.knots[static_cast<std::size_t>(k)].p += offset * std::sin(M_PI * k / t.N) * right;
}

// Alone, the least cost of three starts: the straight line and bent to either side (the
// least-effort path between two points bends sideways; the straight one is a saddle).
planner::SolveSummary solve_alone(const planner::ProblemDefinition& P, double offset,
                                  const planner::SolverOptions& options, planner::Trajectory& x) {
  planner::SolveSummary best;
  best.cost = std::numeric_limits<double>::infinity();
  for (const double side : {0.0, offset, -offset}) {
    planner::Trajectory t(P.N);
    planner::TrajectoryNlp(P).initial_guess(t);
    deflect(t, side);
    const planner::SolveSummary s = planner::solve_with_ipopt(P, t, options);
    const bool better = s.status == planner::SolveStatus::converged &&
                        (best.status != planner::SolveStatus::converged || s.cost < best.cost);
    if (better || (best.status != planner::SolveStatus::converged && side == 0.0)) {
      best = s;
      x.assign(t);
    }
  }
  return best;
}

}  // namespace

FleetReference solve_fleet_reference(const FleetSetup& setup,
                                     const FleetReferenceOptions& options) {
  FleetReference reference;
  const auto& vehicles = setup.fleet.vehicles;
  const int K = static_cast<int>(vehicles.size());
  if (K < 2 || K > kMaxReferenceVehicles) {
    reference.error = "the joint reference plans 2 to " + std::to_string(kMaxReferenceVehicles) +
                      " vehicles, not " + std::to_string(K);
    return reference;
  }
  if (options.N < 2 || options.N > 4096) {
    reference.error = "the joint reference needs N in [2, 4096]";
    return reference;
  }
  for (const config::FleetVehicle& v : vehicles)
    if (v.goals.size() != 1) {
      reference.error = "the joint reference plans one goal per vehicle; vehicle " +
                        std::to_string(v.id) + " has " + std::to_string(v.goals.size());
      return reference;
    }
  std::vector<planner::ProblemDefinition> problems;
  for (const config::FleetVehicle& v : vehicles) {
    problems.push_back(vehicle_problem(setup.scenario.problem, v, options.N));
    reference.plans.emplace_back(options.N);
    const planner::SolveSummary solo = solve_alone(problems.back(), options.passing_offset,
                                                   options.solver, reference.plans.back());
    reference.solo_costs.push_back(solo.cost);
    reference.solo_status.push_back(solo.status);
  }
  // The joint guess: each solo plan moved to its right, one h for all.
  double h = 0.0;
  for (planner::Trajectory& t : reference.plans) {
    deflect(t, options.passing_offset);
    h += t.h / K;
  }
  for (planner::Trajectory& t : reference.plans)
    t.h = h;
  reference.weights = problems[0].weights;
  reference.distance =
      options.separation_distance + 2.0 * hull_radius(setup.scenario.problem.vehicle.body);
  planner::JointSeparation separation;
  separation.distance = reference.distance;
  separation.vertical_scale = options.vertical_scale;
  separation.between = options.between;
  reference.joint =
      planner::solve_jointly_with_ipopt(problems, reference.plans, separation, options.solver);
  // Each joint plan is a plan alone too: none is cheaper alone than its joint plan (a cold
  // IPOPT solve alone from it, pushed off its bounds, can end in a dearer optimum).
  if (reference.joint.costs.size() == problems.size())
    for (std::size_t a = 0; a < problems.size(); ++a)
      reference.solo_costs[a] = std::min(reference.solo_costs[a], reference.joint.costs[a]);
  return reference;
}

}  // namespace dmoc::fleet
