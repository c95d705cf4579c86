// dmoc-simulate: forward simulation with the Cayley LDAP integrator (eqs. 10, 16, 17).
// Runs a torque-free tumble and reports the discrete invariants, then flies a short
// controlled climb with gravity and writes it as CSV.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "dmoc/config/vehicle_config.hpp"
#include "dmoc/core/continuous_dynamics.hpp"
#include "dmoc/core/forward_simulation.hpp"
#include "dmoc/process/process.hpp"

namespace {

struct Options {
  std::string vehicle = "config/vehicle/helicopter.yaml";
  std::string output = "out/demo";
  long steps = 100000;
};

using dmoc::Knot;
using dmoc::Matrix3;
using dmoc::Vector2;
using dmoc::Vector3;

int tumble(const dmoc::HelicopterParameters& vehicle, long steps) {
  dmoc::HelicopterParameters free_body = vehicle;
  free_body.g = 0.0;
  const double h = 0.05;
  Knot previous, current;
  Vector3 Omega_previous(1.0, 2.0, -0.5);
  current.R = dmoc::so3::cay(h * Omega_previous);
  const Vector3 momentum0 =
      dmoc::discrete_spatial_momentum<dmoc::Cayley>(vehicle.inertia, previous.R, Omega_previous, h);
  const double energy0 = dmoc::rotational_energy(vehicle.inertia, Omega_previous);
  double momentum_drift = 0.0, energy_drift = 0.0, orthogonality = 0.0;
  int max_newton = 0;
  dmoc::StepResult step;
  const auto start = std::chrono::steady_clock::now();
  for (long k = 1; k < steps; ++k) {
    const dmoc::Status status =
        dmoc::forward_step<dmoc::Cayley>(free_body, previous, current, Vector2::Zero(),
                                         Vector2::Zero(), Omega_previous, h, {}, step);
    if (status != dmoc::Status::ok) {
      std::fprintf(stderr, "dmoc-simulate: step %ld failed: %s\n", k, dmoc::to_string(status));
      return 1;
    }
    const Vector3 momentum =
        dmoc::discrete_spatial_momentum<dmoc::Cayley>(vehicle.inertia, current.R, step.Omega, h);
    momentum_drift = std::max(momentum_drift, (momentum - momentum0).norm() / momentum0.norm());
    energy_drift = std::max(
        energy_drift,
        std::abs(dmoc::rotational_energy(vehicle.inertia, step.Omega) - energy0) / energy0);
    orthogonality = std::max(orthogonality,
                             (step.R_next.transpose() * step.R_next - Matrix3::Identity()).norm());
    max_newton = std::max(max_newton, step.newton_iterations);
    previous = current;
    current.R = step.R_next;
    Omega_previous = step.Omega;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("torque-free tumble: %ld steps, h = %.3f s, Omega_0 = (1, 2, -0.5) rad/s\n", steps,
              h);
  std::printf("  discrete spatial momentum drift (relative): %.3e\n", momentum_drift);
  std::printf("  energy drift (relative):                    %.3e\n", energy_drift);
  std::printf("  max |R^T R - I|:                            %.3e\n", orthogonality);
  std::printf("  max Newton iterations per step:             %d\n", max_newton);
  std::printf("  %.1f ns per step\n", 1e9 * seconds / static_cast<double>(steps - 1));
  return 0;
}

int climb(const dmoc::HelicopterParameters& vehicle, const std::string& output) {
  // A 6 s climb from hover: collective ramps above hover while small zero-mean blade-angle
  // and tail-rotor oscillations rock the body.
  const double h = 0.02;
  const int N = 300;
  std::vector<Knot> knots(N + 1);
  std::vector<Vector3> Omega(N, Vector3::Zero());
  const double hover = vehicle.m * vehicle.g;
  for (int k = 0; k <= N; ++k) {
    const double t = k * h;
    knots[k].u = Vector2(hover * (1.0 + 0.05 * (1.0 - std::cos(0.5 * t))), 0.01 * std::cos(t));
    knots[k].alpha = Vector2(0.003 * std::cos(2.0 * t), 0.003 * std::cos(1.5 * t));
  }
  dmoc::SimulationReport report;
  const dmoc::Status status = dmoc::simulate<dmoc::Cayley>(vehicle, knots, Omega, h, {}, &report);
  if (status != dmoc::Status::ok) {
    std::fprintf(stderr, "dmoc-simulate: climb failed at step %d: %s\n", report.steps + 1,
                 dmoc::to_string(status));
    return 1;
  }
  std::filesystem::create_directories(output);
  const std::string path = output + "/flight.csv";
  std::ofstream csv(path);
  if (!csv) {
    std::fprintf(stderr, "dmoc-simulate: cannot write %s\n", path.c_str());
    return 1;
  }
  csv << "t,qw,qx,qy,qz,px,py,pz,Omega_x,Omega_y,Omega_z,u_c,u_psi,alpha_p,alpha_r\n";
  char line[512];
  for (int k = 0; k <= N; ++k) {
    const Eigen::Quaterniond q(knots[k].R);
    const Vector3 w = Omega[std::min(k, N - 1)];
    std::snprintf(
        line, sizeof line,
        "%.4f,%.12f,%.12f,%.12f,%.12f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.6f,%.6f,%.6f,%.6f\n", k * h,
        q.w(), q.x(), q.y(), q.z(), knots[k].p.x(), knots[k].p.y(), knots[k].p.z(), w.x(), w.y(),
        w.z(), knots[k].u[0], knots[k].u[1], knots[k].alpha[0], knots[k].alpha[1]);
    csv << line;
  }
  std::printf(
      "controlled climb: N = %d, h = %.2f s, final p = (%.3f, %.3f, %.3f) m, "
      "max Newton iterations %d, max Newton residual %.1e\n",
      N, h, knots[N].p.x(), knots[N].p.y(), knots[N].p.z(), report.max_newton_iterations,
      report.max_newton_residual);
  std::printf("wrote %s\n", path.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  dmoc::process::CommandLine command_line(
      "dmoc-simulate",
      "Forward simulation with the Cayley LDAP integrator: a torque-free tumble's invariants, "
      "then a controlled climb written as CSV.");
  command_line.option("--vehicle", options.vehicle, "vehicle parameters");
  command_line.option("--output", options.output, "folder for flight.csv");
  command_line.option("--steps", options.steps, "torque-free steps for the invariant check", 2,
                      1e9);
  if (const int code = command_line.parse(argc, argv); code >= 0) return code;
  dmoc::HelicopterParameters vehicle;
  const dmoc::config::LoadResult loaded = dmoc::config::load_vehicle(options.vehicle, vehicle);
  if (!loaded.ok) {
    std::fprintf(stderr, "dmoc-simulate: %s\n", loaded.error.c_str());
    return 2;
  }
  if (tumble(vehicle, options.steps) != 0) return 1;
  return climb(vehicle, options.output);
}
