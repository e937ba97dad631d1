// The analytic grasp check (execution.hpp): true geometry, no dynamics.
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"
#include "probgrasp/sim/execution.hpp"

namespace probgrasp::sim {
namespace {

constexpr double kSurfaceSpacingM = 0.003;  // finer than the thinnest hand box (7 mm)

struct Hit {
  double t = std::numeric_limits<double>::infinity();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // outward face normal, world
  int object = -1;                                   // index, -2 = table
};

// Moller-Trumbore; both faces count (the ray may start inside a thin part).
std::optional<std::pair<double, Eigen::Vector3d>> intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                                            const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                                            const Eigen::Vector3d& c) {
  const Eigen::Vector3d e1 = b - a, e2 = c - a, pv = d.cross(e2);
  const double det = e1.dot(pv);
  if (std::abs(det) < 1e-18) return std::nullopt;
  const double inv = 1.0 / det;
  const Eigen::Vector3d tv = o - a;
  const double u = tv.dot(pv) * inv;
  if (u < 0 || u > 1) return std::nullopt;
  const Eigen::Vector3d qv = tv.cross(e1);
  const double v = d.dot(qv) * inv;
  if (v < 0 || u + v > 1) return std::nullopt;
  const double t = e2.dot(qv) * inv;
  if (t <= 0) return std::nullopt;
  return std::make_pair(t, e1.cross(e2).normalized());
}

void castInto(const TriangleMesh& m, const Transform& T, int id, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
              Hit& best) {
  for (const auto& tri : m.triangles) {
    const Eigen::Vector3d a = T * m.vertices[tri[0]].cast<double>();
    const Eigen::Vector3d b = T * m.vertices[tri[1]].cast<double>();
    const Eigen::Vector3d c = T * m.vertices[tri[2]].cast<double>();
    if (auto h = intersect(o, d, a, b, c); h && h->first < best.t) best = {h->first, h->second, id};
  }
}

// Points on every triangle of a mesh at about `spacing` (barycentric grid; the vertices
// included), so a hand box that cuts into a large face contains some of them.
template <class F>
void forSurfacePoints(const TriangleMesh& m, const Transform& T, double spacing, F&& f) {
  for (const auto& tri : m.triangles) {
    const Eigen::Vector3d a = T * m.vertices[tri[0]].cast<double>();
    const Eigen::Vector3d b = T * m.vertices[tri[1]].cast<double>();
    const Eigen::Vector3d c = T * m.vertices[tri[2]].cast<double>();
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    const int n = std::max(1, static_cast<int>(std::ceil(longest / spacing)));
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j) {
        const double u = double(i) / n, v = double(j) / n;
        if (!f(Eigen::Vector3d(a + u * (b - a) + v * (c - a)))) return;
      }
  }
}

bool insideBox(const grasp::GripperBox& b, const Transform& T_W_tcp, const Eigen::Vector3d& p_W) {
  const Eigen::Vector3d q = (T_W_tcp * b.T_tcp_box).inverse() * p_W;
  return (q.array().abs() <= 0.5 * b.size_m.array()).all();
}

}  // namespace

nlohmann::json toJson(const AnalyticCheck& c) {
  return {{"ok", c.ok()},
          {"contacts_on_target", c.contacts_on_target},
          {"normals_in_cone", c.normals_in_cone},
          {"collision_free", c.collision_free},
          {"normal_angle_deg", {c.angle_deg[0], c.angle_deg[1]}}};
}

AnalyticCheck analyticGraspCheck(const SimScene& scene, const grasp::GripperModel& gripper, const Transform& T_W_tcp,
                                 double opening_m, double friction) {
  if (!(friction >= 0) || !std::isfinite(friction)) throwUsageError("friction", "must be a non-negative number");
  AnalyticCheck c;
  const Eigen::Vector3d y = T_W_tcp.linear().col(1);
  const Eigen::Vector3d centre = T_W_tcp.translation();
  const TriangleMesh table = scene.tableMesh();
  bool both_on_target = true, both_in_cone = true;
  const double cone_deg = std::atan(friction) * 180.0 / M_PI;
  for (int s = 0; s < 2; ++s) {
    const double side = s == 0 ? 1.0 : -1.0;
    // From the pad face towards the grasp centre (and a little beyond).
    const Eigen::Vector3d origin = centre + side * (opening_m / 2) * y;
    const Eigen::Vector3d dir = -side * y;
    Hit h;
    for (size_t i = 0; i < scene.objects.size(); ++i)
      castInto(*scene.objects[i].mesh, scene.objects[i].T_W_O, static_cast<int>(i), origin, dir, h);
    castInto(table, Transform::Identity(), -2, origin, dir, h);
    if (h.object != scene.target || h.t > opening_m) {
      both_on_target = false;
      c.angle_deg[s] = 180.0;
      continue;
    }
    c.contact[s] = origin + h.t * dir;
    // The surface normal should point back at the finger (+side y).
    const double cosang = std::clamp(h.normal.dot(side * y), -1.0, 1.0);
    c.angle_deg[s] = std::acos(cosang) * 180.0 / M_PI;
    if (c.angle_deg[s] > cone_deg) both_in_cone = false;
  }
  c.contacts_on_target = both_on_target;
  c.normals_in_cone = both_on_target && both_in_cone;
  // Collision of the open hand at the grasp pose.
  bool free = true;
  const auto boxes = gripper.boxesAt(opening_m);
  const double top = scene.params.table_top_z_m;
  for (const auto& b : boxes) {
    for (int k = 0; k < 8 && free; ++k) {
      const Eigen::Vector3d corner((k & 1) ? 0.5 : -0.5, (k & 2) ? 0.5 : -0.5, (k & 4) ? 0.5 : -0.5);
      if ((T_W_tcp * b.T_tcp_box * corner.cwiseProduct(b.size_m)).z() < top) free = false;
    }
    for (const SimObject& o : scene.objects)
      forSurfacePoints(*o.mesh, o.T_W_O, kSurfaceSpacingM, [&](const Eigen::Vector3d& p) {
        if (free && insideBox(b, T_W_tcp, p)) free = false;
        return free;
      });
  }
  c.collision_free = free;
  return c;
}

}  // namespace probgrasp::sim
