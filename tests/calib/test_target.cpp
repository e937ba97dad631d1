// Target specs and detection on rendered images (exact projection of a known pose), plus
// the modified circle grid detector on the repository's industrial_calibration images.
#include <filesystem>
#include <functional>

#include <gtest/gtest.h>

#include "probgrasp/calib/target.hpp"
#include "probgrasp/core/error.hpp"
#include "repo_data.hpp"
#include "synthetic_views.hpp"

namespace probgrasp::calib {
namespace {

// Renders the plane z = 0 of the target frame: dark(x, y) in metres, white elsewhere,
// 4x4 supersampled, by inverting the plane-to-image homography at every sub-pixel.
GrayImage render(const Transform& T_C_T, const std::function<bool(double, double)>& dark,
                 const std::function<bool(double, double)>& on_board) {
  const auto k = test::testIntrinsics();
  Eigen::Matrix3d H;
  H.col(0) = T_C_T.linear().col(0), H.col(1) = T_C_T.linear().col(1), H.col(2) = T_C_T.translation();
  const Eigen::Matrix3d Hinv = (k.K() * H).inverse();
  GrayImage img(k.width, k.height);
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      double sum = 0;
      for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b) {
          const Eigen::Vector3d p = Hinv * Eigen::Vector3d(u - 0.375 + 0.25 * a, v - 0.375 + 0.25 * b, 1.0);
          const double x = p.x() / p.z(), y = p.y() / p.z();
          sum += !on_board(x, y) ? 90 : dark(x, y) ? 20 : 235;
        }
      img(u, v) = static_cast<std::uint8_t>(sum / 16);
    }
  return img;
}

std::vector<Eigen::Vector2d> projectModel(const std::vector<Eigen::Vector3d>& model, const Transform& T_C_T) {
  const auto k = test::testIntrinsics();
  std::vector<Eigen::Vector2d> out;
  for (const auto& p : model) {
    const Eigen::Vector3d c = T_C_T * p;
    out.emplace_back(k.fx * c.x() / c.z() + k.cx, k.fy * c.y() / c.z() + k.cy);
  }
  return out;
}

double maxError(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b, bool reversed = false) {
  double e = 0;
  for (size_t i = 0; i < a.size(); ++i) e = std::max(e, (a[i] - b[reversed ? b.size() - 1 - i : i]).norm());
  return e;
}

// A camera 0.5 m in front of the grid centre, tilted by `tilt` and rolled by `roll`.
Transform viewOf(const Eigen::Vector3d& centre, double tilt, double azimuth, double roll, double dist = 0.5) {
  const Eigen::Vector3d eye = centre + dist * Eigen::Vector3d(std::sin(tilt) * std::cos(azimuth),
                                                              std::sin(tilt) * std::sin(azimuth), std::cos(tilt));
  return test::lookAt(eye, centre, roll).inverse();
}

TEST(TargetSpec, ParsesAndRejects) {
  const auto s = parseTargetSpec("chessboard:9x6:0.0236");
  EXPECT_EQ(s.type, TargetType::Chessboard);
  EXPECT_EQ(s.cols, 9);
  EXPECT_EQ(s.rows, 6);
  EXPECT_DOUBLE_EQ(s.spacing_m, 0.0236);
  const auto c = parseTargetSpec("charuco:5x7:0.04:0.03:DICT_4X4_50");
  EXPECT_EQ(c.dictionary, "DICT_4X4_50");
  EXPECT_DOUBLE_EQ(c.marker_m, 0.03);
  for (const char* bad :
       {"chessboard", "chessboard:9x6", "square:9x6:0.02", "chessboard:9:0.02", "chessboard:9x6:-1",
        "chessboard:9x6:abc", "chessboard:1x6:0.02", "charuco:5x7:0.04", "charuco:5x7:0.04:0.05", "circles:4x4:0.02:7"})
    EXPECT_THROW(parseTargetSpec(bad), UsageError) << bad;
}

TEST(TargetSpec, ModelPointLayouts) {
  const auto grid = targetPoints(parseTargetSpec("mcircles:4x3:0.02"));
  ASSERT_EQ(grid.size(), 12u);
  EXPECT_TRUE(grid[5].isApprox(Eigen::Vector3d(0.02, 0.02, 0)));  // k = j * 4 + i
  const auto asym = targetPoints(parseTargetSpec("acircles:4x11:0.01"));
  ASSERT_EQ(asym.size(), 44u);
  EXPECT_TRUE(asym[4 + 3].isApprox(Eigen::Vector3d(0.07, 0.01, 0)));  // row 1 shifted by s
  const auto charuco = targetPoints(parseTargetSpec("charuco:5x7:0.04:0.03"));
  ASSERT_EQ(charuco.size(), 24u);  // (5-1) x (7-1) inner corners
  EXPECT_TRUE(charuco[0].isApprox(Eigen::Vector3d(0.04, 0.04, 0)));
}

TEST(TargetDetection, ModifiedCircleGridOriginAtEnlargedDot) {
  const auto spec = parseTargetSpec("mcircles:10x10:0.0254");
  const double s = spec.spacing_m;
  auto dark = [&](double x, double y) {
    const double i = std::round(x / s), j = std::round(y / s);
    if (i < 0 || j < 0 || i > 9 || j > 9) return false;
    const double r = (i == 0 && j == 0) ? 0.4 * s : 0.2 * s;
    return std::hypot(x - i * s, y - j * s) < r;
  };
  auto board = [&](double x, double y) { return x > -2 * s && y > -2 * s && x < 11 * s && y < 11 * s; };
  const auto model = targetPoints(spec);
  const Eigen::Vector3d centre(4.5 * s, 4.5 * s, 0);
  // Rolls of 0, 90, 180 and 270 degrees (plus tilt): the order must follow the big dot.
  for (double roll : {0.1, M_PI / 2 + 0.1, M_PI + 0.1, 3 * M_PI / 2 + 0.1}) {
    const Transform T_C_T = viewOf(centre, 0.3, 0.7, roll);
    const auto det = detectTarget(spec, render(T_C_T, dark, board));
    ASSERT_TRUE(det.has_value()) << "roll " << roll;
    ASSERT_EQ(det->image_points.size(), 100u);
    EXPECT_LT(maxError(det->image_points, projectModel(det->object_points, T_C_T)), 0.5) << "roll " << roll;
  }
}

TEST(TargetDetection, ModifiedCircleGridWithoutBigDotIsNotFound) {
  const auto spec = parseTargetSpec("mcircles:10x10:0.0254");
  const double s = spec.spacing_m;
  auto dark = [&](double x, double y) {
    const double i = std::round(x / s), j = std::round(y / s);
    return i >= 0 && j >= 0 && i <= 9 && j <= 9 && std::hypot(x - i * s, y - j * s) < 0.2 * s;
  };
  auto board = [&](double x, double y) { return x > -2 * s && y > -2 * s && x < 11 * s && y < 11 * s; };
  EXPECT_FALSE(detectTarget(spec, render(viewOf({4.5 * s, 4.5 * s, 0}, 0.2, 0, 0.1), dark, board)).has_value());
}

TEST(TargetDetection, ChessboardCornersMatchProjection) {
  const auto spec = parseTargetSpec("chessboard:7x5:0.03");
  const double s = spec.spacing_m;
  // Inner corners at (i s, j s); squares from -s to 7 s in x, -s to 5 s in y.
  auto dark = [&](double x, double y) {
    const int i = static_cast<int>(std::floor(x / s)), j = static_cast<int>(std::floor(y / s));
    return ((i + j) % 2 + 2) % 2 == 0;
  };
  auto board = [&](double x, double y) { return x >= -s && y >= -s && x <= 7 * s && y <= 5 * s; };
  const auto model = targetPoints(spec);
  const Transform T_C_T = viewOf({3 * s, 2 * s, 0}, 0.35, 1.2, 0.2);
  const auto det = detectTarget(spec, render(T_C_T, dark, board));
  ASSERT_TRUE(det.has_value());
  ASSERT_EQ(det->image_points.size(), 35u);
  const auto proj = projectModel(model, T_C_T);
  // OpenCV may start from either end of a chessboard: accept the model order or its reverse.
  EXPECT_LT(std::min(maxError(det->image_points, proj), maxError(det->image_points, proj, true)), 0.3);
}

TEST(TargetDetection, SymmetricCircleGridMatchesProjection) {
  const auto spec = parseTargetSpec("circles:6x4:0.03");
  const double s = spec.spacing_m;
  auto dark = [&](double x, double y) {
    const double i = std::round(x / s), j = std::round(y / s);
    return i >= 0 && j >= 0 && i <= 5 && j <= 3 && std::hypot(x - i * s, y - j * s) < 0.25 * s;
  };
  auto board = [&](double x, double y) { return x > -2 * s && y > -2 * s && x < 7 * s && y < 5 * s; };
  const Transform T_C_T = viewOf({2.5 * s, 1.5 * s, 0}, 0.3, 0.4, 0.05);
  const auto det = detectTarget(spec, render(T_C_T, dark, board));
  ASSERT_TRUE(det.has_value());
  const auto proj = projectModel(targetPoints(spec), T_C_T);
  EXPECT_LT(std::min(maxError(det->image_points, proj), maxError(det->image_points, proj, true)), 0.5);
}

TEST(TargetDetection, BlankImageFindsNothing) {
  GrayImage blank(640, 480, 128);
  for (const char* spec : {"chessboard:9x6:0.02", "circles:4x4:0.02", "acircles:4x11:0.02", "mcircles:10x10:0.0254"})
    EXPECT_FALSE(detectTarget(parseTargetSpec(spec), blank).has_value()) << spec;
  EXPECT_FALSE(detectTarget(parseTargetSpec("chessboard:9x6:0.02"), GrayImage{}).has_value());
}

TEST(TargetDetection, UnreadableImageIsDataError) { EXPECT_THROW(readGrayImage("/nonexistent/image.png"), DataError); }

TEST(TargetDetection, IndustrialCalibrationImages) {
  const std::filesystem::path dir =
      probgrasp::test_support::repoPath("datasets/handeye/industrial_calibration_10x10/images");
  const auto spec = parseTargetSpec("mcircles:10x10:0.0254");
  int found = 0;
  for (int i = 0; i < 15; ++i) {
    const auto img = readGrayImage((dir / (std::to_string(i) + ".png")).string());
    const auto det = detectTarget(spec, img);
    if (!det) continue;
    ++found;
    ASSERT_EQ(det->image_points.size(), 100u);
    // Neighbouring model points must be neighbouring dots (about 12-25 px apart in these views).
    for (int j = 0; j < 10; ++j)
      for (int c = 0; c + 1 < 10; ++c) {
        const double d = (det->image_points[static_cast<size_t>(j * 10 + c + 1)] -
                          det->image_points[static_cast<size_t>(j * 10 + c)])
                             .norm();
        EXPECT_GT(d, 5.0);
        EXPECT_LT(d, 40.0);
      }
  }
  EXPECT_EQ(found, 15);
}

}  // namespace
}  // namespace probgrasp::calib
