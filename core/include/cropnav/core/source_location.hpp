// Where a value in a YAML file came from, and the one error format every cropnav file error
// uses: `FILE:LINE:COLUMN: key.path: what` (scenarios, includes, --set overrides, sweep files).
// Header-only and free of yaml-cpp: mark_location() takes any YAML::Mark-like type.
#pragma once

#include <string>

#include "cropnav/core/config.hpp"

namespace cropnav {

struct SourceLocation {
  std::string file;  // or a pseudo-file such as "--set KEY=VALUE"
  int line = 0;      // 1-based; 0 when unknown (then only the file is printed)
  int column = 0;    // 1-based

  std::string str() const {
    if (line <= 0) return file;
    return file + ":" + std::to_string(line) + ":" + std::to_string(column);
  }
};

/// A YAML::Mark (0-based line and column, or null) as a 1-based location in `file`.
template <class Mark>
SourceLocation mark_location(const std::string& file, const Mark& mark) {
  if (mark.is_null()) return SourceLocation{file, 0, 0};
  return SourceLocation{file, mark.line + 1, mark.column + 1};
}

/// "LOCATION: key.path: what" (the key path left out when empty).
inline std::string located_message(const SourceLocation& location, const std::string& key_path,
                                   const std::string& what) {
  std::string message = location.str() + ": ";
  if (!key_path.empty()) message += key_path + ": ";
  return message + what;
}

/// Throws ConfigError(located_message(...)).
[[noreturn]] inline void throw_config_error(const SourceLocation& location,
                                            const std::string& key_path, const std::string& what) {
  throw ConfigError(located_message(location, key_path, what));
}

}  // namespace cropnav
