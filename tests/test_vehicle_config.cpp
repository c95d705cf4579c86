#include <gtest/gtest.h>

#include <random>
#include <string>

#include "vehicle_config.hpp"

namespace {

using dmoc::HelicopterParameters;
using dmoc::config::parse_vehicle;

const std::string kGood = R"(vehicle:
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

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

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

TEST(VehicleConfig, ParsesEveryField) {
  HelicopterParameters vehicle;
  const auto result = parse_vehicle(kGood, "good.yaml", vehicle);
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
    const auto result = parse_vehicle(replace(kGood, c.from, c.to), "good.yaml", vehicle);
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
