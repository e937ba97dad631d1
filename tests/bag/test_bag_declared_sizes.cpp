// Bag record lengths (header length, data length = a message's length, a chunk's
// uncompressed size, an index's entry count) are checked against the file before rosbag
// reads by them (issue 19 part 2): DataError naming the bag and the record's byte offset.
// The bags are assembled by hand from the v2 format (wiki.ros.org/Bags/Format/2.0).
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "probgrasp/core/error.hpp"
#include "probgrasp/io/bag.hpp"

namespace {
namespace fs = std::filesystem;

std::string le32(std::uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); }
std::string le64(std::uint64_t v) { return std::string(reinterpret_cast<const char*>(&v), 8); }

std::string field(const std::string& name, const std::string& value) {
  return le32(static_cast<std::uint32_t>(name.size() + 1 + value.size())) + name + "=" + value;
}

// <header_len><fields><data_len><data>; `data_len` overrides the true length when given.
std::string record(std::initializer_list<std::pair<std::string, std::string>> fields, const std::string& data,
                   std::int64_t data_len = -1) {
  std::string h;
  for (const auto& [n, v] : fields) h += field(n, v);
  return le32(static_cast<std::uint32_t>(h.size())) + h +
         le32(static_cast<std::uint32_t>(data_len >= 0 ? data_len : static_cast<std::int64_t>(data.size()))) + data;
}

std::string bagHeader(std::uint64_t index_pos = 0) {
  return record({{"op", "\x03"}, {"index_pos", le64(index_pos)}, {"conn_count", le32(0)}, {"chunk_count", le32(1)}},
                std::string(16, ' '));
}

fs::path write(const std::string& name, const std::string& bytes) {
  const fs::path dir = fs::path(PROBGRASP_TEST_TMP) / "bag_declared";
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary | std::ios::trunc) << bytes;
  return dir / name;
}

void expectRefused(const fs::path& p, std::initializer_list<std::string> parts) {
  try {
    probgrasp::io::listBagTopics(p.string());
    ADD_FAILURE() << "accepted " << p;
  } catch (const probgrasp::DataError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(p.string() + ": record at byte"), std::string::npos) << msg;
    for (const auto& part : parts) EXPECT_NE(msg.find(part), std::string::npos) << "'" << part << "' not in " << msg;
  }
}

const std::string kMagic = "#ROSBAG V2.0\n";

TEST(BagDeclaredSize, MessageLongerThanItsChunk) {
  // A message record declaring 4 GB of data inside an uncompressed chunk of 40 bytes.
  const std::string msg = record({{"op", "\x02"}, {"conn", le32(0)}, {"time", le64(0)}}, "abcd", 0xfffffff0u);
  const std::string chunk =
      record({{"op", "\x05"}, {"compression", "none"}, {"size", le32(static_cast<std::uint32_t>(msg.size()))}}, msg);
  expectRefused(write("message.bag", kMagic + bagHeader() + chunk), {"4294967280", "runs past the end of its chunk"});
}

TEST(BagDeclaredSize, RecordLongerThanTheFile) {
  expectRefused(write("record.bag", kMagic + bagHeader() + le32(0x7fffffff) + "op"),
                {"header length 2147483647", "runs past the end of the file"});
}

TEST(BagDeclaredSize, ChunkOverTheMemoryLimit) {
  // lz4 chunk claiming 3 GB uncompressed: refused before rosbag allocates the buffer.
  const std::string chunk = record({{"op", "\x05"}, {"compression", "lz4"}, {"size", le32(3000000000u)}}, "xxxx");
  expectRefused(write("chunk.bag", kMagic + bagHeader() + chunk), {"3000000000 uncompressed bytes", "over the limit"});
}

TEST(BagDeclaredSize, IndexWithMoreEntriesThanData) {
  const std::string index =
      record({{"op", "\x04"}, {"ver", le32(1)}, {"conn", le32(0)}, {"count", le32(1000000)}}, std::string(24, '\0'));
  expectRefused(write("index.bag", kMagic + bagHeader() + index), {"1000000 index entries", "holds 2"});
}

// rosbag seeks to index_pos and to each chunk info's chunk_pos and reads a record header
// there; an offset into a record's data would make it read data bytes as a length.
TEST(BagDeclaredSize, IndexPosInsideARecord) {
  const std::string chunk =
      record({{"op", "\x05"}, {"compression", "lz4"}, {"size", le32(64)}}, std::string(40, '\xff'));
  const std::uint64_t header_size = bagHeader().size();
  const std::uint64_t chunk_at = kMagic.size() + header_size;
  // Into the chunk's data: a valid record starts at chunk_at, not 20 bytes later.
  expectRefused(write("index_pos.bag", kMagic + bagHeader(chunk_at + 20) + chunk),
                {"index_pos " + std::to_string(chunk_at + 20), "not the start of a record"});
}

TEST(BagDeclaredSize, ChunkPosNotAChunk) {
  const std::uint64_t header_size = bagHeader().size();
  const std::uint64_t info_at = kMagic.size() + header_size;
  // A chunk info whose chunk_pos names the bag header (a record, but not a chunk).
  const std::string info = record({{"op", "\x06"},
                                   {"ver", le32(1)},
                                   {"chunk_pos", le64(kMagic.size())},
                                   {"start_time", le64(0)},
                                   {"end_time", le64(0)},
                                   {"count", le32(0)}},
                                  "");
  expectRefused(write("chunk_pos.bag", kMagic + bagHeader(info_at) + info),
                {"chunk_pos " + std::to_string(kMagic.size()), "not the start of a chunk record"});
}

}  // namespace
