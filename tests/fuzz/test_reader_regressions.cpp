// Inputs the fuzzers (fuzz/) and their review found to break a reader's contract, each fed
// to the reader as a file and expected to give the documented DataError naming file and
// field. Reproducer files live in tests/fuzz/reproducers/ (fuzz/README.md).
#include "edited_files.hpp"
#include "fuzz_test_util.hpp"
#include "probgrasp/calib/calib_data.hpp"
#include "probgrasp/fusion/volume_file.hpp"
#include "probgrasp/geometry/mesh_io.hpp"
#include "probgrasp/io/bag.hpp"
#include "probgrasp/robot/collision_map.hpp"
#include "probgrasp/stats/fc_lut.hpp"

namespace {

using probgrasp::fuzz_test::expectDataError;
using probgrasp::fuzz_test::writeBytes;

TEST(ReaderRegressions, IntrinsicsWidthOutsideIntIsRefusedBeforeTheCast) {
  // width: 1e300 was cast to int (undefined behaviour, UBSan float-cast-overflow).
  for (const char* width : {"1e300", "4e9", "640.5", "0"}) {
    const auto p = writeBytes("k.yaml", std::string("fx: 500\nfy: 500\ncx: 320\ncy: 240\nwidth: ") + width + "\n");
    expectDataError([&] { probgrasp::calib::readCameraIntrinsics(p.string()); }, {p.string(), "width", width});
  }
}

// nlohmann's get<int>() casts a stored double to int: 1e300 was undefined behaviour
// (UBSan float-cast-overflow), 4294967298 wrapped to 2. Every integer of a header is now
// checked (core/json_integer.hpp).
TEST(ReaderRegressions, VolumeHeaderIntegersAreChecked) {
  for (const char* value : {"1e300", "2.5", "-1", "4294967298"}) {
    const auto p = writeBytes("v.pgv", probgrasp::fuzz_test::editedVolume(
                                           [&](nlohmann::json& h) { h["channels"] = nlohmann::json::parse(value); }));
    expectDataError([&] { probgrasp::fusion::loadVolume(p); }, {p.string(), "channels", "an integer in [2, 4]"});
  }
  const auto dims = writeBytes("d.pgv", probgrasp::fuzz_test::editedVolume([](nlohmann::json& h) {
                                 h["block_dims"] = {1, 1e300, 1};
                               }));
  expectDataError([&] { probgrasp::fusion::loadVolume(dims); }, {dims.string(), "block_dims[1]"});
  // get<float> of 1e300: an out-of-range double-to-float cast.
  const auto initial = writeBytes("i.pgv", probgrasp::fuzz_test::editedVolume([](nlohmann::json& h) {
                                    h["initial"] = {1e300, 0.0};
                                  }));
  expectDataError([&] { probgrasp::fusion::loadVolume(initial); }, {initial.string(), "initial", "finite floats"});
}

TEST(ReaderRegressions, CollisionMapHeaderIntegersAreChecked) {
  std::string header = probgrasp::fuzz_test::mapHeader(1);
  header.replace(header.find("[4,4,4,4,4,4]"), 13, "[4,4,1e300,4,4,4]");
  const auto p = writeBytes("m.pgcmap", header + std::string(6, '\0'));
  expectDataError([&] { probgrasp::robot::loadCollisionMap(p.string()); }, {p.string(), "counts[2]", "[1, 127]"});
  std::string negative = probgrasp::fuzz_test::mapHeader(1);
  negative.replace(negative.find("\"cells\":1"), 9, "\"cells\":-1");
  const auto cells = writeBytes("c.pgcmap", negative + std::string(6, '\0'));
  expectDataError([&] { probgrasp::robot::loadCollisionMap(cells.string()); }, {cells.string(), "cells"});
  // A leaf of 0 cells (and 1e300, an undefined cast in nlohmann's value()).
  for (const char* leaf : {"0", "1e300"}) {
    std::string h = probgrasp::fuzz_test::mapHeader(1);
    h.insert(h.size() - 2, std::string(",\"leaf_size\":") + leaf);
    const auto p2 = writeBytes("l.pgcmap", h + std::string(6, '\0'));
    expectDataError([&] { probgrasp::robot::loadCollisionMap(p2.string()); }, {p2.string(), "leaf_size"});
  }
}

TEST(ReaderRegressions, FcLutHeaderIntegersAreChecked) {
  const nlohmann::json h = {{"angle_axis", {{"n", 1e300}, {"max_rad", 1.0}}},
                            {"ratio_axis", {{"n", 4}, {"max", 2.0}}},
                            {"trials", 10},
                            {"friction_angle_deg", 20.0},
                            {"seed", 1},
                            {"data_fnv1a64", "0000000000000000"},
                            {"value_type", "float32"}};
  const std::string head = h.dump();
  const auto p = writeBytes("f.fclut", std::string("PGFCLUT\0", 8) + probgrasp::fuzz_test::le32(1) +
                                           probgrasp::fuzz_test::le32(static_cast<std::uint32_t>(head.size())) + head);
  expectDataError([&] { probgrasp::stats::FcLut::load(p); }, {p.string(), "angle_axis.n"});
}

// fuzz_mesh, timeout: an ASCII PLY whose header has no end_header line; assimp 5.2 never
// returned from it (over 60 s). Refused by the header check before assimp reads it.
// fuzz_bag, out-of-memory (malloc of 4 GB inside rosbag::Bag::open): the bag header's
// index_pos pointed into the middle of a record, so rosbag read data bytes as the header
// length of a connection record. Every record length was valid; the offset was not.
TEST(ReaderRegressions, BagIndexPosInsideARecordIsRefusedBeforeRosbag) {
  const auto p = writeBytes("index_pos.bag",
                            probgrasp::fuzz_test::repoBytes("tests/fuzz/reproducers/bag-index-pos-inside-record.bag"));
  expectDataError([&] { probgrasp::io::listBagTopics(p.string()); }, {p.string(), "record at byte", "index_pos"});
}

TEST(ReaderRegressions, PlyWithoutEndHeaderIsRefusedNotHung) {
  const auto p = writeBytes("no_end_header.ply",
                            probgrasp::fuzz_test::repoBytes("tests/fuzz/reproducers/mesh-ply-without-end-header.ply"));
  expectDataError([&] { probgrasp::geometry::loadMesh(p.string()); }, {p.string(), "header", "end_header"});
}

// fuzz_mesh, leak: an ASCII PLY with a mangled property name and a bad number; assimp's
// PLY importer leaks its partial mesh on it (suppressed in fuzz/lsan.supp, third party).
// The contract on our side: a DataError naming the file.
TEST(ReaderRegressions, MalformedAsciiPlyIsADataError) {
  const auto p = writeBytes("leak.ply", probgrasp::fuzz_test::repoBytes("tests/fuzz/reproducers/mesh-ply-leak.ply"));
  expectDataError([&] { probgrasp::geometry::loadMesh(p.string()); }, {p.string(), "mesh"});
}

// fuzz_mesh, hang (assimp 5.2 seeks forever): a PLY whose magic is "pLy". assimp takes the
// magic in any case, the header check took only "ply" and let the file through unchecked.
TEST(ReaderRegressions, PlyWithMixedCaseMagicIsCheckedNotHung) {
  const auto p = writeBytes("mixed_case.ply",
                            probgrasp::fuzz_test::repoBytes("tests/fuzz/reproducers/mesh-ply-mixed-case-magic.ply"));
  expectDataError([&] { probgrasp::geometry::loadMesh(p.string()); }, {p.string(), "element"});
}

// fuzz_mesh, crash (SIGBUS read inside assimp 5.2's PLY importer): a header line that is
// no PLY keyword ("prop\x9frty float z"). Refused by the header check.
TEST(ReaderRegressions, PlyHeaderWithUnknownLineIsRefusedNotCrashed) {
  const auto p = writeBytes("bad_line.ply",
                            probgrasp::fuzz_test::repoBytes("tests/fuzz/reproducers/mesh-ply-bad-header-line.ply"));
  expectDataError([&] { probgrasp::geometry::loadMesh(p.string()); }, {p.string(), "header", "unknown header line"});
}

// fuzz_mesh, crash (the same SIGBUS in assimp): binary bytes (a NUL) in the data of an
// ASCII PLY. Refused by the header check, which requires ASCII data to be text.
TEST(ReaderRegressions, PlyAsciiDataWithBinaryBytesIsRefusedNotCrashed) {
  const auto p = writeBytes(
      "binary.ply", probgrasp::fuzz_test::repoBytes("tests/fuzz/reproducers/mesh-ply-binary-in-ascii-data.ply"));
  expectDataError([&] { probgrasp::geometry::loadMesh(p.string()); }, {p.string(), "data", "not text"});
}

// fuzz_mesh, crash (the same SIGBUS in assimp): an ASCII face line whose list count (32)
// exceeds the values on it. Refused: every data line must hold exactly its values.
TEST(ReaderRegressions, PlyListCountBeyondItsLineIsRefusedNotCrashed) {
  const auto p = writeBytes(
      "list.ply", probgrasp::fuzz_test::repoBytes("tests/fuzz/reproducers/mesh-ply-list-count-beyond-line.ply"));
  expectDataError([&] { probgrasp::geometry::loadMesh(p.string()); }, {p.string(), "element", "does not hold"});
}

}  // namespace
