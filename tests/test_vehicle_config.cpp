#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <string>

#include "config_text.hpp"
#include "dmoc/config/sim_config.hpp"
#include "dmoc/config/vehicle_config.hpp"

namespace {

using dmoc::testing::replace;

using dmoc::HelicopterParameters;
using dmoc::config::parse_vehicle;

const std::string kGoodVehicle = R"(vehicle:
  mass: 1.5
  inertia: [0.05, 0.07, 0.06]
  d_t: 0.25
  d_r: 0.45
  gravity: 9.81
  bounds:
    u_c: [0.0, 50.0]
    u_psi_max: 3.0
  body:
    spheres:
      - {center: [0.1, 0.0, 0.0], radius: 0.4}
    hull: [[0.5, 0.3, 0.2], [-0.5, 0.3, 0.2], [0.0, -0.3, -0.2]]
)";

TEST(VehicleConfig, ShippedVehicleLoads) {
  HelicopterParameters vehicle;
  const auto result = dmoc::config::load_vehicle(
      std::string(DMOC_SOURCE_DIR) + "/config/vehicle/helicopter.yaml", vehicle);
  ASSERT_TRUE(result.ok) << result.error;
  EXPECT_EQ(vehicle.m, 1.0);
  EXPECT_EQ(vehicle.inertia.diagonal(), dmoc::Vector3(0.05, 0.07, 0.05));
  EXPECT_EQ(vehicle.d_t, 0.2);
  EXPECT_EQ(vehicle.d_r, 0.4);
  EXPECT_EQ(vehicle.g, 9.8);
  EXPECT_DOUBLE_EQ(vehicle.bounds.u_c_max, 4 * 1.0 * 9.8);
  EXPECT_EQ(vehicle.bounds.alpha_p_max, 0.5);
  EXPECT_EQ(vehicle.body.sphere_count, 3);
  EXPECT_EQ(vehicle.body.hull_vertex_count, 12);
  // The clearance spheres cover the hull: random convex combinations of hull vertices
  // lie inside some sphere (so sphere clearance >= d_s implies hull clearance >= d_s).
  std::mt19937 random(4);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (int trial = 0; trial < 20000; ++trial) {
    dmoc::Vector3 point = dmoc::Vector3::Zero();
    double total = 0.0;
    // Mostly pairs and triples of vertices: points on edges and faces of the hull.
    for (int pick = 0; pick < 3; ++pick) {
      const int i = static_cast<int>(uniform(random) * vehicle.body.hull_vertex_count);
      const double w = pick == 2 && trial % 2 ? 0.0 : uniform(random);
      point += w * vehicle.body.hull_vertices[i];
      total += w;
    }
    if (total <= 0.0) continue;
    point /= total;
    bool covered = false;
    for (int j = 0; j < vehicle.body.sphere_count; ++j) {
      covered |= (point - vehicle.body.spheres[j].center).norm() <= vehicle.body.spheres[j].radius;
    }
    ASSERT_TRUE(covered) << point.transpose();
  }
}

// The shipped vehicle's envelope and shaping; the paper's vehicle is the same dynamics and
// body without them.
TEST(VehicleConfig, ShippedVehicleHasLimitsAndThePapersHasTheSameDynamicsWithout) {
  HelicopterParameters vehicle, paper;
  dmoc::config::VehicleDefaults defaults, paper_defaults;
  const std::string dir = std::string(DMOC_SOURCE_DIR) + "/config/vehicle/";
  ASSERT_TRUE(dmoc::config::load_vehicle(dir + "helicopter.yaml", vehicle, &defaults).ok);
  const auto loaded =
      dmoc::config::load_vehicle(dir + "helicopter_paper.yaml", paper, &paper_defaults);
  ASSERT_TRUE(loaded.ok) << loaded.error;
  EXPECT_EQ(defaults.limits.tilt_max, 0.6109);
  EXPECT_EQ(defaults.limits.speed_max, 55.0);
  EXPECT_EQ(defaults.limits.Omega_max, 5.0);
  EXPECT_EQ(defaults.w_du, 1.0);
  EXPECT_EQ(defaults.w_sideslip, 0.1);
  EXPECT_FALSE(paper_defaults.limits.any());
  EXPECT_EQ(paper_defaults.w_du, 0.0);
  EXPECT_EQ(paper_defaults.w_sideslip, 0.0);
  EXPECT_EQ(paper.m, vehicle.m);
  EXPECT_EQ(paper.inertia, vehicle.inertia);
  EXPECT_EQ(paper.d_t, vehicle.d_t);
  EXPECT_EQ(paper.d_r, vehicle.d_r);
  EXPECT_EQ(paper.g, vehicle.g);
  EXPECT_EQ(paper.bounds.u_c_max, vehicle.bounds.u_c_max);
  EXPECT_EQ(paper.bounds.u_psi_max, vehicle.bounds.u_psi_max);
  EXPECT_EQ(paper.bounds.alpha_p_max, vehicle.bounds.alpha_p_max);
  EXPECT_EQ(paper.bounds.alpha_r_max, vehicle.bounds.alpha_r_max);
  ASSERT_EQ(paper.body.sphere_count, vehicle.body.sphere_count);
  for (int j = 0; j < vehicle.body.sphere_count; ++j) {
    EXPECT_EQ(paper.body.spheres[j].center, vehicle.body.spheres[j].center);
    EXPECT_EQ(paper.body.spheres[j].radius, vehicle.body.spheres[j].radius);
  }
  ASSERT_EQ(paper.body.hull_vertex_count, vehicle.body.hull_vertex_count);
  for (int i = 0; i < vehicle.body.hull_vertex_count; ++i)
    EXPECT_EQ(paper.body.hull_vertices[i], vehicle.body.hull_vertices[i]);
}

TEST(VehicleConfig, BadLimitsAndShapingNameTheKey) {
  const std::string shipped = std::string(DMOC_SOURCE_DIR) + "/config/vehicle/helicopter.yaml";
  std::ifstream file(shipped);
  const std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  struct Malformed {
    std::string from, to, expected;
  } cases[] = {
      {"tilt_max: 0.6109", "tilt_max: 1.7", "vehicle.limits.tilt_max: must be in [0, pi/2)"},
      {"speed_max: 55.0", "speed_max: -1", "vehicle.limits: speed_max and Omega_max must be >= 0"},
      {"Omega_max: 5.0", "Omega_maxx: 5.0", "vehicle.limits.Omega_maxx: unknown key"},
      {"w_sideslip: 0.1", "w_sideslip: -0.1", "vehicle.shaping: weights must be >= 0"},
      {"w_du: 1.0", "w_dv: 1.0", "vehicle.shaping.w_dv: unknown key"},
  };
  for (const Malformed& c : cases) {
    HelicopterParameters vehicle;
    vehicle.m = 42.0;
    dmoc::config::VehicleDefaults defaults;
    defaults.w_du = 7.0;
    const auto result = parse_vehicle(replace(text, c.from, c.to), "v.yaml", vehicle, &defaults);
    EXPECT_FALSE(result.ok) << c.to;
    EXPECT_NE(result.error.find(c.expected), std::string::npos)
        << "error was: " << result.error << "\nexpected: " << c.expected;
    EXPECT_EQ(vehicle.m, 42.0);  // untouched on error
    EXPECT_EQ(defaults.w_du, 7.0);
  }
}

TEST(VehicleConfig, ParsesEveryField) {
  HelicopterParameters vehicle;
  const auto result = parse_vehicle(kGoodVehicle, "good.yaml", vehicle);
  ASSERT_TRUE(result.ok) << result.error;
  EXPECT_EQ(vehicle.m, 1.5);
  EXPECT_EQ(vehicle.inertia(2, 2), 0.06);
  EXPECT_EQ(vehicle.inertia(0, 1), 0.0);
  EXPECT_EQ(vehicle.g, 9.81);
  EXPECT_EQ(vehicle.bounds.u_c_max, 50.0);
  EXPECT_EQ(vehicle.bounds.u_psi_max, 3.0);
  EXPECT_EQ(vehicle.bounds.alpha_r_max, 0.5);  // default kept
  EXPECT_EQ(vehicle.body.spheres[0].radius, 0.4);
  EXPECT_EQ(vehicle.body.hull_vertices[2].z(), -0.2);
}

struct Malformed {
  std::string from, to, expected;
};

TEST(VehicleConfig, MalformedInputNamesTheKeyAndLeavesParametersAlone) {
  const Malformed cases[] = {
      {"mass: 1.5", "mass: heavy", "good.yaml:2: vehicle.mass: expected a number, got 'heavy'"},
      {"  d_t: 0.25\n", "", "vehicle.d_t: missing required key"},
      {"inertia: [0.05, 0.07, 0.06]", "inertia: [0.05, 0.07]", "vehicle.inertia"},
      {"u_psi_max: 3.0", "u_psi_maxx: 3.0", "vehicle.bounds.u_psi_maxx: unknown key"},
      {"radius: 0.4", "radius: -1", "vehicle.body.spheres[0].radius: must be >= 0"},
      {"mass: 1.5", "mass: -2", "vehicle: parameters are not physical"},
      {"u_c: [0.0, 50.0]", "u_c: [0.0, 50.0", "good.yaml:"},  // YAML syntax error
      {"vehicle:", "vehicl:", "vehicle: missing required key"},
  };
  for (const Malformed& c : cases) {
    HelicopterParameters vehicle;
    vehicle.m = 42.0;
    const auto result = parse_vehicle(replace(kGoodVehicle, c.from, c.to), "good.yaml", vehicle);
    EXPECT_FALSE(result.ok) << c.to;
    EXPECT_NE(result.error.find(c.expected), std::string::npos)
        << "error was: " << result.error << "\nexpected: " << c.expected;
    EXPECT_EQ(vehicle.m, 42.0);  // untouched on error
  }
}

TEST(VehicleConfig, MissingFileIsAnError) {
  HelicopterParameters vehicle;
  const auto result = dmoc::config::load_vehicle("/nonexistent/vehicle.yaml", vehicle);
  EXPECT_FALSE(result.ok);
  EXPECT_NE(result.error.find("cannot open"), std::string::npos);
}

}  // namespace

// The simulator's reader (tools/config/sim_config): the shipped file, and a typo named by
// key and line.
TEST(SimulatorConfig, ShippedFileLoadsEveryBlock) {
  dmoc::HelicopterParameters vehicle;
  dmoc::sim::SimulatorOptions options;
  dmoc::ContinuousState initial;
  const auto loaded = dmoc::config::load_simulator(
      std::string(DMOC_SOURCE_DIR) + "/config/sim/default.yaml", vehicle, options, initial);
  ASSERT_TRUE(loaded.ok) << loaded.error;
  EXPECT_DOUBLE_EQ(vehicle.m, 1.0);  // config/vehicle/helicopter.yaml, relative to the file
  EXPECT_DOUBLE_EQ(options.dt, 0.001);
  EXPECT_DOUBLE_EQ(options.publish_period, 0.01);
  EXPECT_EQ(options.control, dmoc::sim::VehicleControl::tracking);
  EXPECT_DOUBLE_EQ(options.hold_after, 0.2);
  EXPECT_DOUBLE_EQ(options.gains.attitude, 100.0);
  EXPECT_DOUBLE_EQ(initial.p.z(), 3.0);
  EXPECT_DOUBLE_EQ(options.wind.steady.x(), 0.5);
  EXPECT_DOUBLE_EQ(options.wind.drag, 0.2);
  EXPECT_DOUBLE_EQ(options.mass_scale, 1.03);
  EXPECT_DOUBLE_EQ(options.inertia_scale, 1.05);
}

TEST(SimulatorConfig, UnknownKeyAndBadControlAreNamed) {
  const std::string directory = ::testing::TempDir();
  auto load = [&](const std::string& simulator_block) {
    const std::string path = directory + "/sim_config_test.yaml";
    std::ofstream(path) << "simulator:\n  vehicle: " << DMOC_SOURCE_DIR
                        << "/config/vehicle/helicopter.yaml\n"
                        << simulator_block;
    dmoc::HelicopterParameters vehicle;
    dmoc::sim::SimulatorOptions options;
    dmoc::ContinuousState initial;
    return dmoc::config::load_simulator(path, vehicle, options, initial);
  };
  EXPECT_TRUE(load("  dt: 0.002\n").ok);
  const auto typo = load("  dt: 0.001\n  hold_afterr: 0.2\n");
  EXPECT_FALSE(typo.ok);
  EXPECT_NE(typo.error.find(":4: simulator.hold_afterr: unknown key"), std::string::npos)
      << typo.error;
  const auto control = load("  control: manual\n");
  EXPECT_FALSE(control.ok);
  EXPECT_NE(control.error.find("simulator.control: must be tracking or open_loop"),
            std::string::npos)
      << control.error;
  const auto rate = load("  dt: 0.01\n  publish_hz: 1000\n");
  EXPECT_FALSE(rate.ok);
  EXPECT_NE(rate.error.find("publish_hz <= 1/dt"), std::string::npos) << rate.error;
}
