#include "cropnav/tools/mjpeg_avi.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <system_error>

#include "cropnav/tools/files.hpp"

namespace fs = std::filesystem;

namespace cropnav::tools {
namespace {

// The fixed layout before the first frame: RIFF header, LIST hdrl (avih, LIST strl with strh
// and strf), then the LIST movi header. Positions are from the start of the file.
constexpr std::uint32_t kAvihBytes = 56, kStrhBytes = 56, kStrfBytes = 40;
constexpr std::uint32_t kStrlListBytes = 4 + (8 + kStrhBytes) + (8 + kStrfBytes);
constexpr std::uint32_t kHdrlListBytes = 4 + (8 + kAvihBytes) + (8 + kStrlListBytes);
constexpr std::uint32_t kMoviTypeAt = 12 + 8 + kHdrlListBytes + 8;  // the 'movi' FOURCC
constexpr std::uint32_t kHeaderBytes = kMoviTypeAt + 4;
static_assert(kHeaderBytes == 224);
constexpr std::uint32_t kIndexEntryBytes = 16;
constexpr std::uint32_t kAvifHasIndex = 0x10, kAviifKeyFrame = 0x10;

void put_u32(std::string& out, std::uint32_t value) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((value >> (8 * i)) & 0xFFu));
}
void put_u16(std::string& out, std::uint16_t value) {
  out.push_back(static_cast<char>(value & 0xFFu));
  out.push_back(static_cast<char>(value >> 8));
}
void put_fourcc(std::string& out, const char (&code)[5]) { out.append(code, 4); }

/// Writes all of `bytes` at `offset` (short writes and EINTR retried); errno, or 0.
int write_all_at(int fd, const std::string& bytes, off_t offset) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n =
        ::pwrite(fd, bytes.data() + done, bytes.size() - done, offset + static_cast<off_t>(done));
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    if (n == 0) return EIO;
    done += static_cast<size_t>(n);
  }
  return 0;
}

}  // namespace

MjpegAviWriter::MjpegAviWriter(fs::path path, int width_px, int height_px, double fps,
                               int jpeg_quality)
    : path_(std::move(path)),
      width_px_(width_px),
      height_px_(height_px),
      jpeg_quality_(jpeg_quality) {
  if (width_px <= 0 || height_px <= 0 || width_px > 65535 || height_px > 65535)
    throw std::invalid_argument("MJPEG AVI '" + path_.string() + "': frame size " +
                                std::to_string(width_px) + "x" + std::to_string(height_px) +
                                " is not in 1..65535");
  if (!std::isfinite(fps) || fps <= 0.0 || fps > 1e6)
    throw std::invalid_argument("MJPEG AVI '" + path_.string() + "': frame rate " +
                                std::to_string(fps) + " is not in (0, 1e6] frames per second");
  if (jpeg_quality < 1 || jpeg_quality > 100)
    throw std::invalid_argument("MJPEG AVI '" + path_.string() + "': JPEG quality " +
                                std::to_string(jpeg_quality) + " is not in 1..100");
  // Whole rates exactly (rate/1); others to a thousandth of a frame per second.
  if (fps == std::floor(fps)) {
    rate_ = static_cast<std::uint32_t>(fps);
    scale_ = 1;
  } else {
    rate_ = static_cast<std::uint32_t>(std::lround(fps * 1000.0));
    scale_ = 1000;
  }
  microseconds_per_frame_ = static_cast<std::uint32_t>(std::lround(1e6 / fps));
  movi_end_ = kHeaderBytes;
  temporary_ = temporary_name_for(path_);
  fd_ = ::open(temporary_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd_ < 0) {
    const int error_number = errno;
    std::error_code ignored;
    fs::remove(path_, ignored);
    throw OutputError("cannot write '" + path_.string() + "': " + std::strerror(error_number));
  }
  // The header as it will be, with zero counts until close() patches them.
  write_bytes(header());
}

MjpegAviWriter::~MjpegAviWriter() {
  if (fd_ < 0) return;
  ::close(fd_);
  std::error_code ignored;
  fs::remove(temporary_, ignored);
}

void MjpegAviWriter::fail(const std::string& why) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  std::error_code ignored;
  fs::remove(temporary_, ignored);
  fs::remove(path_, ignored);  // a stale old video must not pass for this one
  throw OutputError("cannot write '" + path_.string() + "': " + why);
}

void MjpegAviWriter::write_bytes(const std::string& bytes) {
  const int error_number = write_all_at(fd_, bytes, static_cast<off_t>(file_bytes_));
  if (error_number != 0) fail(std::strerror(error_number));
  file_bytes_ += bytes.size();
}

std::string MjpegAviWriter::header() const {
  const auto frames = static_cast<std::uint32_t>(index_.size());
  const std::uint32_t index_bytes = frames * kIndexEntryBytes;
  // RIFF size: everything after its own 8 bytes, the idx1 chunk (8 + entries) included.
  const std::uint32_t riff_bytes = movi_end_ + index_bytes;
  const std::uint32_t movi_list_bytes = movi_end_ - kMoviTypeAt;
  const double frame_bytes = frames == 0 ? 0.0 : double(movi_end_ - kHeaderBytes) / frames;
  const auto max_bytes_per_s = static_cast<std::uint32_t>(std::min(
      std::ceil(frame_bytes * rate_ / scale_), double(std::numeric_limits<std::uint32_t>::max())));
  const auto width = static_cast<std::uint32_t>(width_px_);
  const auto height = static_cast<std::uint32_t>(height_px_);
  const std::uint32_t buffer_bytes = largest_frame_bytes_ + 8;

  std::string h;
  h.reserve(kHeaderBytes);
  put_fourcc(h, "RIFF");
  put_u32(h, riff_bytes);
  put_fourcc(h, "AVI ");
  put_fourcc(h, "LIST");
  put_u32(h, kHdrlListBytes);
  put_fourcc(h, "hdrl");
  // AVIMAINHEADER
  put_fourcc(h, "avih");
  put_u32(h, kAvihBytes);
  put_u32(h, microseconds_per_frame_);
  put_u32(h, max_bytes_per_s);
  put_u32(h, 0);  // padding granularity
  put_u32(h, kAvifHasIndex);
  put_u32(h, frames);
  put_u32(h, 0);  // initial frames
  put_u32(h, 1);  // streams
  put_u32(h, buffer_bytes);
  put_u32(h, width);
  put_u32(h, height);
  for (int i = 0; i < 4; ++i) put_u32(h, 0);
  put_fourcc(h, "LIST");
  put_u32(h, kStrlListBytes);
  put_fourcc(h, "strl");
  // AVISTREAMHEADER
  put_fourcc(h, "strh");
  put_u32(h, kStrhBytes);
  put_fourcc(h, "vids");
  put_fourcc(h, "MJPG");
  put_u32(h, 0);  // flags
  put_u16(h, 0);  // priority
  put_u16(h, 0);  // language
  put_u32(h, 0);  // initial frames
  put_u32(h, scale_);
  put_u32(h, rate_);
  put_u32(h, 0);  // start
  put_u32(h, frames);
  put_u32(h, buffer_bytes);
  put_u32(h, 0xFFFFFFFFu);  // quality: the codec's default
  put_u32(h, 0);            // sample size: frames vary in size
  put_u16(h, 0);            // rcFrame left, top, right, bottom
  put_u16(h, 0);
  put_u16(h, static_cast<std::uint16_t>(width_px_));
  put_u16(h, static_cast<std::uint16_t>(height_px_));
  // BITMAPINFOHEADER
  put_fourcc(h, "strf");
  put_u32(h, kStrfBytes);
  put_u32(h, kStrfBytes);
  put_u32(h, width);
  put_u32(h, height);
  put_u16(h, 1);   // planes
  put_u16(h, 24);  // bits per pixel once decoded
  put_fourcc(h, "MJPG");
  put_u32(h, width * height * 3);
  put_u32(h, 0);  // pixels per metre, x and y
  put_u32(h, 0);
  put_u32(h, 0);  // colours used, important
  put_u32(h, 0);
  put_fourcc(h, "LIST");
  put_u32(h, movi_list_bytes);
  put_fourcc(h, "movi");
  return h;
}

void MjpegAviWriter::add_frame(const cv::Mat& image) {
  if (fd_ < 0)
    throw std::logic_error("MJPEG AVI '" + path_.string() + "': a frame added after close");
  if (image.type() != CV_8UC3 || image.cols != width_px_ || image.rows != height_px_)
    throw std::invalid_argument(
        "MJPEG AVI '" + path_.string() + "': a " + std::to_string(image.cols) + "x" +
        std::to_string(image.rows) + " frame of type " + std::to_string(image.type()) +
        ", want 8-bit BGR " + std::to_string(width_px_) + "x" + std::to_string(height_px_));
  std::vector<unsigned char> jpeg;
  bool encoded = false;
  try {
    encoded = cv::imencode(".jpg", image, jpeg, {cv::IMWRITE_JPEG_QUALITY, jpeg_quality_});
  } catch (const cv::Exception& e) {
    fail(std::string("cannot encode frame ") + std::to_string(frames()) + ": " + e.what());
  }
  if (!encoded || jpeg.empty())
    fail("cannot encode frame " + std::to_string(frames()) + " as JPEG");
  const std::uint64_t padded = jpeg.size() + (jpeg.size() & 1u);
  // Everything up to the end of the index must stay describable by the 32-bit RIFF size.
  const std::uint64_t end_with_index =
      file_bytes_ + 8 + padded + 8 + std::uint64_t{kIndexEntryBytes} * (index_.size() + 1);
  if (end_with_index - 8 > std::numeric_limits<std::uint32_t>::max())
    fail("the video passes the 4 GiB an AVI file with 32-bit sizes can hold, at frame " +
         std::to_string(frames()));
  std::string chunk;
  chunk.reserve(8 + padded);
  put_fourcc(chunk, "00dc");
  put_u32(chunk, static_cast<std::uint32_t>(jpeg.size()));
  chunk.append(reinterpret_cast<const char*>(jpeg.data()), jpeg.size());
  if (jpeg.size() & 1u) chunk.push_back('\0');  // chunks start on even offsets
  const auto offset = static_cast<std::uint32_t>(file_bytes_ - kMoviTypeAt);
  write_bytes(chunk);
  movi_end_ = static_cast<std::uint32_t>(file_bytes_);
  index_.push_back({offset, static_cast<std::uint32_t>(jpeg.size())});
  largest_frame_bytes_ = std::max(largest_frame_bytes_, static_cast<std::uint32_t>(jpeg.size()));
}

void MjpegAviWriter::close() {
  if (fd_ < 0) return;
  std::string index;
  index.reserve(8 + kIndexEntryBytes * index_.size());
  put_fourcc(index, "idx1");
  put_u32(index, static_cast<std::uint32_t>(kIndexEntryBytes * index_.size()));
  for (const IndexEntry& entry : index_) {
    put_fourcc(index, "00dc");
    put_u32(index, kAviifKeyFrame);
    put_u32(index, entry.offset);
    put_u32(index, entry.size_bytes);
  }
  write_bytes(index);
  const int error_number = write_all_at(fd_, header(), 0);
  if (error_number != 0) fail(std::strerror(error_number));
  const int fd = fd_;
  fd_ = -1;  // closed below whatever close(2) says; fail() must not close it again
  // close() is where NFS and some full file systems report a failed write.
  if (::close(fd) != 0) fail(std::strerror(errno));
  commit_file(temporary_, path_);
}

}  // namespace cropnav::tools
