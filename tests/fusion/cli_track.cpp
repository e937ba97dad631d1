// `fuse --track icp` and `replay --track icp` end to end through the binary (issue 18) on
// a short hand-held D435 sweep (synth:bin?path=handheld, 30 Hz, 0.5 m/s, D435 noise):
// without poses no frame is lost and the ATE against the hidden ground truth stays below
// a stated bound; --out-poses writes a TUM file that parses back to the per-frame report's
// trajectory; with drifting reported poses, --track brings the error down.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "probgrasp/fusion/trajectory_error.hpp"
#include "probgrasp/io/dataset_spec.hpp"
#include "probgrasp/synth/synth.hpp"

namespace fs = std::filesystem;
using namespace probgrasp;

namespace {

using test_support::CliRun;
CliRun run(const std::string& args) { return test_support::runCli(args, false); }

fs::path scratch() {
  static const fs::path p = [] {
    const fs::path d = test_support::makeScratchDir("track_cli");
    ::setenv("PROBGRASP_CACHE_DIR", (d / "cache").c_str(), 1);
    return d;
  }();
  return p;
}

// 12 frames (0.4 s) of a slow walk around the low bin, D435 noise; the camera moves
// 17 mm and 3.9 deg per frame.
const std::string kScene = "synth:bin?fill=low&path=handheld&sensor=d435&speed_mps=0.5&views=12";
const std::string kFuse = " --variant traditional --voxel-size 0.005 --truncation 0.02";

/// The exact camera poses (the spec without poses=none / pose errors).
std::vector<Transform> groundTruth() {
  synth::registerDatasetKind();
  (void)scratch();
  const auto seq = io::openDataset(kScene);
  std::vector<Transform> gt;
  for (size_t i = 0; i < seq->size(); ++i) gt.push_back(seq->frame(i).T_W_C);
  return gt;
}

nlohmann::json readJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

Transform poseOf(const nlohmann::json& t, const nlohmann::json& q) {
  Transform T = Transform::Identity();
  T.linear() = Eigen::Quaterniond(q[3].get<double>(), q[0].get<double>(), q[1].get<double>(), q[2].get<double>())
                   .normalized()
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(t[0].get<double>(), t[1].get<double>(), t[2].get<double>());
  return T;
}

struct TumPose {
  double t_s;
  Transform T;
};

/// The TUM file's poses (comment lines skipped); a malformed line fails the test.
std::vector<TumPose> readTum(const fs::path& p) {
  std::ifstream in(p);
  std::vector<TumPose> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    double t, x, y, z, qx, qy, qz, qw;
    if (!(s >> t >> x >> y >> z >> qx >> qy >> qz >> qw)) {
      ADD_FAILURE() << "bad TUM line: " << line;
      continue;
    }
    out.push_back({t, poseOf(nlohmann::json::array({x, y, z}), nlohmann::json::array({qx, qy, qz, qw}))});
  }
  return out;
}

/// Mean over frames and the bin's 8 box corners of |T_a^-1 x - T_b^-1 x|: how far the
/// scene lands from where it should in each camera (what a pose error does to the fusion;
/// the camera centre alone mixes in the rotation/translation ambiguity of a narrow view).
double meanSceneError(const std::vector<Transform>& a, const std::vector<Transform>& b) {
  const Eigen::AlignedBox3d bin(Eigen::Vector3d(-0.1, -0.075, 0), Eigen::Vector3d(0.1, 0.075, 0.05));
  double sum = 0;
  for (size_t i = 0; i < a.size(); ++i)
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d x = bin.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c));
      sum += (a[i].inverse() * x - b[i].inverse() * x).norm();
    }
  return sum / (8.0 * a.size());
}

TEST(TrackCli, FuseWithoutPosesTracksEveryFrameAndWritesTum) {
  const fs::path out = scratch() / "fuse.json", tum = scratch() / "fuse.tum", cloud = scratch() / "c.ply";
  const CliRun r = run("fuse '" + kScene + "&poses=none'" + kFuse + " --track icp --out-poses " + tum.string() +
                       " --out-cloud " + cloud.string() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = readJson(out);
  EXPECT_EQ(j["poses_given"], false);
  ASSERT_EQ(j["tracking"]["frames"].size(), 12u);
  EXPECT_EQ(j["tracking"]["lost_frames"], 0);
  std::vector<Transform> est;
  for (const auto& f : j["tracking"]["frames"]) {
    EXPECT_TRUE(f["tracked"].get<bool>()) << f.dump();
    est.push_back(poseOf(f["t_m"], f["q_xyzw"]));
  }
  EXPECT_EQ(j["tracking"]["frames"][0]["status"], "first");
  // The TUM file parses back to the report's trajectory (9 significant digits) with the
  // 30 Hz timestamps.
  const std::vector<TumPose> poses = readTum(tum);
  ASSERT_EQ(poses.size(), est.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    EXPECT_NEAR(poses[i].t_s, i / 30.0, 1e-6);
    EXPECT_LT((poses[i].T.matrix() - est[i].matrix()).cwiseAbs().maxCoeff(), 1e-6) << i;
  }
  // Against the hidden ground truth (TUM ATE after the rigid alignment; the world of the
  // tracker is the first camera). Bound: 5 mm over 190 mm / 43 deg of motion with
  // 5 mm voxels (bench/tracking/RESULTS.md measures the longer runs).
  const std::vector<Transform> gt = groundTruth();
  const fusion::TrajectoryError e = fusion::trajectoryError(gt, est);
  EXPECT_LT(e.ate_rmse_m, 5e-3);
  EXPECT_LT(e.rpe_rotation_rmse_rad, 1.0 * M_PI / 180);
  // Not trivially small: the identity trajectory is far off.
  const std::vector<Transform> still(gt.size(), Transform::Identity());
  EXPECT_GT(fusion::trajectoryError(gt, still).ate_rmse_m, 0.05);
}

TEST(TrackCli, ReplayWithoutPosesTracksEveryFrame) {
  const fs::path out = scratch() / "replay.json", tum = scratch() / "replay.tum", lut = scratch() / "fc.bin";
  // A small force-closure table (the default one takes minutes to build).
  ASSERT_EQ(run("fc-lut --out " + lut.string() + " --trials 4000 --angles 46 --ratios 100").code, 0);
  // Every frame fused, grasps planned at 5 Hz; without poses the world is the first
  // camera, the bin about 0.5 m in front of it (grasping is not what is tested).
  const CliRun r = run("replay '" + kScene + "&poses=none'" + kFuse + " --fc-lut " + lut.string() +
                       " --bbox -0.15,-0.15,0.35,0.15,0.15,0.65 --integrate all --track icp --out-poses " +
                       tum.string() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = readJson(out);
  ASSERT_TRUE(j.contains("tracking")) << j.dump().substr(0, 400);
  EXPECT_EQ(j["tracking"]["lost_frames"], 0);
  const std::vector<TumPose> poses = readTum(tum);
  const std::vector<Transform> gt = groundTruth();
  ASSERT_EQ(poses.size(), gt.size());
  std::vector<Transform> est;
  for (const auto& p : poses) est.push_back(p.T);
  // Measured 3.7-4.8 mm on seeds 1-4 of this scene (bench/tracking/RESULTS.md); before the
  // windowed half-resolution cast 5.0-7.0 mm on seeds 1-3 (5.7 mm on seed 1, the default).
  EXPECT_LT(fusion::trajectoryError(gt, est).ate_rmse_m, 5e-3);
}

TEST(TrackCli, GivenPosesAreRefined) {
  // The reported poses drift to 10 mm / 1 deg at the last frame (pose_error_*): --track
  // refines from them, and the error against the exact poses goes down.
  const std::string drifting = kScene + "&pose_error_mm=10&pose_error_deg=1";
  const fs::path out = scratch() / "refine.json", tum = scratch() / "refine.tum";
  const CliRun r = run("fuse '" + drifting + "'" + kFuse + " --track icp --out-poses " + tum.string() +
                       " --out-cloud " + (scratch() / "r.ply").string() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = readJson(out);
  EXPECT_EQ(j["poses_given"], true);
  EXPECT_EQ(j["tracking"]["lost_frames"], 0);
  std::vector<Transform> reported, tracked;
  const std::vector<Transform> gt = groundTruth();  // registers the synth: kind
  {
    const auto seq = io::openDataset(drifting);
    for (size_t i = 0; i < seq->size(); ++i) reported.push_back(seq->frame(i).T_W_C);
  }
  for (const auto& p : readTum(tum)) tracked.push_back(p.T);
  ASSERT_EQ(tracked.size(), gt.size());
  const double before = meanSceneError(reported, gt), after = meanSceneError(tracked, gt);
  EXPECT_GT(before, 5e-3);  // the drift is there (a 0..10 mm, 0..1 deg ramp)
  // Measured after / before on seeds 1-4 of this scene: 0.81, 0.66, 0.56, 0.32 (seed 1, the
  // default: 6.3 -> 5.1 mm); before the windowed half-resolution cast 0.66, 0.65, 0.40 on
  // seeds 1-3. The tracking branch's 3.3 mm on seed 1 differed from main's 4.1 mm only by
  // the D435 depth range (0.1-10 m instead of 0.1-2 m): 12 flying pixels beyond 2 m move the
  // automatic box's quantiles and so the voxel lattice (bench/tracking/RESULTS.md).
  EXPECT_LT(after, 0.85 * before) << "before " << before << " after " << after;
}

}  // namespace
