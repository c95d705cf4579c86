// Shared by the suites that read configuration files or edit their text.
#pragma once

#include <gtest/gtest.h>

#include <string>

namespace dmoc::testing {

// The scenario files in config/scenarios/.
inline const std::string kScenarios = std::string(DMOC_SOURCE_DIR) + "/config/scenarios/";

// text with its first occurrence of from replaced by to (a test failure if there is none).
inline std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

}  // namespace dmoc::testing
