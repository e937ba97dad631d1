// makeBinLayout: random parts dropped into the bin (Bullet) or stacked by rejection
// sampling; parts that end outside the bin are removed.
#include <algorithm>
#include <cmath>
#include <memory>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "parts.hpp"
#include "probgrasp/geometry/procedural.hpp"
#include "settle.hpp"

namespace probgrasp::synth {
namespace {

// Random-number streams of one scene; the layout depends on fill and seed only.
constexpr std::uint64_t kLayoutStream = 0x6C61796F7574ULL;  // "layout"

Eigen::Quaterniond randomRotation(Rng& rng) {
  const double u1 = uniform01(rng), u2 = uniform01(rng), u3 = uniform01(rng);
  const double a = std::sqrt(1 - u1), b = std::sqrt(u1), t1 = 2 * M_PI * u2, t2 = 2 * M_PI * u3;
  return Eigen::Quaterniond(b * std::cos(t2), a * std::sin(t1), a * std::cos(t1), b * std::sin(t2)).normalized();
}

// Start poses for the drop: a grid of cells above the bin, layer by layer, each cell as
// wide as the largest part, with random jitter inside the cell and random orientation.
std::vector<Transform> dropPoses(const std::vector<detail::Part>& parts, Rng& rng, const BinSceneParams& p) {
  double r_max = 0;
  for (const auto& part : parts) r_max = std::max(r_max, part.radius_m);
  const double ix = 0.5 * p.bin_outer_m.x() - p.bin_wall_m, iy = 0.5 * p.bin_outer_m.y() - p.bin_wall_m;
  const double cell = 2 * r_max + 0.002;
  const int nx = std::max(1, static_cast<int>(std::floor(2 * ix / cell)));
  const int ny = std::max(1, static_cast<int>(std::floor(2 * iy / cell)));
  const double gx = 2 * ix / nx, gy = 2 * iy / ny;
  std::vector<Transform> poses;
  for (size_t i = 0; i < parts.size(); ++i) {
    const int layer = static_cast<int>(i) / (nx * ny), c = static_cast<int>(i) % (nx * ny);
    const int cx = c % nx, cy = c / nx;
    const double slack_x = std::max(0.0, 0.5 * gx - parts[i].radius_m),
                 slack_y = std::max(0.0, 0.5 * gy - parts[i].radius_m);
    Transform T = Transform::Identity();
    T.linear() = randomRotation(rng).toRotationMatrix();
    T.translation() = Eigen::Vector3d(-ix + (cx + 0.5) * gx + uniform(rng, -slack_x, slack_x),
                                      -iy + (cy + 0.5) * gy + uniform(rng, -slack_y, slack_y),
                                      p.bin_outer_m.z() + r_max + 0.005 + layer * (cell + 0.005));
    poses.push_back(T);
  }
  return poses;
}

bool insideBin(const TriangleMesh& mesh, const Transform& T, const Eigen::AlignedBox3d& inner, double tol) {
  for (const auto& v : mesh.vertices) {
    const Eigen::Vector3d w = T * v.cast<double>();
    if (w.x() < inner.min().x() - tol || w.x() > inner.max().x() + tol || w.y() < inner.min().y() - tol ||
        w.y() > inner.max().y() + tol || w.z() < inner.min().z() - tol)
      return false;
  }
  return true;
}

}  // namespace

BinLayout makeBinLayout(const BinSceneParams& p) {
  p.validate("synth:bin parameters");
  BinLayout layout;
  const double ix = 0.5 * p.bin_outer_m.x() - p.bin_wall_m, iy = 0.5 * p.bin_outer_m.y() - p.bin_wall_m;
  layout.bin_inner =
      Eigen::AlignedBox3d(Eigen::Vector3d(-ix, -iy, p.bin_wall_m), Eigen::Vector3d(ix, iy, p.bin_outer_m.z()));
  layout.look_at = Eigen::Vector3d(0, 0, p.bin_wall_m + p.look_at_height_m);

  const std::string fill = toString(p.fill);
  Rng rng = makeRng(p.seed, kLayoutStream + (p.fill == Fill::Full ? 0 : 1));
  std::vector<detail::Part> parts;
  for (int i = 0; i < p.partCount(); ++i)
    parts.push_back(detail::makeRandomPart(rng, p.part_min_size_m, p.part_max_size_m));
  std::vector<const TriangleMesh*> meshes;
  for (const auto& part : parts) meshes.push_back(&part.mesh);
  layout.dropped = static_cast<int>(parts.size());

  std::vector<Transform> poses;
  std::vector<bool> keep(parts.size(), true);
  if (p.settle == SettleMethod::Bullet) {
    poses = detail::settleWithBullet(meshes, dropPoses(parts, rng, p), p);
    // Bullet keeps parts apart up to its contact margins; 1 mm tolerance for "inside".
    for (size_t i = 0; i < parts.size(); ++i) keep[i] = insideBin(parts[i].mesh, poses[i], layout.bin_inner, 0.001);
  } else {
    poses = detail::placeByRejection(meshes, rng, p, keep);
  }

  auto bin = std::make_shared<TriangleMesh>(geometry::makeBin(p.bin_outer_m, p.bin_wall_m));
  ObjectInstance bin_obj;
  bin_obj.name = "bin";
  bin_obj.category = "fixture";
  bin_obj.id = -1;
  bin_obj.mesh = bin;
  layout.scene.fixtures.push_back(bin_obj);
  layout.scene.name = fmt::format("synth bin {} seed {}", fill, p.seed);

  int id = 1;
  for (size_t i = 0; i < parts.size(); ++i) {
    if (!keep[i]) {
      ++layout.escaped;
      continue;
    }
    ObjectInstance o;
    // Unique across the scenes of one output folder (full and low layouts differ).
    o.name = fmt::format("{}{}_{:02d}_{}", fill, p.seed, id, parts[i].type);
    o.category = toString(p.material);
    o.id = id++;
    o.T_W_O = poses[i];
    o.mesh = std::make_shared<TriangleMesh>(std::move(parts[i].mesh));
    layout.scene.objects.push_back(std::move(o));
    layout.part_types.push_back(parts[i].type);
  }
  spdlog::debug("synth:bin {} seed {}: {} parts dropped, {} outside the bin removed", fill, p.seed, layout.dropped,
                layout.escaped);
  return layout;
}

}  // namespace probgrasp::synth
