// dmoc-send-goal: publish one goal (x, y, z, yaw) on LCM.
#include <lcm/lcm-cpp.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "dmoc/goal_t.hpp"

int main(int argc, char** argv) {
  std::string url, channel = "DMOC_GOAL";
  double values[4] = {0, 0, 0, 0};
  int count = 0;
  long id = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--lcm-url" && i + 1 < argc)
      url = argv[++i];
    else if (arg == "--channel" && i + 1 < argc)
      channel = argv[++i];
    else if (arg == "--id" && i + 1 < argc)
      id = std::atol(argv[++i]);
    else if (count < 4) {
      char* end = nullptr;
      values[count++] = std::strtod(argv[i], &end);
      if (*end != '\0') count = 99;
    } else
      count = 99;
  }
  if (count < 3 || count > 4) {
    std::fprintf(stderr,
                 "usage: dmoc-send-goal [--lcm-url URL] [--channel C] [--id n] x y z [yaw]\n");
    return 2;
  }
  lcm::LCM bus(url);
  if (!bus.good()) {
    std::fprintf(stderr, "dmoc-send-goal: cannot open LCM at '%s'\n", url.c_str());
    return 1;
  }
  dmoc::goal_t goal{};
  goal.utime = std::chrono::duration_cast<std::chrono::microseconds>(
                   std::chrono::system_clock::now().time_since_epoch())
                   .count();
  goal.goal_id = id;
  for (int i = 0; i < 3; ++i)
    goal.p[i] = values[i];
  goal.yaw = values[3];
  bus.publish(channel, &goal);
  std::printf("sent goal %ld: (%g, %g, %g), yaw %g\n", id, values[0], values[1], values[2],
              values[3]);
  return 0;
}
