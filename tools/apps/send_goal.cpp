// dmoc-send-goal: publish one goal (x, y, z, yaw) on LCM.
#include <lcm/lcm-cpp.hpp>

#include <cstdio>
#include <string>
#include <vector>

#include "dmoc/goal_t.hpp"
#include "dmoc/process/process.hpp"

int main(int argc, char** argv) {
  using namespace dmoc;
  std::string url;
  process::Channels channels;
  std::vector<double> values;
  long id = 1;
  process::CommandLine command_line("dmoc-send-goal", "Publishes one goal (x, y, z, yaw) on LCM.");
  command_line.bus(url);
  command_line.channels(channels, process::uses_goal);
  command_line.option("--id", id, "goal id");
  command_line.positionals("goal", values, "x y z [yaw] (m, m, m, rad)", 3, 4);
  if (const int code = command_line.parse(argc, argv); code >= 0) return code;
  values.resize(4, 0.0);
  lcm::LCM bus(url);
  if (!bus.good()) {
    std::fprintf(stderr, "dmoc-send-goal: cannot open LCM at '%s'\n", url.c_str());
    return 1;
  }
  goal_t goal{};
  goal.utime = process::wall_utime();
  goal.goal_id = id;
  for (int i = 0; i < 3; ++i)
    goal.p[i] = values[i];
  goal.yaw = values[3];
  bus.publish(channels.goal, &goal);
  std::printf("sent goal %ld: (%g, %g, %g), yaw %g\n", id, values[0], values[1], values[2],
              values[3]);
  return 0;
}
