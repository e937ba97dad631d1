// Fig 36 as PLY (trial_figure.hpp).
#include "probgrasp/sim/trial_figure.hpp"

#include <array>
#include <cmath>
#include <sstream>

#include <iomanip>

#include "probgrasp/core/atomic_file.hpp"
#include "probgrasp/core/error.hpp"

namespace probgrasp::sim {
namespace {

using Rgb = std::array<int, 3>;
constexpr Rgb kPath{30, 80, 220}, kFrustum{120, 170, 255}, kGrasp{20, 170, 40}, kTarget{220, 30, 30},
    kObstacle{60, 60, 60};

struct Ply {
  std::vector<std::pair<Eigen::Vector3d, Rgb>> vertices;
  std::vector<std::array<int, 5>> edges;  // a, b, r, g, b
  std::vector<std::array<int, 6>> faces;  // a, b, c, r, g, b

  int add(const Eigen::Vector3d& p, const Rgb& c) {
    vertices.emplace_back(p, c);
    return static_cast<int>(vertices.size()) - 1;
  }
  void edge(int a, int b, const Rgb& c) { edges.push_back({a, b, c[0], c[1], c[2]}); }
  void mesh(const TriangleMesh& m, const Transform& T, const Rgb& c) {
    const int base = static_cast<int>(vertices.size());
    for (const Eigen::Vector3f& v : m.vertices) add(T * v.cast<double>(), c);
    for (const Eigen::Vector3i& t : m.triangles)
      faces.push_back({base + t[0], base + t[1], base + t[2], c[0], c[1], c[2]});
  }
};

}  // namespace

std::vector<int> figureFrustumSteps(int steps, int every) {
  if (every < 1) throwUsageError("frustum_every_steps", "must be at least 1");
  std::vector<int> out;
  for (int s = 0; s < steps; s += every) out.push_back(s);
  return out;
}

std::string trialFigurePly(const SimScene& scene, const TrialResult& r, const Intrinsics& k,
                           const TrialFigureParams& p) {
  if (!(p.frustum_depth_m > 0) || !(p.finger_length_m > 0) || !(p.stem_length_m >= 0))
    throwUsageError("trial figure", "frustum_depth_m and finger_length_m must be positive, stem_length_m >= 0");
  const std::vector<int> steps = figureFrustumSteps(static_cast<int>(r.policy_poses.size()), p.frustum_every_steps);
  Ply ply;
  // Camera path: one vertex per sensor frame.
  for (size_t i = 0; i < r.camera_path.size(); ++i) {
    const int v = ply.add(r.camera_path[i].translation(), kPath);
    if (i > 0) ply.edge(v - 1, v, kPath);
  }
  // Frusta: apex, then the image corners (0, 0), (w, 0), (w, h), (0, h) at the drawn depth.
  for (int s : steps) {
    const Transform& T = r.policy_poses[static_cast<size_t>(s)];
    const int apex = ply.add(T.translation(), kFrustum);
    const double d = p.frustum_depth_m;
    const std::array<std::array<double, 2>, 4> px = {
        {{-0.5, -0.5}, {k.width - 0.5, -0.5}, {k.width - 0.5, k.height - 0.5}, {-0.5, k.height - 0.5}}};
    for (const auto& c : px)
      ply.add(T * Eigen::Vector3d((c[0] - k.cx) / k.fx * d, (c[1] - k.cy) / k.fy * d, d), kFrustum);
    for (int i = 0; i < 4; ++i) {
      ply.edge(apex, apex + 1 + i, kFrustum);
      ply.edge(apex + 1 + i, apex + 1 + (i + 1) % 4, kFrustum);
    }
  }
  // The grasp's U: TCP frame, fingers at +-opening/2 along y, approach along +z.
  if (r.grasp) {
    const Transform& T = r.grasp->T_W_tcp;
    const double h = r.opening_m / 2, L = p.finger_length_m;
    const int tip_a = ply.add(T * Eigen::Vector3d(0, h, L / 2), kGrasp);
    const int base_a = ply.add(T * Eigen::Vector3d(0, h, -L / 2), kGrasp);
    const int base_b = ply.add(T * Eigen::Vector3d(0, -h, -L / 2), kGrasp);
    const int tip_b = ply.add(T * Eigen::Vector3d(0, -h, L / 2), kGrasp);
    const int palm = ply.add(T * Eigen::Vector3d(0, 0, -L / 2), kGrasp);
    const int stem = ply.add(T * Eigen::Vector3d(0, 0, -L / 2 - p.stem_length_m), kGrasp);
    ply.edge(tip_a, base_a, kGrasp);
    ply.edge(base_a, palm, kGrasp);
    ply.edge(palm, base_b, kGrasp);
    ply.edge(base_b, tip_b, kGrasp);
    ply.edge(palm, stem, kGrasp);
  }
  size_t target_tris = 0, obstacle_tris = 0;
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const SimObject& o = scene.objects[i];
    const bool target = static_cast<int>(i) == scene.target;
    ply.mesh(*o.mesh, o.T_W_O, target ? kTarget : kObstacle);
    (target ? target_tris : obstacle_tris) += o.mesh->triangles.size();
  }

  std::ostringstream os;
  os << "ply\nformat ascii 1.0\ncomment probgrasp sim trial figure (thesis Fig 36)\n"
     << "comment path_vertices " << r.camera_path.size() << "\n"
     << "comment frusta " << steps.size() << " (5 vertices, 8 edges each) at policy steps";
  for (int s : steps) os << " " << s;
  os << "\ncomment grasp " << (r.grasp ? 1 : 0) << " (6 vertices, 5 edges)\n"
     << "comment target_triangles " << target_tris << "\ncomment obstacle_triangles " << obstacle_tris << "\n"
     << "comment outcome " << (r.outcome.empty() ? "none" : r.outcome) << "\n"
     << "element vertex " << ply.vertices.size()
     << "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\nproperty "
        "uchar blue\n"
     << "element edge " << ply.edges.size()
     << "\nproperty int vertex1\nproperty int vertex2\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
     << "element face " << ply.faces.size()
     << "\nproperty list uchar int vertex_indices\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
     << "end_header\n";
  os << std::fixed << std::setprecision(6);
  for (const auto& [v, c] : ply.vertices)
    os << v.x() << " " << v.y() << " " << v.z() << " " << c[0] << " " << c[1] << " " << c[2] << "\n";
  for (const auto& e : ply.edges) os << e[0] << " " << e[1] << " " << e[2] << " " << e[3] << " " << e[4] << "\n";
  for (const auto& f : ply.faces)
    os << "3 " << f[0] << " " << f[1] << " " << f[2] << " " << f[3] << " " << f[4] << " " << f[5] << "\n";
  return os.str();
}

void writeTrialFigure(const std::filesystem::path& path, const SimScene& scene, const TrialResult& r,
                      const Intrinsics& k, const TrialFigureParams& p) {
  writeFileAtomically(path, trialFigurePly(scene, r, k, p));
}

}  // namespace probgrasp::sim
