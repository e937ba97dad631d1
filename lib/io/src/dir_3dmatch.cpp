// `dir:` flavour 3DMatch / 7-Scenes: frame-XXXXXX.depth.png (16-bit, millimetres; 7-Scenes
// marks invalid pixels with 65535, read as 0 here), frame-XXXXXX.pose.txt (4x4 camera in
// world, metres), camera-intrinsics.txt (3x3 K). Width and height come from the first PNG.
// Spec parameters: fx, fy, cx, cy [px] (replace camera-intrinsics.txt), depth_unit_m
// (default 0.001).
#include <nlohmann/json.hpp>

#include "file_util.hpp"
#include "list_sequence.hpp"
#include "probgrasp/core/error.hpp"

namespace fs = std::filesystem;

namespace probgrasp::io::detail {

std::unique_ptr<Sequence> open3DMatchDirectory(const DatasetSpec& spec) {
  spec.allowOnly({"format", "fx", "fy", "cx", "cy", "depth_unit_m"});
  const fs::path dir(spec.path);
  const auto pngs = numberedFiles(dir, "frame-", ".depth.png");
  if (pngs.empty()) throwDataError(dir.string(), "", "no frame-XXXXXX.depth.png files");
  Intrinsics k;
  k.depth_unit_m = spec.getDouble("depth_unit_m", 1e-3);
  if (k.depth_unit_m <= 0) throw UsageError("dataset spec '" + spec.text + "': depth_unit_m: must be positive");
  std::string k_source = "spec parameters";
  if (!intrinsicsFromSpec(spec, k)) {
    const fs::path kfile = dir / "camera-intrinsics.txt";
    k_source = kfile.string();
    std::error_code ec;
    if (!fs::exists(kfile, ec)) throwDataError(kfile.string(), "", "not found (or give ?fx=&fy=&cx=&cy= in pixels)");
    const auto v = readNumbers(kfile);
    if (v.size() != 9)
      throwDataError(kfile.string(), "K", "expected 9 numbers (3x3 matrix), got " + std::to_string(v.size()));
    if (v[1] != 0 || v[3] != 0 || v[6] != 0 || v[7] != 0 || v[8] != 1)
      throwDataError(kfile.string(), "K", "expected [fx 0 cx; 0 fy cy; 0 0 1]");
    k.fx = v[0];
    k.cx = v[2];
    k.fy = v[4];
    k.cy = v[5];
  }
  const auto [w, h] = pngSize(pngs.front().second);
  k.width = w;
  k.height = h;
  k.validate(k_source);

  std::vector<PngFrameRef> refs;
  for (const auto& [number, png] : pngs) {
    std::string pose_name = png.filename().string();
    pose_name.replace(pose_name.size() - std::string(".depth.png").size(), std::string::npos, ".pose.txt");
    const fs::path pose = dir / pose_name;
    const auto v = readNumbers(pose);
    if (v.size() != 16)
      throwDataError(pose.string(), "pose", "expected 16 numbers (4x4 matrix), got " + std::to_string(v.size()));
    Eigen::Matrix4d m;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) m(r, c) = v[static_cast<size_t>(4 * r + c)];
    PngFrameRef ref;
    ref.png = png;
    ref.T_W_C = makeRigidTransform(m, pose.string(), "pose");
    ref.timestamp_s = static_cast<double>(refs.size());  // no timestamps in this format: 1 s per frame
    refs.push_back(ref);
  }
  SequenceMetadata meta;
  meta.spec = spec.text;
  meta.kind = "3dmatch";
  // 3DMatch's RGB-D scenes come from Kinect-type structured-light sensors (7-Scenes, SUN3D,
  // Analysis-by-Synthesis...): the Kinect noise model and its 0.4-4 m range (configs/sensors),
  // instead of the ROBI defaults (a 2 m cut kept 5 % of a room-scale frame, issue 18).
  meta.sensor = "kinect";
  meta.name = fs::absolute(dir).lexically_normal().filename().string();
  meta.extra["flavour"] = "3dmatch";
  meta.extra["intrinsics_source"] = k_source;
  return std::make_unique<PngListSequence>(meta, k, std::move(refs), Scene{}, 65535);
}

}  // namespace probgrasp::io::detail
