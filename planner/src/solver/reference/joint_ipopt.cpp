// IPOPT on the joint NLP (joint_reference.hpp), each vehicle in its own chart
// R = R_ref cay(delta) (chart.hpp); the pair and link rows involve only p and h, which the
// charts leave as they are.
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <chrono>
#include <cmath>

#include "dmoc/planner/solver/reference/chart.hpp"
#include "dmoc/planner/solver/reference/joint_reference.hpp"
#include "ipopt_common.hpp"

namespace dmoc::planner {

namespace {

using Ipopt::Index;
using Ipopt::Number;

class JointTnlp : public Ipopt::TNLP {
 public:
  JointTnlp(const JointNlp& nlp, std::span<Trajectory> x, const Multipliers* warm)
      : nlp_(nlp), x_(x), warm_(warm) {
    coordinates_.resize(static_cast<std::size_t>(nlp.variable_count()));
    for (int a = 0; a < nlp.vehicles(); ++a) {
      charts_.push_back(std::make_unique<Chart>(nlp.vehicle(a)));
      charts_.back()->recenter(x[static_cast<std::size_t>(a)], coordinates(a, coordinates_.data()));
      points_.emplace_back(nlp.vehicle(a).problem().N);
    }
  }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = nlp_.variable_count();
    m = nlp_.row_count();
    nnz_jac_g = static_cast<Index>(nlp_.jacobian_pattern().size());
    nnz_h_lag = static_cast<Index>(nlp_.hessian_pattern().size());
    index_style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    for (int a = 0; a < nlp_.vehicles(); ++a) {
      const TrajectoryNlp& v = nlp_.vehicle(a);
      for (int i = 0; i < v.variable_count(); ++i) {
        const double lower = v.lower_bounds()[static_cast<std::size_t>(i)];
        const double upper = v.upper_bounds()[static_cast<std::size_t>(i)];
        x_l[nlp_.variable_offset(a) + i] = std::isfinite(lower) ? lower : -2e19;
        x_u[nlp_.variable_offset(a) + i] = std::isfinite(upper) ? upper : 2e19;
      }
    }
    for (Index i = 0; i < m; ++i) {
      g_l[i] = 0.0;
      g_u[i] = nlp_.is_equality(i) ? 0.0 : 2e19;
    }
    return true;
  }
  bool get_starting_point(Index n, bool, Number* x, bool init_z, Number* z_L, Number* z_U, Index m,
                          bool init_lambda, Number* lambda) override {
    for (Index i = 0; i < n; ++i)
      x[i] = coordinates_[static_cast<std::size_t>(i)];
    if (init_z && warm_) {
      for (Index i = 0; i < n; ++i) {
        z_L[i] = warm_->z_lower[static_cast<std::size_t>(i)];
        z_U[i] = warm_->z_upper[static_cast<std::size_t>(i)];
      }
    }
    if (init_lambda && warm_)
      for (Index i = 0; i < m; ++i)
        lambda[i] = warm_->y[static_cast<std::size_t>(i)];
    return true;
  }
  bool eval_f(Index, const Number* x, bool, Number& f) override {
    if (!load(x)) return false;
    f = nlp_.cost(points_);
    return std::isfinite(f);
  }
  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    if (!load(x)) return false;
    nlp_.cost_gradient(points_, std::span<double>(grad, static_cast<std::size_t>(n)));
    return true;
  }
  bool eval_g(Index, const Number* x, bool, Index m, Number* g) override {
    return load(x) && nlp_.evaluate_rows(
                          points_, std::span<double>(g, static_cast<std::size_t>(m))) == Status::ok;
  }
  bool eval_jac_g(Index, const Number* x, bool, Index, Index nele, Index* rows, Index* cols,
                  Number* values) override {
    if (values == nullptr) {
      for (Index e = 0; e < nele; ++e) {
        rows[e] = nlp_.jacobian_pattern()[static_cast<std::size_t>(e)].row;
        cols[e] = nlp_.jacobian_pattern()[static_cast<std::size_t>(e)].col;
      }
      return true;
    }
    if (!load(x)) return false;
    const std::span<double> v(values, static_cast<std::size_t>(nele));
    if (nlp_.evaluate_jacobian(points_, v) != Status::ok) return false;
    for (int a = 0; a < nlp_.vehicles(); ++a)
      charts_[static_cast<std::size_t>(a)]->map_jacobian(
          coordinates(a, x), v.subspan(static_cast<std::size_t>(nlp_.jacobian_offset(a)),
                                       nlp_.vehicle(a).jacobian_pattern().size()));
    return true;
  }
  bool eval_h(Index, const Number* x, bool, Number obj_factor, Index m, const Number* lambda, bool,
              Index nele, Index* rows, Index* cols, Number* values) override {
    if (values == nullptr) {
      for (Index e = 0; e < nele; ++e) {  // IPOPT takes the lower triangle
        rows[e] = nlp_.hessian_pattern()[static_cast<std::size_t>(e)].col;
        cols[e] = nlp_.hessian_pattern()[static_cast<std::size_t>(e)].row;
      }
      return true;
    }
    if (!load(x)) return false;
    const std::span<double> v(values, static_cast<std::size_t>(nele));
    if (nlp_.evaluate_hessian(points_, obj_factor,
                              std::span<const double>(lambda, static_cast<std::size_t>(m)),
                              v) != Status::ok) {
      return false;
    }
    for (int a = 0; a < nlp_.vehicles(); ++a)
      charts_[static_cast<std::size_t>(a)]->map_hessian(
          coordinates(a, x), v.subspan(static_cast<std::size_t>(nlp_.hessian_offset(a)),
                                       nlp_.vehicle(a).hessian_pattern().size()));
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number* z_L,
                         const Number* z_U, Index m, const Number*, const Number* lambda, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    return_status = status;
    step_norm = 0.0;
    for (int a = 0; a < nlp_.vehicles(); ++a) {
      const auto span = coordinates(a, x);
      charts_[static_cast<std::size_t>(a)]->to_trajectory(span, x_[static_cast<std::size_t>(a)]);
      const VariableLayout& v = nlp_.vehicle(a).variables();
      for (int k = 0; k <= v.N; ++k)
        for (int j = 0; j < 3; ++j)
          step_norm = std::max(step_norm, std::abs(span[static_cast<std::size_t>(v.delta(k) + j)]));
    }
    solution.y.assign(lambda, lambda + m);
    solution.z_lower.assign(z_L, z_L + n);
    solution.z_upper.assign(z_U, z_U + n);
  }

  Ipopt::SolverReturn return_status = Ipopt::UNASSIGNED;
  double step_norm = 0.0;
  Multipliers solution;

 private:
  std::span<const double> coordinates(int a, const Number* x) const {
    return {x + nlp_.variable_offset(a),
            static_cast<std::size_t>(nlp_.vehicle(a).variable_count())};
  }
  std::span<double> coordinates(int a, double* x) const {
    return {x + nlp_.variable_offset(a),
            static_cast<std::size_t>(nlp_.vehicle(a).variable_count())};
  }
  bool load(const Number* x) {
    for (int a = 0; a < nlp_.vehicles(); ++a) {
      Trajectory& point = points_[static_cast<std::size_t>(a)];
      charts_[static_cast<std::size_t>(a)]->to_trajectory(coordinates(a, x), point);
      if (!(point.h > 0.0)) return false;
    }
    return true;
  }
  const JointNlp& nlp_;
  std::span<Trajectory> x_;
  const Multipliers* warm_;
  std::vector<std::unique_ptr<Chart>> charts_;
  std::vector<Trajectory> points_;
  std::vector<double> coordinates_;
};

}  // namespace

JointSolveSummary solve_jointly_with_ipopt(std::span<const ProblemDefinition> problems,
                                           std::span<Trajectory> x,
                                           const JointSeparation& separation,
                                           const SolverOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  JointSolveSummary joint;
  JointNlp nlp(problems, separation);
  if (!nlp.error().empty() || x.size() != problems.size()) return joint;
  for (std::size_t a = 0; a < x.size(); ++a)
    if (x[a].N != problems[a].N || x[a].transcription != problems[a].transcription) return joint;
  SolveSummary& summary = joint.summary;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = detail::ipopt_application(options);
  if (!Ipopt::IsValid(app)) {
    summary.status = SolveStatus::numerical_failure;
    return joint;
  }
  Multipliers previous;
  for (int round = 0; round < 3; ++round) {
    Ipopt::SmartPtr<JointTnlp> tnlp = new JointTnlp(nlp, x, round > 0 ? &previous : nullptr);
    if (round > 0) detail::ipopt_warm_start(*app);
    app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(Ipopt::GetRawPtr(tnlp)));
    if (Ipopt::IsValid(app->Statistics()))
      summary.iterations += app->Statistics()->IterationCount();
    summary.status = detail::solve_status(tnlp->return_status);
    if (summary.status != SolveStatus::converged || tnlp->step_norm < 1e-9) break;
    previous = tnlp->solution;
  }
  std::vector<double> rows(static_cast<std::size_t>(nlp.row_count()));
  double violation = std::numeric_limits<double>::infinity();
  if (nlp.evaluate_rows(x, rows) == Status::ok) {
    violation = 0.0;
    for (int i = 0; i < nlp.row_count(); ++i) {
      const double r = rows[static_cast<std::size_t>(i)];
      violation = std::max(violation, nlp.is_equality(i) ? std::abs(r) : -r);
    }
  }
  summary.max_violation = summary.primal = violation;
  summary.cost = nlp.cost(std::span<const Trajectory>(x.data(), x.size()));
  for (int a = 0; a < nlp.vehicles(); ++a)
    joint.costs.push_back(nlp.vehicle(a).cost(x[static_cast<std::size_t>(a)]));
  joint.closest = nlp.closest(x, &joint.closest_a, &joint.closest_b);
  summary.solve_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return joint;
}

}  // namespace dmoc::planner
