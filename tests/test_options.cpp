// Every options struct checks itself: the defaults pass, and each field set out of its
// range (NaN, and a value past a bound) is named in validate()'s message. The planner and
// the service refuse to work with options that fail.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "dmoc/daemon/planner_service.hpp"
#include "dmoc/planner/guide/global_guide.hpp"
#include "dmoc/planner/horizon/receding_horizon.hpp"
#include "dmoc/planner/solver/solver.hpp"
#include "dmoc/planner/verify/defect_check.hpp"
#include "dmoc/planner/verify/exact_check.hpp"
#include "planner_scenarios.hpp"

namespace {

using namespace dmoc;
using namespace dmoc::planner;
constexpr double nan = std::numeric_limits<double>::quiet_NaN();

template <typename Options>
struct BadField {
  const char* name;                     // as the message names it
  std::function<void(Options&)> spoil;  // sets it out of range
};

template <typename Options>
void expect_each_named(const std::vector<BadField<Options>>& fields) {
  EXPECT_EQ(Options{}.validate(), "");
  for (const BadField<Options>& field : fields) {
    Options options;
    field.spoil(options);
    const std::string message = options.validate();
    EXPECT_NE(message.find(std::string(".") + field.name + " is"), std::string::npos)
        << field.name << ": '" << message << "'";
    EXPECT_NE(message.find("must be"), std::string::npos) << message;
  }
}

TEST(Options, SolverOptionsNameEachBadField) {
  using O = SolverOptions;
  expect_each_named<O>({
      {"primal_tolerance", [](O& o) { o.primal_tolerance = 0.0; }},
      {"dual_tolerance", [](O& o) { o.dual_tolerance = nan; }},
      {"complementarity_tolerance", [](O& o) { o.complementarity_tolerance = -1.0; }},
      {"max_iterations", [](O& o) { o.max_iterations = -1; }},
      {"deadline_seconds", [](O& o) { o.deadline_seconds = nan; }},
      {"mu_initial", [](O& o) { o.mu_initial = 0.0; }},
      {"mu_warm", [](O& o) { o.mu_warm = nan; }},
      {"kappa_mu", [](O& o) { o.kappa_mu = 1.0; }},
      {"theta_mu", [](O& o) { o.theta_mu = 1.0; }},
      {"kappa_epsilon", [](O& o) { o.kappa_epsilon = nan; }},
      {"tau_min", [](O& o) { o.tau_min = 1.5; }},
      {"bound_push", [](O& o) { o.bound_push = 0.0; }},
      {"warm_bound_push", [](O& o) { o.warm_bound_push = 1.0; }},
      {"delta_c", [](O& o) { o.delta_c = -1e-9; }},
      {"epsilon_w", [](O& o) { o.epsilon_w = nan; }},
      {"refinement_steps", [](O& o) { o.refinement_steps = -1; }},
      {"max_line_search_trials", [](O& o) { o.max_line_search_trials = 0; }},
      {"max_factorizations", [](O& o) { o.max_factorizations = 0; }},
      {"acceptable_primal_tolerance", [](O& o) { o.acceptable_primal_tolerance = 1e-9; }},
      {"acceptable_dual_tolerance", [](O& o) { o.acceptable_dual_tolerance = nan; }},
      {"acceptable_complementarity_tolerance",
       [](O& o) { o.acceptable_complementarity_tolerance = 0.0; }},
      {"elastic_penalty", [](O& o) { o.elastic_penalty = nan; }},
      {"elastic_quadratic", [](O& o) { o.elastic_quadratic = -1.0; }},
      {"kappa_rti", [](O& o) { o.kappa_rti = 0.0; }},
      {"mu_rti_min", [](O& o) { o.mu_rti_min = nan; }},
      {"rti_qp_iterations", [](O& o) { o.rti_qp_iterations = 0; }},
  });
  // An infinite deadline is no deadline, and allowed; an infinite tolerance is not.
  SolverOptions options;
  options.deadline_seconds = std::numeric_limits<double>::infinity();
  EXPECT_EQ(options.validate(), "");
  options.dual_tolerance = std::numeric_limits<double>::infinity();
  EXPECT_NE(options.validate().find("finite"), std::string::npos) << options.validate();
}

TEST(Options, CheckOptionsNameEachBadField) {
  using D = DefectCheckOptions;
  expect_each_named<D>({
      {"dt", [](D& o) { o.dt = 0.0; }},
      {"position_tolerance", [](D& o) { o.position_tolerance = nan; }},
      {"attitude_tolerance", [](D& o) { o.attitude_tolerance = -1.0; }},
  });
  using E = ExactCheckOptions;
  expect_each_named<E>({
      {"substeps", [](E& o) { o.substeps = 0; }},
      {"search_radius", [](E& o) { o.search_radius = nan; }},
      {"tolerance", [](E& o) { o.tolerance = 0.0; }},
      {"recovery_fraction", [](E& o) { o.recovery_fraction = 2.0; }},
  });
  using G = GuideOptions;
  expect_each_named<G>({
      {"margin", [](G& o) { o.margin = nan; }},
      {"max_samples", [](G& o) { o.max_samples = 0; }},
      {"time_limit", [](G& o) { o.time_limit = 0.0; }},
      {"range", [](G& o) { o.range = -1.0; }},
      {"cruise_speed", [](G& o) { o.cruise_speed = nan; }},
      {"acceleration", [](G& o) { o.acceleration = -1.0; }},
      {"lift_max", [](G& o) { o.lift_max = nan; }},
      {"box_margin", [](G& o) { o.box_margin = -1.0; }},
  });
}

TEST(Options, RecedingHorizonOptionsNameEachBadFieldStructureAndTuning) {
  using O = RecedingHorizonOptions;
  expect_each_named<O>({
      {"full_N", [](O& o) { o.full_N = 1; }},
      {"horizon_N", [](O& o) { o.horizon_N = 100000; }},
      {"window", [](O& o) { o.window = 0.0; }},
      {"latency", [](O& o) { o.latency = nan; }},
      {"stop_deceleration", [](O& o) { o.stop_deceleration = 0.0; }},
      {"replan_deadline", [](O& o) { o.replan_deadline = 0.0; }},
      {"first_window_deadline", [](O& o) { o.first_window_deadline = -1.0; }},
      {"full_deadline", [](O& o) { o.full_deadline = nan; }},
      {"disturbance_time_constant", [](O& o) { o.disturbance_time_constant = -1.0; }},
      {"disturbance_max", [](O& o) { o.disturbance_max = nan; }},
      {"plan_start_position_tolerance", [](O& o) { o.plan_start_position_tolerance = -1.0; }},
      {"plan_start_velocity_tolerance", [](O& o) { o.plan_start_velocity_tolerance = nan; }},
      {"full_lead", [](O& o) { o.full_lead = -0.1; }},
      {"goal_integral_gain", [](O& o) { o.goal_integral_gain = nan; }},
      {"goal_integral_radius", [](O& o) { o.goal_integral_radius = -1.0; }},
      {"goal_integral_speed", [](O& o) { o.goal_integral_speed = nan; }},
      {"goal_integral_limit", [](O& o) { o.goal_integral_limit = -1.0; }},
      {"rate_weight", [](O& o) { o.rate_weight = nan; }},
      {"tilt_margin", [](O& o) { o.tilt_margin = 2.0; }},
      {"speed_margin", [](O& o) { o.speed_margin = -0.1; }},
      {"window_dual_tolerance", [](O& o) { o.window_dual_tolerance = 0.0; }},
      {"window_mu", [](O& o) { o.window_mu = nan; }},
      {"refine_mu", [](O& o) { o.refine_mu = 0.0; }},
      {"real_time_mu", [](O& o) { o.real_time_mu = -1.0; }},
      {"window_complementarity_tolerance", [](O& o) { o.window_complementarity_tolerance = nan; }},
      {"clearance_margin", [](O& o) { o.clearance_margin = -0.1; }},
      {"reference_clearance_margin", [](O& o) { o.reference_clearance_margin = nan; }},
      {"elastic_penalty", [](O& o) { o.elastic_penalty = nan; }},
      {"elastic_quadratic", [](O& o) { o.elastic_quadratic = -1.0; }},
      {"prepared_time_tolerance", [](O& o) { o.prepared_time_tolerance = -1.0; }},
      {"terminal_tolerance", [](O& o) { o.terminal_tolerance = 0.0; }},
      // Nested structs are named through their field.
      {"defect -> DefectCheckOptions.dt", [](O& o) { o.defect.dt = nan; }},
      {"guide -> GuideOptions.max_samples", [](O& o) { o.guide.max_samples = 0; }},
  });
  // The structure is checked on its own too.
  RecedingHorizonStructure structure;
  structure.full_N = 0;
  EXPECT_NE(structure.validate().find("full_N"), std::string::npos);
}

TEST(Options, ServiceOptionsNameEachBadField) {
  using O = daemon::ServiceOptions;
  expect_each_named<O>({
      {"horizon -> RecedingHorizonOptions.latency", [](O& o) { o.horizon.latency = -1.0; }},
      {"rate", [](O& o) { o.rate = 0.0; }},
      {"far_from_plan", [](O& o) { o.far_from_plan = nan; }},
      {"check_substeps", [](O& o) { o.check_substeps = 0; }},
      {"full_lead_factor", [](O& o) { o.full_lead_factor = -1.0; }},
      {"full_lead_min", [](O& o) { o.full_lead_min = nan; }},
      {"full_lead_max", [](O& o) { o.full_lead_max = 0.01; }},
      {"failures_before_converged", [](O& o) { o.failures_before_converged = 0; }},
      {"failures_before_scratch", [](O& o) { o.failures_before_scratch = 1; }},
      {"failures_before_full_plan", [](O& o) { o.failures_before_full_plan = 2; }},
      {"goal_attempts", [](O& o) { o.goal_attempts = 0; }},
      {"max_state_jump", [](O& o) { o.max_state_jump = nan; }},
      {"clock_reset_states", [](O& o) { o.clock_reset_states = 0; }},
      {"max_state_age", [](O& o) { o.max_state_age = 0.0; }},
      {"max_goal_offset", [](O& o) { o.max_goal_offset = nan; }},
      {"envelope.position_margin", [](O& o) { o.envelope.position_margin = -1.0; }},
      {"envelope.position_limit", [](O& o) { o.envelope.position_limit = nan; }},
      {"envelope.max_speed", [](O& o) { o.envelope.max_speed = 0.0; }},
      {"envelope.max_rate", [](O& o) { o.envelope.max_rate = -1.0; }},
      {"envelope.control_margin", [](O& o) { o.envelope.control_margin = nan; }},
  });
  EXPECT_EQ(daemon::lockstep_options(daemon::ServiceOptions{}).validate(), "");
}

TEST(Options, ASolverAndAPlannerWithBadOptionsRefuseToWork) {
  SolverOptions bad;
  bad.tau_min = nan;
  InteriorPointSolver solver(dmoc::testing::scenario_a(16), bad);
  EXPECT_NE(solver.options_error().find("tau_min"), std::string::npos);
  Trajectory x(16);
  solver.nlp().initial_guess(x);
  EXPECT_EQ(solver.solve(x).status, SolveStatus::invalid_input);

  // A size out of range would be a bad allocation: the planner is built at the defaults'
  // sizes instead, refuses goals with the message and hovers.
  RecedingHorizonOptions options;
  options.horizon_N = -7;
  RecedingHorizonPlanner planner(dmoc::testing::scenario_a(16), options);
  EXPECT_NE(planner.options_error().find("horizon_N"), std::string::npos);
  ContinuousState state;
  const ReplanResult goal = planner.set_goal(Vector3(10, 5, 2), 0.0, state, 0.0);
  EXPECT_EQ(goal.source, PlanSource::hover);
  EXPECT_NE(std::string(goal.reason).find("horizon_N"), std::string::npos);
  EXPECT_FALSE(planner.has_goal());
  const ReplanResult window = planner.replan(state, 0.05);
  EXPECT_EQ(window.source, PlanSource::hover);
  EXPECT_NE(std::string(window.reason).find("horizon_N"), std::string::npos);
}

}  // namespace
