// Forward simulation: discrete invariants over 10^5 steps, RK4 drift for contrast, and
// second-order convergence with controls and gravity.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "dmoc/core/continuous_dynamics.hpp"
#include "dmoc/core/forward_simulation.hpp"

namespace {

std::string scientific(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3e", value);
  return text;
}

using dmoc::Knot;
using dmoc::Matrix3;
using dmoc::Vector2;
using dmoc::Vector3;

struct Drift {
  double momentum = 0.0;        // max relative change of the discrete spatial momentum
  double plain_momentum = 0.0;  // same for R_k I Omega_k
  double energy = 0.0;          // max relative change of 1/2 Omega.I Omega
  double orthogonality = 0.0;   // max |R^T R - I|
  double energy_first_half = 0.0, energy_second_half = 0.0;
  int max_newton_iterations = 0;
};

// Torque-free, gravity-free tumble with the discrete equations.
template <class Map>
Drift tumble(const Matrix3& inertia, double h, long steps) {
  dmoc::HelicopterParameters body;
  body.inertia = inertia;
  body.g = 0.0;
  Knot previous, current;
  Vector3 Omega_previous(1.0, 2.0, -0.5);
  current.R = Map::tau(h * Omega_previous);
  const Vector3 momentum0 =
      dmoc::discrete_spatial_momentum<Map>(inertia, previous.R, Omega_previous, h);
  const Vector3 plain0 = inertia * Omega_previous;
  const double energy0 = dmoc::rotational_energy(inertia, Omega_previous);
  Drift drift;
  dmoc::StepResult step;
  for (long k = 1; k < steps; ++k) {
    const dmoc::Status status = dmoc::forward_step<Map>(
        body, previous, current, Vector2::Zero(), Vector2::Zero(), Omega_previous, h, {}, step);
    EXPECT_EQ(status, dmoc::Status::ok);
    if (status != dmoc::Status::ok) return drift;
    const Vector3 momentum =
        dmoc::discrete_spatial_momentum<Map>(inertia, current.R, step.Omega, h);
    drift.momentum = std::max(drift.momentum, (momentum - momentum0).norm() / momentum0.norm());
    drift.plain_momentum = std::max(
        drift.plain_momentum, (current.R * inertia * step.Omega - plain0).norm() / plain0.norm());
    const double energy_error =
        std::abs(dmoc::rotational_energy(inertia, step.Omega) - energy0) / energy0;
    drift.energy = std::max(drift.energy, energy_error);
    double& half = 2 * k < steps ? drift.energy_first_half : drift.energy_second_half;
    half = std::max(half, energy_error);
    drift.orthogonality = std::max(
        drift.orthogonality, (step.R_next.transpose() * step.R_next - Matrix3::Identity()).norm());
    drift.max_newton_iterations = std::max(drift.max_newton_iterations, step.newton_iterations);
    previous = current;
    current.R = step.R_next;
    Omega_previous = step.Omega;
  }
  return drift;
}

const Matrix3 kScenarioInertia = Vector3(0.05, 0.07, 0.05).asDiagonal();
const Matrix3 kGeneralInertia = Vector3(0.05, 0.07, 0.09).asDiagonal();

TEST(ForwardSimulation, CayleyPreservesMomentumEnergyAndOrthogonality) {
  const Drift d = tumble<dmoc::Cayley>(kScenarioInertia, 0.05, 100000);
  RecordProperty("momentum_drift", scientific(d.momentum));
  RecordProperty("energy_drift", scientific(d.energy));
  RecordProperty("orthogonality", scientific(d.orthogonality));
  EXPECT_LE(d.momentum, 1e-11);
  EXPECT_LE(d.energy, 1e-11);
  EXPECT_LE(d.orthogonality, 1e-11);
  EXPECT_LE(d.max_newton_iterations, 6);
  // The plain R_k I Omega_k is not the conserved quantity: it oscillates visibly (~1%).
  EXPECT_GE(d.plain_momentum, 1e-3);
}

TEST(ForwardSimulation, ExponentialMapAlsoPreservesItsMomentum) {
  const Drift d = tumble<dmoc::Exponential>(kScenarioInertia, 0.05, 20000);
  EXPECT_LE(d.momentum, 1e-11);
  EXPECT_LE(d.orthogonality, 1e-11);
}

TEST(ForwardSimulation, GeneralInertiaEnergyOscillatesAtSecondOrderWithoutDrift) {
  const double T = 2000.0;
  const Drift coarse = tumble<dmoc::Cayley>(kGeneralInertia, 0.05, static_cast<long>(T / 0.05));
  const Drift fine = tumble<dmoc::Cayley>(kGeneralInertia, 0.025, static_cast<long>(T / 0.025));
  const double ratio = coarse.energy / fine.energy;
  RecordProperty("energy_amplitude_ratio", scientific(ratio));
  EXPECT_GT(coarse.energy, 1e-6);  // it does oscillate for I1 != I3
  EXPECT_NEAR(ratio, 4.0, 0.6);
  // Bounded: the second half of the run oscillates no wider than the first.
  EXPECT_LE(coarse.energy_second_half, 1.05 * coarse.energy_first_half);
  EXPECT_LE(fine.energy_second_half, 1.05 * fine.energy_first_half);
}

TEST(ForwardSimulation, Rk4DriftsWhereTheVariationalIntegratorDoesNot) {
  dmoc::HelicopterParameters body;
  body.inertia = kScenarioInertia;
  body.g = 0.0;
  dmoc::ContinuousState state;
  state.Omega = Vector3(1.0, 2.0, -0.5);
  const double energy0 = dmoc::rotational_energy(body.inertia, state.Omega);
  const Vector3 momentum0 = state.R * body.inertia * state.Omega;
  const dmoc::ControlInput none;
  for (long k = 0; k < 100000; ++k) {
    ASSERT_EQ(dmoc::rk4_step(body, state, none, none, none, 0.05, false, state), dmoc::Status::ok);
  }
  const double energy_drift =
      std::abs(dmoc::rotational_energy(body.inertia, state.Omega) - energy0) / energy0;
  const double momentum_drift =
      (state.R * body.inertia * state.Omega - momentum0).norm() / momentum0.norm();
  const double orthogonality = (state.R.transpose() * state.R - Matrix3::Identity()).norm();
  RecordProperty("rk4_energy_drift", scientific(energy_drift));
  RecordProperty("rk4_momentum_drift", scientific(momentum_drift));
  RecordProperty("rk4_orthogonality", scientific(orthogonality));
  EXPECT_GT(energy_drift, 1e-7);  // 10^4 times the variational bound above
  EXPECT_GT(orthogonality, 1e-4);
}

// Smooth controls for the convergence test.
dmoc::ControlInput control_at(double t) {
  dmoc::ControlInput c;
  c.u = Vector2(9.8 * (1.0 + 0.2 * std::sin(1.3 * t)), 0.3 * std::cos(0.7 * t));
  c.alpha = Vector2(0.1 * std::sin(0.9 * t), -0.08 * std::cos(1.1 * t + 0.3));
  return c;
}

TEST(ForwardSimulation, SecondOrderWithControlsAndGravity) {
  dmoc::HelicopterParameters vehicle;
  vehicle.inertia = kGeneralInertia;
  const double T = 2.0, dt = 1e-4;
  // Fine RK4 reference of the continuous equations, sampled every 0.01 s.
  std::vector<dmoc::ContinuousState> reference;
  dmoc::ContinuousState state;
  state.Omega = Vector3(0.3, -0.2, 0.5);
  state.v = Vector3(1.0, 0.0, 0.5);
  const long steps = std::lround(T / dt), every = std::lround(0.01 / dt);
  reference.push_back(state);
  for (long i = 0; i < steps; ++i) {
    const double t = i * dt;
    ASSERT_EQ(dmoc::rk4_step(vehicle, state, control_at(t), control_at(t + dt / 2),
                             control_at(t + dt), dt, true, state),
              dmoc::Status::ok);
    if ((i + 1) % every == 0) reference.push_back(state);
  }
  auto error_at = [&](double h) {
    const int N = static_cast<int>(std::lround(T / h));
    const long stride = std::lround(h / 0.01);
    std::vector<Knot> knots(N + 1);
    std::vector<Vector3> Omega(N);
    for (int k = 0; k <= N; ++k) {
      const dmoc::ControlInput c = control_at(k * h);
      knots[k].u = c.u;
      knots[k].alpha = c.alpha;
    }
    // Consistent start: g_0 and g_1 on the exact solution, Omega_0 from (10).
    knots[0].R = reference[0].R;
    knots[0].p = reference[0].p;
    knots[1].p = reference[stride].p;
    Omega[0] = dmoc::so3::cay_inverse(reference[0].R.transpose() * reference[stride].R) / h;
    EXPECT_EQ(dmoc::simulate<dmoc::Cayley>(vehicle, knots, Omega, h), dmoc::Status::ok);
    const dmoc::ContinuousState& exact = reference.back();
    return (knots[N].p - exact.p).norm() + dmoc::so3::angle_between(knots[N].R, exact.R);
  };
  const double e1 = error_at(0.04), e2 = error_at(0.02), e3 = error_at(0.01);
  RecordProperty("errors", scientific(e1) + " " + scientific(e2) + " " + scientific(e3));
  EXPECT_NEAR(e1 / e2, 4.0, 0.6);
  EXPECT_NEAR(e2 / e3, 4.0, 0.6);
  EXPECT_LT(e3, 5e-3);
}

// The discrete Legendre transform: segment_velocities inverts initial_step, the two ends
// that meet at a knot agree ((16), (17)), and the end velocities converge to the
// continuous ones at second order.
TEST(ForwardSimulation, SegmentVelocitiesInvertTheInitialStepAndMeetAtEveryKnot) {
  dmoc::HelicopterParameters vehicle;
  vehicle.inertia = kGeneralInertia;
  vehicle.external_force = Vector3(0.2, -0.1, 0.05);
  const Vector3 Omega_0(0.3, -0.2, 0.5), v_0(1.0, 0.0, 0.5);
  const double T = 2.0;
  // Fine RK4 reference of the end state.
  dmoc::ContinuousState exact;
  exact.Omega = Omega_0;
  exact.v = v_0;
  const double dt = 1e-4;
  for (long i = 0; i < std::lround(T / dt); ++i) {
    const double t = i * dt;
    // (the vehicle's external_force is in both models through constant_force)
    ASSERT_EQ(dmoc::rk4_step(vehicle, exact, control_at(t), control_at(t + dt / 2),
                             control_at(t + dt), dt, true, exact),
              dmoc::Status::ok);
  }
  auto end_error = [&](double h) {
    const int N = static_cast<int>(std::lround(T / h));
    std::vector<Knot> knots(N + 1);
    std::vector<Vector3> Omega(N);
    for (int k = 0; k <= N; ++k) {
      knots[k].u = control_at(k * h).u;
      knots[k].alpha = control_at(k * h).alpha;
    }
    dmoc::StepResult first;
    EXPECT_EQ(dmoc::initial_step<dmoc::Cayley>(vehicle, knots[0], knots[1].u, knots[1].alpha,
                                               Omega_0, v_0, h, {}, first),
              dmoc::Status::ok);
    knots[1].p = first.p_next;
    Omega[0] = first.Omega;
    EXPECT_EQ(dmoc::simulate<dmoc::Cayley>(vehicle, knots, Omega, h), dmoc::Status::ok);
    const auto start =
        dmoc::segment_velocities<dmoc::Cayley>(vehicle, knots[0], knots[1], Omega[0], h);
    EXPECT_LT((start.Omega_start - Omega_0).norm(), 1e-12);
    EXPECT_LT((start.v_start - v_0).norm(), 1e-12);
    double worst = 0.0;
    for (int k = 1; k < N; ++k) {
      const auto before =
          dmoc::segment_velocities<dmoc::Cayley>(vehicle, knots[k - 1], knots[k], Omega[k - 1], h);
      const auto after =
          dmoc::segment_velocities<dmoc::Cayley>(vehicle, knots[k], knots[k + 1], Omega[k], h);
      worst = std::max({worst, (before.Omega_end - after.Omega_start).norm(),
                        (before.v_end - after.v_start).norm()});
    }
    EXPECT_LT(worst, 1e-11);
    const auto last =
        dmoc::segment_velocities<dmoc::Cayley>(vehicle, knots[N - 1], knots[N], Omega[N - 1], h);
    return (last.v_end - exact.v).norm() + (last.Omega_end - exact.Omega).norm();
  };
  const double e1 = end_error(0.04), e2 = end_error(0.02), e3 = end_error(0.01);
  RecordProperty("errors", scientific(e1) + " " + scientific(e2) + " " + scientific(e3));
  EXPECT_NEAR(e1 / e2, 4.0, 0.8);
  EXPECT_NEAR(e2 / e3, 4.0, 0.8);
}

TEST(ForwardSimulation, InitialAverageVelocityWithoutForcesFliesStraight) {
  // Gravity off, no thrust: p moves at the given average velocity, exactly.
  dmoc::HelicopterParameters vehicle;
  vehicle.g = 0.0;
  std::vector<Knot> knots(21);
  std::vector<Vector3> Omega(20, Vector3::Zero());
  dmoc::set_initial_average_velocity(knots, Vector3(1.0, -2.0, 0.5), 0.1);
  ASSERT_EQ(dmoc::simulate<dmoc::Cayley>(vehicle, knots, Omega, 0.1), dmoc::Status::ok);
  EXPECT_LT((knots[20].p - Vector3(2.0, -4.0, 1.0)).norm(), 1e-13);
}

TEST(ForwardSimulation, BadInputGivesStatus) {
  dmoc::HelicopterParameters vehicle;
  std::vector<Knot> knots(11);
  std::vector<Vector3> Omega(10, Vector3::Zero());
  for (Knot& knot : knots)
    knot.u = Vector2(9.8, 0.0);
  EXPECT_EQ(dmoc::simulate<dmoc::Cayley>(vehicle, knots, Omega, 0.05), dmoc::Status::ok);
  EXPECT_EQ(dmoc::simulate<dmoc::Cayley>(vehicle, knots, Omega, 0.0),
            dmoc::Status::invalid_time_step);
  EXPECT_EQ(dmoc::simulate<dmoc::Cayley>(vehicle, knots, std::span(Omega).first(5), 0.05),
            dmoc::Status::invalid_size);
  knots[4].u[0] = NAN;
  EXPECT_EQ(dmoc::simulate<dmoc::Cayley>(vehicle, knots, Omega, 0.05),
            dmoc::Status::non_finite_input);
  knots[4].u[0] = 9.8;
  Omega[0] = Vector3(NAN, 0, 0);
  EXPECT_EQ(dmoc::simulate<dmoc::Cayley>(vehicle, knots, Omega, 0.05),
            dmoc::Status::non_finite_input);
  Omega[0].setZero();
  dmoc::HelicopterParameters broken = vehicle;
  broken.m = -1.0;
  EXPECT_EQ(dmoc::simulate<dmoc::Cayley>(broken, knots, Omega, 0.05),
            dmoc::Status::invalid_parameters);
}

TEST(ForwardSimulation, NewtonNonConvergenceIsReported) {
  dmoc::HelicopterParameters vehicle;
  Knot previous, current;
  const Vector3 Omega_previous(30.0, -20.0, 25.0);  // h |Omega| ~ 2: several iterations needed
  current.R = dmoc::so3::cay(0.05 * Omega_previous);
  dmoc::StepResult step;
  dmoc::NewtonOptions one_iteration;
  one_iteration.max_iterations = 1;
  previous.u = current.u = Vector2(20.0, 1.5);
  previous.alpha = current.alpha = Vector2(0.4, -0.4);
  EXPECT_EQ(dmoc::forward_step<dmoc::Cayley>(vehicle, previous, current, current.u, current.alpha,
                                             Omega_previous, 0.05, one_iteration, step),
            dmoc::Status::newton_not_converged);
  EXPECT_EQ(step.newton_iterations, 1);
  EXPECT_GT(step.newton_residual, 1e-13);
  EXPECT_EQ(dmoc::forward_step<dmoc::Cayley>(vehicle, previous, current, current.u, current.alpha,
                                             Omega_previous, 0.05, {}, step),
            dmoc::Status::ok);
  EXPECT_LE(step.newton_residual, 1e-13 * 10);
}

}  // namespace
