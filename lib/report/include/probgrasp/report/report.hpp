#pragma once
// `probgrasp report INPUT... --out DIR`: one self-contained folder (index.html, data/*.js,
// assets/ with three.js copied from Debian's libjs-three) that opens from file:// or any
// static web server. Data travels as JavaScript files assigning base64 strings (file://
// forbids fetch()); clouds, meshes and wireframes are binary Float32/Uint32 buffers.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace probgrasp::report {

/// A result already in memory (`eval --report`, `replay --report`): shown as if read from
/// a file called `source`.
struct ReportDocument {
  std::string source;
  nlohmann::json json;
};

/// A surface cloud in memory (replay's final reconstruction), sigma per point.
struct ReportCloud {
  std::string name;
  std::vector<Eigen::Vector3f> points;
  std::vector<float> sigma;    ///< empty or one per point
  double sigma_threshold = 0;  ///< the slider's start (the extraction threshold); 0 = none
};

struct ReportParams {
  std::vector<std::string> inputs;                        ///< files (JSON, JSONL, PLY, .pgv) or dataset specs
  std::vector<ReportDocument> documents;                  ///< results in memory, shown before the inputs
  std::vector<ReportCloud> clouds;                        ///< clouds in memory
  std::filesystem::path out_dir;                          ///< the report folder (replaced atomically)
  size_t max_points = 1000000;                            ///< clouds above this are decimated (every k-th point)
  std::string config_dir;                                 ///< configs/ (gripper models for grasp wireframes)
  std::string three_dir = "/usr/share/javascript/three";  ///< libjs-three's folder
  std::string title = "probgrasp report";
  size_t max_frusta = 60;  ///< camera frusta drawn per dataset (the path uses every frame)
};

/// Builds the report (at least one input, document or cloud). Throws DataError naming the input and field for
/// unreadable or unknown inputs (nothing is written then), UsageError for bad parameters. Returns a summary: index
/// path, sections (kind, source, notes), buffer bytes.
nlohmann::json writeReport(const ReportParams& params);

}  // namespace probgrasp::report
