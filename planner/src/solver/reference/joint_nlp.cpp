#include <cmath>
#include <limits>

#include "dmoc/planner/solver/reference/joint_reference.hpp"

namespace dmoc::planner {

JointNlp::JointNlp(std::span<const ProblemDefinition> problems, const JointSeparation& separation)
    : separation_(separation) {
  const int K = static_cast<int>(problems.size());
  if (K < 2) {
    error_ = "a joint solve needs two vehicles or more";
    return;
  }
  for (int a = 0; a < K; ++a) {
    const ProblemDefinition& problem = problems[static_cast<std::size_t>(a)];
    if (!is_valid(problem)) {
      error_ = "vehicle " + std::to_string(a) + "'s problem is not valid";
      return;
    }
    if (problem.N != problems[0].N || problem.transcription != problems[0].transcription) {
      error_ = "the vehicles' problems must have one N and one transcription";
      return;
    }
  }
  if (!(separation.distance >= 0.0) || !(separation.vertical_scale >= 1.0) ||
      separation.between < 0 || separation.between > 64) {
    error_ = "the separation needs distance >= 0, vertical_scale >= 1, between in [0, 64]";
    return;
  }
  for (const ProblemDefinition& problem : problems)
    nlps_.push_back(std::make_unique<TrajectoryNlp>(problem));
  for (const auto& nlp : nlps_) {
    variable_offset_.push_back(variable_count_);
    row_offset_.push_back(row_count_);
    variable_count_ += nlp->variable_count();
    row_count_ += nlp->equality_count() + nlp->inequality_count();
    row_is_equality_.insert(row_is_equality_.end(), nlp->equality_count(), 1);
    row_is_equality_.insert(row_is_equality_.end(), nlp->inequality_count(), 0);
  }
  const int N = problems[0].N;
  instants_ = N * (separation.between + 1) + 1;
  link_row_ = row_count_;
  pair_row_ = link_row_ + K - 1;
  pair_rows_ = K * (K - 1) / 2 * instants_;
  row_count_ = pair_row_ + pair_rows_;
  row_is_equality_.insert(row_is_equality_.end(), K - 1, 1);
  row_is_equality_.insert(row_is_equality_.end(), pair_rows_, 0);

  for (int a = 0; a < K; ++a) {
    jacobian_offset_.push_back(static_cast<int>(jacobian_pattern_.size()));
    hessian_offset_.push_back(static_cast<int>(hessian_pattern_.size()));
    for (const Entry& e : vehicle(a).jacobian_pattern())
      jacobian_pattern_.push_back({row_offset(a) + e.row, variable_offset(a) + e.col});
    for (const Entry& e : vehicle(a).hessian_pattern())
      hessian_pattern_.push_back({variable_offset(a) + e.row, variable_offset(a) + e.col});
  }
  for (int a = 1; a < K; ++a) {
    jacobian_pattern_.push_back({link_row(a), variable_offset(a) + vehicle(a).variables().h()});
    jacobian_pattern_.push_back({link_row(a), variable_offset(0) + vehicle(0).variables().h()});
  }
  for_each_pair_instant([this](int a, int b, int i, int row) {
    int k = 0;
    double c[4];
    coefficients(i, k, c);
    const VariableLayout& v = vehicle(a).variables();
    const int columns[4] = {variable_offset(a) + v.p(k), variable_offset(a) + v.p(k + 1),
                            variable_offset(b) + v.p(k), variable_offset(b) + v.p(k + 1)};
    for (int t = 0; t < 4; ++t)
      for (int m = 0; m < 3; ++m)
        jacobian_pattern_.push_back({row, columns[t] + m});
    for (int t = 0; t < 4; ++t)
      for (int u = t; u < 4; ++u)
        for (int m = 0; m < 3; ++m)
          hessian_pattern_.push_back({columns[t] + m, columns[u] + m});
  });
}

JointNlp::~JointNlp() = default;

void JointNlp::coefficients(int i, int& k, double c[4]) const {
  const int per_segment = separation_.between + 1;
  double s = 1.0;
  k = vehicle(0).variables().N - 1;
  if (i < instants_ - 1) {
    k = i / per_segment;
    s = static_cast<double>(i % per_segment) / per_segment;
  }
  c[0] = 1.0 - s;
  c[1] = s;
  c[2] = -(1.0 - s);
  c[3] = -s;
}

void JointNlp::instant(int i, int& k, double& s) const {
  double c[4];
  coefficients(i, k, c);
  s = c[1];
}

Vector3 JointNlp::downwash_squared() const {
  return Vector3(1.0, 1.0, 1.0 / separation_.vertical_scale).cwiseAbs2();
}

double JointNlp::pair_distance() const {
  return std::max(separation_.distance, 1e-9);
}

Vector3 JointNlp::chord(std::span<const Trajectory> x, int a, int b, int i) const {
  int k = 0;
  double c[4];
  coefficients(i, k, c);
  const auto& A = x[static_cast<std::size_t>(a)].knots;
  const auto& B = x[static_cast<std::size_t>(b)].knots;
  const auto at = [](const std::vector<Knot>& knots, int j) {
    return knots[static_cast<std::size_t>(j)].p;
  };
  return c[0] * at(A, k) + c[1] * at(A, k + 1) + c[2] * at(B, k) + c[3] * at(B, k + 1);
}

double JointNlp::cost(std::span<const Trajectory> x) const {
  double total = 0.0;
  for (int a = 0; a < vehicles(); ++a)
    total += vehicle(a).cost(x[static_cast<std::size_t>(a)]);
  return total;
}

void JointNlp::cost_gradient(std::span<const Trajectory> x, std::span<double> gradient) const {
  for (int a = 0; a < vehicles(); ++a)
    vehicle(a).cost_gradient(
        x[static_cast<std::size_t>(a)],
        gradient.subspan(static_cast<std::size_t>(variable_offset(a)),
                         static_cast<std::size_t>(vehicle(a).variable_count())));
}

Status JointNlp::evaluate_rows(std::span<const Trajectory> x, std::span<double> rows) const {
  for (int a = 0; a < vehicles(); ++a) {
    const TrajectoryNlp& nlp = vehicle(a);
    const auto first = static_cast<std::size_t>(row_offset(a));
    const auto equalities = static_cast<std::size_t>(nlp.equality_count());
    const Status status = nlp.evaluate_constraints(
        x[static_cast<std::size_t>(a)], rows.subspan(first, equalities),
        rows.subspan(first + equalities, static_cast<std::size_t>(nlp.inequality_count())));
    if (status != Status::ok) return status;
  }
  for (int a = 1; a < vehicles(); ++a)
    rows[static_cast<std::size_t>(link_row(a))] = x[static_cast<std::size_t>(a)].h - x[0].h;
  const Vector3 S2 = downwash_squared();
  const double D = pair_distance();
  for_each_pair_instant([&](int a, int b, int i, int row) {
    const Vector3 d = chord(x, a, b, i);
    rows[static_cast<std::size_t>(row)] = (d.dot(S2.cwiseProduct(d)) - D * D) / (2.0 * D);
  });
  return Status::ok;
}

Status JointNlp::evaluate_jacobian(std::span<const Trajectory> x, std::span<double> values) const {
  for (int a = 0; a < vehicles(); ++a) {
    const Status status = vehicle(a).evaluate_jacobian(
        x[static_cast<std::size_t>(a)], values.subspan(static_cast<std::size_t>(jacobian_offset(a)),
                                                       vehicle(a).jacobian_pattern().size()));
    if (status != Status::ok) return status;
  }
  std::size_t e = static_cast<std::size_t>(jacobian_offset(vehicles() - 1)) +
                  vehicle(vehicles() - 1).jacobian_pattern().size();
  for (int a = 1; a < vehicles(); ++a) {
    values[e++] = 1.0;
    values[e++] = -1.0;
  }
  const Vector3 S2 = downwash_squared();
  const double D = pair_distance();
  for_each_pair_instant([&](int a, int b, int i, int) {
    int k = 0;
    double c[4];
    coefficients(i, k, c);
    const Vector3 gradient = S2.cwiseProduct(chord(x, a, b, i)) / D;
    for (int t = 0; t < 4; ++t)
      for (int m = 0; m < 3; ++m)
        values[e++] = c[t] * gradient[m];
  });
  return Status::ok;
}

Status JointNlp::evaluate_hessian(std::span<const Trajectory> x, double sigma,
                                  std::span<const double> y, std::span<double> values) const {
  for (int a = 0; a < vehicles(); ++a) {
    const TrajectoryNlp& nlp = vehicle(a);
    const Status status = nlp.evaluate_hessian(
        x[static_cast<std::size_t>(a)], sigma,
        y.subspan(static_cast<std::size_t>(row_offset(a)),
                  static_cast<std::size_t>(nlp.equality_count() + nlp.inequality_count())),
        values.subspan(static_cast<std::size_t>(hessian_offset(a)), nlp.hessian_pattern().size()));
    if (status != Status::ok) return status;
  }
  std::size_t e = static_cast<std::size_t>(hessian_offset(vehicles() - 1)) +
                  vehicle(vehicles() - 1).hessian_pattern().size();
  const Vector3 S2 = downwash_squared();
  const double D = pair_distance();
  for_each_pair_instant([&](int, int, int i, int row) {
    int k = 0;
    double c[4];
    coefficients(i, k, c);
    const double weight = y[static_cast<std::size_t>(row)] / D;
    for (int t = 0; t < 4; ++t)
      for (int u = t; u < 4; ++u)
        for (int m = 0; m < 3; ++m)
          values[e++] = weight * c[t] * c[u] * S2[m];
  });
  return Status::ok;
}

double JointNlp::closest(std::span<const Trajectory> x, int* a_closest, int* b_closest) const {
  const Vector3 S(1.0, 1.0, 1.0 / separation_.vertical_scale);
  double least = std::numeric_limits<double>::infinity();
  for_each_pair_instant([&](int a, int b, int i, int) {
    const double d = S.cwiseProduct(chord(x, a, b, i)).norm();
    if (d >= least) return;
    least = d;
    if (a_closest) *a_closest = a;
    if (b_closest) *b_closest = b;
  });
  return least;
}

}  // namespace dmoc::planner
