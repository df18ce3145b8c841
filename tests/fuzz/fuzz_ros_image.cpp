// Fuzzes the conversion of sensor_msgs/Image payloads (ros1 backend and bag reader): every
// encoding the plugin accepts plus unknown ones, any width, height and step (odd, short,
// padded, overflowing), any amount of data. Header (10 bytes): encoding selector, width (2),
// height (2), step (4, signed), data-size trim; the rest is the pixel data.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "cropnav/core/types.hpp"
#include "cropnav/ros1/image_conversion.hpp"

namespace {

std::vector<std::string> encodings() {
  std::vector<std::string> list;
  std::stringstream text(cropnav::ros1::supported_encodings());
  std::string item;
  while (std::getline(text, item, ',')) {
    const auto first = item.find_first_not_of(' ');
    if (first != std::string::npos) list.push_back(item.substr(first));
  }
  // Refused ones: unknown, 16-bit, YUV, a prefix and a case variant of accepted names.
  for (const char* other : {"mono16", "16UC1", "yuv422", "bgr", "BGR8", "bayer_rggb16", ""}) {
    list.push_back(other);
  }
  return list;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::vector<std::string> kEncodings = encodings();
  if (size < 10) return 0;
  std::uint16_t width = 0, height = 0;
  std::int32_t step = 0;
  std::memcpy(&width, data + 1, 2);
  std::memcpy(&height, data + 3, 2);
  std::memcpy(&step, data + 5, 4);
  cropnav::ros1::RawImage raw;
  raw.encoding = kEncodings[data[0] % kEncodings.size()];
  // Sizes beyond what the data can hold are refused before any allocation; keep the dimensions
  // small enough that the accepted ones stay fast, yet let width * 4 overflow int16.
  raw.width = static_cast<int>(width % 4096) - (data[0] & 0x80 ? 8 : 0);
  raw.height = static_cast<int>(height % 4096);
  raw.step_bytes = step;
  raw.data = data + 10;
  raw.size_bytes = size - 10;
  // Also claim less data than given (a message whose buffer is shorter than width x step).
  if (data[9] & 1) raw.size_bytes -= std::min<std::size_t>(raw.size_bytes, data[9] >> 1);

  cropnav::Image out;
  out.width = -1;
  const std::string error = cropnav::ros1::convert_image(raw, out);
  if (!error.empty()) {
    if (out.width != -1) std::abort();  // a refused image leaves `out` unchanged
    return 0;
  }
  const std::size_t expected = static_cast<std::size_t>(out.width) *
                               static_cast<std::size_t>(out.height) *
                               static_cast<std::size_t>(cropnav::bytes_per_pixel(out.format));
  if (out.width != raw.width || out.height != raw.height || out.pixels.size() != expected) {
    std::abort();
  }
  return 0;
}
