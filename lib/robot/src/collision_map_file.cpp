// The collision map file: a JSON header line, then int8 grid indices (6 per cell), and
// the KD-subtrees beside it in `path`.kdtree (nanoflann saveIndex per subtree).
#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <fstream>

#include <fmt/format.h>

#include "collision_map_index_impl.hpp"
#include "probgrasp/core/atomic_file.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/json_integer.hpp"
#include "probgrasp/robot/collision_map_robot.hpp"

namespace probgrasp::robot {
namespace {
constexpr char kMagic[] = "PGCMAP1";
constexpr char kTreeMagic[8] = {'P', 'G', 'C', 'K', 'D', 'T', '2', '\0'};  // sidecar: subtrees
}  // namespace

void saveCollisionMap(const CollisionMap& map, const std::string& path) {
  nlohmann::json h = map.meta_;
  h["format"] = kMagic;
  h["lower_rad"] = map.grid_.lower;
  h["counts"] = map.grid_.counts;
  h["step_rad"] = map.grid_.step;
  h["cells"] = map.count_;
  std::string header = h.dump();
  // Pad so the int8 payload starts at a 64-byte boundary.
  header.push_back('\n');
  while (header.size() % 64 != 0) header.insert(header.size() - 1, " ");
  // Streamed, not concatenated: the full map's cells are 2 GB.
  writeFileAtomically(path, [&](std::ostream& os) {
    os.write(header.data(), static_cast<std::streamsize>(header.size()));
    os.write(reinterpret_cast<const char*>(map.points_), static_cast<std::streamsize>(map.count_ * kMapDims));
  });
  // The KD-subtrees (nanoflann saveIndex: permutation + nodes) beside it, so loading skips the build.
  if (map.index_ && !map.index_->parts.empty()) {
    writeFileAtomically(path + ".kdtree", [&](std::ostream& os) {
      const std::int32_t leaf = map.index_->leaf;
      const std::uint64_t n = map.count_;
      const std::int32_t parts = static_cast<std::int32_t>(map.index_->parts.size());
      os.write(kTreeMagic, sizeof kTreeMagic);
      os.write(reinterpret_cast<const char*>(&leaf), sizeof leaf);
      os.write(reinterpret_cast<const char*>(&n), sizeof n);
      os.write(reinterpret_cast<const char*>(&parts), sizeof parts);
      for (const auto& part : map.index_->parts) {
        const std::uint64_t off = part.offset, cnt = part.data.n;
        os.write(reinterpret_cast<const char*>(&off), sizeof off);
        os.write(reinterpret_cast<const char*>(&cnt), sizeof cnt);
        os.write(reinterpret_cast<const char*>(part.lo.data()), sizeof(float) * kMapDims);
        os.write(reinterpret_cast<const char*>(part.hi.data()), sizeof(float) * kMapDims);
        part.tree->saveIndex(os);
      }
    });
  }
}

namespace {
// Reads the `.kdtree` sidecar when it belongs to this map and has the wanted leaf size;
// nullptr otherwise (the caller rebuilds).
std::unique_ptr<CollisionMap::Index> loadIndexSidecar(const std::string& path, const std::int8_t* pts, size_t count,
                                                      int want_leaf) {
  std::ifstream side(path, std::ios::binary);
  char magic[sizeof kTreeMagic] = {};
  std::int32_t leaf = 0, parts = 0;
  std::uint64_t n = 0;
  if (!side || !side.read(magic, sizeof magic) || std::memcmp(magic, kTreeMagic, sizeof magic) != 0) return nullptr;
  if (!side.read(reinterpret_cast<char*>(&leaf), sizeof leaf) || !side.read(reinterpret_cast<char*>(&n), sizeof n) ||
      !side.read(reinterpret_cast<char*>(&parts), sizeof parts))
    throwDataError(path, "header", "truncated KD-tree file");
  if (leaf != want_leaf || n != count || n == 0) return nullptr;
  if (parts < 1 || parts > 64) throwDataError(path, "parts", fmt::format("{} subtrees (expected 1..64)", parts));
  auto index = std::make_unique<CollisionMap::Index>();
  index->leaf = leaf;
  index->parts.resize(static_cast<size_t>(parts));
  std::uint64_t expect_offset = 0;
  for (auto& part : index->parts) {
    std::uint64_t off = 0, cnt = 0;
    side.read(reinterpret_cast<char*>(&off), sizeof off);
    side.read(reinterpret_cast<char*>(&cnt), sizeof cnt);
    side.read(reinterpret_cast<char*>(part.lo.data()), sizeof(float) * kMapDims);
    side.read(reinterpret_cast<char*>(part.hi.data()), sizeof(float) * kMapDims);
    if (!side || off != expect_offset || cnt > n - off)
      throwDataError(path, "parts", "subtree ranges do not tile the cells");
    expect_offset += cnt;
    part.offset = off;
    part.data = Dataset{pts + off * kMapDims, cnt};
    part.tree = emptyTree(part.data, leaf);
    part.tree->loadIndex(side);
    if (!side) throwDataError(path, "", "truncated KD-tree file");
  }
  if (expect_offset != n) throwDataError(path, "parts", "subtree ranges do not tile the cells");
  return index;
}
}  // namespace

CollisionMap loadCollisionMap(const std::string& path, int leaf_size) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) throwDataError(path, "", "cannot open collision map");
  const off_t bytes = ::lseek(fd, 0, SEEK_END);
  void* mem = bytes > 0 ? ::mmap(nullptr, static_cast<size_t>(bytes), PROT_READ, MAP_PRIVATE, fd, 0) : MAP_FAILED;
  ::close(fd);
  if (mem == MAP_FAILED) throwDataError(path, "", "cannot memory-map collision map");
  CollisionMap map;
  map.mapping_ = mem;
  map.mapping_bytes_ = static_cast<size_t>(bytes);
  const char* c = static_cast<const char*>(mem);
  const void* nl = std::memchr(c, '\n', std::min<size_t>(static_cast<size_t>(bytes), 1 << 20));
  if (!nl) throwDataError(path, "header", "no header line");
  const size_t hlen = static_cast<size_t>(static_cast<const char*>(nl) - c) + 1;
  nlohmann::json h;
  try {
    h = nlohmann::json::parse(std::string(c, hlen));
    if (h.at("format") != kMagic) throwDataError(path, "format", "not a probgrasp collision map");
    map.grid_.lower = h.at("lower_rad").get<std::array<double, kMapDims>>();
    const nlohmann::json& counts = h.at("counts");
    if (!counts.is_array() || counts.size() != kMapDims) throwDataError(path, "counts", "expected 6 integers");
    for (int a = 0; a < kMapDims; ++a)
      map.grid_.counts[a] = jsonInteger<int>(counts[a], path, "counts[" + std::to_string(a) + "]", 1, 127);
    map.grid_.step = h.at("step_rad").get<double>();
    map.count_ = jsonInteger<size_t>(h.at("cells"), path, "cells");
  } catch (const nlohmann::json::exception& e) {
    throwDataError(path, "header", e.what());
  }
  // Compared by division: a declared count near 2^64 / kMapDims would wrap the product.
  const size_t body = static_cast<size_t>(bytes) - hlen;
  if (map.count_ > body / kMapDims || map.count_ * kMapDims != body)
    throwDataError(path, "cells",
                   fmt::format("the header declares {} cells ({} bytes), the file holds {} bytes after it", map.count_,
                               map.count_ > body / kMapDims ? std::string("more than the file")
                                                            : std::to_string(map.count_ * kMapDims),
                               body));
  map.points_ = reinterpret_cast<const std::int8_t*>(c + hlen);
  for (size_t i = 0; i < map.count_ * kMapDims; ++i)
    if (map.points_[i] < 0 || map.points_[i] >= map.grid_.counts[i % kMapDims])
      throwDataError(path, "cells", fmt::format("cell {} out of grid", i / kMapDims));
  map.meta_ = h;
  // The header's index settings, range-checked (a leaf of 0 cells would never split).
  const int want = leaf_size > 0             ? leaf_size
                   : h.contains("leaf_size") ? jsonInteger<int>(h["leaf_size"], path, "leaf_size", 1, 1 << 20)
                                             : 100;
  const int parts = h.contains("index_parts") ? jsonInteger<int>(h["index_parts"], path, "index_parts", 0, 64) : 0;
  map.index_ = loadIndexSidecar(path + ".kdtree", map.points_, map.count_, want);
  if (map.index_) {
    map.orderCellsAsIndex();  // a map saved before cells were stored in tree order
    return map;
  }
  map.buildIndex(want, parts);
  return map;
}

void requireCollisionMapRobot(const CollisionMap& map, const RobotModel& m, const std::string& path) {
  const nlohmann::json& h = map.metadata();
  if (!h.contains("robot") || !h["robot"].is_string())
    throwDataError(path, "robot", "the header names no robot; rebuild the map for " + m.name);
  const std::string built_for = h["robot"].get<std::string>();
  if (built_for != m.name) throwDataError(path, "robot", "the map was built for " + built_for + ", not for " + m.name);
}

}  // namespace probgrasp::robot
