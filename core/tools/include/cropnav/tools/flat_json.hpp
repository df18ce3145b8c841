// Reads the flat JSON objects cropnav writes itself (metrics.json, sweep.json): string, number,
// bool and null values, no nesting. Enough for sweeps and reports without a JSON dependency.
#pragma once

#include <map>
#include <string>

namespace cropnav::tools {

/// key -> value text (strings unquoted and unescaped, numbers and bools as written).
/// Returns false with `error` set when the text is not a flat JSON object.
bool parse_flat_json(const std::string& text, std::map<std::string, std::string>& values,
                     std::string& error);

/// Reads and parses a file; false with `error` naming the file on failure.
bool read_flat_json_file(const std::string& path, std::map<std::string, std::string>& values,
                         std::string& error);

}  // namespace cropnav::tools
