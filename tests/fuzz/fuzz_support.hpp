// Shared by the fuzz targets: a private temporary folder per process, file writing, and the
// split of one fuzz input into parts at a marker line (so one input can stand for a scenario,
// its include and its --set lines).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace cropnav::fuzz {

/// A fresh folder under $TMPDIR, removed at exit.
inline const std::filesystem::path& temp_dir() {
  static const std::filesystem::path dir = [] {
    std::string pattern = (std::filesystem::temp_directory_path() / "cropnav-fuzz-XXXXXX").string();
    if (!mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed");
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(temp_dir(), ec);
    });
    return std::filesystem::path(pattern);
  }();
  return dir;
}

inline void write_file(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out.flush()) throw std::runtime_error("cannot write " + path.string());
}

/// The input cut at every line that is exactly `marker` (the marker lines dropped); always at
/// least `min_parts` parts (missing ones empty).
inline std::vector<std::string> split_parts(const std::uint8_t* data, std::size_t size,
                                            const std::string& marker, std::size_t min_parts) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string cut = "\n" + marker + "\n";
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const std::size_t at = text.find(cut, start);
    if (at == std::string::npos) {
      parts.push_back(text.substr(start));
      break;
    }
    parts.push_back(text.substr(start, at - start + 1));
    start = at + cut.size();
  }
  while (parts.size() < min_parts) parts.emplace_back();
  return parts;
}

}  // namespace cropnav::fuzz
