// `dir:` flavour TUM RGB-D (Sturm et al. 2012): depth.txt ("timestamp file" per line, #
// comments), groundtruth.txt ("timestamp tx ty tz qx qy qz qw", camera optical centre in
// world, metres), depth PNGs with 5000 counts per metre. Each depth frame takes the
// ground-truth pose with the nearest timestamp if it is within max_dt_s (default 0.02 s,
// as the benchmark's associate.py); frames without one are dropped (counted in
// metadata.extra["dropped_frames"]). Intrinsics: ?fx=&fy=&cx=&cy= [px], else the
// published calibration of the Freiburg camera named by ?freiburg=1|2|3 or by the folder
// name (rgbd_dataset_freiburgN_...). The depth images are registered to the colour
// camera, so the colour camera's intrinsics apply.
#include <algorithm>
#include <regex>
#include <sstream>

#include <nlohmann/json.hpp>

#include "file_util.hpp"
#include "list_sequence.hpp"
#include "probgrasp/core/error.hpp"

namespace fs = std::filesystem;

namespace probgrasp::io::detail {
namespace {

// TUM RGB-D "File Formats / Intrinsic Camera Calibration of the Kinect" (colour camera,
// to which the depth images are registered): fx fy cx cy [px].
struct Freiburg {
  double fx, fy, cx, cy;
};
constexpr Freiburg kFreiburg[3] = {
    {517.3, 516.5, 318.6, 255.3}, {520.9, 521.0, 325.1, 249.7}, {535.4, 539.2, 320.1, 247.6}};
constexpr double kTumDepthUnitM = 1.0 / 5000.0;  // 5000 counts per metre

std::vector<std::vector<std::string>> tokens(const fs::path& path) {
  std::vector<std::vector<std::string>> out;
  for (const auto& line : readLines(path, true)) {
    std::istringstream ss(line);
    std::vector<std::string> t;
    std::string s;
    while (ss >> s) t.push_back(s);
    out.push_back(t);
  }
  return out;
}

}  // namespace

std::unique_ptr<Sequence> openTumDirectory(const DatasetSpec& spec) {
  spec.allowOnly({"format", "fx", "fy", "cx", "cy", "freiburg", "max_dt_s"});
  const fs::path dir(spec.path);
  const double max_dt = spec.getDouble("max_dt_s", 0.02);
  if (max_dt < 0) throw UsageError("dataset spec '" + spec.text + "': max_dt_s: must be non-negative [s]");

  Intrinsics k;
  k.depth_unit_m = kTumDepthUnitM;
  std::string k_source = "spec parameters";
  if (!intrinsicsFromSpec(spec, k)) {
    int fr = spec.getInt("freiburg", 0);
    if (spec.has("freiburg") && (fr < 1 || fr > 3))
      throw UsageError("dataset spec '" + spec.text + "': freiburg: " + spec.get("freiburg") +
                       " is not a TUM camera (expected 1, 2 or 3)");
    if (!spec.has("freiburg")) {
      std::smatch m;
      const std::string name = fs::absolute(dir).lexically_normal().filename().string();
      static const std::regex re("(?:freiburg|fr)([123])");
      if (std::regex_search(name, m, re)) fr = std::stoi(m[1].str());
    }
    if (fr < 1 || fr > 3)
      throw UsageError(
          "dataset spec '" + spec.text +
          "': TUM intrinsics unknown: the folder name names no freiburg1/2/3 camera; give ?freiburg=1|2|3 or "
          "?fx=&fy=&cx=&cy= [px]");
    const Freiburg& f = kFreiburg[fr - 1];
    k.fx = f.fx;
    k.fy = f.fy;
    k.cx = f.cx;
    k.cy = f.cy;
    k_source = "TUM Freiburg " + std::to_string(fr) + " published calibration";
  }

  // Ground truth, sorted by time.
  const fs::path gt_path = dir / "groundtruth.txt";
  std::vector<std::pair<double, Transform>> gt;
  {
    const auto rows = tokens(gt_path);
    for (size_t i = 0; i < rows.size(); ++i) {
      const std::string field = "line " + std::to_string(i + 1);
      if (rows[i].size() != 8)
        throwDataError(gt_path.string(), field,
                       "expected 'timestamp tx ty tz qx qy qz qw', got " + std::to_string(rows[i].size()) + " values");
      double v[8];
      for (int c = 0; c < 8; ++c) v[c] = parseNumber(rows[i][static_cast<size_t>(c)], gt_path.string(), field);
      if (!std::isfinite(v[0])) throwDataError(gt_path.string(), field, "timestamp is not finite");
      gt.emplace_back(v[0],
                      transformFromXyzQuat({v[1], v[2], v[3]}, {v[4], v[5], v[6], v[7]}, gt_path.string(), field));
    }
    if (gt.empty()) throwDataError(gt_path.string(), "", "no poses");
    std::stable_sort(gt.begin(), gt.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  }

  const fs::path depth_list = dir / "depth.txt";
  std::vector<PngFrameRef> refs;
  size_t dropped = 0;
  {
    const auto rows = tokens(depth_list);
    for (size_t i = 0; i < rows.size(); ++i) {
      const std::string field = "line " + std::to_string(i + 1);
      if (rows[i].size() != 2) throwDataError(depth_list.string(), field, "expected 'timestamp filename'");
      const double t = parseNumber(rows[i][0], depth_list.string(), field);
      if (!std::isfinite(t)) throwDataError(depth_list.string(), field, "timestamp is not finite");
      auto it = std::lower_bound(gt.begin(), gt.end(), t, [](const auto& a, double x) { return a.first < x; });
      const std::pair<double, Transform>* best = nullptr;
      if (it != gt.end()) best = &*it;
      if (it != gt.begin() && (!best || t - std::prev(it)->first <= best->first - t)) best = &*std::prev(it);
      if (!best || std::abs(best->first - t) > max_dt) {
        ++dropped;
        continue;
      }
      refs.push_back({dir / rows[i][1], best->second, t});
    }
  }
  if (refs.empty())
    throwDataError(depth_list.string(), "",
                   "no depth frame has a ground-truth pose within max_dt_s = " + std::to_string(max_dt) + " s");
  const auto [w, h] = pngSize(refs.front().png);
  k.width = w;
  k.height = h;
  k.validate(k_source);

  SequenceMetadata meta;
  meta.spec = spec.text;
  meta.kind = "tum";
  meta.name = fs::absolute(dir).lexically_normal().filename().string();
  meta.sensor = "kinect";
  meta.extra["flavour"] = "tum";
  meta.extra["intrinsics_source"] = k_source;
  meta.extra["dropped_frames"] = std::to_string(dropped);
  return std::make_unique<PngListSequence>(meta, k, std::move(refs), Scene{});
}

}  // namespace probgrasp::io::detail
