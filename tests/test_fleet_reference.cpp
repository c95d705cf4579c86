// A fleet's centralized reference from its fleet file (dmoc-solve --fleet): the circle's
// vehicles planned jointly keep the pair distance at the knots and between them, each
// plan's cost (18) is what control_cost measures on flown controls, and fleets it cannot
// plan are refused with a reason.
#include <gtest/gtest.h>

#include <string>

#include "dmoc/fleet/fleet_reference.hpp"

namespace {

using namespace dmoc;

std::string source(const std::string& path) {
  return std::string(DMOC_SOURCE_DIR) + "/" + path;
}

fleet::FleetSetup load(const std::string& file, int vehicles) {
  fleet::FleetSetup setup;
  const config::LoadResult loaded = fleet::load_fleet_setup(
      source(file), {vehicles, 0}, config::LoadOptions{DMOC_TEST_MAP_CACHE}, setup);
  EXPECT_TRUE(loaded.ok) << loaded.error;
  return setup;
}

TEST(FleetReference, TheCircleOfThreePlannedJointlyKeepsApartAtItsCostOfControls) {
  const fleet::FleetSetup setup = load("config/fleets/circle.yaml", 3);
  fleet::FleetReferenceOptions options;
  options.N = 24;
  const fleet::FleetReference r = fleet::solve_fleet_reference(setup, options);
  ASSERT_TRUE(r.error.empty()) << r.error;
  ASSERT_EQ(r.joint.summary.status, planner::SolveStatus::converged);
  EXPECT_LT(r.joint.summary.max_violation, 1e-7);
  EXPECT_NEAR(r.distance, setup.centre_bound(1.0), 1e-12);
  // The rows bind: the closest pair is at the distance.
  EXPECT_GT(r.joint.closest, r.distance - 1e-6);
  EXPECT_LT(r.joint.closest, r.distance + 1e-2);
  ASSERT_EQ(r.plans.size(), 3u);
  double total = 0.0;
  for (std::size_t a = 0; a < r.plans.size(); ++a) {
    const planner::Trajectory& x = r.plans[a];
    EXPECT_NEAR(x.h, r.plans[0].h, 1e-9);
    // The plan starts and ends where the fleet file says.
    EXPECT_LT((x.knots[0].p - setup.fleet.vehicles[a].start).norm(), 1e-6);
    EXPECT_LT(
        (x.knots[static_cast<std::size_t>(x.N)].p - setup.fleet.vehicles[a].goals[0].p).norm(),
        1e-6);
    // The cost (18) of its knots as control samples is the NLP's cost of the plan, less the
    // envelope's penalty (0 inside the vehicle's limits; ~1e-3 where a plan leans on one).
    const double measured = fleet::control_cost(fleet::plan_controls(x), r.weights);
    EXPECT_LE(measured, r.joint.costs[a] + 1e-9);
    EXPECT_NEAR(measured, r.joint.costs[a], 2e-6 * r.joint.costs[a]);
    EXPECT_LE(r.solo_costs[a], r.joint.costs[a]);
    total += r.joint.costs[a];
  }
  EXPECT_NEAR(total, r.joint.summary.cost, 1e-9 * total);
  // The full plans' extra terms are not in the reference's weights.
  EXPECT_EQ(r.weights.w_du, 0.0);
  EXPECT_EQ(r.weights.w_sideslip, 0.0);
  EXPECT_EQ(r.weights.w_u, setup.scenario.problem.weights.w_u);
}

TEST(FleetReference, ControlCostIsTheTrapezoidOfEffortAndTheBladeRates) {
  planner::CostWeights weights;
  weights.w_u = 2.0;
  weights.w_alpha = 3.0;
  weights.w_T = 0.5;
  // u = (1, 0) then (3, 0) over 0.5 s, then held; alpha ramps 0.1 rad over the second 0.5 s.
  const std::vector<fleet::ControlSample> samples = {{0.0, Vector2(1, 0), Vector2(0, 0)},
                                                     {0.5, Vector2(3, 0), Vector2(0, 0)},
                                                     {1.0, Vector2(3, 0), Vector2(0.1, 0)}};
  const double effort = 0.25 * (1 + 9) + 0.25 * (9 + 9);
  const double blades = 0.01 / 0.5;
  EXPECT_NEAR(fleet::control_cost(samples, weights), 2.0 * effort + 3.0 * blades + 0.5 * 1.0,
              1e-12);
  EXPECT_EQ(fleet::control_cost(std::span(samples).first(1), weights), 0.0);
}

TEST(FleetReference, RefusesFleetsItCannotPlanWithAReason) {
  fleet::FleetReferenceOptions options;
  options.N = 8;
  const fleet::FleetReference five =
      fleet::solve_fleet_reference(load("config/fleets/circle.yaml", 5), options);
  EXPECT_NE(five.error.find("2 to 4 vehicles"), std::string::npos) << five.error;
  const fleet::FleetReference retarget =
      fleet::solve_fleet_reference(load("config/fleets/retarget.yaml", 2), options);
  EXPECT_NE(retarget.error.find("one goal per vehicle"), std::string::npos) << retarget.error;
  options.N = 1;
  EXPECT_FALSE(
      fleet::solve_fleet_reference(load("config/fleets/circle.yaml", 2), options).error.empty());
}

}  // namespace
