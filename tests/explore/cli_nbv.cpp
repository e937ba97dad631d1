// `probgrasp nbv` end to end through the binary. The done-when check of issue 16: a volume
// fused from ONE view of synth:tabletop (`probgrasp fuse`), the camera pose of that view
// (`probgrasp dataset convert`) and the object's box (`probgrasp dataset info`): the chosen
// view lies on the object's far side. Also: same bytes for any --threads, --out-ply, the
// robot's reachability, and exit codes 1 / 2 with the file or flag named and no partial output.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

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
  static const fs::path p = probgrasp::test_support::makeScratchDir("explore_cli");
  return p;
}

struct Scene {
  fs::path volume, pose;
  std::string bbox;
};

// `frames` sensor frames at the one view (frames_per_view, each with its own noise).
Scene makeScene(int frames) {
  const std::string spec =
      "\"synth:tabletop?object=cylinder&views=1&seed=1&frames_per_view=" + std::to_string(frames) + "\"";
  Scene out;
  const fs::path dir = scratch() / ("frames" + std::to_string(frames));
  fs::create_directories(dir);
  out.volume = dir / "one_view.pgv";
  const CliRun fuse = run(std::string("fuse ") + spec + " --out-volume " + out.volume.string() + " --out-cloud " +
                              (dir / "one_view.ply").string() + " --out " + (dir / "fuse.json").string(),
                          true);
  EXPECT_EQ(fuse.code, 0) << fuse.out;
  const CliRun conv = run(std::string("dataset convert ") + spec + " --out " + (dir / "plain").string(), true);
  EXPECT_EQ(conv.code, 0) << conv.out;
  const nlohmann::json ds = nlohmann::json::parse(slurp(dir / "plain" / "dataset.json"));
  const nlohmann::json& T = ds.at("frames").at(0).at("T_W_C");
  out.pose = dir / "pose.txt";
  std::ofstream p(out.pose);
  p.precision(17);
  for (const auto& row : T) {
    for (const auto& v : row) p << v.get<double>() << ' ';
    p << '\n';
  }
  const CliRun info = run(std::string("dataset info ") + spec, true);
  EXPECT_EQ(info.code, 0) << info.out;
  const nlohmann::json ij = nlohmann::json::parse(info.out.substr(info.out.find('{')));
  const nlohmann::json& b = ij.at("objects").at(0).at("bbox");
  std::ostringstream bb;
  bb.precision(17);
  for (size_t i = 0; i < 6; ++i) bb << (i ? "," : "") << b.at(i).get<double>();
  out.bbox = bb.str();
  return out;
}

// Fused once per test process (ctest runs the cases as separate processes).
const Scene& scene() {
  static const Scene s = makeScene(1);
  return s;
}

std::string nbvArgs(const std::string& extra = "", const Scene& s = scene()) {
  return "nbv --volume " + s.volume.string() + " --bbox " + s.bbox + " --camera-pose " + s.pose.string() + " " + extra;
}

std::vector<double> numbers(const std::string& csv) {
  std::vector<double> v;
  std::stringstream ss(csv);
  std::string t;
  while (std::getline(ss, t, ',')) v.push_back(std::stod(t));
  return v;
}

}  // namespace

// The chosen candidate of `gain` lies on the far side of the object from the camera: its
// horizontal direction from the bbox centre opposes the camera's.
void expectFarSide(const Scene& s, const std::string& gain, const std::string& extra = "") {
  const std::vector<double> b = numbers(s.bbox);
  const double cx = 0.5 * (b[0] + b[3]), cy = 0.5 * (b[1] + b[4]);
  std::ifstream pin(s.pose);
  double T[16];
  for (double& v : T) pin >> v;
  const double cam_x = T[3] - cx, cam_y = T[7] - cy;
  const fs::path out = s.volume.parent_path() / ("far_" + gain + ".json");
  const CliRun r = run(nbvArgs("--gain " + gain + " " + extra + " --out " + out.string(), s), true);
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(slurp(out));
  ASSERT_TRUE(j.at("chosen").is_number()) << gain;
  const nlohmann::json& c = j.at("candidates").at(j.at("chosen").get<size_t>());
  const double px = c.at("position_m").at(0).get<double>() - cx, py = c.at("position_m").at(1).get<double>() - cy;
  EXPECT_LT(px * cam_x + py * cam_y, 0.0)
      << gain << ": chose phi " << c.at("phi_deg") << " for a camera at (" << cam_x << ", " << cam_y << ")";
  EXPECT_EQ(j.at("candidates").size(), 16u);
  EXPECT_EQ(j.at("gain"), gain);
  EXPECT_TRUE(j.at("gain_meaning").is_string());
  EXPECT_EQ(j.at("variant"), "proposed");
  EXPECT_GT(c.at("visible_voxels").get<int>(), 0);
}

// The done-when check of issue 16 on the volume of one fused frame. The average entropy is
// nearly flat there (the D435 model gives most voxels of one frame sigma_t of several xi, so
// their posterior is close to the prior: gains within 0.5 % of each other) and eq 69's cost
// term picks a near candidate; see the next test and lib/explore/README.md.
TEST(NbvCli, OneTabletopViewChoosesAViewOnTheFarSide) {
  for (const char* gain : {"summed-entropy", "rear-side", "unknown-count"}) expectFarSide(scene(), gain);
}

// 30 frames (one second at 30 Hz) at the same view: the seen side becomes certain, the
// average entropy's maximum is on the far side (gamma 0: the gain alone, eq 67-68).
TEST(NbvCli, OneTabletopViewAtSensorRateAverageEntropyOnTheFarSide) {
  static const Scene s30 = makeScene(30);
  expectFarSide(s30, "average-entropy", "--gamma 0");
  expectFarSide(s30, "summed-entropy");
  expectFarSide(s30, "rear-side");
}

TEST(NbvCli, SameBytesForAnyThreadCountAndFrustaPly) {
  const fs::path a = scratch() / "t1.json", b = scratch() / "t2.json", ply = scratch() / "frusta.ply";
  ASSERT_EQ(run(nbvArgs("--threads 1 --out " + a.string())).code, 0);
  ASSERT_EQ(run(nbvArgs("--threads 2 --out-ply " + ply.string() + " --out " + b.string())).code, 0);
  nlohmann::json ja = nlohmann::json::parse(slurp(a)), jb = nlohmann::json::parse(slurp(b));
  jb.erase("ply");
  EXPECT_EQ(ja.dump(), jb.dump());
  EXPECT_EQ(slurp(ply).rfind("ply\n", 0), 0u);
  EXPECT_NE(slurp(ply).find("element vertex"), std::string::npos);
}

TEST(NbvCli, RobotReachability) {
  const fs::path out = scratch() / "robot.json";
  const CliRun r = run(nbvArgs("--robot panda --table-height 0 --out " + out.string()), true);
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(slurp(out));
  EXPECT_EQ(j.at("robot"), "panda");
  for (const auto& c : j.at("candidates")) {
    EXPECT_TRUE(c.at("reach_checked").get<bool>());
    EXPECT_EQ(c.at("q_rad").size(), c.at("reachable").get<bool>() ? 7u : 0u);
  }
  if (j.at("chosen").is_number()) {
    EXPECT_TRUE(j.at("candidates").at(j.at("chosen").get<size_t>()).at("reachable").get<bool>());
  }
}

TEST(NbvCli, BadInputExitCodesAndNoPartialOutput) {
  const fs::path out = scratch() / "bad.json";
  // A camera pose that is not a rotation: data error naming the file.
  const fs::path bad_pose = scratch() / "bad_pose.txt";
  std::ofstream(bad_pose) << "1 0 0 0\n0 2 0 0\n0 0 1 0\n0 0 0 1\n";
  const Scene& s = scene();
  CliRun r = run("nbv --volume " + s.volume.string() + " --bbox " + s.bbox + " --camera-pose " + bad_pose.string() +
                     " --out " + out.string(),
                 true);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("bad_pose.txt"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out));
  // A box outside the volume: usage error naming --bbox.
  r = run("nbv --volume " + s.volume.string() + " --bbox 3,3,3,3.1,3.1,3.1 --camera-pose " + s.pose.string() +
              " --out " + out.string(),
          true);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--bbox"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out));
  r = run(nbvArgs("--gain entropy --out " + out.string()), true);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--gain"), std::string::npos) << r.out;
  r = run(nbvArgs("--gamma 3 --out " + out.string()), true);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--gamma"), std::string::npos) << r.out;
  r = run(
      "nbv --volume " + (scratch() / "missing.pgv").string() + " --bbox 0,0,0,1,1,1 --camera-pose " + s.pose.string(),
      true);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("missing.pgv"), std::string::npos) << r.out;
  r = run(nbvArgs("--q 0,0,0 --out " + out.string()), true);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_FALSE(fs::exists(out));
}

TEST(NbvCli, HelpNamesEveryFlagWithUnits) {
  const CliRun r = run("nbv --help");
  EXPECT_EQ(r.code, 0);
  for (const char* flag : {"--volume", "--bbox", "--camera-pose", "--gain", "--out-ply", "--robot", "--hand-eye",
                           "--gamma", "[m]", "[rad]", "[deg]"})
    EXPECT_NE(r.out.find(flag), std::string::npos) << flag;
}
