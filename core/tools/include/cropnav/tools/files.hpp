// Whole-file text I/O for the tools' outputs (tables, reports, sweep bookkeeping): a write is
// only reported done when the bytes are on disk as written, so a full disk or a vanished
// folder is an error naming the file, not a silently short table.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace cropnav::tools {

/// Writes `text` to `path` (replacing it), closes the file and checks that the stream had no
/// error and the file now has exactly text.size() bytes. Throws std::runtime_error
/// "cannot write 'PATH': why" otherwise.
void write_text_file(const std::filesystem::path& path, std::string_view text);

/// The whole file (binary-safe), or nullopt when it does not exist or cannot be read.
std::optional<std::string> read_text_file(const std::filesystem::path& path);

}  // namespace cropnav::tools
