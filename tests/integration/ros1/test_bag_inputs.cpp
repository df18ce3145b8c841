// Bad bag files: the reader refuses each with a BagInputError naming the file and the byte,
// before rosbag_storage sees it, and `cropnav replay` exits 2. The inputs are fuzzer findings
// that crashed rosbag_storage (bad_bags/) and corruptions of a small bag written by the
// recorder's own writer; the unchanged bag still reads.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "cropnav/ros1/bag_io.hpp"
#include "ros_test_support.hpp"

namespace cropnav::test {
namespace {

namespace ros1 = cropnav::ros1;
using Bytes = std::vector<std::uint8_t>;

const std::string kBadBags = std::string(CROPNAV_SOURCE_DIR) + "/tests/integration/ros1/bad_bags";

Bytes read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return Bytes(std::istreambuf_iterator<char>(in), {});
}

std::string write_bytes(const std::string& path, const Bytes& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  REQUIRE(out.flush());
  return path;
}

std::uint32_t u32_at(const Bytes& b, std::size_t at) {
  return static_cast<std::uint32_t>(b[at] | b[at + 1] << 8 | b[at + 2] << 16 |
                                    static_cast<std::uint32_t>(b[at + 3]) << 24);
}
void set_u32(Bytes& b, std::size_t at, std::uint32_t value) {
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>(value >> (8 * i));
}

/// A top-level record of a well-formed bag: where it starts and its op.
struct Record {
  std::size_t pos, header_len, data_len;
  std::uint8_t op;
};
std::vector<Record> records_of(const Bytes& b) {
  std::vector<Record> out;
  for (std::size_t pos = 13; pos + 8 <= b.size();) {
    Record r{pos, u32_at(b, pos), 0, 0};
    for (std::size_t at = pos + 4; at < pos + 4 + r.header_len;) {
      const std::uint32_t n = u32_at(b, at);
      if (n == 4 && std::memcmp(&b[at + 4], "op=", 3) == 0) r.op = b[at + 7];
      at += 4 + n;
    }
    r.data_len = u32_at(b, pos + 4 + r.header_len);
    out.push_back(r);
    pos += 8 + r.header_len + r.data_len;
  }
  return out;
}
const Record& first_of(const std::vector<Record>& records, std::uint8_t op) {
  for (const Record& r : records)
    if (r.op == op) return r;
  FAIL("no record of op " << int(op));
  return records.front();
}

/// A small recording through the writer of `cropnav run --record`.
std::string write_good_bag(const std::string& path) {
  auto writer = ros1::open_bag_writer(path);
  writer->write_string(ros1::topic::kScenario, "run: {max_sim_time_s: 1}\n", 0.0);
  CameraIntrinsics intrinsics;
  intrinsics.width_px = 4;
  intrinsics.height_px = 2;
  std::vector<std::uint8_t> pixels(4 * 2 * 3, 7);
  for (int tick = 0; tick < 3; ++tick) {
    const double t_s = 0.05 * tick;
    writer->write_camera_info(ros1::topic::kFrontCameraInfo, "front", intrinsics, t_s);
    writer->write_image(ros1::topic::kFrontImage, "front",
                        ImageView{pixels.data(), 4, 2, 12, PixelFormat::kRgb8, t_s}, t_s);
    writer->write_twist(ros1::topic::kRecordedCmdVel, VelocityCommand{0.2, 0.01 * tick}, t_s);
  }
  writer->close();
  return path;
}

Bytes le(std::uint64_t value, int n) {
  Bytes out;
  for (int i = 0; i < n; ++i) out.push_back(static_cast<std::uint8_t>(value >> (8 * i)));
  return out;
}
Bytes text(const std::string& s) { return Bytes(s.begin(), s.end()); }
Bytes cat(std::initializer_list<Bytes> parts) {
  Bytes out;
  for (const Bytes& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}
/// A header field or a serialized string: u32 length, bytes.
Bytes sized(const Bytes& bytes) { return cat({le(bytes.size(), 4), bytes}); }
Bytes field(const std::string& name, const Bytes& value) {
  return sized(cat({text(name + "="), value}));
}
Bytes record(const Bytes& header, const Bytes& data) { return cat({sized(header), sized(data)}); }

/// A bag built byte by byte (independent of rosbag's writer): one uncompressed chunk holding a
/// connection record and one 1x1 rgb8 sensor_msgs/Image whose data field claims
/// `image_data_count` bytes (3 are there), and an index entry at `index_offset` in the chunk
/// (-1: the message).
Bytes hand_made_bag(std::uint32_t image_data_count, long index_offset = -1) {
  const Bytes connection_header =
      cat({field("topic", text("/front/image_raw")), field("type", text("sensor_msgs/Image")),
           field("md5sum", text("060021388200f6f0f447d0fcd9c64743")),
           field("message_definition", text(""))});
  const Bytes connection = record(
      cat({field("op", {0x07}), field("conn", le(0, 4)), field("topic", text("/front/image_raw"))}),
      connection_header);
  const Bytes image = cat({le(0, 4),
                           le(1000000000, 4),
                           le(0, 4),
                           sized(text("f")),
                           le(1, 4),
                           le(1, 4),
                           sized(text("rgb8")),
                           {0},
                           le(3, 4),
                           le(image_data_count, 4),
                           {1, 2, 3}});
  const Bytes stamp = cat({le(1000000000, 4), le(0, 4)});
  const Bytes message =
      record(cat({field("op", {0x02}), field("conn", le(0, 4)), field("time", stamp)}), image);
  const Bytes chunk_data = cat({connection, message});
  const Bytes chunk = record(cat({field("op", {0x05}), field("compression", text("none")),
                                  field("size", le(chunk_data.size(), 4))}),
                             chunk_data);
  const std::uint64_t offset = index_offset < 0 ? connection.size() : index_offset;
  const Bytes index = record(cat({field("op", {0x04}), field("ver", le(1, 4)),
                                  field("conn", le(0, 4)), field("count", le(1, 4))}),
                             cat({stamp, le(offset, 4)}));
  const auto bag_header = [&](std::uint64_t index_pos) {
    return record(cat({field("op", {0x03}), field("index_pos", le(index_pos, 8)),
                       field("conn_count", le(1, 4)), field("chunk_count", le(1, 4))}),
                  Bytes(64, ' '));
  };
  const std::uint64_t chunk_pos = 13 + bag_header(0).size();
  const std::uint64_t index_pos = chunk_pos + chunk.size() + index.size();
  const Bytes chunk_info =
      record(cat({field("op", {0x06}), field("ver", le(1, 4)), field("chunk_pos", le(chunk_pos, 8)),
                  field("start_time", stamp), field("end_time", stamp), field("count", le(1, 4))}),
             cat({le(0, 4), le(1, 4)}));
  return cat({text("#ROSBAG V2.0\n"), bag_header(index_pos), chunk, index, connection, chunk_info});
}

/// The BagInputError message of reading `path`, which must name the file.
std::string refusal(const std::string& path) {
  try {
    ros1::read_bag_summary(path);
  } catch (const ros1::BagInputError& e) {
    const std::string message = e.what();
    INFO(message);
    CHECK(message.rfind(path + ": ", 0) == 0);
    return message;
  }
  FAIL("read_bag_summary accepted " << path);
  return {};
}

}  // namespace

TEST_CASE("the bag reader still reads a well-formed bag", "[ros1][bag][bag_input]") {
  const std::string dir = scratch_dir("bag_input_good");
  const std::string bag = write_good_bag(dir + "/good.bag");
  const ros1::BagSummary summary = ros1::read_bag_summary(bag);
  CHECK(summary.recorded_run);
  std::size_t images = 0, twists = 0;
  ros1::read_bag(bag, {}, [&](const ros1::BagMessage& m) {
    if (m.kind == ros1::BagMessage::Kind::kImage && m.image_error.empty()) ++images;
    if (m.kind == ros1::BagMessage::Kind::kTwist) ++twists;
    return true;
  });
  CHECK(images == 3);
  CHECK(twists == 3);
}

TEST_CASE("fuzzer findings that crashed rosbag_storage are refused by offset",
          "[ros1][bag][bag_input]") {
  // Record header lengths of 0.6 and 2.3 GB in a 26 KB file (rosbag allocated 2.3 GB before
  // reading; the walk stops at the first).
  CHECK_THAT(refusal(kBadBags + "/huge_header_alloc.bag"),
             Catch::Contains("byte 4117: record header length 577726062 runs past the end of "
                             "the file (22183 bytes left)"));
  // Header fields whose lengths run past their header (ros::Header::parse read out of bounds
  // and, in the second file, copied overlapping memory).
  CHECK_THAT(refusal(kBadBags + "/header_parse_overflow.bag"),
             Catch::Contains("byte 78: header field of 1024 bytes runs past the end of its header "
                             "(4 bytes left)"));
  CHECK_THAT(refusal(kBadBags + "/header_parse_overlap.bag"),
             Catch::Contains("byte 19645: record header length 1714447415 runs past the end"));
}

TEST_CASE("corrupted bags are refused naming the byte", "[ros1][bag][bag_input]") {
  const std::string dir = scratch_dir("bag_input_corrupt");
  const Bytes good = read_bytes(write_good_bag(dir + "/good.bag"));
  const std::vector<Record> records = records_of(good);
  REQUIRE(records.size() >= 5);
  const Record& last = records.back();

  SECTION("truncated inside a record's data") {
    const Bytes cut(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(good.size() - 3));
    CHECK_THAT(refusal(write_bytes(dir + "/cut.bag", cut)),
               Catch::Contains("byte " + std::to_string(last.pos + 4 + last.header_len) +
                               ": record data length " + std::to_string(last.data_len) +
                               " runs past the end of the file"));
  }
  SECTION("truncated where a record starts") {
    const Bytes cut(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(last.pos + 2));
    CHECK_THAT(refusal(write_bytes(dir + "/cut2.bag", cut)),
               Catch::Contains("byte " + std::to_string(last.pos) + ": truncated record"));
  }
  SECTION("a chunk's data length past the end of the file") {
    Bytes bad = good;
    const Record& chunk = first_of(records, 0x05);
    set_u32(bad, chunk.pos + 4 + chunk.header_len, 0x7fffffff);
    CHECK_THAT(refusal(write_bytes(dir + "/past_eof.bag", bad)),
               Catch::Contains("byte " + std::to_string(chunk.pos + 4 + chunk.header_len) +
                               ": record data length 2147483647 runs past the end of the file"));
  }
  SECTION("a huge header length") {
    Bytes bad = good;
    set_u32(bad, 13, 0xfffffff0u);
    CHECK_THAT(refusal(write_bytes(dir + "/huge_header.bag", bad)),
               Catch::Contains("byte 13: record header length 4294967280 runs past the end"));
  }
  SECTION("a header field without '='") {
    Bytes bad = good;
    // The bag header's fields are sorted by name; "op=" is its last.
    const auto header_end = bad.begin() + 17 + u32_at(bad, 13);
    const auto op = std::search(bad.begin() + 17, header_end, "op=", "op=" + 3);
    REQUIRE(op != header_end);
    op[2] = '_';
    const auto field_pos = static_cast<std::size_t>(op - bad.begin()) - 4;
    CHECK_THAT(refusal(write_bytes(dir + "/no_equals.bag", bad)),
               Catch::Contains("byte " + std::to_string(field_pos) + ": header field 'op_" +
                               "\\x03' has no '='"));
  }
  SECTION("a header field longer than its header") {
    Bytes bad = good;
    set_u32(bad, 17, 5000);  // the bag header's first field
    CHECK_THAT(refusal(write_bytes(dir + "/long_field.bag", bad)),
               Catch::Contains("byte 17: header field of 5000 bytes runs past the end of its "
                               "header"));
  }
  SECTION("an index position that is no record") {
    Bytes bad = good;
    const auto header_end = bad.begin() + 17 + u32_at(bad, 13);
    const char name[] = "index_pos=";
    const auto field = std::search(bad.begin() + 17, header_end, name, name + 10);
    REQUIRE(field != header_end);
    field[10] = static_cast<std::uint8_t>(field[10] + 1);
    CHECK_THAT(refusal(write_bytes(dir + "/index_pos.bag", bad)),
               Catch::Contains("byte 13: the bag header's index position"));
  }
  SECTION("an index entry pointing into a message") {
    Bytes bad = good;
    const Record& index = first_of(records, 0x04);
    const std::size_t entry = index.pos + 8 + index.header_len;
    set_u32(bad, entry + 8, u32_at(bad, entry + 8) + 1);
    CHECK_THAT(refusal(write_bytes(dir + "/index_entry.bag", bad)),
               Catch::Contains("byte " + std::to_string(entry) + ": index entry of connection"));
  }
  SECTION("not a bag, a missing file, a directory") {
    CHECK_THAT(refusal(write_bytes(dir + "/text.bag", Bytes{'h', 'i', '\n'})),
               Catch::Contains("byte 0: not a ROS bag"));
    CHECK_THAT(refusal(dir + "/missing.bag"), Catch::Contains("can not open the bag"));
    CHECK_THAT(refusal(dir), Catch::Contains("is a directory"));
  }
}

TEST_CASE("a hand-made uncompressed bag reads, and is refused when a message or index misfits",
          "[ros1][bag][bag_input]") {
  const std::string dir = scratch_dir("bag_input_hand_made");
  // The file layout as rosbag_storage reads it: this bag must load.
  const std::string good = write_bytes(dir + "/good.bag", hand_made_bag(3));
  std::vector<ros1::BagMessage> messages;
  ros1::read_bag(good, {}, [&](const ros1::BagMessage& m) {
    messages.push_back(m);
    return true;
  });
  REQUIRE(messages.size() == 1);
  CHECK(messages[0].kind == ros1::BagMessage::Kind::kImage);
  CHECK(messages[0].image_error.empty());
  CHECK(messages[0].image.width == 1);

  // roscpp would resize the image to the claimed 4 GB before checking the bytes are there.
  const Bytes huge = hand_made_bag(0xfffffff0u);
  const std::vector<Record> records = records_of(huge);
  const Record& chunk = first_of(records, 0x05);
  const std::size_t chunk_data = chunk.pos + 8 + chunk.header_len;
  const std::size_t message_pos = chunk_data + u32_at(huge, chunk_data) + 8 +
                                  u32_at(huge, chunk_data + 4 + u32_at(huge, chunk_data));
  CHECK_THAT(refusal(write_bytes(dir + "/huge_image.bag", huge)),
             Catch::Contains("byte " + std::to_string(message_pos) +
                             ": sensor_msgs/Image message of connection 0: its fields do not fit"));
  // rosbag would read the connection record there as if it were a message's header.
  CHECK_THAT(refusal(write_bytes(dir + "/index_at_connection.bag", hand_made_bag(3, 0))),
             Catch::Contains("points at offset 0 of the chunk at byte " +
                             std::to_string(chunk.pos) + ", where no message record starts"));
}

TEST_CASE("cropnav replay exits 2 for a malformed bag, naming the file and the byte",
          "[ros1][bag][bag_input][replay]") {
  const std::string dir = scratch_dir("bag_input_replay");
  const std::string bag = kBadBags + "/huge_header_alloc.bag";
  Child replay({CROPNAV_BIN, "replay", bag, "--out", dir + "/out", "--quiet"},
               {std::string("CROPNAV_PLUGIN_PATH=") + CROPNAV_PLUGIN_DIR}, dir + "/replay.log");
  REQUIRE(replay.wait(30.0));
  INFO(replay.output());
  CHECK(replay.exit_code() == 2);
  CHECK_THAT(replay.output(), Catch::Contains(bag + ": byte 4117: record header length"));
}

}  // namespace cropnav::test
