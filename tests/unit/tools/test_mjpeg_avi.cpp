// The MJPEG AVI writer of `cropnav run --video` (cropnav/tools/mjpeg_avi.hpp): the RIFF
// structure parsed here byte by byte (sizes, the stream headers, every '00dc' chunk and the
// idx1 entry pointing at it), the frames read back by OpenCV's own video reader (an
// independent check that players open our files), and the checked-write contract (written
// aside, nothing left behind on failure or when never closed).
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cropnav/tools/files.hpp"
#include "cropnav/tools/mjpeg_avi.hpp"
#include "files.hpp"

using cropnav::tools::MjpegAviWriter;
using cropnav::tools::OutputError;
namespace fs = std::filesystem;

namespace {

using cropnav::test::slurp;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("cropnav-mjpeg-avi-" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::uint32_t u32_at(const std::string& bytes, size_t at) {
  REQUIRE(at + 4 <= bytes.size());
  std::uint32_t value = 0;
  for (int i = 3; i >= 0; --i) value = (value << 8) | static_cast<unsigned char>(bytes[at + i]);
  return value;
}

std::uint16_t u16_at(const std::string& bytes, size_t at) {
  REQUIRE(at + 2 <= bytes.size());
  return static_cast<std::uint16_t>(static_cast<unsigned char>(bytes[at]) |
                                    (static_cast<unsigned char>(bytes[at + 1]) << 8));
}

std::string fourcc_at(const std::string& bytes, size_t at) {
  REQUIRE(at + 4 <= bytes.size());
  return bytes.substr(at, 4);
}

/// Frame i: a colour ramp that moves with i plus a little seeded noise, so frames differ and
/// their JPEG sizes vary (some odd, some even) (JPEG at quality 90 keeps each within ~12 grey
/// levels of mean error; two different frames are ~80 apart).
cv::Mat test_frame(int i, int width_px, int height_px) {
  cv::Mat frame(height_px, width_px, CV_8UC3);
  for (int y = 0; y < height_px; ++y)
    for (int x = 0; x < width_px; ++x)
      frame.at<cv::Vec3b>(y, x) =
          cv::Vec3b(static_cast<uchar>((x * 4 + i * 37) % 256),
                    static_cast<uchar>((y * 5 + i * 11) % 256), static_cast<uchar>(i * 60 % 256));
  cv::Mat noise(frame.size(), CV_8UC3);
  cv::RNG rng(static_cast<std::uint64_t>(i) + 1);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 8);
  return frame + noise;
}

double mean_abs_difference(const cv::Mat& a, const cv::Mat& b) {
  REQUIRE(a.size() == b.size());
  REQUIRE(a.type() == b.type());
  const cv::Scalar d = cv::mean(cv::abs(a - b) + cv::abs(b - a));
  return (d[0] + d[1] + d[2]) / 3.0;
}

struct ParsedAvi {
  std::uint32_t total_frames = 0, width_px = 0, height_px = 0, scale = 0, rate = 0, length = 0;
  std::vector<size_t> chunk_at;  // file offset of each '00dc' chunk id
  std::vector<std::string> jpegs;
};

/// Walks the file as a reader would and checks every size and offset on the way.
ParsedAvi parse_avi(const std::string& f) {
  ParsedAvi avi;
  REQUIRE(fourcc_at(f, 0) == "RIFF");
  CHECK(u32_at(f, 4) == f.size() - 8);
  REQUIRE(fourcc_at(f, 8) == "AVI ");
  REQUIRE(fourcc_at(f, 12) == "LIST");
  const size_t hdrl_end = 20 + u32_at(f, 16);
  REQUIRE(fourcc_at(f, 20) == "hdrl");
  REQUIRE(fourcc_at(f, 24) == "avih");
  REQUIRE(u32_at(f, 28) == 56);
  CHECK((u32_at(f, 44) & 0x10u) != 0);  // AVIF_HASINDEX
  avi.total_frames = u32_at(f, 48);
  CHECK(u32_at(f, 56) == 1);  // one stream
  avi.width_px = u32_at(f, 64);
  avi.height_px = u32_at(f, 68);
  REQUIRE(fourcc_at(f, 88) == "LIST");
  const size_t strl_end = 96 + u32_at(f, 92);
  REQUIRE(fourcc_at(f, 96) == "strl");
  REQUIRE(fourcc_at(f, 100) == "strh");
  REQUIRE(u32_at(f, 104) == 56);
  CHECK(fourcc_at(f, 108) == "vids");
  CHECK(fourcc_at(f, 112) == "MJPG");
  avi.scale = u32_at(f, 128);
  avi.rate = u32_at(f, 132);
  avi.length = u32_at(f, 140);
  CHECK(u32_at(f, 144) >= 8);  // a suggested buffer that holds a chunk
  CHECK(u16_at(f, 160) == avi.width_px);
  CHECK(u16_at(f, 162) == avi.height_px);
  REQUIRE(fourcc_at(f, 164) == "strf");
  REQUIRE(u32_at(f, 168) == 40);
  CHECK(u32_at(f, 172) == 40);
  CHECK(u32_at(f, 176) == avi.width_px);
  CHECK(u32_at(f, 180) == avi.height_px);
  CHECK(u16_at(f, 184) == 1);
  CHECK(u16_at(f, 186) == 24);
  CHECK(fourcc_at(f, 188) == "MJPG");
  CHECK(strl_end == 212);
  CHECK(hdrl_end == 212);
  REQUIRE(fourcc_at(f, 212) == "LIST");
  const size_t movi_type_at = 220;
  const size_t movi_end = movi_type_at + u32_at(f, 216);
  REQUIRE(fourcc_at(f, movi_type_at) == "movi");
  size_t at = movi_type_at + 4;
  while (at < movi_end) {
    CHECK(at % 2 == 0);
    REQUIRE(fourcc_at(f, at) == "00dc");
    const std::uint32_t size = u32_at(f, at + 4);
    REQUIRE(at + 8 + size <= movi_end);
    avi.chunk_at.push_back(at);
    avi.jpegs.push_back(f.substr(at + 8, size));
    at += 8 + size + (size & 1u);
  }
  CHECK(at == movi_end);
  REQUIRE(fourcc_at(f, movi_end) == "idx1");
  const std::uint32_t index_bytes = u32_at(f, movi_end + 4);
  CHECK(movi_end + 8 + index_bytes == f.size());
  REQUIRE(index_bytes == 16 * avi.chunk_at.size());
  for (size_t i = 0; i < avi.chunk_at.size(); ++i) {
    const size_t entry = movi_end + 8 + 16 * i;
    CHECK(fourcc_at(f, entry) == "00dc");
    CHECK((u32_at(f, entry + 4) & 0x10u) != 0);  // AVIIF_KEYFRAME
    // Offsets count from the 'movi' list type, and point at the chunk's id.
    CHECK(u32_at(f, entry + 8) + movi_type_at == avi.chunk_at[i]);
    CHECK(u32_at(f, entry + 12) == avi.jpegs[i].size());
  }
  return avi;
}

}  // namespace

TEST_CASE("video: MJPEG AVI structure: headers, padded chunks and idx1 entries agree",
          "[tools][video]") {
  const fs::path dir = fresh_dir("structure");
  const fs::path path = dir / "camera.avi";
  const int width_px = 96, height_px = 60;
  std::vector<cv::Mat> written;
  bool wrote_odd_sized = false;
  {
    MjpegAviWriter writer(path, width_px, height_px, 12.5);
    CHECK_FALSE(fs::exists(path));  // written aside until closed
    CHECK(fs::exists(writer.temporary_path()));
    CHECK(writer.temporary_path().extension() == ".avi");
    // At least three frames, then until one JPEG of odd size has been padded.
    size_t chunk_at = fs::file_size(writer.temporary_path());
    for (int i = 0; i < 40 && (i < 3 || !wrote_odd_sized); ++i) {
      written.push_back(test_frame(i, width_px, height_px));
      writer.add_frame(written.back());
      const std::string so_far = slurp(writer.temporary_path());  // frames go straight to disk
      wrote_odd_sized = wrote_odd_sized || u32_at(so_far, chunk_at + 4) % 2 == 1;
      chunk_at = so_far.size();
    }
    writer.close();
    CHECK(writer.frames() == static_cast<int>(written.size()));
    CHECK_FALSE(fs::exists(writer.temporary_path()));
  }
  REQUIRE(fs::exists(path));
  const std::string file = slurp(path);
  const ParsedAvi avi = parse_avi(file);
  CHECK(avi.total_frames == written.size());
  CHECK(avi.length == written.size());
  CHECK(avi.width_px == static_cast<std::uint32_t>(width_px));
  CHECK(avi.height_px == static_cast<std::uint32_t>(height_px));
  REQUIRE(avi.scale > 0);
  CHECK(static_cast<double>(avi.rate) / avi.scale == Approx(12.5));
  REQUIRE(avi.jpegs.size() == written.size());
  bool any_odd = false;
  for (size_t i = 0; i < written.size(); ++i) {
    const std::string& jpeg = avi.jpegs[i];
    any_odd = any_odd || jpeg.size() % 2 == 1;
    REQUIRE(jpeg.size() > 4);
    CHECK(static_cast<unsigned char>(jpeg[0]) == 0xFF);  // SOI
    CHECK(static_cast<unsigned char>(jpeg[1]) == 0xD8);
    CHECK(static_cast<unsigned char>(jpeg[jpeg.size() - 2]) == 0xFF);  // EOI
    CHECK(static_cast<unsigned char>(jpeg[jpeg.size() - 1]) == 0xD9);
    const cv::Mat decoded =
        cv::imdecode(std::vector<uchar>(jpeg.begin(), jpeg.end()), cv::IMREAD_COLOR);
    REQUIRE_FALSE(decoded.empty());
    CHECK(mean_abs_difference(decoded, written[i]) < 20.0);
  }
  CHECK(any_odd);  // the padding byte was exercised
}

TEST_CASE("video: OpenCV's video readers play the frames back in order, at the frame rate",
          "[tools][video]") {
  const fs::path dir = fresh_dir("readback");
  const fs::path path = dir / "camera.avi";
  const int width_px = 80, height_px = 64;
  std::vector<cv::Mat> written;
  {
    MjpegAviWriter writer(path, width_px, height_px, 20.0);
    for (int i = 0; i < 7; ++i) {
      written.push_back(test_frame(i, width_px, height_px));
      writer.add_frame(written.back());
    }
    writer.close();
  }
  // OpenCV's built-in MJPEG reader and whichever backend it picks by default (FFmpeg).
  for (const int backend :
       {static_cast<int>(cv::CAP_OPENCV_MJPEG), static_cast<int>(cv::CAP_ANY)}) {
    INFO("backend " << backend);
    cv::VideoCapture capture(path.string(), backend);
    REQUIRE(capture.isOpened());
    CHECK(capture.get(cv::CAP_PROP_FRAME_COUNT) == Approx(7));
    CHECK(capture.get(cv::CAP_PROP_FPS) == Approx(20.0));
    CHECK(capture.get(cv::CAP_PROP_FRAME_WIDTH) == width_px);
    CHECK(capture.get(cv::CAP_PROP_FRAME_HEIGHT) == height_px);
    size_t read = 0;
    cv::Mat frame;
    while (capture.read(frame) && !frame.empty()) {
      REQUIRE(read < written.size());
      // Each frame is its own: closer to the frame written at its place than to the others.
      const double own = mean_abs_difference(frame, written[read]);
      CHECK(own < 20.0);
      for (size_t other = 0; other < written.size(); ++other)
        if (other != read) CHECK(mean_abs_difference(frame, written[other]) > own);
      ++read;
    }
    CHECK(read == written.size());
  }
}

TEST_CASE("video: a writer not closed leaves nothing, a closed one replaces an old file",
          "[tools][video]") {
  const fs::path dir = fresh_dir("lifecycle");
  const fs::path path = dir / "camera.avi";
  { std::ofstream(path) << "an old video"; }
  fs::path temporary;
  {
    MjpegAviWriter writer(path, 32, 24, 10.0);
    writer.add_frame(test_frame(0, 32, 24));
    temporary = writer.temporary_path();
    CHECK(fs::exists(temporary));
  }  // destroyed without close(): as if the run had never started the video
  CHECK_FALSE(fs::exists(temporary));
  CHECK(slurp(path) == "an old video");
  {
    MjpegAviWriter writer(path, 32, 24, 10.0);
    writer.close();  // no frames: still a well-formed, empty video
    writer.close();  // a second close does nothing
  }
  const ParsedAvi empty = parse_avi(slurp(path));
  CHECK(empty.total_frames == 0);
  CHECK(empty.jpegs.empty());
  CHECK(std::distance(fs::directory_iterator(dir), fs::directory_iterator()) == 1);
}

TEST_CASE("video: bad frames and parameters are refused, an unwritable folder is named",
          "[tools][video]") {
  const fs::path dir = fresh_dir("refused");
  const fs::path path = dir / "camera.avi";
  CHECK_THROWS_AS(MjpegAviWriter(path, 0, 24, 10.0), std::invalid_argument);
  CHECK_THROWS_AS(MjpegAviWriter(path, 32, 24, 0.0), std::invalid_argument);
  CHECK_THROWS_AS(MjpegAviWriter(path, 32, 24, std::nan("")), std::invalid_argument);
  CHECK_THROWS_AS(MjpegAviWriter(path, 32, 24, 10.0, 0), std::invalid_argument);
  {
    MjpegAviWriter writer(path, 32, 24, 10.0);
    CHECK_THROWS_WITH(writer.add_frame(test_frame(0, 33, 24)),
                      Catch::Contains("33x24") && Catch::Contains("32x24"));
    cv::Mat gray(24, 32, CV_8UC1, cv::Scalar(0));
    CHECK_THROWS_AS(writer.add_frame(gray), std::invalid_argument);
    writer.add_frame(test_frame(1, 32, 24));
    writer.close();
    CHECK(writer.frames() == 1);
    CHECK_THROWS_AS(writer.add_frame(test_frame(2, 32, 24)), std::logic_error);
  }
  CHECK(parse_avi(slurp(path)).total_frames == 1);
  const fs::path missing = dir / "no-such-folder" / "camera.avi";
  CHECK_THROWS_WITH(MjpegAviWriter(missing, 32, 24, 10.0),
                    Catch::StartsWith("cannot write '" + missing.string() + "': ") &&
                        Catch::Contains("No such file"));
  CHECK_THROWS_AS(MjpegAviWriter(missing, 32, 24, 10.0), OutputError);
}
