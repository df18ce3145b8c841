// Reads a whole file for tests; a missing or unreadable file reads as "" (tests then assert on
// the content, which names what was expected).
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace cropnav::test {

inline std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace cropnav::test
