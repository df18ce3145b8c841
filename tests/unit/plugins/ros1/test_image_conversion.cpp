// The ros1 backend's ROS-free image handling: encodings (packed and padded rows, Bayer
// patterns, refusals with a message) and the camera_info -> scenario intrinsics mapping.
#include <catch2/catch.hpp>
#include <cmath>

#include "cropnav/ros1/image_conversion.hpp"

using cropnav::CameraIntrinsics;
using cropnav::Image;
using cropnav::PixelFormat;
using cropnav::ros1::convert_image;
using cropnav::ros1::IntrinsicsMapper;
using cropnav::ros1::RawCameraInfo;
using cropnav::ros1::RawImage;

namespace {

RawImage raw(const std::string& encoding, int width, int height, int step,
             const std::vector<std::uint8_t>& data) {
  return RawImage{encoding, width, height, step, data.data(), data.size()};
}

// A w x h frame of one colour (r, g, b) in the given 3-channel order.
std::vector<std::uint8_t> solid(int w, int h, int pad, std::uint8_t a, std::uint8_t b,
                                std::uint8_t c) {
  std::vector<std::uint8_t> data(static_cast<std::size_t>((w * 3 + pad) * h), 0xEE);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = &data[static_cast<std::size_t>(y * (w * 3 + pad) + x * 3)];
      p[0] = a;
      p[1] = b;
      p[2] = c;
    }
  return data;
}

// A Bayer mosaic of a uniform red scene in the given 2x2 pattern, e.g. "rggb".
std::vector<std::uint8_t> bayer_red(int w, int h, const std::string& pattern) {
  std::vector<std::uint8_t> data(static_cast<std::size_t>(w * h));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const char colour = pattern[(y % 2) * 2 + (x % 2)];
      data[static_cast<std::size_t>(y * w + x)] = colour == 'r' ? 200 : 10;
    }
  return data;
}

}  // namespace

TEST_CASE("bgr8, rgb8 and mono8 keep their layout; padded rows are packed", "[ros1]") {
  Image out;
  const auto bgr = solid(4, 3, 4, 1, 2, 3);  // 4 bytes of padding per row
  REQUIRE(convert_image(raw("bgr8", 4, 3, 16, bgr), out).empty());
  CHECK(out.format == PixelFormat::kBgr8);
  CHECK(out.width == 4);
  CHECK(out.height == 3);
  REQUIRE(out.pixels.size() == 36u);
  CHECK(out.pixels[33] == 1);
  CHECK(out.pixels[34] == 2);
  CHECK(out.pixels[35] == 3);

  REQUIRE(convert_image(raw("rgb8", 4, 3, 16, bgr), out).empty());
  CHECK(out.format == PixelFormat::kRgb8);

  const std::vector<std::uint8_t> mono(6 * 2, 77);
  for (const char* encoding : {"mono8", "8UC1"}) {
    REQUIRE(convert_image(raw(encoding, 6, 2, 6, mono), out).empty());
    CHECK(out.format == PixelFormat::kGray8);
    CHECK(out.pixels.size() == 12u);
  }
}

TEST_CASE("bgra8 and rgba8 drop alpha", "[ros1]") {
  std::vector<std::uint8_t> bgra = {10, 20, 30, 255, 40, 50, 60, 255};
  Image out;
  REQUIRE(convert_image(raw("bgra8", 2, 1, 8, bgra), out).empty());
  CHECK(out.format == PixelFormat::kBgr8);
  CHECK(out.pixels == std::vector<std::uint8_t>{10, 20, 30, 40, 50, 60});
  REQUIRE(convert_image(raw("rgba8", 2, 1, 8, bgra), out).empty());
  CHECK(out.format == PixelFormat::kRgb8);
  CHECK(out.pixels == std::vector<std::uint8_t>{10, 20, 30, 40, 50, 60});
}

TEST_CASE("each Bayer pattern demosaics a red scene to red", "[ros1]") {
  for (const std::string pattern : {"rggb", "bggr", "gbrg", "grbg"}) {
    INFO(pattern);
    const auto mosaic = bayer_red(16, 12, pattern);
    Image out;
    REQUIRE(convert_image(raw("bayer_" + pattern + "8", 16, 12, 16, mosaic), out).empty());
    REQUIRE(out.format == PixelFormat::kBgr8);
    // An interior pixel: red channel (index 2 in BGR) high, blue and green low.
    const std::size_t i = static_cast<std::size_t>((6 * 16 + 8) * 3);
    CHECK(out.pixels[i + 2] > 150);
    CHECK(out.pixels[i + 1] < 50);
    CHECK(out.pixels[i + 0] < 50);
  }
}

TEST_CASE("unsupported encodings and inconsistent sizes are refused with a message", "[ros1]") {
  Image out;
  out.width = 99;  // unchanged on error
  const std::vector<std::uint8_t> data(64, 0);
  for (const char* encoding : {"32FC1", "mono16", "yuv422", "bayer_rggb16", ""}) {
    const std::string error = convert_image(raw(encoding, 4, 4, 16, data), out);
    CHECK_THAT(error, Catch::Contains(std::string("'") + encoding + "' is not supported") &&
                          Catch::Contains("bgr8"));
  }
  CHECK_THAT(convert_image(raw("bgr8", 4, 4, 8, data), out), Catch::Contains("step 8"));
  CHECK_THAT(convert_image(raw("bgr8", 8, 4, 24, data), out), Catch::Contains("needs 96"));
  CHECK_THAT(convert_image(raw("mono8", 0, 4, 0, data), out), Catch::Contains("empty"));
  CHECK(out.width == 99);
}

TEST_CASE("camera_info maps a camera onto the scenario's intrinsics", "[ros1]") {
  const CameraIntrinsics target{160, 120, 100.0, 100.0, 79.5, 59.5};
  IntrinsicsMapper mapper(target);
  Image in;
  in.width = 320;
  in.height = 240;
  in.format = PixelFormat::kGray8;
  in.pixels.assign(320 * 240, 0);

  SECTION("without camera_info the size must match") {
    Image out;
    CHECK_THAT(mapper.map(in, out), Catch::Contains("320x240") && Catch::Contains("160x120") &&
                                        Catch::Contains("camera_info"));
    in.width = 160;
    in.height = 120;
    in.pixels.assign(160 * 120, 5);
    REQUIRE(mapper.map(in, out).empty());
    CHECK(out.pixels == in.pixels);
  }

  SECTION("a camera with twice the focal length and size is resampled") {
    // A bright dot at pixel (200, 100) of the 320x240 camera (fx 200, cx 159.5, cy 119.5) lies at
    // normalised (0.2025, -0.0975): at (99.75, 49.75) in the target.
    for (int y = 99; y <= 101; ++y)
      for (int x = 199; x <= 201; ++x) in.pixels[static_cast<std::size_t>(y * 320 + x)] = 255;
    RawCameraInfo info;
    info.width = 320;
    info.height = 240;
    info.distortion_model = "plumb_bob";
    info.D = {0, 0, 0, 0, 0};
    const double K[9] = {200, 0, 159.5, 0, 200, 119.5, 0, 0, 1};
    std::copy(K, K + 9, info.K);
    REQUIRE(mapper.set_camera_info(info).empty());
    Image out;
    REQUIRE(mapper.map(in, out).empty());
    REQUIRE(out.width == 160);
    REQUIRE(out.height == 120);
    double sum = 0, su = 0, sv = 0;
    for (int y = 0; y < 120; ++y)
      for (int x = 0; x < 160; ++x) {
        const double w = out.pixels[static_cast<std::size_t>(y * 160 + x)];
        sum += w;
        su += w * x;
        sv += w * y;
      }
    REQUIRE(sum > 0);
    CHECK(su / sum == Approx(99.75).margin(0.3));
    CHECK(sv / sum == Approx(49.75).margin(0.3));
    // The image must have the size camera_info names.
    in.width = 100;
    CHECK_THAT(mapper.map(in, out), Catch::Contains("camera_info says 320x240"));
  }

  SECTION("unknown distortion models and uncalibrated cameras are refused") {
    RawCameraInfo info;
    info.width = 160;
    info.height = 120;
    info.distortion_model = "equidistant";
    info.D = {0.1, 0.01, 0, 0};
    const double K[9] = {100, 0, 79.5, 0, 100, 59.5, 0, 0, 1};
    std::copy(K, K + 9, info.K);
    CHECK_THAT(mapper.set_camera_info(info), Catch::Contains("'equidistant' is not supported"));
    RawCameraInfo zero;
    zero.width = 160;
    zero.height = 120;
    CHECK_THAT(mapper.set_camera_info(zero), Catch::Contains("not calibrated"));
    CHECK_FALSE(mapper.has_camera_info());
  }
}
