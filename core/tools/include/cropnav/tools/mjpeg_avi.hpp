// An MJPEG video in an AVI 1.0 file (RIFF 'AVI ', one 'vids'/'MJPG' stream, an idx1 index),
// written by the project itself so that cropnav does not link OpenCV's videoio and the ~240
// libraries it pulls in (ffmpeg, gstreamer), whose symbol lookups cost every process start
// more time than most commands take. Frames are JPEG-encoded with cv::imencode.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace cv {
class Mat;
}

namespace cropnav::tools {

/// Writes `path` aside (temporary_name_for, same folder), one frame at a time straight to
/// disk, every write checked; close() writes the index, patches the header (frame count,
/// largest frame, data rate), checks close(2) and renames the file into place. Any failure
/// throws OutputError "cannot write 'PATH': why" and leaves neither the temporary file nor an
/// old `path` behind; the writer is then closed. Destroyed without close(): the temporary file
/// is removed and `path` is left as it was.
class MjpegAviWriter {
 public:
  /// width_px, height_px > 0; fps > 0 and finite; jpeg_quality in [1, 100]. The file is
  /// created here (OutputError when it cannot be); std::invalid_argument for bad parameters.
  MjpegAviWriter(std::filesystem::path path, int width_px, int height_px, double fps,
                 int jpeg_quality = 90);
  ~MjpegAviWriter();
  MjpegAviWriter(const MjpegAviWriter&) = delete;
  MjpegAviWriter& operator=(const MjpegAviWriter&) = delete;

  /// Appends one frame: 8-bit BGR (or gray), exactly width_px x height_px (std::invalid_argument
  /// otherwise). OutputError when it cannot be encoded or written, or when the file would pass
  /// the 4 GiB that 32-bit RIFF sizes can describe.
  void add_frame(const cv::Mat& image);
  /// Finishes the file and renames it into place (see the class comment). A second call, or one
  /// after a failure, does nothing.
  void close();

  bool is_open() const { return fd_ >= 0; }
  int width_px() const { return width_px_; }
  int height_px() const { return height_px_; }
  int frames() const { return static_cast<int>(index_.size()); }
  const std::filesystem::path& path() const { return path_; }
  /// The file being written (under its temporary name until close()).
  const std::filesystem::path& temporary_path() const { return temporary_; }

 private:
  struct IndexEntry {
    std::uint32_t offset;  // of the chunk's id, from the 'movi' list type
    std::uint32_t size_bytes;
  };
  [[noreturn]] void fail(const std::string& why);
  void write_bytes(const std::string& bytes);
  std::string header() const;

  std::filesystem::path path_, temporary_;
  int width_px_, height_px_;
  std::uint32_t rate_, scale_;  // frames per second = rate_ / scale_
  std::uint32_t microseconds_per_frame_;
  int jpeg_quality_;
  int fd_ = -1;
  std::uint64_t file_bytes_ = 0;  // written so far
  std::uint32_t movi_end_ = 0;    // the end of the last frame chunk
  std::uint32_t largest_frame_bytes_ = 0;
  std::vector<IndexEntry> index_;
};

}  // namespace cropnav::tools
