// Fuzzes the bag reader of `cropnav replay` (rosbag_storage underneath): any file is either
// read message by message (images converted like the ros1 backend does) or refused with a
// BagError naming the file; any other exception or a crash is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "cropnav/ros1/bag_io.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = cropnav::fuzz::temp_dir() / "input.bag";
  cropnav::fuzz::write_file(file, std::string(reinterpret_cast<const char*>(data), size));
  const std::string path = file.string();
  try {
    const cropnav::ros1::BagSummary summary = cropnav::ros1::read_bag_summary(path);
    std::size_t messages = 0;
    cropnav::ros1::read_bag(path, {}, [&](const cropnav::ros1::BagMessage& message) {
      ++messages;
      if (message.kind == cropnav::ros1::BagMessage::Kind::kImage && message.image_error.empty() &&
          message.image.pixels.size() != static_cast<std::size_t>(message.image.width) *
                                             message.image.height *
                                             cropnav::bytes_per_pixel(message.image.format)) {
        std::abort();
      }
      return true;
    });
    cropnav::ros1::read_recorded_commands(path, summary);
  } catch (const cropnav::ros1::BagError& e) {
    if (std::string(e.what()).find(path) == std::string::npos) std::abort();  // names the file
  }
  return 0;
}
