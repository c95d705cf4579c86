// dmoc-fleet-plan: a fleet file expanded for tools/scripts/fleet, one directory per
// vehicle: DIR/vehicle_N/start ("x y z yaw") and DIR/vehicle_N/goals (one "x y z yaw at"
// per line, in order; at: s after the first goal, 0: on arrival at the one before), DIR/ids, and
// the scenario and simulator paths in DIR/scenario, DIR/sim. What each vehicle's processes are
// given: its own entry, nothing of the others.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "dmoc/config/fleet_config.hpp"
#include "dmoc/process/process.hpp"

int main(int argc, char** argv) {
  std::string fleet_path, output;
  int vehicles = 0;
  std::uint64_t seed = 0;
  dmoc::process::CommandLine command_line("dmoc-fleet-plan",
                                          "A fleet file expanded, one directory per vehicle.");
  command_line.positional("fleet", fleet_path, "fleet YAML");
  command_line.option("--vehicles", vehicles, "how many (0: the file's)", 0, 16);
  command_line.option("--seed", seed, "start and goal offsets (0: none)");
  command_line.option("--output", output, "the directory to write");
  if (const int code = command_line.parse(argc, argv); code >= 0) return code;
  dmoc::config::Fleet fleet;
  const dmoc::config::LoadResult loaded =
      dmoc::config::load_fleet(fleet_path, {vehicles, seed}, fleet);
  if (!loaded.ok) return std::fprintf(stderr, "dmoc-fleet-plan: %s\n", loaded.error.c_str()), 2;
  namespace fs = std::filesystem;
  std::error_code error;
  std::ofstream(output + "/scenario") << fs::absolute(fleet.scenario).string() << "\n";
  std::ofstream(output + "/sim") << fs::absolute(fleet.sim).string() << "\n";
  std::ofstream ids(output + "/ids");
  for (const auto& v : fleet.vehicles) {
    const std::string dir = output + "/vehicle_" + std::to_string(v.id);
    fs::create_directories(dir, error);
    std::ofstream start(dir + "/start");
    start << v.start.x() << " " << v.start.y() << " " << v.start.z() << " " << v.yaw << "\n";
    std::ofstream goals(dir + "/goals");
    for (const auto& g : v.goals)
      goals << g.p.x() << " " << g.p.y() << " " << g.p.z() << " " << g.yaw << " " << g.at << "\n";
    if (!start || !goals)
      return std::fprintf(stderr, "dmoc-fleet-plan: cannot write %s\n", dir.c_str()), 1;
    ids << v.id << "\n";
  }
  std::printf("%zu vehicles\n", fleet.vehicles.size());
  return ids ? 0 : 1;
}
