// Where a value in a YAML file came from, and the one error format every cropnav file error
// uses: `FILE:LINE:COLUMN: key.path: what` (scenarios, includes, --set overrides, sweep files).
// Header-only and free of yaml-cpp: mark_location() takes any YAML::Mark-like type.
#pragma once

#include <cstddef>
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

/// At most `max_chars` of `text` for quoting input back in a message: control and non-ASCII
/// bytes escaped as \xNN, longer text cut with "..." and its full length, so a huge or binary
/// value (or the first line of a file that is not YAML) never floods the terminal.
inline std::string excerpt(const std::string& text, std::size_t max_chars = 60) {
  static const char* kHex = "0123456789abcdef";
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (out.size() >= max_chars) {
      return out + "... (" + std::to_string(text.size()) + " bytes)";
    }
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 0xf];
    }
  }
  return out;
}

/// "LOCATION: key.path: what" (the key path left out when empty). Keys and messages are bounded
/// (see excerpt) since both may carry user input.
inline std::string located_message(const SourceLocation& location, const std::string& key_path,
                                   const std::string& what) {
  std::string message = excerpt(location.str(), 300) + ": ";
  if (!key_path.empty()) message += excerpt(key_path, 120) + ": ";
  return message + excerpt(what, 1000);
}

/// Throws ConfigError(located_message(...)).
[[noreturn]] inline void throw_config_error(const SourceLocation& location,
                                            const std::string& key_path, const std::string& what) {
  throw ConfigError(located_message(location, key_path, what));
}

}  // namespace cropnav
