// Hand-eye inputs (pose files, intrinsics, folders) and the repository's real data set.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "probgrasp/calib/calib_data.hpp"
#include "probgrasp/core/error.hpp"
#include "repo_data.hpp"

namespace probgrasp::calib {
namespace {
namespace fs = std::filesystem;

fs::path tmpDir(const std::string& name) {
  const fs::path d = fs::path(PROBGRASP_TEST_TMP) / "calib" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

TEST(PoseFile, AllFormatsGiveTheSameTransform) {
  const auto d = tmpDir("poses");
  // Rotation of 90 deg about z, translation (1, 2, 3).
  write(d / "m.txt", "0 -1 0 1\n1 0 0 2\n0 0 1 3\n0 0 0 1\n");
  write(d / "q.txt", "1, 2, 3, 0, 0, 0.7071067811865476, 0.7071067811865476\n");
  write(d / "aa.txt", "1 2 3 0 0 1.5707963267948966\n");
  write(d / "q.yaml", "x: 1\ny: 2\nz: 3\nqx: 0\nqy: 0\nqz: 0.7071067811865476\nqw: 0.7071067811865476\n");
  write(d / "aa.yaml", "x: 1.0\ny: 2.0\nz: 3.0\nrx: 0\nry: 0\nrz: 1.5707963267948966\n");
  write(d / "mat.yaml", "matrix:\n  - [0, -1, 0, 1]\n  - [1, 0, 0, 2]\n  - [0, 0, 1, 3]\n  - [0, 0, 0, 1]\n");
  Transform expect = Transform::Identity();
  expect.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  expect.translation() = Eigen::Vector3d(1, 2, 3);
  for (const char* f : {"m.txt", "q.txt", "aa.txt", "q.yaml", "aa.yaml", "mat.yaml"}) {
    const Transform t = readPoseFile((d / f).string());
    EXPECT_LT(translationDistance(t, expect), 1e-12) << f;
    EXPECT_LT(rotationAngle(t, expect), 1e-9) << f;
  }
}

TEST(PoseFile, BadInputsAreDataErrors) {
  const auto d = tmpDir("bad_poses");
  write(d / "five.txt", "1 2 3 4 5\n");
  write(d / "zeroq.txt", "1 2 3 0 0 0 0\n");
  write(d / "shear.txt", "1 0.5 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  write(d / "noq.yaml", "x: 1\ny: 2\nz: 3\n");
  write(d / "text.yaml", "x: 1\ny: two\nz: 3\nqx: 0\nqy: 0\nqz: 0\nqw: 1\n");
  for (const char* f : {"five.txt", "zeroq.txt", "shear.txt", "noq.yaml", "text.yaml", "missing.txt"}) {
    try {
      readPoseFile((d / f).string());
      ADD_FAILURE() << f << " accepted";
    } catch (const DataError& e) {
      EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what();  // names the file
    }
  }
}

TEST(CameraIntrinsics, ReadsTopLevelOrNestedAndRejectsMissing) {
  const auto d = tmpDir("intrinsics");
  write(d / "k.yaml",
        "fx: 600\nfy: 601\ncx: 320.5\ncy: 240.5\nwidth: 640\nheight: 480\ndistortion: [0.1, -0.2, 0, 0, 0.01]\n");
  write(d / "nested.yaml", "intrinsics:\n  fx: 550.0\n  fy: 550.0\n  cx: 320.0\n  cy: 240.0\n");
  write(d / "nofx.yaml", "fy: 550\ncx: 320\ncy: 240\n");
  write(d / "neg.yaml", "fx: -550\nfy: 550\ncx: 320\ncy: 240\n");
  const auto k = readCameraIntrinsics((d / "k.yaml").string());
  EXPECT_DOUBLE_EQ(k.k.fy, 601);
  EXPECT_EQ(k.k.width, 640);
  ASSERT_EQ(k.distortion.size(), 5u);
  EXPECT_DOUBLE_EQ(readCameraIntrinsics((d / "nested.yaml").string()).k.fx, 550);
  EXPECT_THROW(readCameraIntrinsics((d / "nofx.yaml").string()), DataError);
  EXPECT_THROW(readCameraIntrinsics((d / "neg.yaml").string()), DataError);
}

TEST(CalibrationFolder, SameStemPairsAndMissingPose) {
  const auto d = tmpDir("folder");
  write(d / "a.png", "x");
  write(d / "a.txt", "0 0 0 0 0 0 1\n");
  write(d / "b.png", "x");
  write(d / "b.yaml", "x: 0\ny: 0\nz: 0\nqx: 0\nqy: 0\nqz: 0\nqw: 1\n");
  const auto pairs = listCalibrationPairs(d.string());
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(fs::path(pairs[1].pose).filename(), "b.yaml");
  write(d / "c.png", "x");
  EXPECT_THROW(listCalibrationPairs(d.string()), DataError);
  EXPECT_THROW(listCalibrationPairs((d / "nope").string()), DataError);
  const auto e = tmpDir("cal_data");
  write(e / "cal_data.yaml", "data:\n  - pose: p.yaml\n    image: i.png\n");
  EXPECT_THROW(listCalibrationPairs(e.string()), DataError);  // listed files absent
}

TEST(CalibrationFolder, UnreadableImagesAreDataErrors) {
  const auto d = tmpDir("broken_images");
  for (const char* s : {"a", "b", "c"}) {
    write(d / (std::string(s) + ".png"), "not a png");
    write(d / (std::string(s) + ".txt"), "0 0 0 0 0 0 1\n");
  }
  CameraCalibration cam;
  cam.k.fx = cam.k.fy = 550, cam.k.cx = 320, cam.k.cy = 240;
  EXPECT_THROW(calibrateHandEyeFromDirectory(d.string(), parseTargetSpec("chessboard:9x6:0.02"), cam, {}), DataError);
}

TEST(RealHandEyeSet, MeetsTheOriginProjectsAcceptance) {
  const fs::path dir = probgrasp::test_support::repoPath("datasets/handeye/industrial_calibration_10x10");
  // The set's own intrinsics file (its README's nominal values) agrees with cal_data.yaml's.
  const auto cam = readCameraIntrinsics(
      probgrasp::test_support::repoPath("datasets/handeye/industrial_calibration_10x10/intrinsics.yaml").string());
  const auto listed = readCameraIntrinsics((dir / "cal_data.yaml").string());
  for (auto [got, want] : {std::pair{cam.k.fx, listed.k.fx}, std::pair{cam.k.fy, listed.k.fy},
                           std::pair{cam.k.cx, listed.k.cx}, std::pair{cam.k.cy, listed.k.cy}})
    EXPECT_EQ(got, want);
  EXPECT_EQ(cam.k.fx, 550.0);
  EXPECT_EQ(cam.k.cy, 240.0);
  EXPECT_EQ(cam.k.width, 640);
  EXPECT_EQ(cam.k.height, 480);
  EXPECT_TRUE(cam.distortion.empty());
  const auto run = calibrateHandEyeFromDirectory(dir.string(), parseTargetSpec("mcircles:10x10:0.0254"), cam, {});
  const auto& r = run.result;
  EXPECT_TRUE(run.rejected.empty());
  EXPECT_EQ(r.images.size(), 15u);
  // industrial_calibration's own test: sqrt(final cost / residuals) < 1.5 px, mean PnP
  // position difference < 2 cm, orientation < 3 deg. Its cost metric is half the per-point
  // RMS; the per-point RMS itself stays near 2.3 px with the nominal intrinsics.
  EXPECT_LT(r.sqrt_cost_per_residual_px, 1.5);
  EXPECT_NEAR(r.sqrt_cost_per_residual_px, 0.5 * r.rms_px, 1e-12);
  EXPECT_LT(r.rms_px, 3.0);
  EXPECT_LT(r.mean_position_diff_m, 0.02);
  EXPECT_LT(r.mean_orientation_diff_deg, 3.0);
}

}  // namespace
}  // namespace probgrasp::calib
