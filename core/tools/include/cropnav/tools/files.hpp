// Whole-file I/O for every output cropnav writes (run results, pictures, tables, reports, sweep
// bookkeeping): a write is only reported done when the bytes are on disk as written. Each file
// is written aside (a hidden temporary name in the same folder), checked through close (and
// fsync where a resume trusts it), then renamed into place, so a full disk or a vanished folder
// is an OutputError naming the file and the OS error, never a short or empty file that looks
// like a result.
#pragma once

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace cv {
class Mat;
}

namespace cropnav::tools {

/// An output that could not be written: "cannot write 'PATH': why". The commands turn it into
/// exit code 3 (kExitOutputLost), apart from a job that failed in other ways.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// kDurable: also fsync the file and its folder before reporting success (results that a
/// resumed sweep trusts: exit_code, metrics.json).
enum class Durability { kNormal, kDurable };

/// Writes `bytes` to `path`: into a temporary file beside it, checked through close (every
/// write and close result, ENOSPC included), then renamed over `path`. When that fails the
/// temporary file and any old `path` are removed (a stale file must not pass for the new one)
/// and OutputError "cannot write 'PATH': why" is thrown. A `path` that exists and is not a
/// regular file (a FIFO, /dev/stdout, /dev/full) is written in place, still checked.
void write_text_file(const std::filesystem::path& path, std::string_view bytes,
                     Durability durability = Durability::kNormal);

/// Encodes `image` in the format of `path`'s extension (.png, .jpg, .bmp, ...) in memory and
/// writes it with write_text_file. OutputError when it can not be encoded or written.
void write_image_file(const std::filesystem::path& path, const cv::Mat& image);

/// A hidden name for writing `path` aside, in the same folder (so the rename stays on one
/// file system), unique per process and call, keeping the extension (gnuplot and OpenCV's
/// video writer choose the format from it): DIR/.NAME.tmp-PID-N.EXT.
std::filesystem::path temporary_name_for(const std::filesystem::path& path);

/// Renames `written` (a finished temporary file) over `path`, fsyncing it first with
/// kDurable. On failure removes `written` and throws OutputError naming `path`.
void commit_file(const std::filesystem::path& written, const std::filesystem::path& path,
                 Durability durability = Durability::kNormal);

/// The whole file (binary-safe), or nullopt when it does not exist or cannot be read.
std::optional<std::string> read_text_file(const std::filesystem::path& path);

}  // namespace cropnav::tools
