// Calibration target specs, model points and detection (OpenCV calib3d / features2d / aruco).
#include "probgrasp/calib/target.hpp"

#include <array>
#include <cmath>
#include <map>
#include <sstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#ifdef PROBGRASP_HAS_ARUCO
#include <opencv2/aruco/charuco.hpp>
#endif

#include "probgrasp/core/error.hpp"

namespace probgrasp::calib {
namespace {

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string item;
  std::istringstream in(s);
  while (std::getline(in, item, sep)) out.push_back(item);
  if (!s.empty() && s.back() == sep) out.emplace_back();
  return out;
}

double parsePositive(const std::string& text, const std::string& option, const std::string& what) {
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || !std::isfinite(v) || v <= 0)
    throwUsageError(option, what + " must be a positive number [m], got '" + text + "'");
  return v;
}

#ifdef PROBGRASP_HAS_ARUCO
const std::map<std::string, int>& arucoDictionaries() {
  static const std::map<std::string, int> d = {{"DICT_4X4_50", cv::aruco::DICT_4X4_50},
                                               {"DICT_4X4_100", cv::aruco::DICT_4X4_100},
                                               {"DICT_4X4_250", cv::aruco::DICT_4X4_250},
                                               {"DICT_4X4_1000", cv::aruco::DICT_4X4_1000},
                                               {"DICT_5X5_50", cv::aruco::DICT_5X5_50},
                                               {"DICT_5X5_100", cv::aruco::DICT_5X5_100},
                                               {"DICT_5X5_250", cv::aruco::DICT_5X5_250},
                                               {"DICT_5X5_1000", cv::aruco::DICT_5X5_1000},
                                               {"DICT_6X6_50", cv::aruco::DICT_6X6_50},
                                               {"DICT_6X6_100", cv::aruco::DICT_6X6_100},
                                               {"DICT_6X6_250", cv::aruco::DICT_6X6_250},
                                               {"DICT_6X6_1000", cv::aruco::DICT_6X6_1000},
                                               {"DICT_7X7_50", cv::aruco::DICT_7X7_50},
                                               {"DICT_7X7_100", cv::aruco::DICT_7X7_100},
                                               {"DICT_7X7_250", cv::aruco::DICT_7X7_250},
                                               {"DICT_7X7_1000", cv::aruco::DICT_7X7_1000},
                                               {"DICT_ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL}};
  return d;
}

cv::Ptr<cv::aruco::CharucoBoard> makeBoard(const TargetSpec& spec) {
  auto dict = cv::aruco::getPredefinedDictionary(arucoDictionaries().at(spec.dictionary));
  return cv::aruco::CharucoBoard::create(spec.cols, spec.rows, static_cast<float>(spec.spacing_m),
                                         static_cast<float>(spec.marker_m), dict);
}
#endif

cv::Mat asMat(const GrayImage& gray) {
  return cv::Mat(gray.height(), gray.width(), CV_8UC1, const_cast<std::uint8_t*>(gray.data()));
}

// Blob detector for the modified circle grid: the values of industrial_calibration's
// cal_data.yaml (dark dots, area 25-5000 px^2, convexity >= 0.95).
cv::Ptr<cv::SimpleBlobDetector> modifiedGridBlobDetector() {
  cv::SimpleBlobDetector::Params p;
  p.minThreshold = 20;
  p.maxThreshold = 220;
  p.thresholdStep = 10;
  p.minRepeatability = 3;
  p.minDistBetweenBlobs = 5;
  p.filterByColor = true;
  p.blobColor = 0;
  p.filterByArea = true;
  p.minArea = 25;
  p.maxArea = 5000;
  p.filterByCircularity = false;
  p.filterByInertia = false;
  p.filterByConvexity = true;
  p.minConvexity = 0.95f;
  p.maxConvexity = 1e9f;
  return cv::SimpleBlobDetector::create(p);
}

TargetDetection withModel(const TargetSpec& spec, const std::vector<cv::Point2f>& pts) {
  TargetDetection d;
  d.object_points = targetPoints(spec);
  for (const auto& p : pts) d.image_points.emplace_back(p.x, p.y);
  return d;
}

// Grids without an origin marker (chessboard, symmetric circles) come back from OpenCV
// starting at any corner. Flip the rows when needed so that the labelling is right-handed
// with z towards the camera (x right, y up in the image: cross(x, y) < 0); the remaining
// 180 deg ambiguity is the target's own symmetry (keep views within +-90 deg of roll).
std::vector<cv::Point2f> canonicalHandedness(std::vector<cv::Point2f> pts, int cols, int rows) {
  const cv::Point2f o = pts[0], x = pts[static_cast<size_t>(cols - 1)] - o,
                    y = pts[static_cast<size_t>((rows - 1) * cols)] - o;
  if (x.x * y.y - x.y * y.x < 0) return pts;
  std::vector<cv::Point2f> flipped;
  for (int j = rows - 1; j >= 0; --j)
    for (int i = 0; i < cols; ++i) flipped.push_back(pts[static_cast<size_t>(j * cols + i)]);
  return flipped;
}

// Orders a rows x cols grid found by findCirclesGrid so that the enlarged dot is model
// point 0; for square grids the labelling with z towards the camera is chosen.
std::optional<TargetDetection> orderModifiedGrid(const TargetSpec& spec, const std::vector<cv::Point2f>& grid,
                                                 const std::vector<cv::KeyPoint>& blobs) {
  const int rows = spec.rows, cols = spec.cols;
  auto at = [&](int r, int c) { return grid[static_cast<size_t>(r * cols + c)]; };
  auto sizeNear = [&](const cv::Point2f& p) {
    double best = 1e18, size = 0;
    for (const auto& b : blobs) {
      const double d = cv::norm(b.pt - p);
      if (d < best) best = d, size = b.size;
    }
    return size;
  };
  // The enlarged dot: the largest of the four corners, clearly larger than the others.
  const std::array<std::pair<int, int>, 4> corners{{{0, 0}, {0, cols - 1}, {rows - 1, 0}, {rows - 1, cols - 1}}};
  int best = -1;
  double best_size = 0, second = 0;
  for (int i = 0; i < 4; ++i) {
    const double s = sizeNear(at(corners[i].first, corners[i].second));
    if (s > best_size)
      second = best_size, best_size = s, best = i;
    else if (s > second)
      second = s;
  }
  if (best < 0 || best_size < 1.2 * second) return std::nullopt;
  const auto [r0, c0] = corners[best];
  struct Labelling {
    bool transpose, flip_r, flip_c;
  };
  std::vector<Labelling> candidates;
  for (int t = 0; t < (rows == cols ? 2 : 1); ++t) candidates.push_back({t == 1, r0 != 0, c0 != 0});
  auto pointAt = [&](const Labelling& l, int i, int j) {  // model (i along x, j along y)
    int r = l.transpose ? i : j, c = l.transpose ? j : i;
    if (l.flip_r) r = rows - 1 - r;
    if (l.flip_c) c = cols - 1 - c;
    return at(r, c);
  };
  const int nx = cols, ny = rows;
  const Labelling* chosen = &candidates[0];
  if (candidates.size() == 2) {
    for (const auto& l : candidates) {
      const cv::Point2f o = pointAt(l, 0, 0), x = pointAt(l, nx - 1, 0) - o, y = pointAt(l, 0, ny - 1) - o;
      // Target z towards the camera <=> x right, y up in the image: cross(x, y) < 0.
      if (x.x * y.y - x.y * y.x < 0) chosen = &l;
    }
  }
  std::vector<cv::Point2f> ordered;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) ordered.push_back(pointAt(*chosen, i, j));
  return withModel(spec, ordered);
}

}  // namespace

TargetSpec parseTargetSpec(const std::string& text, const std::string& option) {
  const auto parts = split(text, ':');
  if (parts.size() < 3)
    throwUsageError(option, "'" + text + "': expected TYPE:COLSxROWS:SPACING_M (e.g. chessboard:9x6:0.0236)");
  TargetSpec s;
  s.text = text;
  const std::string& type = parts[0];
  if (type == "chessboard")
    s.type = TargetType::Chessboard;
  else if (type == "circles")
    s.type = TargetType::Circles;
  else if (type == "acircles")
    s.type = TargetType::AsymmetricCircles;
  else if (type == "mcircles")
    s.type = TargetType::ModifiedCircles;
  else if (type == "charuco")
    s.type = TargetType::Charuco;
  else
    throwUsageError(option, "'" + type + "': unknown target type (chessboard|circles|acircles|mcircles|charuco)");
  const auto dims = split(parts[1], 'x');
  int c = 0, r = 0;
  char extra = 0;
  if (dims.size() != 2 || std::sscanf(parts[1].c_str(), "%dx%d%c", &c, &r, &extra) != 2 || c < 2 || r < 2)
    throwUsageError(option, "'" + parts[1] + "': expected COLSxROWS, both >= 2");
  s.cols = c;
  s.rows = r;
  s.spacing_m = parsePositive(parts[2], option, "spacing");
  if (s.type == TargetType::Charuco) {
    if (parts.size() < 4 || parts.size() > 5)
      throwUsageError(option, "charuco: expected charuco:COLSxROWS:SQUARE_M:MARKER_M[:DICT]");
    s.marker_m = parsePositive(parts[3], option, "marker side");
    if (s.marker_m >= s.spacing_m) throwUsageError(option, "charuco: marker side must be smaller than the square");
    s.dictionary = parts.size() == 5 ? parts[4] : "DICT_5X5_100";
#ifdef PROBGRASP_HAS_ARUCO
    if (!arucoDictionaries().count(s.dictionary))
      throwUsageError(option, "charuco: unknown dictionary '" + s.dictionary + "'");
#endif
  } else if (parts.size() != 3) {
    throwUsageError(option, "'" + text + "': too many fields");
  }
  if (s.type == TargetType::ModifiedCircles && (s.cols < 3 || s.rows < 3))
    throwUsageError(option, "mcircles needs at least 3x3 dots");
  return s;
}

std::vector<Eigen::Vector3d> targetPoints(const TargetSpec& spec) {
  std::vector<Eigen::Vector3d> pts;
  const double s = spec.spacing_m;
  switch (spec.type) {
    case TargetType::AsymmetricCircles:
      for (int j = 0; j < spec.rows; ++j)
        for (int i = 0; i < spec.cols; ++i) pts.emplace_back((2 * i + j % 2) * s, j * s, 0.0);
      break;
    case TargetType::Charuco:  // inner corners of the COLSxROWS squares (OpenCV's chessboardCorners)
      for (int j = 0; j < spec.rows - 1; ++j)
        for (int i = 0; i < spec.cols - 1; ++i) pts.emplace_back((i + 1) * s, (j + 1) * s, 0.0);
      break;
    default:
      for (int j = 0; j < spec.rows; ++j)
        for (int i = 0; i < spec.cols; ++i) pts.emplace_back(i * s, j * s, 0.0);
  }
  return pts;
}

bool targetTypeAvailable(TargetType type) {
#ifdef PROBGRASP_HAS_ARUCO
  (void)type;
  return true;
#else
  return type != TargetType::Charuco;
#endif
}

std::optional<TargetDetection> detectTarget(const TargetSpec& spec, const GrayImage& gray) {
  if (gray.empty()) return std::nullopt;
  const cv::Mat img = asMat(gray);
  const cv::Size pattern(spec.cols, spec.rows);
  std::vector<cv::Point2f> pts;
  switch (spec.type) {
    case TargetType::Chessboard: {
      if (!cv::findChessboardCorners(img, pattern, pts, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
        return std::nullopt;
      cv::cornerSubPix(img, pts, cv::Size(5, 5), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3));
      return withModel(spec, canonicalHandedness(pts, spec.cols, spec.rows));
    }
    case TargetType::Circles:
      if (!cv::findCirclesGrid(img, pattern, pts, cv::CALIB_CB_SYMMETRIC_GRID) &&
          !cv::findCirclesGrid(img, pattern, pts, cv::CALIB_CB_SYMMETRIC_GRID | cv::CALIB_CB_CLUSTERING))
        return std::nullopt;
      return withModel(spec, canonicalHandedness(pts, spec.cols, spec.rows));
    case TargetType::AsymmetricCircles:
      if (!cv::findCirclesGrid(img, pattern, pts, cv::CALIB_CB_ASYMMETRIC_GRID)) return std::nullopt;
      return withModel(spec, pts);
    case TargetType::ModifiedCircles: {
      auto detector = modifiedGridBlobDetector();
      if (!cv::findCirclesGrid(img, pattern, pts, cv::CALIB_CB_SYMMETRIC_GRID | cv::CALIB_CB_CLUSTERING, detector))
        if (!cv::findCirclesGrid(img, pattern, pts, cv::CALIB_CB_SYMMETRIC_GRID, detector)) return std::nullopt;
      std::vector<cv::KeyPoint> blobs;
      detector->detect(img, blobs);
      return orderModifiedGrid(spec, pts, blobs);
    }
    case TargetType::Charuco: {
#ifdef PROBGRASP_HAS_ARUCO
      auto board = makeBoard(spec);
      std::vector<std::vector<cv::Point2f>> marker_corners;
      std::vector<int> marker_ids;
      cv::aruco::detectMarkers(img, board->dictionary, marker_corners, marker_ids);
      if (marker_ids.empty()) return std::nullopt;
      std::vector<cv::Point2f> corners;
      std::vector<int> ids;
      cv::aruco::interpolateCornersCharuco(marker_corners, marker_ids, img, board, corners, ids);
      if (ids.size() < 6) return std::nullopt;  // too few for a stable PnP
      TargetDetection d;
      const auto model = targetPoints(spec);
      for (size_t i = 0; i < ids.size(); ++i) {
        d.image_points.emplace_back(corners[i].x, corners[i].y);
        d.object_points.push_back(model.at(static_cast<size_t>(ids[i])));
      }
      return d;
#else
      throwUsageError("target", "charuco: this build has no OpenCV aruco module");
#endif
    }
  }
  return std::nullopt;
}

GrayImage readGrayImage(const std::string& path) {
  const cv::Mat m = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (m.empty()) throwDataError(path, "", "cannot read image");
  GrayImage g(m.cols, m.rows);
  for (int v = 0; v < m.rows; ++v)
    for (int u = 0; u < m.cols; ++u) g(u, v) = m.at<std::uint8_t>(v, u);
  return g;
}

}  // namespace probgrasp::calib
