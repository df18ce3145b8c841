// check_bag_file(): the bag's records walked as rosbag_storage 1.15 reads them
// (Bag::startReadingVersion200, readHeader, readChunkInfoRecord, readConnectionIndexRecord200,
// decompressChunk, readMessageDataHeaderFromBuffer, instantiateBuffer), every length checked
// before anything is allocated or read. Layout of a format 2.0 bag:
//   "#ROSBAG V2.0\n", then records: u32 header_len, header, u32 data_len, data.
//   A header is a list of fields: u32 field_len, then "name=value" (values binary, little
//   endian). Field "op" (1 byte) names the record: 0x03 bag header (index_pos, conn_count,
//   chunk_count; data is padding), 0x05 chunk (compression, size; data: records, possibly
//   compressed), 0x04 index data after each chunk (ver, conn, count; data: count x {sec, nsec,
//   offset}), then at index_pos conn_count 0x07 connections (conn, topic; data: the connection
//   header's fields) and chunk_count 0x06 chunk infos (ver, chunk_pos, start_time, end_time,
//   count; data: count x {conn, messages}). Inside a chunk: 0x07 connections and 0x02 messages
//   (conn, time; data: the serialized message).
#include "bag_check.hpp"

#include <bzlib.h>
#include <fcntl.h>
#include <roslz4/lz4s.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <map>
#include <memory>
#include <set>
#include <vector>

#include "cropnav/ros1/bag_io.hpp"

namespace cropnav::ros1 {
namespace {

constexpr char kVersionLine[] = "#ROSBAG V2.0\n";
constexpr std::uint64_t kVersionLineBytes = sizeof(kVersionLine) - 1;

constexpr std::uint8_t kOpMessage = 0x02;
constexpr std::uint8_t kOpBagHeader = 0x03;
constexpr std::uint8_t kOpIndexData = 0x04;
constexpr std::uint8_t kOpChunk = 0x05;
constexpr std::uint8_t kOpChunkInfo = 0x06;
constexpr std::uint8_t kOpConnection = 0x07;

using Fields = std::map<std::string, std::string>;

std::uint64_t little_endian(const std::uint8_t* bytes, std::size_t n) {
  std::uint64_t value = 0;
  for (std::size_t i = n; i-- > 0;) value = (value << 8) | bytes[i];
  return value;
}

/// At most 24 characters of `text`, non-printable bytes escaped: error messages quote the
/// file's bytes, never copy them unbounded.
std::string excerpt(const std::string& text) {
  static const char* const kHex = "0123456789abcdef";
  std::string out;
  for (std::size_t i = 0; i < text.size() && i < 24; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f && c != '\\') {
      out += static_cast<char>(c);
    } else {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  if (text.size() > 24) out += "...";
  return "'" + out + "'";
}

std::string op_name(std::uint8_t op) {
  static const char* const kHex = "0123456789abcdef";
  return std::string("0x") + kHex[op >> 4] + kHex[op & 15];
}

/// Bytes to check: the file itself, or one chunk's (decompressed) data. Every offset is
/// relative to its start; where() names a byte for an error message.
class Bytes {
 public:
  explicit Bytes(std::string path) : path_(std::move(path)) {}
  virtual ~Bytes() = default;
  virtual std::uint64_t size() const = 0;
  /// Copies [offset, offset + n), which the caller has checked to lie inside size().
  virtual void read(std::uint64_t offset, std::size_t n, std::uint8_t* out) const = 0;
  virtual std::string where(std::uint64_t offset) const = 0;
  /// "file" or "chunk": what a length can run past the end of.
  virtual const char* what() const = 0;

  [[noreturn]] void fail(std::uint64_t offset, const std::string& message) const {
    throw BagInputError(path_ + ": " + where(offset) + ": " + message);
  }
  std::uint64_t number(std::uint64_t offset, std::size_t n) const {
    std::uint8_t bytes[8];
    read(offset, n, bytes);
    return little_endian(bytes, n);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

class FileBytes final : public Bytes {
 public:
  explicit FileBytes(const std::string& path) : Bytes(path) {
    // O_NONBLOCK: opening a FIFO must not wait for a writer (it is refused below).
    fd_ = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) throw BagInputError(path + ": can not open the bag: " + std::strerror(errno));
    struct stat st {};
    if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
      const bool directory = S_ISDIR(st.st_mode);
      ::close(fd_);
      throw BagInputError(path + (directory ? ": is a directory, not a bag file"
                                            : ": not a regular file, so not a bag file"));
    }
    size_ = static_cast<std::uint64_t>(st.st_size);
  }
  ~FileBytes() override { ::close(fd_); }
  FileBytes(const FileBytes&) = delete;
  FileBytes& operator=(const FileBytes&) = delete;

  std::uint64_t size() const override { return size_; }
  void read(std::uint64_t offset, std::size_t n, std::uint8_t* out) const override {
    while (n > 0) {
      const ssize_t got = ::pread(fd_, out, n, static_cast<off_t>(offset));
      if (got < 0 && errno == EINTR) continue;
      if (got <= 0) {
        fail(offset, got < 0 ? std::string("can not read: ") + std::strerror(errno)
                             : std::string("the file became shorter while it was checked"));
      }
      out += got;
      n -= static_cast<std::size_t>(got);
      offset += static_cast<std::uint64_t>(got);
    }
  }
  std::string where(std::uint64_t offset) const override {
    return "byte " + std::to_string(offset);
  }
  const char* what() const override { return "file"; }

 private:
  int fd_ = -1;
  std::uint64_t size_ = 0;
};

/// A chunk's records in memory. An uncompressed chunk's bytes are named by their file offset,
/// a compressed one's by the chunk's offset and the offset in its uncompressed data.
class ChunkBytes final : public Bytes {
 public:
  ChunkBytes(const std::string& path, std::vector<std::uint8_t> data, std::uint64_t chunk_pos,
             bool compressed, std::uint64_t data_pos)
      : Bytes(path),
        data_(std::move(data)),
        chunk_pos_(chunk_pos),
        compressed_(compressed),
        data_pos_(data_pos) {}

  std::uint64_t size() const override { return data_.size(); }
  void read(std::uint64_t offset, std::size_t n, std::uint8_t* out) const override {
    std::memcpy(out, data_.data() + offset, n);
  }
  std::string where(std::uint64_t offset) const override {
    if (!compressed_) return "byte " + std::to_string(data_pos_ + offset);
    return "chunk at byte " + std::to_string(chunk_pos_) + ", offset " + std::to_string(offset) +
           " of its uncompressed data";
  }
  const char* what() const override { return "chunk"; }
  const std::uint8_t* data() const { return data_.data(); }

 private:
  std::vector<std::uint8_t> data_;
  std::uint64_t chunk_pos_;
  bool compressed_;
  std::uint64_t data_pos_;
};

/// One record whose lengths fit its bytes.
struct Record {
  std::uint64_t pos = 0;  // offset of its header length
  std::uint32_t header_len = 0;
  std::uint32_t data_len = 0;
  std::uint8_t op = 0;
  std::uint64_t header_pos() const { return pos + 4; }
  std::uint64_t data_pos() const { return pos + 8 + header_len; }
  std::uint64_t end() const { return data_pos() + data_len; }
};

/// The fields of the n bytes at `offset`, each "name=value" inside them (ros::Header::parse
/// reads a field's length and bytes without checking them against the header's size).
Fields parse_fields(const Bytes& bytes, std::uint64_t offset, std::uint32_t n) {
  std::vector<std::uint8_t> buffer(n);
  bytes.read(offset, n, buffer.data());
  Fields fields;
  std::uint32_t at = 0;
  while (at < n) {
    const std::uint32_t left = n - at;
    if (left < 4) {
      bytes.fail(offset + at, "header field length: " + std::to_string(left) +
                                  " bytes left in the header, 4 needed");
    }
    const auto field_len = static_cast<std::uint32_t>(little_endian(buffer.data() + at, 4));
    if (field_len > left - 4) {
      bytes.fail(offset + at, "header field of " + std::to_string(field_len) +
                                  " bytes runs past the end of its header (" +
                                  std::to_string(left - 4) + " bytes left)");
    }
    if (field_len > kMaxBagHeaderFieldBytes) {
      bytes.fail(offset + at, "header field of " + std::to_string(field_len) +
                                  " bytes is above the limit of " +
                                  std::to_string(kMaxBagHeaderFieldBytes));
    }
    const char* field = reinterpret_cast<const char*>(buffer.data() + at + 4);
    const void* equals = std::memchr(field, '=', field_len);
    if (equals == nullptr) {
      bytes.fail(offset + at, "header field " + excerpt(std::string(field, field_len)) +
                                  " has no '=' (fields are name=value)");
    }
    const auto name_len = static_cast<std::size_t>(static_cast<const char*>(equals) - field);
    // The last of two equal names wins, as in ros::Header.
    fields[std::string(field, name_len)] =
        std::string(field + name_len + 1, field_len - name_len - 1);
    at += 4 + field_len;
  }
  return fields;
}

/// The record's header fields (its lengths were checked by walk_records).
Fields fields_of(const Bytes& bytes, const Record& r) {
  return parse_fields(bytes, r.header_pos(), r.header_len);
}

/// A field of exactly n bytes (rosbag's readField requires that size), as a number.
std::uint64_t number_field(const Bytes& bytes, const Record& r, const Fields& fields,
                           const char* record, const std::string& name, std::size_t n) {
  const auto it = fields.find(name);
  if (it == fields.end())
    bytes.fail(r.pos, std::string(record) + " record without field '" + name + "'");
  if (it->second.size() != n) {
    bytes.fail(r.pos, std::string(record) + " record: field '" + name + "' has " +
                          std::to_string(it->second.size()) + " bytes, not " + std::to_string(n));
  }
  return little_endian(reinterpret_cast<const std::uint8_t*>(it->second.data()), n);
}

const std::string& string_field(const Bytes& bytes, const Record& r, const Fields& fields,
                                const char* record, const std::string& name) {
  const auto it = fields.find(name);
  if (it == fields.end())
    bytes.fail(r.pos, std::string(record) + " record without field '" + name + "'");
  return it->second;
}

/// Every record from `begin` to the end of `bytes`: each length inside what is left, each
/// header's fields well formed, each with an 'op' field of one byte.
std::vector<Record> walk_records(const Bytes& bytes, std::uint64_t begin) {
  std::vector<Record> records;
  const std::uint64_t size = bytes.size();
  for (std::uint64_t pos = begin; pos < size;) {
    const std::uint64_t left = size - pos;
    if (left < 4) {
      bytes.fail(pos, "truncated record: " + std::to_string(left) +
                          " bytes left where a 4-byte header length starts");
    }
    Record r;
    r.pos = pos;
    r.header_len = static_cast<std::uint32_t>(bytes.number(pos, 4));
    if (r.header_len > left - 4) {
      bytes.fail(pos, "record header length " + std::to_string(r.header_len) +
                          " runs past the end of the " + bytes.what() + " (" +
                          std::to_string(left - 4) + " bytes left)");
    }
    if (r.header_len > kMaxBagRecordHeaderBytes) {
      bytes.fail(pos, "record header length " + std::to_string(r.header_len) +
                          " is above the limit of " + std::to_string(kMaxBagRecordHeaderBytes));
    }
    const Fields fields = fields_of(bytes, r);
    const auto op = fields.find("op");
    if (op == fields.end() || op->second.size() != 1) {
      bytes.fail(pos, op == fields.end() ? "record without an 'op' field"
                                         : "record whose 'op' field is not 1 byte");
    }
    r.op = static_cast<std::uint8_t>(op->second[0]);
    const std::uint64_t len_pos = pos + 4 + r.header_len;
    if (size - len_pos < 4) {
      bytes.fail(len_pos, "truncated record: " + std::to_string(size - len_pos) +
                              " bytes left where its 4-byte data length starts");
    }
    r.data_len = static_cast<std::uint32_t>(bytes.number(len_pos, 4));
    if (r.data_len > size - len_pos - 4) {
      bytes.fail(len_pos, "record data length " + std::to_string(r.data_len) +
                              " runs past the end of the " + bytes.what() + " (" +
                              std::to_string(size - len_pos - 4) + " bytes left)");
    }
    records.push_back(r);
    pos = r.end();
  }
  return records;
}

/// Index into `records` (sorted by position) of the one starting at pos, or records.size().
std::size_t record_at(const std::vector<Record>& records, std::uint64_t pos) {
  const auto it = std::lower_bound(records.begin(), records.end(), pos,
                                   [](const Record& r, std::uint64_t p) { return r.pos < p; });
  return it != records.end() && it->pos == pos ? static_cast<std::size_t>(it - records.begin())
                                               : records.size();
}

/// Reads serialized ROS message fields, never past the message's end.
class MessageReader {
 public:
  MessageReader(const std::uint8_t* data, std::uint64_t size) : data_(data), left_(size) {}
  bool skip(std::uint64_t n) {
    if (n > left_) return false;
    data_ += n;
    left_ -= n;
    return true;
  }
  /// A string or a variable-length array of `element_bytes` elements: u32 count, elements.
  bool sequence(std::uint64_t element_bytes) {
    if (left_ < 4) return false;
    const std::uint64_t count = little_endian(data_, 4);
    return skip(4) && skip(count * element_bytes);
  }
  bool header() { return skip(4 + 8) && sequence(1); }  // seq, stamp, frame_id

 private:
  const std::uint8_t* data_;
  std::uint64_t left_;
};

// roscpp's vector deserializer resizes to the stored count before it checks that the bytes
// are there (a 4-byte count can ask for 4 GB): every variable-length field of the types the
// reader deserializes must fit the message.
bool image_fits(MessageReader m) {
  // header, height, width, encoding, is_bigendian, step, data
  return m.header() && m.skip(8) && m.sequence(1) && m.skip(1 + 4) && m.sequence(1);
}
bool camera_info_fits(MessageReader m) {
  // header, height, width, distortion_model, D, K, R, P, binning_x/y, roi
  return m.header() && m.skip(8) && m.sequence(1) && m.sequence(8) && m.skip(8 * (9 + 9 + 12)) &&
         m.skip(8) && m.skip(4 * 4 + 1);
}

class BagChecker {
 public:
  explicit BagChecker(const std::string& path) : file_(path) {}

  void run() {
    check_version_line();
    records_ = walk_records(file_, kVersionLineBytes);
    if (records_.empty() || records_[0].op != kOpBagHeader) {
      file_.fail(kVersionLineBytes, "the first record is not the bag header (op 0x03)");
    }
    const Record& header = records_[0];
    const Fields fields = fields_of(file_, header);
    const auto encryptor = fields.find("encryptor");
    if (encryptor != fields.end() && !encryptor->second.empty()) {
      file_.fail(header.pos, "an encrypted bag (encryptor " + excerpt(encryptor->second) +
                                 "): this reader reads unencrypted bags");
    }
    const std::uint64_t index_pos =
        number_field(file_, header, fields, "bag header", "index_pos", 8);
    const std::uint64_t connections =
        number_field(file_, header, fields, "bag header", "conn_count", 4);
    const std::uint64_t chunks =
        number_field(file_, header, fields, "bag header", "chunk_count", 4);
    if (index_pos == 0) {
      file_.fail(header.pos,
                 "the bag has no index (its recording did not finish): `rosbag reindex` adds it");
    }
    std::size_t next = index_pos == file_.size() ? records_.size() : record_at(records_, index_pos);
    if (next == records_.size() && index_pos != file_.size()) {
      file_.fail(header.pos, "the bag header's index position " + std::to_string(index_pos) +
                                 " is not the start of a record (the file has " +
                                 std::to_string(file_.size()) + " bytes)");
    }
    if (connections + chunks > records_.size() - next) {
      file_.fail(header.pos, "the bag header names " + std::to_string(connections) +
                                 " connections and " + std::to_string(chunks) +
                                 " chunks at its index position " + std::to_string(index_pos) +
                                 ", but only " + std::to_string(records_.size() - next) +
                                 " records start there");
    }
    for (std::uint64_t i = 0; i < connections; ++i) check_connection(file_, records_[next++], true);
    std::vector<std::pair<std::uint64_t, std::size_t>> chunk_infos;  // record, connections
    for (std::uint64_t i = 0; i < chunks; ++i)
      chunk_infos.push_back(check_chunk_info(records_[next++]));
    std::set<std::uint64_t> chunks_named;
    for (const auto& [info_pos, chunk_connections] : chunk_infos)
      check_chunk(info_pos, chunk_connections, chunks_named);
  }

 private:
  void check_version_line() {
    std::string line(
        static_cast<std::size_t>(std::min<std::uint64_t>(file_.size(), kVersionLineBytes)), '\0');
    file_.read(0, line.size(), reinterpret_cast<std::uint8_t*>(line.data()));
    if (line == kVersionLine) return;
    if (line.rfind("#ROSBAG V", 0) == 0) {
      file_.fail(0, "bag format " + excerpt(line.substr(9)) +
                        ": this reader reads format 2.0 (written since ROS C Turtle)");
    }
    file_.fail(0, "not a ROS bag: it does not start with '#ROSBAG V2.0'");
  }

  /// A connection record: conn, topic, and a data section that is a connection header.
  void check_connection(const Bytes& bytes, const Record& r, bool in_index) {
    if (r.op != kOpConnection) {
      bytes.fail(r.pos, "expected a connection record (op 0x07), found op " + op_name(r.op));
    }
    const Fields fields = fields_of(bytes, r);
    const auto id =
        static_cast<std::uint32_t>(number_field(bytes, r, fields, "connection", "conn", 4));
    string_field(bytes, r, fields, "connection", "topic");
    const Fields connection_header = parse_fields(bytes, r.data_pos(), r.data_len);
    if (!in_index) return;
    // rosbag keeps the first record of a connection id.
    const auto md5 = connection_header.find("md5sum");
    md5_of_connection_.emplace(id, md5 == connection_header.end() ? std::string() : md5->second);
  }

  /// A chunk info record: its chunk's position and the number of distinct connections in its
  /// data (one index record per connection follows the chunk).
  std::pair<std::uint64_t, std::size_t> check_chunk_info(const Record& r) {
    if (r.op != kOpChunkInfo) {
      file_.fail(r.pos, "expected a chunk info record (op 0x06), found op " + op_name(r.op));
    }
    const Fields fields = fields_of(file_, r);
    const std::uint64_t version = number_field(file_, r, fields, "chunk info", "ver", 4);
    if (version != 1)
      file_.fail(r.pos, "chunk info version " + std::to_string(version) + ", not 1");
    number_field(file_, r, fields, "chunk info", "chunk_pos", 8);
    number_field(file_, r, fields, "chunk info", "start_time", 8);
    number_field(file_, r, fields, "chunk info", "end_time", 8);
    const std::uint64_t count = number_field(file_, r, fields, "chunk info", "count", 4);
    // rosbag reads count entries without looking at the data length: they must be the data.
    if (count * 8 != r.data_len) {
      file_.fail(r.pos, "chunk info of " + std::to_string(count) + " connections needs " +
                            std::to_string(count * 8) + " bytes of data, the record holds " +
                            std::to_string(r.data_len));
    }
    std::vector<std::uint8_t> data(r.data_len);
    file_.read(r.data_pos(), data.size(), data.data());
    std::set<std::uint32_t> ids;
    for (std::uint64_t i = 0; i < count; ++i)
      ids.insert(static_cast<std::uint32_t>(little_endian(data.data() + 8 * i, 4)));
    return {r.pos, ids.size()};
  }

  void check_chunk(std::uint64_t info_pos, std::size_t chunk_connections,
                   std::set<std::uint64_t>& chunks_named) {
    const Record& info = records_[record_at(records_, info_pos)];
    const std::uint64_t chunk_pos =
        number_field(file_, info, fields_of(file_, info), "chunk info", "chunk_pos", 8);
    const std::size_t at = record_at(records_, chunk_pos);
    if (at == records_.size() || records_[at].op != kOpChunk) {
      file_.fail(info.pos, "chunk info names a chunk at byte " + std::to_string(chunk_pos) +
                               ", where no chunk record starts");
    }
    if (!chunks_named.insert(chunk_pos).second) {
      file_.fail(info.pos, "chunk info names the chunk at byte " + std::to_string(chunk_pos) +
                               ", which an earlier chunk info names too");
    }
    const std::vector<std::uint32_t> messages = check_chunk_data(records_[at]);
    if (chunk_connections > records_.size() - at - 1) {
      file_.fail(chunk_pos, "chunk of " + std::to_string(chunk_connections) +
                                " connections: only " + std::to_string(records_.size() - at - 1) +
                                " records follow it, one index record per connection expected");
    }
    for (std::size_t i = 1; i <= chunk_connections; ++i)
      check_index(records_[at + i], chunk_pos, messages);
  }

  /// The chunk's data decompressed and its records checked; returns the offsets (in the
  /// uncompressed data) of its message records, sorted.
  std::vector<std::uint32_t> check_chunk_data(const Record& r) {
    const Fields fields = fields_of(file_, r);
    const std::string& compression = string_field(file_, r, fields, "chunk", "compression");
    const std::uint64_t size = number_field(file_, r, fields, "chunk", "size", 4);
    if (compression != "none" && compression != "bz2" && compression != "lz4") {
      file_.fail(r.pos, "chunk compression " + excerpt(compression) + ": not none, bz2 or lz4");
    }
    if (size > kMaxBagChunkBytes) {
      file_.fail(r.pos, "chunk of " + std::to_string(size) +
                            " uncompressed bytes is above the limit of " +
                            std::to_string(kMaxBagChunkBytes));
    }
    // Compression can grow data a little (lz4: 0.4 %, bz2: 1 % + 600 bytes).
    if (r.data_len > kMaxBagChunkBytes + kMaxBagChunkBytes / 64) {
      file_.fail(r.pos, "chunk of " + std::to_string(r.data_len) +
                            " compressed bytes is above the limit of " +
                            std::to_string(kMaxBagChunkBytes + kMaxBagChunkBytes / 64));
    }
    std::vector<std::uint8_t> stored(r.data_len);
    file_.read(r.data_pos(), stored.size(), stored.data());
    std::vector<std::uint8_t> data;
    if (compression == "none") {
      if (size != r.data_len) {
        file_.fail(r.pos, "uncompressed chunk of " + std::to_string(r.data_len) +
                              " bytes whose size field says " + std::to_string(size));
      }
      data = std::move(stored);
    } else {
      data.resize(size);
      unsigned int produced = static_cast<unsigned int>(size);
      int status = 0;
      bool ok = false;
      // Both decoders get the whole output buffer and report the bytes they wrote.
      if (compression == "lz4") {
        status = roslz4_buffToBuffDecompress(reinterpret_cast<char*>(stored.data()), r.data_len,
                                             reinterpret_cast<char*>(data.data()), &produced);
        ok = status == ROSLZ4_OK;
      } else {
        char empty = 0;
        status = BZ2_bzBuffToBuffDecompress(
            data.empty() ? &empty : reinterpret_cast<char*>(data.data()), &produced,
            reinterpret_cast<char*>(stored.data()), r.data_len, 0, 0);
        ok = status == BZ_OK;
      }
      if (!ok) {
        file_.fail(r.pos, "the chunk's " + compression + " data does not decompress to the " +
                              std::to_string(size) + " bytes its size field states (error " +
                              std::to_string(status) + ")");
      }
      if (produced != size) {
        file_.fail(r.pos, "the chunk's " + compression + " data decompresses to " +
                              std::to_string(produced) + " bytes, its size field states " +
                              std::to_string(size));
      }
    }
    const ChunkBytes chunk(file_.path(), std::move(data), r.pos, compression != "none",
                           r.data_pos());
    std::vector<std::uint32_t> messages;
    for (const Record& inner : walk_records(chunk, 0)) {
      if (inner.op == kOpConnection) {
        check_connection(chunk, inner, false);
      } else if (inner.op == kOpMessage) {
        check_message(chunk, inner);
        messages.push_back(static_cast<std::uint32_t>(inner.pos));
      } else {
        chunk.fail(inner.pos, "a record of op " + op_name(inner.op) +
                                  " inside a chunk (only messages and connections belong there)");
      }
    }
    return messages;
  }

  void check_message(const ChunkBytes& chunk, const Record& r) {
    const Fields fields = fields_of(chunk, r);
    const auto id =
        static_cast<std::uint32_t>(number_field(chunk, r, fields, "message", "conn", 4));
    number_field(chunk, r, fields, "message", "time", 8);
    const auto connection = md5_of_connection_.find(id);
    if (connection == md5_of_connection_.end()) return;  // rosbag refuses it when read
    const MessageReader message(chunk.data() + r.data_pos(), r.data_len);
    const char* type = nullptr;
    if (connection->second == ros::message_traits::MD5Sum<sensor_msgs::Image>::value()) {
      if (!image_fits(message)) type = "sensor_msgs/Image";
    } else if (connection->second ==
               ros::message_traits::MD5Sum<sensor_msgs::CameraInfo>::value()) {
      if (!camera_info_fits(message)) type = "sensor_msgs/CameraInfo";
    }
    if (type != nullptr) {
      chunk.fail(r.pos, std::string(type) + " message of connection " + std::to_string(id) +
                            ": its fields do not fit its " + std::to_string(r.data_len) + " bytes");
    }
  }

  /// An index record after a chunk: every entry points at a message record of that chunk.
  void check_index(const Record& r, std::uint64_t chunk_pos,
                   const std::vector<std::uint32_t>& messages) {
    if (r.op != kOpIndexData) {
      file_.fail(r.pos, "expected the index record (op 0x04) of the chunk at byte " +
                            std::to_string(chunk_pos) + ", found op " + op_name(r.op));
    }
    const Fields fields = fields_of(file_, r);
    const std::uint64_t version = number_field(file_, r, fields, "index", "ver", 4);
    if (version != 1) file_.fail(r.pos, "index version " + std::to_string(version) + ", not 1");
    const std::uint64_t connection = number_field(file_, r, fields, "index", "conn", 4);
    const std::uint64_t count = number_field(file_, r, fields, "index", "count", 4);
    if (count * 12 != r.data_len) {
      file_.fail(r.pos, "index of " + std::to_string(count) + " entries needs " +
                            std::to_string(count * 12) + " bytes of data, the record holds " +
                            std::to_string(r.data_len));
    }
    std::vector<std::uint8_t> data(r.data_len);
    file_.read(r.data_pos(), data.size(), data.data());
    for (std::uint64_t i = 0; i < count; ++i) {
      const std::uint8_t* entry = data.data() + 12 * i;
      const std::uint64_t entry_pos = r.data_pos() + 12 * i;
      if (little_endian(entry + 4, 4) >= 1000000000u) {
        file_.fail(entry_pos, "index entry of connection " + std::to_string(connection) +
                                  ": nanoseconds " + std::to_string(little_endian(entry + 4, 4)) +
                                  " not below 10^9");
      }
      const std::uint64_t offset = little_endian(entry + 8, 4);
      if (!std::binary_search(messages.begin(), messages.end(), offset)) {
        file_.fail(entry_pos, "index entry of connection " + std::to_string(connection) +
                                  " points at offset " + std::to_string(offset) +
                                  " of the chunk at byte " + std::to_string(chunk_pos) +
                                  ", where no message record starts");
      }
    }
  }

  FileBytes file_;
  std::vector<Record> records_;
  std::map<std::uint32_t, std::string> md5_of_connection_;
};

}  // namespace

void check_bag_file(const std::string& path) { BagChecker(path).run(); }

}  // namespace cropnav::ros1
