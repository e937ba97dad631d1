// `probgrasp control fig41` (Fig 41: outcomes and, from the --csv-dir files, the camera
// trajectories) and `probgrasp robot collision-map bench` (Fig 38).
#include <filesystem>
#include <fstream>
#include <sstream>

#include "builder.hpp"
#include "probgrasp/core/error.hpp"

namespace fs = std::filesystem;

namespace probgrasp::report {
namespace {

constexpr size_t kMaxTrajectoryPoints = 2000;

/// Columns cam_x_m, cam_y_m, cam_z_m of a fig41 CSV, every k-th row so at most
/// kMaxTrajectoryPoints remain (the last row always kept: it is the outcome).
nlohmann::json readTrajectory(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  if (!in || !std::getline(in, line)) return nullptr;
  std::vector<std::string> names;
  std::stringstream hs(line);
  for (std::string f; std::getline(hs, f, ',');) names.push_back(f);
  int cx = -1, cy = -1, cz = -1;
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i] == "cam_x_m") cx = static_cast<int>(i);
    if (names[i] == "cam_y_m") cy = static_cast<int>(i);
    if (names[i] == "cam_z_m") cz = static_cast<int>(i);
  }
  if (cx < 0 || cy < 0 || cz < 0) throwDataError(csv.string(), "header", "cam_x_m, cam_y_m, cam_z_m: missing");
  std::vector<std::array<double, 3>> rows;
  while (std::getline(in, line)) {
    std::vector<double> v;
    std::stringstream ls(line);
    for (std::string f; std::getline(ls, f, ',');) v.push_back(std::strtod(f.c_str(), nullptr));
    if (v.size() < names.size()) continue;
    rows.push_back({v[static_cast<size_t>(cx)], v[static_cast<size_t>(cy)], v[static_cast<size_t>(cz)]});
  }
  const size_t step = std::max<size_t>(1, (rows.size() + kMaxTrajectoryPoints - 1) / kMaxTrajectoryPoints);
  nlohmann::json x = nlohmann::json::array(), y = x, z = x;
  for (size_t i = 0; i < rows.size(); i += step) {
    x.push_back(rows[i][0]);
    y.push_back(rows[i][1]);
    z.push_back(rows[i][2]);
  }
  if (!rows.empty() && (rows.size() - 1) % step) {
    x.push_back(rows.back()[0]);
    y.push_back(rows.back()[1]);
    z.push_back(rows.back()[2]);
  }
  return {{"x", x}, {"y", y}, {"z", z}};
}

}  // namespace

void addFig41Section(const DetectedInput& in, ReportBuilder& b) {
  const auto& j = in.json;
  if (!j.contains("runs") || !j["runs"].is_array())
    throwDataError(in.source, "runs", "missing: not a control fig41 result");
  auto& s = b.addSection("fig41", in.source, "Controller comparison (thesis Fig 41, eq 89 vs eq 90)");
  s["setup"] = j.value("setup", nlohmann::json::object());
  nlohmann::json runs = nlohmann::json::array();
  size_t missing = 0;
  for (const auto& r : j["runs"]) {
    nlohmann::json run = r;
    if (r.contains("csv") && r["csv"].is_string()) {
      fs::path csv = r["csv"].get<std::string>();
      if (!fs::exists(csv)) csv = fs::path(in.source).parent_path() / csv.filename();
      if (fs::exists(csv))
        run["trajectory"] = readTrajectory(csv);
      else
        ++missing;
    }
    runs.push_back(run);
  }
  s["runs"] = runs;
  if (missing)
    s["notes"].push_back(std::to_string(missing) + " trajectory CSV files not found: those runs are not drawn");
  if (runs.empty() || !runs[0].contains("trajectory"))
    s["notes"].push_back("trajectories need `control fig41 --csv-dir DIR`; only the outcome table is shown");
  else
    s["commands"].push_back("/usr/bin/python3 eval/plots/control_fig41.py '" +
                            fs::path(in.source).parent_path().string() + "'");
}

void addCollisionBenchSection(const DetectedInput& in, ReportBuilder& b) {
  const auto& j = in.json;
  if (!j.contains("rows") || !j["rows"].is_array() || j["rows"].empty())
    throwDataError(in.source, "rows", "missing or empty: not a collision-map bench result");
  auto& s = b.addSection("collision-bench", in.source, "k-NN query time per KD-tree leaf size (thesis Fig 38)");
  s["rows"] = j["rows"];
  s["k"] = j.value("k", nlohmann::json(nullptr));
  s["cells"] = j.value("cells", nlohmann::json(nullptr));
  s["commands"].push_back("/usr/bin/python3 eval/plots/fig38_knn_leaf_size.py '" + in.source + "' --out fig38.png");
}

}  // namespace probgrasp::report
