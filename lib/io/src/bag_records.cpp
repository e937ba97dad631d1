// ROS bag v2 records (http://wiki.ros.org/Bags/Format/2.0): "#ROSBAG V2.0\n", then records
// <header_len u32><header: fields <len u32><name=value>><data_len u32><data>, little endian.
// op codes: 0x02 message data, 0x03 bag header, 0x04 index data, 0x05 chunk, 0x06 chunk
// info, 0x07 connection.
#include "bag_records.hpp"

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <vector>

#include "probgrasp/core/error.hpp"

namespace probgrasp::io::detail {
namespace {

constexpr char kMagic[] = "#ROSBAG V2.0\n";
constexpr std::uint64_t kMaxHeaderBytes = 16u << 20;  // real record headers are well under 1 kB

std::uint32_t u32(const char* p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  return v;  // little endian, as the x86/ARM hosts rosbag runs on
}

class RecordWalker {
 public:
  RecordWalker(const std::string& path, double limit) : path_(path), limit_(limit), in_(path, std::ios::binary) {}

  std::uint64_t fileSize() const { return std::filesystem::file_size(path_); }

  /// Walks the records in [begin, end); inside a chunk when `in_chunk`.
  void walk(std::uint64_t begin, std::uint64_t end, bool in_chunk) {
    std::uint64_t pos = begin;
    while (pos < end) {
      const std::string where = "record at byte " + std::to_string(pos);
      const std::string container = in_chunk ? "its chunk" : "the file";
      const std::uint32_t header_len = readU32(pos, end, where, "header length");
      if (header_len > end - pos - 4 || header_len > kMaxHeaderBytes)
        throwDataError(path_, where,
                       "declared header length " + std::to_string(header_len) + " runs past the end of " + container);
      const std::string header = readBytes(pos + 4, header_len, where);
      const auto fields = parseFields(header, where);
      const std::uint64_t data_at = pos + 4 + header_len;
      const std::uint32_t data_len = readU32(data_at, end, where, "data length");
      if (data_len > end - data_at - 4)
        throwDataError(path_, where,
                       "declared data length " + std::to_string(data_len) + " runs past the end of " + container);
      if (data_len > limit_)
        throwDataError(path_, where,
                       "declared data length " + std::to_string(data_len) + " bytes is over the limit of " +
                           std::to_string(static_cast<long long>(limit_)) + " bytes");
      if (!in_chunk) record_starts_.insert(pos);
      checkRecord(fields, pos, data_at + 4, data_len, where, in_chunk);
      pos = data_at + 4 + data_len;
    }
  }

  /// rosbag seeks to the bag header's index_pos (connection and chunk info records) and to
  /// every chunk info's chunk_pos (a chunk) and reads a record header there: an offset into
  /// the middle of a record would make it read data bytes as a header length. Each must be
  /// the start of a top-level record the walk checked (a chunk for chunk_pos).
  void checkOffsets() const {
    if (index_pos_ && index_pos_->second != 0 && index_pos_->second != fileSize() &&
        !record_starts_.count(index_pos_->second))
      throwDataError(path_, "record at byte " + std::to_string(index_pos_->first),
                     "index_pos " + std::to_string(index_pos_->second) + " is not the start of a record");
    for (const auto& [record, chunk_pos] : chunk_positions_)
      if (!chunk_starts_.count(chunk_pos))
        throwDataError(path_, "record at byte " + std::to_string(record),
                       "chunk_pos " + std::to_string(chunk_pos) + " is not the start of a chunk record");
  }

 private:
  std::uint32_t readU32(std::uint64_t pos, std::uint64_t end, const std::string& where, const char* what) {
    if (end - pos < 4) throwDataError(path_, where, std::string("truncated (no ") + what + ")");
    return u32(readBytes(pos, 4, where).data());
  }

  std::string readBytes(std::uint64_t pos, std::uint64_t n, const std::string& where) {
    std::string s(n, '\0');
    in_.clear();
    in_.seekg(static_cast<std::streamoff>(pos));
    in_.read(s.data(), static_cast<std::streamsize>(n));
    if (!in_) throwDataError(path_, where, "truncated");
    return s;
  }

  std::map<std::string, std::string> parseFields(const std::string& header, const std::string& where) const {
    std::map<std::string, std::string> fields;
    size_t off = 0;
    while (off < header.size()) {
      if (header.size() - off < 4) throwDataError(path_, where, "truncated header field");
      const std::uint32_t len = u32(header.data() + off);
      off += 4;
      if (len > header.size() - off)
        throwDataError(path_, where, "header field length " + std::to_string(len) + " runs past the record header");
      const std::string field = header.substr(off, len);
      off += len;
      const auto eq = field.find('=');
      if (eq == std::string::npos) throwDataError(path_, where, "header field without '='");
      fields[field.substr(0, eq)] = field.substr(eq + 1);
    }
    return fields;
  }

  std::uint32_t fieldU32(const std::map<std::string, std::string>& f, const char* name,
                         const std::string& where) const {
    const auto it = f.find(name);
    if (it == f.end() || it->second.size() != 4)
      throwDataError(path_, where, std::string("field '") + name + "' missing or not 4 bytes");
    return u32(it->second.data());
  }

  void checkRecord(const std::map<std::string, std::string>& f, std::uint64_t record_at, std::uint64_t data_at,
                   std::uint32_t data_len, const std::string& where, bool in_chunk) {
    const auto op_it = f.find("op");
    if (op_it == f.end() || op_it->second.size() != 1) throwDataError(path_, where, "no 1-byte 'op' field");
    const int op = static_cast<unsigned char>(op_it->second[0]);
    if (op == 0x05) {
      if (in_chunk) throwDataError(path_, where, "a chunk inside a chunk");
      const auto c = f.find("compression");
      if (c == f.end()) throwDataError(path_, where, "chunk without 'compression'");
      const std::uint32_t size = fieldU32(f, "size", where);
      if (size > limit_)
        throwDataError(path_, where,
                       "chunk declares " + std::to_string(size) + " uncompressed bytes, over the limit of " +
                           std::to_string(static_cast<long long>(limit_)) + " bytes");
      chunk_starts_.insert(record_at);
      if (c->second == "none") {
        if (size != data_len)
          throwDataError(
              path_, where,
              "uncompressed chunk declares " + std::to_string(size) + " bytes but holds " + std::to_string(data_len));
        walk(data_at, data_at + data_len, true);
      }
    } else if (op == 0x04 || op == 0x06) {
      // index data: count x (time 8 + offset 4); chunk info: count x (conn 4 + count 4)
      const std::uint32_t count = fieldU32(f, "count", where);
      const std::uint64_t entry = op == 0x04 ? 12 : 8;
      if (count > data_len / entry)
        throwDataError(
            path_, where,
            "declares " + std::to_string(count) + " index entries, its data holds " + std::to_string(data_len / entry));
      if (op == 0x06) {
        const auto it = f.find("chunk_pos");
        if (it == f.end() || it->second.size() != 8)
          throwDataError(path_, where, "chunk info without 8-byte chunk_pos");
        std::uint64_t chunk_pos;
        std::memcpy(&chunk_pos, it->second.data(), 8);
        chunk_positions_.emplace_back(record_at, chunk_pos);
      }
    } else if (op == 0x03) {
      const auto it = f.find("index_pos");
      if (it == f.end() || it->second.size() != 8) throwDataError(path_, where, "bag header without 8-byte index_pos");
      std::uint64_t index_pos;
      std::memcpy(&index_pos, it->second.data(), 8);
      if (index_pos > fileSize())
        throwDataError(path_, where, "index_pos " + std::to_string(index_pos) + " is past the end of the file");
      index_pos_ = std::make_pair(record_at, index_pos);
    }
  }

  std::string path_;
  double limit_;
  std::ifstream in_;
  std::set<std::uint64_t> record_starts_;  // top-level records
  std::set<std::uint64_t> chunk_starts_;
  std::optional<std::pair<std::uint64_t, std::uint64_t>> index_pos_;      // (bag header at, index_pos)
  std::vector<std::pair<std::uint64_t, std::uint64_t>> chunk_positions_;  // (chunk info at, chunk_pos)
};

}  // namespace

void checkBagRecords(const std::string& path, double memory_limit_bytes) {
  RecordWalker w(path, memory_limit_bytes);
  std::ifstream in(path, std::ios::binary);
  char magic[sizeof kMagic - 1] = {};
  in.read(magic, sizeof magic);
  if (!in || std::memcmp(magic, kMagic, sizeof magic) != 0)
    throwDataError(path, "version", "not a ROS bag v2 file (no '#ROSBAG V2.0' line)");
  w.walk(sizeof magic, w.fileSize(), false);
  w.checkOffsets();
}

}  // namespace probgrasp::io::detail
