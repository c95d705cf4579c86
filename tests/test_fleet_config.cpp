// Fleet files (config/fleets/*.yaml): the circle's placement, the listed vehicles, seeds,
// and errors that name the key.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "dmoc/config/fleet_config.hpp"
#include "dmoc/config/scenario_config.hpp"

namespace {

using namespace dmoc;
using config::Fleet;

config::LoadResult parse(const std::string& text, Fleet& fleet, int vehicles = 0,
                         std::uint64_t seed = 0) {
  return config::parse_fleet(text, "fleet.yaml", "/fleets", {vehicles, seed}, fleet);
}

const char* kCircle =
    "fleet:\n  scenario: ../scenarios/field.yaml\n  sim: /sims/default.yaml\n"
    "  circle: {radius: 30.0, altitude: 5.0, vehicles: 4, jitter: 0.5}\n";

TEST(FleetConfig, TheCircleFacesItsCentreAndEachVehicleFliesToItsAntipode) {
  Fleet fleet;
  const config::LoadResult loaded = parse(kCircle, fleet, 6);
  ASSERT_TRUE(loaded.ok) << loaded.error;
  EXPECT_EQ(fleet.scenario, "/fleets/../scenarios/field.yaml");
  EXPECT_EQ(fleet.sim, "/sims/default.yaml");
  ASSERT_EQ(fleet.vehicles.size(), 6u);  // the selection's count, not the file's
  for (int i = 0; i < 6; ++i) {
    const config::FleetVehicle& v = fleet.vehicles[i];
    EXPECT_EQ(v.id, i + 1);
    EXPECT_NEAR(v.start.head<2>().norm(), 30.0, 1e-9);
    EXPECT_EQ(v.start.z(), 5.0);
    ASSERT_EQ(v.goals.size(), 1u);
    EXPECT_LT((v.goals[0].p + v.start - 2.0 * Vector3(0, 0, 5)).norm(), 1e-9);  // antipode
    // Facing the centre: the heading points from the start to it.
    EXPECT_NEAR(std::cos(v.yaw) * v.start.x() + std::sin(v.yaw) * v.start.y(), -30.0, 1e-9);
  }
  EXPECT_NEAR(fleet.vehicles[1].start.x(), 30.0 * std::cos(M_PI / 3.0), 1e-9);
}

TEST(FleetConfig, ASeedMovesStartsAndGoalsWithinTheJitterAndRepeats) {
  Fleet plain, a, b, c;
  ASSERT_TRUE(parse(kCircle, plain).ok);
  ASSERT_TRUE(parse(kCircle, a, 0, 7).ok);
  ASSERT_TRUE(parse(kCircle, b, 0, 7).ok);
  ASSERT_TRUE(parse(kCircle, c, 0, 8).ok);
  ASSERT_EQ(a.vehicles.size(), 4u);  // the file's count
  double moved = 0.0;
  for (int i = 0; i < 4; ++i) {
    const Vector3 d = a.vehicles[i].start - plain.vehicles[i].start;
    EXPECT_LE(d.cwiseAbs().maxCoeff(), 0.5);
    EXPECT_EQ(d.z(), 0.0);
    EXPECT_LE((a.vehicles[i].goals[0].p - plain.vehicles[i].goals[0].p).cwiseAbs().maxCoeff(), 0.5);
    EXPECT_EQ(a.vehicles[i].start, b.vehicles[i].start);
    moved += (a.vehicles[i].start - c.vehicles[i].start).norm();
  }
  EXPECT_GT(moved, 0.1);  // another seed, other offsets
}

TEST(FleetConfig, ListedVehiclesAreTakenInOrderWithTheirGoals) {
  Fleet fleet;
  const std::string text =
      "fleet:\n  scenario: s.yaml\n  sim: m.yaml\n  timeout: 30\n  vehicles:\n"
      "    - {start: [0, 0, 3], goals: [{p: [10, 0, 3]}, {p: [10, 5, 3], yaw: 1.5, at: 4}]}\n"
      "    - {start: [10, 0, 3], yaw: 3.14, goals: [{p: [0, 0, 3]}]}\n"
      "    - {start: [5, 5, 3], goals: [{p: [5, -5, 3]}]}\n";
  ASSERT_TRUE(parse(text, fleet, 2).ok);
  ASSERT_EQ(fleet.vehicles.size(), 2u);
  EXPECT_EQ(fleet.timeout, 30.0);
  EXPECT_EQ(fleet.vehicles[0].goals.size(), 2u);
  EXPECT_EQ(fleet.vehicles[0].goals[1].at, 4.0);
  EXPECT_EQ(fleet.vehicles[0].goals[1].yaw, 1.5);
  EXPECT_EQ(fleet.vehicles[1].yaw, 3.14);
  const config::LoadResult too_many = parse(text, fleet, 4);
  EXPECT_FALSE(too_many.ok);
  EXPECT_NE(too_many.error.find("fleet.vehicles: lists 3 vehicles"), std::string::npos)
      << too_many.error;
}

TEST(FleetConfig, BadFilesAreRefusedNamingTheKey) {
  const std::string head = "fleet:\n  scenario: s.yaml\n  sim: m.yaml\n";
  const struct {
    std::string text;
    const char* key;
  } cases[] = {
      {head, "fleet: expected exactly one of circle and vehicles"},
      {head + "  circle: {radius: 30, altitude: 5, vehicles: 17}\n", "fleet.circle.vehicles"},
      {head + "  circle: {radius: -1, altitude: 5, vehicles: 2}\n", "fleet.circle.radius"},
      {head + "  circle: {radius: 30, altitude: .nan, vehicles: 2}\n", "fleet.circle.altitude"},
      {head + "  circle: {radius: 30, altitude: 5, vehicles: 2, wobble: 1}\n",
       "fleet.circle.wobble: unknown key"},
      {head + "  vehicles:\n    - {start: [0, 0, 1e9], goals: [{p: [0, 0, 1]}]}\n",
       "fleet.vehicles[0].start"},
      {head + "  vehicles:\n    - {start: [0, 0, 1], goals: [{p: [0, 0, 1], at: 5}, {p: [1, 0, 1], "
              "at: 2}]}\n",
       "fleet.vehicles[0].goals[1].at"},
      {"fleet:\n  sim: m.yaml\n  circle: {radius: 30, altitude: 5, vehicles: 2}\n",
       "fleet.scenario: missing required key"},
  };
  for (const auto& c : cases) {
    Fleet fleet;
    const config::LoadResult result = parse(c.text, fleet);
    EXPECT_FALSE(result.ok) << c.text;
    EXPECT_NE(result.error.find(c.key), std::string::npos) << result.error;
    EXPECT_EQ(result.error.rfind("fleet.yaml:", 0), 0u) << result.error;
  }
  Fleet fleet;
  EXPECT_FALSE(config::load_fleet("/no/such/fleet.yaml", {}, fleet).ok);
}

TEST(FleetConfig, TheFleetsInConfigLoadWithTheirScenarios) {
  int count = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(DMOC_SOURCE_DIR) + "/config/fleets")) {
    SCOPED_TRACE(entry.path().string());
    Fleet fleet;
    config::LoadResult loaded = config::load_fleet(entry.path().string(), {}, fleet);
    ASSERT_TRUE(loaded.ok) << loaded.error;
    EXPECT_GE(fleet.vehicles.size(), 2u);
    config::Scenario scenario;
    loaded =
        config::load_scenario(fleet.scenario, scenario, config::LoadOptions{DMOC_TEST_MAP_CACHE});
    EXPECT_TRUE(loaded.ok) << loaded.error;
    ++count;
    if (entry.path().stem() != "retarget") continue;
    for (const auto& vehicle : fleet.vehicles) {  // goals changed 4 s in
      ASSERT_EQ(vehicle.goals.size(), 2u);
      EXPECT_EQ(vehicle.goals[1].at, 4.0);
    }
  }
  EXPECT_GE(count, 4);
}

}  // namespace
