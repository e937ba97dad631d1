// Geometry inputs of the 3D scene: PLY clouds and meshes, volume files (their surface,
// unthresholded so the page's sigma slider acts as the extraction threshold), and dataset
// specs (camera path and frusta, Fig 36).
#include <algorithm>
#include <cmath>
#include <filesystem>

#include "builder.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/fusion/volume_file.hpp"
#include "probgrasp/io/dataset_spec.hpp"
#include "probgrasp/report/ply_reader.hpp"
#include "scene_geometry.hpp"

namespace fs = std::filesystem;

namespace probgrasp::report {
namespace {

/// Quantile q of the finite values (nearest rank), NaN when there are none.
double quantile(std::vector<float> v, double q) {
  v.erase(std::remove_if(v.begin(), v.end(), [](float x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return NAN;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

struct Cloud {
  std::vector<float> xyz, sigma, error_mm;
  std::vector<std::uint8_t> rgb;
};

/// Every k-th point (k = ceil(n / max_points)): deterministic, spatially uniform for the
/// canonical (block, voxel) order the toolkit writes.
size_t decimationStep(size_t n, size_t max_points) { return std::max<size_t>(1, (n + max_points - 1) / max_points); }

void addCloudLayer(ReportBuilder& b, nlohmann::json& section, const std::string& name, const Cloud& c, size_t original,
                   const std::string& role, double sigma_threshold) {
  const size_t n = c.xyz.size() / 3;
  nlohmann::json layer = {
      {"name", name}, {"kind", "points"}, {"group", name}, {"count", n}, {"position", b.addFloats(c.xyz)},
      {"role", role}};
  if (n < original) {
    layer["decimated_from"] = original;
    section["notes"].push_back("decimated from " + std::to_string(original) + " to " + std::to_string(n) +
                               " points (--max-points " + std::to_string(b.params().max_points) + ")");
  }
  if (!c.sigma.empty()) {
    layer["sigma"] = b.addFloats(c.sigma);
    layer["sigma_range"] = {quantile(c.sigma, 0.0), quantile(c.sigma, 0.99), quantile(c.sigma, 1.0)};
    if (sigma_threshold > 0) layer["sigma_threshold"] = sigma_threshold;
  }
  if (!c.error_mm.empty()) {
    layer["error_mm"] = b.addFloats(c.error_mm);
    layer["error_range"] = {0.0, std::max(2.0, quantile(c.error_mm, 0.99))};
  }
  if (!c.rgb.empty()) layer["rgb"] = b.addBytes(c.rgb);
  section["layer"] = name;
  section["points"] = n;
  b.addLayer(layer);
}

}  // namespace

void addPlySection(const DetectedInput& in, ReportBuilder& b) {
  const PlyData ply = readPly(in.source);
  for (const char* k : {"x", "y", "z"})
    if (!ply.has(k)) throwDataError(in.source, std::string("vertex.") + k, "missing property");
  const std::string stem = fs::path(in.source).stem().string();
  const bool gt = stem.size() > 3 && stem.compare(stem.size() - 3, 3, "_gt") == 0;
  const auto& x = ply.vertex.at("x");
  const auto& y = ply.vertex.at("y");
  const auto& z = ply.vertex.at("z");
  if (!ply.triangles.empty()) {
    auto& s = b.addSection("mesh", in.source, "Mesh " + fs::path(in.source).filename().string());
    std::vector<float> xyz;
    xyz.reserve(ply.vertex_count * 3);
    for (size_t i = 0; i < ply.vertex_count; ++i) xyz.insert(xyz.end(), {x[i], y[i], z[i]});
    s["vertices"] = ply.vertex_count;
    s["triangles"] = ply.triangles.size() / 3;
    s["layer"] = in.source;
    b.addLayer({{"name", in.source},
                {"kind", "mesh"},
                {"group", in.source},
                {"count", ply.vertex_count},
                {"position", b.addFloats(xyz)},
                {"index", b.addUints(ply.triangles)},
                {"triangles", ply.triangles.size() / 3},
                {"role", gt ? "gt" : ""}});
    return;
  }
  auto& s = b.addSection("cloud", in.source,
                         std::string(gt ? "Ground-truth cloud " : "Cloud ") + fs::path(in.source).filename().string());
  s["properties"] = ply.vertex_properties;
  if (ply.vertex_count == 0) {
    s["notes"].push_back("the PLY has no vertices: nothing to show");
    return;
  }
  const size_t step = decimationStep(ply.vertex_count, b.params().max_points);
  const bool has_sigma = ply.has("sigma"), has_error = ply.has("error_mm") && !gt;
  const bool has_rgb = ply.has("red") && ply.has("green") && ply.has("blue");
  Cloud c;
  for (size_t i = 0; i < ply.vertex_count; i += step) {
    c.xyz.insert(c.xyz.end(), {x[i], y[i], z[i]});
    if (has_sigma) c.sigma.push_back(ply.vertex.at("sigma")[i]);
    if (has_error) c.error_mm.push_back(ply.vertex.at("error_mm")[i]);
    if (has_rgb)
      for (const char* k : {"red", "green", "blue"}) c.rgb.push_back(static_cast<std::uint8_t>(ply.vertex.at(k)[i]));
  }
  if (!has_sigma)
    s["notes"].push_back(
        "no 'sigma' vertex property: this cloud is coloured by height (or its colours) and the sigma "
        "slider does not apply to it (write clouds with probgrasp fuse --out-cloud or eval --export-ply)");
  if (has_error) s["notes"].push_back("per-point error_mm present: 'colour by error' shows the Fig 27 colouring");
  if (gt) s["notes"].push_back("ground truth (*_gt.ply): drawn beside the reconstruction, shifted along +x");
  addCloudLayer(b, s, in.source, c, ply.vertex_count, gt ? "gt" : "", 0);
}

void addVolumeSection(const DetectedInput& in, ReportBuilder& b) {
  const auto vol = fusion::loadVolume(in.source);
  const std::string vname = vol->metadata.value("variant", "proposed");
  fusion::FusionParams fp;
  fp.variant = fusion::parseVariant(vname);
  fusion::ExtractionParams ep;
  ep.apply_threshold = false;  // the page's slider applies sigma_thr
  const auto pts = fusion::extractSurface(*vol, fp.variant, fp, ep);
  auto& s = b.addSection("volume", in.source, "Volume " + fs::path(in.source).filename().string() + " (" + vname + ")");
  s["facts"] = {{"variant", vname},
                {"voxel_size_m", vol->voxelSize()},
                {"truncation_m", vol->truncation()},
                {"allocated_blocks", vol->blockCount()},
                {"surface_points_unthresholded", pts.size()}};
  double thr = 0;
  const auto params = vol->metadata.value("parameters", nlohmann::json::object());
  // FusionParams::toJson names it sigma_threshold_normalized (the resolved threshold).
  if (fusion::usesSigmaThreshold(fp.variant))
    for (const char* key : {"sigma_threshold_normalized", "sigma_threshold"})
      if (params.contains(key) && params[key].is_number() && thr <= 0) thr = params[key].get<double>();
  if (thr > 0)
    s["notes"].push_back("the slider starts at the volume's extraction threshold sigma_thr = " + std::to_string(thr) +
                         " (normalized units): points above it are what extraction drops");
  else
    s["notes"].push_back(
        "no extraction sigma threshold in the volume's metadata: the slider starts at the largest sigma");
  const size_t step = decimationStep(pts.size(), b.params().max_points);
  Cloud c;
  for (size_t i = 0; i < pts.size(); i += step) {
    c.xyz.insert(c.xyz.end(), {pts[i].position.x(), pts[i].position.y(), pts[i].position.z()});
    c.sigma.push_back(pts[i].sigma);
  }
  if (pts.empty())
    s["notes"].push_back("the volume has no surface crossings");
  else
    addCloudLayer(b, s, in.source, c, pts.size(), "", thr);
  const Eigen::AlignedBox3d box = vol->box();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = box.center();
  Wireframe w;
  addBoxEdges(w, T, box.sizes(), 0.5);
  addLinesLayer(b, "volume bounds " + in.source, w, "", 0, 1, in.source);
}

void addMemoryCloudSection(const ReportCloud& cloud, ReportBuilder& b) {
  auto& s = b.addSection("cloud", cloud.name, "Cloud " + cloud.name);
  s["commands"] = nlohmann::json::array();
  const size_t n = cloud.points.size();
  if (!cloud.sigma.empty() && cloud.sigma.size() != n)
    throwUsageError("clouds", cloud.name + ": sigma size differs from points");
  if (n == 0) {
    s["notes"].push_back("the cloud has no points");
    return;
  }
  const size_t step = decimationStep(n, b.params().max_points);
  Cloud c;
  for (size_t i = 0; i < n; i += step) {
    c.xyz.insert(c.xyz.end(), {cloud.points[i].x(), cloud.points[i].y(), cloud.points[i].z()});
    if (!cloud.sigma.empty()) c.sigma.push_back(cloud.sigma[i]);
  }
  if (cloud.sigma_threshold > 0)
    s["notes"].push_back("unthresholded surface; the slider starts at the extraction threshold sigma_thr = " +
                         std::to_string(cloud.sigma_threshold));
  addCloudLayer(b, s, cloud.name, c, n, "", cloud.sigma_threshold);
}

void addDatasetSection(const DetectedInput& in, ReportBuilder& b) {
  const auto seq = io::openDataset(in.source);
  const size_t n = seq->size();
  auto& s = b.addSection("dataset", in.source, "Camera path and frusta of " + in.source);
  if (n == 0) {
    s["notes"].push_back("the dataset has no frames");
    return;
  }
  const Intrinsics& k = seq->intrinsics();
  constexpr size_t kMaxPath = 2000;
  const size_t path_step = std::max<size_t>(1, (n + kMaxPath - 1) / kMaxPath);
  const size_t frustum_step =
      std::max<size_t>(1, (n + b.params().max_frusta - 1) / std::max<size_t>(1, b.params().max_frusta));
  std::vector<Eigen::Isometry3d> poses;
  std::vector<size_t> index;
  for (size_t i = 0; i < n; ++i) {
    if (i % path_step && i % frustum_step && i + 1 != n) continue;
    poses.push_back(seq->frame(i).T_W_C);
    index.push_back(i);
  }
  Eigen::AlignedBox3d extent;
  for (const auto& T : poses) extent.extend(T.translation());
  const double depth = 0.15 * std::max(0.2, extent.sizes().norm());
  Wireframe path, frusta;
  for (size_t i = 0; i < poses.size(); ++i) {
    const double t = n > 1 ? static_cast<double>(index[i]) / static_cast<double>(n - 1) : 0;
    if (i) path.segment(poses[i - 1].translation(), poses[i].translation(), t);
    if (index[i] % frustum_step == 0 || index[i] + 1 == n)
      addFrustum(frusta, poses[i], k.fx, k.fy, k.cx, k.cy, k.width, k.height, depth, t);
  }
  s["facts"] = {{"frames", n}, {"width", k.width}, {"height", k.height}, {"fx", k.fx}, {"fy", k.fy}};
  s["notes"].push_back("frusta of every " + std::to_string(frustum_step) + "-th frame, " + std::to_string(depth) +
                       " m deep, coloured by frame order (blue first, red last)");
  addLinesLayer(b, "camera path " + in.source, path, "frame (0 first, 1 last)", 0, 1, in.source);
  addLinesLayer(b, "camera frusta " + in.source, frusta, "frame (0 first, 1 last)", 0, 1, in.source);
}

}  // namespace probgrasp::report
