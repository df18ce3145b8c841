#include "cropnav/tools/files.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace cropnav::tools {

void write_text_file(const std::filesystem::path& path, std::string_view text) {
  auto fail = [&](const std::string& why) {
    throw std::runtime_error("cannot write '" + path.string() + "': " + why);
  };
  errno = 0;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) fail(errno != 0 ? std::strerror(errno) : "cannot open");
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.close();  // flushes: a full disk shows up here, not at the write
  if (out.fail()) fail(errno != 0 ? std::strerror(errno) : "write failed");
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) fail(ec.message());
  if (size != text.size()) {
    fail("wrote " + std::to_string(text.size()) + " bytes, the file has " + std::to_string(size));
  }
}

std::optional<std::string> read_text_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return std::nullopt;
  return buffer.str();
}

}  // namespace cropnav::tools
