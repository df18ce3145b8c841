// The structural check of a ROS bag (format 2.0) that runs before rosbag_storage opens it.
// rosbag_storage trusts every length a file holds: it allocates a record's header length
// before reading it, parses header fields without bounds, and reads messages at the index's
// offsets inside a chunk without checking them against the chunk. check_bag_file() walks what
// rosbag will read, against the file's size and the caps below, so rosbag only sees a bag whose
// every read stays inside its buffers.
#pragma once

#include <cstdint>
#include <string>

namespace cropnav::ros1 {

/// Largest record header accepted (rosbag writes a few hundred bytes: op, topic, counts).
inline constexpr std::uint32_t kMaxBagRecordHeaderBytes = 1u << 20;
/// Largest header field (name=value), as ros::Header::parse's own limit.
inline constexpr std::uint32_t kMaxBagHeaderFieldBytes = 1000000;
/// Largest uncompressed chunk (rosbag's chunks are 768 KiB plus at most one message).
inline constexpr std::uint32_t kMaxBagChunkBytes = 256u << 20;

/// Throws BagInputError ("PATH: byte N: what", compressed chunks: "PATH: chunk at byte N,
/// offset M of its uncompressed data: what") unless PATH is a regular file holding a bag of
/// format 2.0 whose records all fit the file: the version line; every record's header length,
/// header fields (name=value, each inside its header) and data length; the bag header's index
/// position and counts; each connection and chunk info record there; each chunk a chunk info
/// names (compression none, bz2 or lz4, decompressing to the size it states) with its index
/// records, every record inside it, every index entry pointing at a message of that chunk, and
/// the variable-length fields of its sensor_msgs/Image and CameraInfo messages (the types the
/// reader deserializes).
void check_bag_file(const std::string& path);

}  // namespace cropnav::ros1
