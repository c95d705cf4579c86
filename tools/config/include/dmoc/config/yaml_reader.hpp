// Small helpers for reading YAML configuration with located, key-naming errors.
#pragma once

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include <Eigen/Core>

namespace dmoc::config::yaml {

// Carries a located message out of the nested readers; caught in located_errors.
struct ConfigError {
  std::string message;
};

[[noreturn]] inline void fail(const YAML::Node& node, const std::string& key,
                              const std::string& why) {
  std::ostringstream out;
  out << (node.Mark().is_null() ? 0 : node.Mark().line + 1) << ": " << key << ": " << why;
  throw ConfigError{out.str()};
}

inline void check_keys(const YAML::Node& map, const std::string& key,
                       const std::set<std::string>& allowed) {
  if (!map.IsMap()) fail(map, key, "expected a mapping");
  for (const auto& entry : map) {
    const std::string name = entry.first.as<std::string>();
    if (!allowed.count(name)) fail(entry.first, key + "." + name, "unknown key");
  }
}

inline YAML::Node required(const YAML::Node& map, const std::string& parent,
                           const std::string& name) {
  const YAML::Node node = map[name];
  if (!node) fail(map, parent + "." + name, "missing required key");
  return node;
}

inline double number(const YAML::Node& node, const std::string& key) {
  if (!node.IsScalar()) fail(node, key, "expected a number");
  try {
    return node.as<double>();
  } catch (const YAML::Exception&) {
    fail(node, key, "expected a number, got '" + node.Scalar() + "'");
  }
}

inline double number_or(const YAML::Node& map, const std::string& parent, const std::string& name,
                        double fallback) {
  const YAML::Node node = map[name];
  return node ? number(node, parent + "." + name) : fallback;
}

template <int Size>
Eigen::Matrix<double, Size, 1> vector(const YAML::Node& node, const std::string& key) {
  if (!node.IsSequence() || node.size() != static_cast<std::size_t>(Size)) {
    fail(node, key, "expected a list of " + std::to_string(Size) + " numbers");
  }
  Eigen::Matrix<double, Size, 1> v;
  for (int i = 0; i < Size; ++i) {
    v[i] = number(node[static_cast<std::size_t>(i)], key + "[" + std::to_string(i) + "]");
  }
  return v;
}

/// Runs `read`, which throws ConfigError or YAML::Exception on bad input; returns "" or the
/// located message "SOURCE:LINE: KEY: reason".
template <class Read>
std::string located_errors(const std::string& source, Read&& read) {
  try {
    read();
  } catch (const ConfigError& error) {
    return source + ":" + error.message;
  } catch (const YAML::Exception& error) {
    return source + ":" + std::to_string(error.mark.line + 1) + ": " + error.msg;
  }
  return {};
}

/// The whole file as text; false when it cannot be opened.
inline bool read_text_file(const std::string& path, std::string& text) {
  std::ifstream file(path);
  if (!file) return false;
  std::ostringstream buffer;
  buffer << file.rdbuf();
  text = buffer.str();
  return true;
}

}  // namespace dmoc::config::yaml
