#include <cmath>
#include <limits>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "io_test_util.hpp"
#include "probgrasp/io/depth_png.hpp"

using namespace probgrasp;
using namespace probgrasp::io;
using probgrasp::test::expectError;

TEST(DepthPng, WritesRoundedCountsAndReadsMetres) {
  const auto dir = probgrasp::test::scratch();
  const double unit = 3.125e-5;  // ROBI Ensenso: 0.03125 mm per count
  DepthImage d(5, 3, 0.0f);
  for (int v = 0; v < 3; ++v)
    for (int u = 0; u < 5; ++u) d(u, v) = static_cast<float>(0.4 + 0.01 * u + 0.1 * v + 1e-6);
  d(0, 0) = 0.0f;
  const auto path = (dir / "d.png").string();
  EXPECT_EQ(writeDepthPng(d, path, unit), 0u);
  // Independent check of the stored counts with OpenCV directly.
  const cv::Mat raw = cv::imread(path, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(raw.type(), CV_16UC1);
  for (int v = 0; v < 3; ++v)
    for (int u = 0; u < 5; ++u)
      EXPECT_EQ(raw.at<std::uint16_t>(v, u),
                static_cast<std::uint16_t>(std::lround(static_cast<double>(d(u, v)) / unit)));
  const DepthImage back = readDepthPng(path, unit, 5, 3);
  for (int v = 0; v < 3; ++v)
    for (int u = 0; u < 5; ++u) {
      EXPECT_NEAR(back(u, v), d(u, v), unit / 2 + 1e-7);
      EXPECT_FLOAT_EQ(back(u, v), static_cast<float>(raw.at<std::uint16_t>(v, u) * unit));
    }
  EXPECT_EQ(back(0, 0), 0.0f);
}

TEST(DepthPng, OutOfRangeBecomesInvalidAndIsCounted) {
  const auto dir = probgrasp::test::scratch();
  DepthImage d(4, 1, 1.0f);
  d(0, 0) = 70.0f;                                    // 70000 counts of 1 mm: beyond 16 bits
  d(1, 0) = std::numeric_limits<float>::quiet_NaN();  // invalid input stays invalid, not counted
  d(2, 0) = -1.0f;
  d(3, 0) = 0.0002f;  // rounds to 0 counts: lost
  const auto path = (dir / "d.png").string();
  EXPECT_EQ(writeDepthPng(d, path, 1e-3), 2u);
  const DepthImage back = readDepthPng(path, 1e-3);
  for (int u = 0; u < 4; ++u) EXPECT_EQ(back(u, 0), 0.0f);
}

TEST(DepthPng, SameInputSameBytes) {
  const auto dir = probgrasp::test::scratch();
  DepthImage d(16, 9, 0.5f);
  d(3, 4) = 0.75f;
  writeDepthPng(d, (dir / "a.png").string(), 1e-4);
  writeDepthPng(d, (dir / "b.png").string(), 1e-4);
  EXPECT_EQ(probgrasp::test::readBytes(dir / "a.png"), probgrasp::test::readBytes(dir / "b.png"));
}

TEST(DepthPng, BadFilesNameTheFile) {
  const auto dir = probgrasp::test::scratch();
  const std::string missing = (dir / "missing.png").string();
  expectError<DataError>([&] { readDepthPng(missing, 1e-3); }, {missing, "not found"});

  const std::string corrupt = (dir / "corrupt.png").string();
  probgrasp::test::writeText(corrupt, "\x89PNG\r\n\x1a\nthis is not a png at all");
  expectError<DataError>([&] { readDepthPng(corrupt, 1e-3); }, {corrupt, "decode"});

  const std::string eight = (dir / "eight.png").string();
  cv::imwrite(eight, cv::Mat(3, 4, CV_8UC1, cv::Scalar(7)));
  expectError<DataError>([&] { readDepthPng(eight, 1e-3); }, {eight, "bit depth", "8-bit"});

  const std::string rgb = (dir / "rgb.png").string();
  cv::imwrite(rgb, cv::Mat(3, 4, CV_16UC3, cv::Scalar(7, 8, 9)));
  expectError<DataError>([&] { readDepthPng(rgb, 1e-3); }, {rgb, "channels", "3"});

  const std::string ok = (dir / "ok.png").string();
  cv::imwrite(ok, cv::Mat(3, 4, CV_16UC1, cv::Scalar(1000)));
  EXPECT_NO_THROW(readDepthPng(ok, 1e-3, 4, 3));
  expectError<DataError>([&] { readDepthPng(ok, 1e-3, 8, 6); }, {ok, "size", "4x3", "8x6"});
  expectError<DataError>([&] { readDepthPng(ok, 0.0); }, {ok, "depth_unit_m"});
}
