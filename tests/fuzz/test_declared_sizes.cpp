// A size declared in a header (image width x height, volume blocks, map cells, LUT nodes,
// PLY element counts, bag record lengths) larger than the file or than a memory limit is
// refused before anything is allocated (issue 19 part 2): DataError naming file and field.
#include <cstring>
#include <functional>

#include <nlohmann/json.hpp>

#include "edited_files.hpp"
#include "fuzz_test_util.hpp"
#include "probgrasp/fusion/volume.hpp"
#include "probgrasp/fusion/volume_file.hpp"
#include "probgrasp/geometry/mesh_io.hpp"
#include "probgrasp/io/depth_png.hpp"
#include "probgrasp/robot/collision_map.hpp"
#include "probgrasp/stats/fc_lut.hpp"

namespace {

using probgrasp::fuzz_test::expectDataError;
using probgrasp::fuzz_test::le32;
using probgrasp::fuzz_test::writeBytes;

std::string be32(std::uint32_t v) {
  return std::string{static_cast<char>(v >> 24), static_cast<char>((v >> 16) & 0xff),
                     static_cast<char>((v >> 8) & 0xff), static_cast<char>(v & 0xff)};
}

// A PNG signature and IHDR chunk declaring width x height 16-bit grey, then a few bytes.
std::string pngHeader(std::uint32_t width, std::uint32_t height) {
  std::string s("\x89PNG\r\n\x1a\n", 8);
  s += be32(13) + "IHDR" + be32(width) + be32(height) + std::string("\x10\x00\x00\x00\x00", 5) + be32(0);
  return s + be32(4) + "IDAT" + std::string(8, '\0');
}

TEST(DeclaredSize, PngLargerThanTheFileCanHold) {
  // 800 MB of 16-bit pixels (under the 1 GB default limit) declared in 49 bytes.
  const auto p = writeBytes("huge.png", pngHeader(20000, 20000));
  expectDataError([&] { probgrasp::io::readDepthPng(p.string(), 0.001); },
                  {p.string(), "IHDR", "20000x20000", "cannot come from a file of 49 bytes"});
  const auto big = writeBytes("big.png", pngHeader(100000, 100000));  // 20 GB
  expectDataError([&] { probgrasp::io::readDepthPng(big.string(), 0.001); },
                  {big.string(), "IHDR", "100000x100000", "over the memory limit of 1024 MB"});
  const auto zero = writeBytes("zero.png", pngHeader(0, 6));
  expectDataError([&] { probgrasp::io::readDepthPng(zero.string(), 0.001); }, {zero.string(), "IHDR", "0x6"});
}

TEST(DeclaredSize, PngOverTheMemoryLimit) {
  const std::string fixture =
      std::string(PROBGRASP_SOURCE_DIR) + "/datasets/fixtures/robi_tiny/Tiny/Scene_1/Ensenso/Depth/DEPTH_view_71.png";
  EXPECT_NO_THROW(probgrasp::io::readDepthPng(fixture, 0.001, 0, 0, 96));  // 8 x 6 x 2 bytes: at the limit
  expectDataError([&] { probgrasp::io::readDepthPng(fixture, 0.001, 0, 0, 95); },
                  {fixture, "IHDR", "8x6", "memory limit"});
}

TEST(DeclaredSize, VolumeBlocksBeyondTheFile) {
  for (const double blocks : {1e12, 4.49e15}) {  // the second times 4108 bytes per block wraps 2^64
    const auto p = writeBytes("blocks.pgv", probgrasp::fuzz_test::editedVolume([&](nlohmann::json& h) {
                                h["blocks"] = static_cast<std::uint64_t>(blocks);
                              }));
    expectDataError([&] { probgrasp::fusion::loadVolume(p); },
                    {p.string(), "blocks", "declares", "more than the file"});
  }
}

TEST(DeclaredSize, VolumeOverTheMemoryLimit) {
  // A 1 km box of 1 mm voxels: its block table alone would be far above 256 MB.
  const auto p = writeBytes("big.pgv", probgrasp::fuzz_test::editedVolume([](nlohmann::json& h) {
                              h["box_m"] = {0, 0, 0, 1000, 1000, 1000};
                              h["voxel_size_m"] = 0.001;
                            }));
  expectDataError([&] { probgrasp::fusion::loadVolume(p, 256.0 * (1 << 20)); }, {p.string(), "header", "memory"});
}

TEST(DeclaredSize, CollisionMapCellsBeyondTheFile) {
  const auto p = writeBytes("short.pgcmap", probgrasp::fuzz_test::mapHeader(1000) + std::string(6, '\1'));
  expectDataError([&] { probgrasp::robot::loadCollisionMap(p.string()); }, {p.string(), "cells", "1000 cells"});
  // 3074457345618258603 cells x 6 bytes = 2^64 + 2: the product wraps to the 2 bytes present.
  const auto wrap =
      writeBytes("wrap.pgcmap", probgrasp::fuzz_test::mapHeader(3074457345618258603ull) + std::string(2, '\1'));
  expectDataError([&] { probgrasp::robot::loadCollisionMap(wrap.string()); },
                  {wrap.string(), "cells", "more than the file"});
}

TEST(DeclaredSize, FcLutNodesBeyondTheFile) {
  const nlohmann::json h = {{"angle_axis", {{"n", 100000}, {"max_rad", 1.0}}},
                            {"ratio_axis", {{"n", 100000}, {"max", 2.0}}},
                            {"trials", 10},
                            {"friction_angle_deg", 20.0},
                            {"seed", 1},
                            {"data_fnv1a64", "0000000000000000"},
                            {"value_type", "float32"}};
  const std::string head = h.dump();
  const auto p = writeBytes("big.fclut", std::string("PGFCLUT\0", 8) + le32(1) + le32(head.size()) + head + "abcd");
  // 1e10 nodes = 40 GB declared, 4 bytes present.
  expectDataError([&] { probgrasp::stats::FcLut::load(p); }, {p.string(), "data", "truncated", "40000000000"});
}

TEST(DeclaredSize, PlyElementCountsBeyondTheFile) {
  const auto ascii = writeBytes("ascii.ply",
                                "ply\nformat ascii 1.0\nelement vertex 4000000000\nproperty float x\n"
                                "property float y\nproperty float z\nelement face 1\nproperty list uchar int "
                                "vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  expectDataError([&] { probgrasp::geometry::loadMesh(ascii.string()); },
                  {ascii.string(), "element vertex", "4000000000", "bytes after the header"});
  const auto binary = writeBytes("binary.ply",
                                 "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
                                 "property float y\nproperty float z\nelement face 1000000000\nproperty list uchar "
                                 "int vertex_indices\nend_header\n" +
                                     std::string(36 + 13, '\0'));
  expectDataError([&] { probgrasp::geometry::loadMesh(binary.string()); }, {binary.string(), "element face"});
  // A well-formed file passes the check: 3 vertices x 12 bytes + 1 face x 13 bytes.
  std::string ok =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  ok.append(reinterpret_cast<const char*>(v), sizeof v);
  ok += std::string("\x03", 1) + le32(0) + le32(1) + le32(2);
  const auto good = writeBytes("ok.ply", ok);
  EXPECT_EQ(probgrasp::geometry::loadMesh(good.string()).triangles.size(), 1u);
}

}  // namespace
