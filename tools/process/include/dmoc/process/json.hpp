// JSON output of the tools and benchmarks (nlohmann-json: escaped strings, non-finite
// numbers as null).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace dmoc::process {

/// Writes `value` indented by 2 with a final newline; false if the file cannot be written.
bool write_json_file(const std::string& path, const nlohmann::json& value);

}  // namespace dmoc::process
