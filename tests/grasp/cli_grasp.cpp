// `probgrasp grasp ...` end to end through the binary: a volume file written here from an
// analytic signed distance (a box on a table, in the documented .pgv layout of
// lib/fusion/include/probgrasp/fusion/volume_file.hpp), a small force-closure table from
// `probgrasp fc-lut`, then grasps: JSON, --out-mesh, same bytes twice, exit codes 1 / 2
// with the file or flag named, and no partial output on failure.
#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"

namespace fs = std::filesystem;

namespace {

using probgrasp::test_support::CliRun;
CliRun run(const std::string& args, bool with_stderr = false) {
  return probgrasp::test_support::runCli(args, with_stderr);
}

using probgrasp::test_support::slurp;

fs::path scratch() {
  static const fs::path p = probgrasp::test_support::makeScratchDir("grasp_cli");
  return p;
}

// Signed distance [m]: a 4 x 6 x 8 cm box standing on a table whose top is z = 0.
double sceneSdf(double x, double y, double z) {
  const double q[3] = {std::abs(x) - 0.02, std::abs(y) - 0.03, std::abs(z - 0.04) - 0.04};
  const double out =
      std::sqrt(std::pow(std::max(q[0], 0.0), 2) + std::pow(std::max(q[1], 0.0), 2) + std::pow(std::max(q[2], 0.0), 2));
  const double in = std::min(std::max(q[0], std::max(q[1], q[2])), 0.0);
  return std::min(out + in, z);
}

// The volume file format: "PGVOLUME" | u32 version 1 | u32 n | JSON header | per block
// (z, y, x order) i32 bx by bz + float32 [channels][512] | u64 FNV-1a | "PGVOLEND".
// Every voxel is measured (W = 1000) with mu = clamp(sdf / xi, -1, 1), 80^3 voxels of
// 3.75 mm over a 0.3 m cube (the simulation settings).
fs::path writeVolume() {
  const fs::path path = scratch() / "box.pgv";
  const double h = 0.00375, xi = 0.01125;
  const double lo[3] = {-0.15, -0.15, -0.03};
  const int blocks = 10, side = 8, channels = 4;
  nlohmann::json params = {{"variant", "proposed"},
                           {"voxel_size_m", h},
                           {"truncation_m", xi},
                           {"tau0_sq_normalized", 0.81},
                           {"v0_normalized", 0.0375},
                           {"sigma_threshold_normalized", 0.5},
                           {"weight_threshold", 3.0},
                           {"sensor", "d435"},
                           {"allocation", "dense"},
                           {"bounds_m", {lo[0], lo[1], lo[2], lo[0] + 0.3, lo[1] + 0.3, lo[2] + 0.3}},
                           {"a_key_from_a_newer_writer", 1}};
  nlohmann::json hdr = {{"box_m", {lo[0], lo[1], lo[2], lo[0] + 0.3, lo[1] + 0.3, lo[2] + 0.3}},
                        {"voxel_size_m", h},
                        {"truncation_m", xi},
                        {"block_side", side},
                        {"block_dims", {blocks, blocks, blocks}},
                        {"channels", channels},
                        {"channel_names", {"mu_normalized", "weight", "tau_sq_normalized", "v_normalized"}},
                        {"initial", {0.0, 0.0, 0.81, 0.0375}},
                        {"dense", true},
                        {"blocks", blocks * blocks * blocks},
                        {"metadata", {{"variant", "proposed"}, {"parameters", params}}}};
  const std::string header = hdr.dump();
  std::string bytes;
  auto put = [&](const void* p, size_t n) { bytes.append(static_cast<const char*>(p), n); };
  put("PGVOLUME", 8);
  const std::uint32_t version = 1, n = static_cast<std::uint32_t>(header.size());
  put(&version, 4);
  put(&n, 4);
  put(header.data(), header.size());
  std::vector<float> block(static_cast<size_t>(channels) * 512);
  for (int bz = 0; bz < blocks; ++bz)
    for (int by = 0; by < blocks; ++by)
      for (int bx = 0; bx < blocks; ++bx) {
        const std::int32_t c[3] = {bx, by, bz};
        put(c, 12);
        for (int z = 0; z < side; ++z)
          for (int y = 0; y < side; ++y)
            for (int x = 0; x < side; ++x) {
              const int off = x + side * (y + side * z);
              const double px = lo[0] + (bx * side + x + 0.5) * h, py = lo[1] + (by * side + y + 0.5) * h,
                           pz = lo[2] + (bz * side + z + 0.5) * h;
              block[off] = static_cast<float>(std::clamp(sceneSdf(px, py, pz) / xi, -1.0, 1.0));
              block[512 + off] = 1000.f;
              block[1024 + off] = 0.81f;
              block[1536 + off] = 0.0375f;
            }
        put(block.data(), block.size() * sizeof(float));
      }
  std::uint64_t fnv = 1469598103934665603ull;
  for (const unsigned char b : bytes) fnv = (fnv ^ b) * 1099511628211ull;
  put(&fnv, 8);
  put("PGVOLEND", 8);
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

const fs::path& volume() {
  static const fs::path p = writeVolume();
  return p;
}

const fs::path& table() {
  static const fs::path p = [] {
    const fs::path t = scratch() / "fc.bin";
    const CliRun r = run("fc-lut --out " + t.string() + " --trials 4000 --angles 46 --ratios 100");
    EXPECT_EQ(r.code, 0) << r.out;
    return t;
  }();
  return p;
}

const std::string kBox = " --bbox -0.1,-0.1,0.005,0.1,0.1,0.2";

std::string base() { return "grasp --volume " + volume().string() + kBox + " --fc-lut " + table().string(); }

}  // namespace

TEST(CliGrasp, RanksGraspsOnTheBoxAndWritesTheMesh) {
  const fs::path out = scratch() / "g.json", mesh = scratch() / "g.ply";
  const CliRun r = run(base() + " --top 4 --out " + out.string() + " --out-mesh " + mesh.string() + " --timing");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(r.out.empty());  // --out keeps stdout quiet
  const auto j = nlohmann::json::parse(slurp(out));
  EXPECT_EQ(j.at("command"), "grasp");
  EXPECT_TRUE(j.contains("probgrasp_version"));
  EXPECT_TRUE(j.contains("seed"));
  EXPECT_EQ(j.at("parameters").at("evaluator"), "probabilistic");
  EXPECT_DOUBLE_EQ(j.at("parameters").at("pairs").at("p_threshold").get<double>(), 0.85);
  for (const char* stage : {"contacts", "pairs", "poses"}) EXPECT_TRUE(j.at("timing").contains(stage)) << stage;
  const auto& grasps = j.at("grasps");
  ASSERT_EQ(grasps.size(), 4u);
  for (const auto& g : grasps) {
    EXPECT_GT(g.at("p_fc").get<double>(), 0.85);
    EXPECT_TRUE(g.at("feasible").get<bool>());
    const double w = g.at("width_m").get<double>();
    EXPECT_TRUE(std::abs(w - 0.04) < 0.008 || std::abs(w - 0.06) < 0.008) << w;
    EXPECT_EQ(g.at("pose").at("rotation").size(), 9u);
  }
  // The PLY holds the gripper (9 boxes, 12 triangles each) at every reported grasp.
  const std::string ply = slurp(mesh);
  EXPECT_NE(ply.find("element face " + std::to_string(4 * 9 * 12)), std::string::npos);
}

TEST(CliGrasp, SameBytesTwice) {
  const fs::path a = scratch() / "a.json", b = scratch() / "b.json";
  ASSERT_EQ(run(base() + " --out " + a.string()).code, 0);
  ASSERT_EQ(run(base() + " --out " + b.string()).code, 0);
  EXPECT_EQ(slurp(a), slurp(b));
  EXPECT_FALSE(slurp(a).empty());
}

TEST(CliGrasp, BaselineEvaluatorsAndRobot) {
  for (const char* e : {"antipodal-energy", "cluster"}) {
    const CliRun r = run(base() + " --top 2 --evaluator " + e);
    ASSERT_EQ(r.code, 0) << e;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j.at("parameters").at("evaluator"), e);
    EXPECT_EQ(j.at("grasps").size(), 2u) << e;
    // Their own score under its own name; no force-closure probability was computed.
    for (const auto& g : j.at("grasps")) {
      EXPECT_TRUE(g.at("p_fc").is_null()) << e;
      EXPECT_TRUE(g.contains(std::string(e) == "cluster" ? "cluster_score" : "energy")) << e;
    }
    EXPECT_TRUE(j.at("stats").at("best_p_fc").is_null());
    EXPECT_TRUE(j.at("stats").at("reachable").is_null());  // no --robot
  }
  const CliRun r = run(base() + " --top 2 --robot panda --robot-base -0.45,0,0");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("robot"), "panda");
  ASSERT_FALSE(j.at("grasps").empty());
  EXPECT_TRUE(j.at("grasps")[0].at("ik_ok").get<bool>());
  EXPECT_EQ(j.at("grasps")[0].at("q_rad").size(), 7u);
}

TEST(CliGrasp, BadInputExitsWithTheFieldNamedAndNoOutput) {
  const fs::path out = scratch() / "never.json";
  auto expectFail = [&](const std::string& args, int code, const std::string& named) {
    fs::remove(out);
    const CliRun r = run(args + " --out " + out.string(), true);
    EXPECT_EQ(r.code, code) << args << "\n" << r.out;
    EXPECT_NE(r.out.find(named), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(out)) << args;
  };
  const std::string v = " --fc-lut " + table().string();
  expectFail("grasp --volume " + volume().string() + " --bbox 1,2,3" + v, 2, "--bbox");
  expectFail("grasp --volume " + volume().string() + " --bbox 0,0,0,0.1,-0.1,0.1" + v, 2, "--bbox");
  expectFail("grasp --volume " + volume().string() + " --bbox 1,1,1,2,2,2" + v, 2, "--bbox");
  expectFail("grasp --volume " + volume().string() + " --bbox 0,0,a,1,1,1" + v, 2, "--bbox");
  const fs::path missing = scratch() / "missing.pgv";
  expectFail("grasp --volume " + missing.string() + kBox + v, 1, missing.string());
  const fs::path junk = scratch() / "junk.pgv";
  std::ofstream(junk) << "not a volume";
  expectFail("grasp --volume " + junk.string() + kBox + v, 1, junk.string());
  expectFail(base() + " --evaluator best", 2, "--evaluator");
  expectFail(base() + " --gripper no_such_hand", 2, "--gripper");
  expectFail(base() + " --robot-base 0,0,0", 2, "--robot");
  expectFail(base() + " --robot jaco7", 2, "gripper");  // no gripper config for the Jaco: refused
  expectFail("grasp --volume " + volume().string() + kBox + " --fc-lut " + (scratch() / "nofc.bin").string(), 1,
             "nofc.bin");
}

TEST(CliGrasp, NoGraspSaysWhyAndWritesNoMesh) {
  const fs::path out = scratch() / "none.json", mesh = scratch() / "none.ply";
  fs::remove(mesh);
  // No pair of the 4 x 6 cm box fits a 2 mm opening.
  const CliRun r = run(base() + " --max-width 0.002 --out " + out.string() + " --out-mesh " + mesh.string(), true);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("no contact pair passed P_thr"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("best P_fc"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(mesh));  // no empty PLY
  const auto j = nlohmann::json::parse(slurp(out));
  EXPECT_TRUE(j.at("grasps").empty());
  EXPECT_TRUE(j.at("reason").is_string());
  EXPECT_TRUE(j.at("mesh").is_null());
}

TEST(CliGrasp, FcLutQueryClampsAboveTheGridAndRefusesNaN) {
  auto p = [](const std::string& q) {
    const CliRun r = run("fc-lut --table " + table().string() + " --query " + q);
    EXPECT_EQ(r.code, 0) << r.out;
    return nlohmann::json::parse(r.out).at("p").get<double>();
  };
  // One rule with the grasp module (note 16): ratios above 10 read as 10.
  EXPECT_EQ(p("0.1,20"), p("0.1,10"));
  EXPECT_GT(p("0.1,20"), 0.5);
  EXPECT_EQ(p("0.9,5"), 0.0);  // beyond pi/4
  for (const char* q : {"nan,3", "0.1,nan"}) {
    const CliRun r = run("fc-lut --table " + table().string() + " --query " + q, true);
    EXPECT_EQ(r.code, 2) << q << r.out;
    EXPECT_NE(r.out.find("--query"), std::string::npos) << r.out;
  }
}

TEST(CliGrasp, FramesAndControllerFields) {
  const CliRun w = run(base() + " --top 1");
  ASSERT_EQ(w.code, 0) << w.out;
  const auto jw = nlohmann::json::parse(w.out);
  const auto& g = jw.at("grasps").at(0);
  for (const char* key :
       {"tcp_pose", "flange_pose", "pregrasp_pose", "approach_distance_m", "opening_m", "expected_width_m", "checks"})
    EXPECT_TRUE(g.contains(key)) << key;
  // The camera frame: a pure translation by (1, 2, 3) shifts every position by -(1, 2, 3).
  const CliRun c = run(base() + " --top 1 --frame camera --camera-pose 1,2,3,0,0,0,1");
  ASSERT_EQ(c.code, 0) << c.out;
  const auto jc = nlohmann::json::parse(c.out);
  EXPECT_EQ(jc.at("frame"), "camera");
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(jc.at("grasps")[0].at("tcp_pose").at("position_m")[i].get<double>(),
                g.at("tcp_pose").at("position_m")[i].get<double>() - (i + 1), 1e-9);
  EXPECT_EQ(run(base() + " --frame camera", true).code, 2);  // needs --camera-pose
  EXPECT_EQ(run(base() + " --frame base", true).code, 2);    // needs --robot
}

TEST(CliGrasp, SupportPlaneAutoFitsTheTableGivenIsRecordedNoneChecksNoPlane) {
  // auto (the default): the RANSAC fit of the surface outside --bbox finds the table z = 0.
  const CliRun a = run(base() + " --top 4");
  ASSERT_EQ(a.code, 0) << a.out;
  const auto ja = nlohmann::json::parse(a.out);
  const auto& rec = ja.at("parameters").at("support_plane");
  EXPECT_EQ(rec.at("mode"), "auto");
  EXPECT_EQ(rec.at("source"), "ransac");
  ASSERT_FALSE(rec.at("plane").is_null()) << rec.dump();
  const auto n = rec.at("plane").at("normal");
  EXPECT_NEAR(n[2].get<double>(), 1.0, 1e-4) << rec.dump();
  EXPECT_NEAR(rec.at("plane").at("offset_m").get<double>(), 0.0, 0.002) << rec.dump();
  ASSERT_FALSE(ja.at("grasps").empty());
  for (const auto& g : ja.at("grasps")) EXPECT_TRUE(g.at("checks").at("support_plane").get<bool>());
  // none: no plane, no plane check; the same grasps as with the plane check switched off.
  const CliRun none = run(base() + " --top 4 --support-plane none");
  ASSERT_EQ(none.code, 0) << none.out;
  const auto jn = nlohmann::json::parse(none.out);
  EXPECT_EQ(jn.at("parameters").at("support_plane").at("mode"), "none");
  EXPECT_TRUE(jn.at("parameters").at("support_plane").at("plane").is_null());
  for (const auto& g : jn.at("grasps")) EXPECT_TRUE(g.at("checks").at("support_plane").is_null());
  const CliRun off = run(base() + " --top 4 --no-plane-check");
  ASSERT_EQ(off.code, 0) << off.out;
  EXPECT_EQ(jn.at("grasps").dump(), nlohmann::json::parse(off.out).at("grasps").dump());
  // A,B,C,D: normalized and recorded.
  const CliRun given = run(base() + " --top 2 --support-plane 0,0,2,-0.01");
  ASSERT_EQ(given.code, 0) << given.out;
  const auto jg = nlohmann::json::parse(given.out).at("parameters").at("support_plane");
  EXPECT_EQ(jg.at("mode"), "given");
  EXPECT_DOUBLE_EQ(jg.at("plane").at("offset_m").get<double>(), -0.005);
  EXPECT_DOUBLE_EQ(jg.at("plane").at("normal")[2].get<double>(), 1.0);
  // Bad planes are usage errors naming the flag.
  for (const char* bad : {"0,0,0,1", "1,2", "0,0,1,nan", "table"}) {
    const CliRun r = run(base() + " --support-plane " + bad, true);
    EXPECT_EQ(r.code, 2) << bad << "\n" << r.out;
    EXPECT_NE(r.out.find("--support-plane"), std::string::npos) << r.out;
  }
}
