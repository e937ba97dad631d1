// Renderer against analytic depth (planes, spheres), a brute-force double-precision ray
// caster (facet-exact depth), normals, incidence angles, ids, misses and determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "probgrasp/core/camera_model.hpp"
#include "probgrasp/core/cpu_dispatch.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/look_at.hpp"
#include "probgrasp/core/parallel.hpp"
#include "probgrasp/geometry/procedural.hpp"
#include "probgrasp/geometry/renderer.hpp"

namespace probgrasp::geometry {
namespace {

constexpr double kPi = 3.14159265358979323846;

Intrinsics smallCamera(int w = 64, int h = 48, double f = 55) {
  Intrinsics k;
  k.width = w;
  k.height = h;
  k.fx = f;
  k.fy = f * 1.02;
  k.cx = (w - 1) / 2.0 + 0.3;
  k.cy = (h - 1) / 2.0 - 0.2;
  return k;
}

Transform pose(const Eigen::Vector3d& axis, double angle, const Eigen::Vector3d& t) {
  Transform T = Transform::Identity();
  T.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  T.translation() = t;
  return T;
}

/// Unnormalised camera-frame ray of pixel (u, v) with z = 1 (eq 1).
Eigen::Vector3d ray(int u, int v, const Intrinsics& k) { return backproject(u, v, 1.0, k); }

const Renderer::RayMode kModes[] = {Renderer::RayMode::kSingle, Renderer::RayMode::kPacket4,
                                    Renderer::RayMode::kPacket8, Renderer::RayMode::kPacket16};

TEST(Renderer, TiltedPlaneDepthNormalAndIncidenceAreExact) {
  const TriangleMesh plane = makePlane(20.0);
  const Transform T_W_O = pose({1, 2, 0.5}, 0.6, {0.1, -0.2, 0.05});
  const Transform T_W_C = lookAt({0.4, -1.1, 1.3}, {0.0, 0.1, 0.0});
  const Intrinsics k = smallCamera();
  // Analytic plane: n . (x - p0) = 0 with n = R_W_O e_z, p0 = t_W_O.
  const Eigen::Vector3d n_W = T_W_O.linear().col(2), p0 = T_W_O.translation();
  for (auto mode : kModes) {
    Renderer r;
    r.setRayMode(mode);
    r.add({&plane, T_W_O, 7, 2});
    r.build();
    const RenderedView view = r.render(k, T_W_C);
    double worst = 0;
    for (int v = 0; v < k.height; ++v)
      for (int u = 0; u < k.width; ++u) {
        const Eigen::Vector3d d_C = ray(u, v, k), d_W = T_W_C.linear() * d_C;
        const double z = n_W.dot(p0 - T_W_C.translation()) / n_W.dot(d_W);
        ASSERT_GT(z, 0);
        ASSERT_GT(view.depth(u, v), 0) << u << " " << v;
        worst = std::max(worst, std::abs(view.depth(u, v) - z));
        Eigen::Vector3d n_C = T_W_C.linear().transpose() * n_W;
        if (n_C.dot(d_C) > 0) n_C = -n_C;
        ASSERT_LT((view.normal_C(u, v).cast<double>() - n_C).norm(), 1e-6);
        const double incidence = std::acos(std::abs(n_C.dot(d_C.normalized())));
        ASSERT_NEAR(view.incidence_rad(u, v), incidence, 1e-6);
        ASSERT_EQ(view.object_id(u, v), 7);
        ASSERT_EQ(view.material(u, v), 2);
      }
    EXPECT_LT(worst, 1e-6);
    // The float depth image rounds the exact double depth: at most half an ulp at ~2 m.
    EXPECT_LT(worst, 2.5e-7);
  }
}

TEST(Renderer, FrontoParallelPlaneHasConstantDepthAndZeroIncidenceAtPrincipalRay) {
  const TriangleMesh plane = makePlane(10.0);
  Renderer r;
  r.add({&plane, pose({0, 0, 1}, 0, {0, 0, 1.5}), 1, 0});
  r.build();
  Intrinsics k = smallCamera(33, 21, 40);
  k.cx = 16;
  k.cy = 10;
  const RenderedView view = r.render(k, Transform::Identity());
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      ASSERT_EQ(view.depth(u, v), 1.5f);
      // Normal faces the camera: -z in the camera frame (the plane's +z faces away).
      ASSERT_TRUE(view.normal_C(u, v).isApprox(Eigen::Vector3f(0, 0, -1)));
      const double expected = std::atan(std::hypot((u - k.cx) / k.fx, (v - k.cy) / k.fy));
      ASSERT_NEAR(view.incidence_rad(u, v), expected, 1e-6);
    }
  EXPECT_EQ(view.incidence_rad(16, 10), 0.0f);
}

/// Exact sphere: nearest root of |o + t d - c| = R.
std::optional<double> sphereHit(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& c,
                                double R) {
  const Eigen::Vector3d oc = o - c;
  const double a = d.squaredNorm(), b = 2 * d.dot(oc), cc = oc.squaredNorm() - R * R;
  const double disc = b * b - 4 * a * cc;
  if (disc < 0) return std::nullopt;
  return (-b - std::sqrt(disc)) / (2 * a);
}

/// Brute force, double precision: nearest ray/triangle hit over all triangles
/// (Moller-Trumbore; t is the ray parameter, i.e. z for the z = 1 camera ray).
std::optional<double> bruteForce(const std::vector<Eigen::Vector3d>& world, const TriangleMesh& m,
                                 const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  std::optional<double> best;
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d &a = world[t[0]], &b = world[t[1]], &c = world[t[2]];
    const Eigen::Vector3d e1 = b - a, e2 = c - a, p = d.cross(e2);
    const double det = e1.dot(p);
    if (std::abs(det) < 1e-18) continue;
    const Eigen::Vector3d s = o - a;
    const double beta = s.dot(p) / det;
    if (beta < 0 || beta > 1) continue;
    const Eigen::Vector3d q = s.cross(e1);
    const double gamma = d.dot(q) / det;
    if (gamma < 0 || beta + gamma > 1) continue;
    const double hit = e2.dot(q) / det;
    if (hit > 0 && (!best || hit < *best)) best = hit;
  }
  return best;
}

TEST(Renderer, IcosphereDepthIsFacetExactAndWithinChordErrorOfSphere) {
  const double R = 0.1;
  const TriangleMesh sphere = makeSphere(R, 4);  // 5120 facets
  const Eigen::Vector3d c(0.05, 0.02, 0.0);
  const Transform T_W_O = pose({0.3, 1, 0.2}, 0.4, c);
  const Transform T_W_C = lookAt({0.3, -0.35, 0.25}, c);
  const Intrinsics k = smallCamera(40, 30, 60);
  Renderer r;
  r.add({&sphere, T_W_O, 3, 1});
  r.build();
  const RenderedView view = r.render(k, T_W_C);
  // The icosphere is convex, inscribed in the sphere and contains the ball of radius h (its
  // smallest facet-plane distance), so along every ray its depth lies between the sphere's
  // and the inner ball's entry depths; h is within the chord sagitta of R.
  double h = R;
  for (const auto& t : sphere.triangles) {
    const Eigen::Vector3d a = sphere.vertices[t[0]].cast<double>(), b = sphere.vertices[t[1]].cast<double>(),
                          cc = sphere.vertices[t[2]].cast<double>();
    h = std::min(h, std::abs((b - a).cross(cc - a).normalized().dot(a)));
  }
  double e = 0;
  for (const auto& t : sphere.triangles)
    for (int j = 0; j < 3; ++j)
      e = std::max(e, static_cast<double>((sphere.vertices[t[j]] - sphere.vertices[t[(j + 1) % 3]]).norm()));
  ASSERT_GT(h, std::sqrt(R * R - e * e / 3) * (1 - 1e-6));  // acute facets: circumradius <= e / sqrt 3
  std::vector<Eigen::Vector3d> world;
  for (const auto& p : sphere.vertices) world.push_back(T_W_O * p.cast<double>());
  int hits = 0, misses = 0;
  double worst_facet = 0;
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d d_W = T_W_C.linear() * ray(u, v, k);
      const auto exact = sphereHit(T_W_C.translation(), d_W, c, R);
      const auto facet = bruteForce(world, sphere, T_W_C.translation(), d_W);
      const double z = view.depth(u, v);
      if (!facet) {
        ASSERT_EQ(z, 0.0f) << u << " " << v;
        ASSERT_EQ(view.object_id(u, v), 0);
        ASSERT_EQ(view.material(u, v), -1);
        ++misses;
        continue;
      }
      ++hits;
      ASSERT_GT(z, 0) << u << " " << v;
      worst_facet = std::max(worst_facet, std::abs(z - *facet));  // t is z (d_C.z = 1)
      ASSERT_TRUE(exact.has_value());
      ASSERT_GE(z, *exact - 1e-6) << u << " " << v;  // facets are inside the sphere
      const auto inner = sphereHit(T_W_C.translation(), d_W, c, h);
      if (inner) {
        ASSERT_LE(z, *inner + 1e-6) << u << " " << v;
        // The facet normal is within the facet's angular size of the sphere normal.
        const Eigen::Vector3d p_W = T_W_C.translation() + *exact * d_W;
        const Eigen::Vector3d n_C = T_W_C.linear().transpose() * (p_W - c).normalized();
        ASSERT_LT(std::acos(std::min(1.0, n_C.dot(view.normal_C(u, v).cast<double>()))), 1.5 * e / R);
      }
      ASSERT_EQ(view.object_id(u, v), 3);
    }
  EXPECT_GT(hits, 200);
  EXPECT_GT(misses, 50);
  EXPECT_LT(worst_facet, 1e-6);
  EXPECT_LT(worst_facet, 5e-8);  // in fact: float rounding of ~0.35 m depths only
}

TEST(Renderer, OcclusionIdsMaterialsAndMaxDepth) {
  const TriangleMesh box = makeBox({0.2, 0.2, 0.2});
  const TriangleMesh floor = makePlane(4.0);
  Renderer r;
  r.add({&floor, Transform::Identity(), -1, 0});
  r.add({&box, pose({0, 0, 1}, 0, {-0.3, 0, 0.1}), 11, 1});
  r.add({&box, pose({0, 0, 1}, 0.5, {0.3, 0, 0.1}), 12, 2});
  r.build();
  EXPECT_EQ(r.triangleCount(), 2u + 12u + 12u);
  // Camera 1 m above the floor looking straight down (x right, y down in the image).
  Transform T_W_C = Transform::Identity();
  T_W_C.linear() = Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T_W_C.translation() = Eigen::Vector3d(0, 0, 1);
  Intrinsics k = smallCamera(81, 41, 60);
  k.cx = 40;
  k.cy = 20;
  const RenderedView view = r.render(k, T_W_C);
  auto pixelOf = [&](const Eigen::Vector3d& p_W) {
    const auto px = projectToPixel(T_W_C.inverse() * p_W, k);
    EXPECT_TRUE(px.valid);
    return px;
  };
  const auto a = pixelOf({-0.3, 0, 0.2}), b = pixelOf({0.3, 0, 0.2}), f = pixelOf({0, 0.3, 0});
  EXPECT_EQ(view.object_id(a.u, a.v), 11);
  EXPECT_EQ(view.material(a.u, a.v), 1);
  EXPECT_NEAR(view.depth(a.u, a.v), 0.8, 1e-6);  // box top at z = 0.2
  EXPECT_EQ(view.object_id(b.u, b.v), 12);
  EXPECT_EQ(view.material(b.u, b.v), 2);
  EXPECT_NEAR(view.depth(b.u, b.v), 0.8, 1e-6);
  EXPECT_EQ(view.object_id(f.u, f.v), -1);
  EXPECT_NEAR(view.depth(f.u, f.v), 1.0, 1e-6);
  EXPECT_TRUE(view.normal_C(a.u, a.v).isApprox(Eigen::Vector3f(0, 0, -1), 1e-6f));

  // max_depth: the floor at 1 m disappears, the box tops at 0.8 m stay.
  const RenderedView near = r.render(k, T_W_C, 0.9);
  EXPECT_EQ(near.depth(f.u, f.v), 0.0f);
  EXPECT_EQ(near.object_id(f.u, f.v), 0);
  EXPECT_EQ(near.material(f.u, f.v), -1);
  EXPECT_EQ(near.normal_C(f.u, f.v), Eigen::Vector3f::Zero());
  EXPECT_EQ(near.object_id(a.u, a.v), 11);

  // renderInto over a buffer that holds another view overwrites every pixel.
  RenderedView reused = r.render(k, T_W_C);
  r.renderInto(k, T_W_C, reused, 0.9);
  EXPECT_TRUE(reused.depth == near.depth);
  EXPECT_TRUE(reused.normal_C == near.normal_C);
  EXPECT_TRUE(reused.object_id == near.object_id);
  EXPECT_TRUE(reused.material == near.material);
  EXPECT_TRUE(reused.incidence_rad == near.incidence_rad);

  // Looking away: every pixel misses.
  const RenderedView away = r.render(k, Transform::Identity() * Eigen::Translation3d(0, 0, 2));
  for (float z : away.depth.pixels()) ASSERT_EQ(z, 0.0f);
  for (int id : away.object_id.pixels()) ASSERT_EQ(id, 0);
}

TEST(Renderer, DeterministicAcrossThreadCountsAndRayModes) {
  const TriangleMesh bin = makeBin({0.5, 0.4, 0.2}, 0.01);
  const TriangleMesh gear = makeGear(0.03, 0.037, 0.01, 14, 0.008);
  const TriangleMesh screw = makeHexScrew(0.012, 0.005, 0.004, 0.03);
  Renderer r;
  r.add({&bin, Transform::Identity(), -1, 0});
  for (int i = 0; i < 12; ++i)
    r.add({i % 2 ? &gear : &screw,
           pose({std::sin(i), 1, 0.3 * i}, 0.5 * i, {0.03 * (i % 4) - 0.06, 0.03 * (i / 4) - 0.03, 0.05}), i + 1,
           i % 3});
  r.build();
  const Intrinsics k = smallCamera(97, 67, 90);
  const Transform T_W_C = lookAt({0.2, -0.3, 0.7}, {0, 0, 0.03});
  setThreadCount(1);
  const RenderedView one = r.render(k, T_W_C);
  setThreadCount(2);
  const RenderedView two = r.render(k, T_W_C);
  setThreadCount(0);
  EXPECT_TRUE(one.depth == two.depth);
  EXPECT_TRUE(one.normal_C == two.normal_C);
  EXPECT_TRUE(one.object_id == two.object_id);
  EXPECT_TRUE(one.incidence_rad == two.incidence_rad);
  EXPECT_TRUE(one.material == two.material);
  int objects = 0;
  for (int id : one.object_id.pixels()) objects += id > 0;
  EXPECT_GT(objects, 100);
  // Packets and single rays find the same facets, hence bit-identical depth here; at a
  // shared edge they may pick the neighbour facet, whose plane agrees to ~1e-9 m.
  for (auto mode : kModes) {
    r.setRayMode(mode);
    const RenderedView other = r.render(k, T_W_C);
    int differing_ids = 0;
    for (size_t i = 0; i < one.depth.size(); ++i) {
      ASSERT_NEAR(other.depth.pixels()[i], one.depth.pixels()[i], 1e-6) << i;
      differing_ids += other.object_id.pixels()[i] != one.object_id.pixels()[i];
    }
    EXPECT_LE(differing_ids, 2);
  }
}

TEST(Renderer, EveryDispatchLevelRendersTheSameBytesAsScalar) {
  // The shading lanes are picked per batch by core/cpu_dispatch (PROBGRASP_SIMD caps it);
  // a whole render on each level the CPU runs must equal the scalar one in every channel.
  const TriangleMesh bin = makeBin({0.5, 0.4, 0.2}, 0.01);
  const TriangleMesh sphere = makeSphere(0.04, 3);
  const TriangleMesh gear = makeGear(0.03, 0.037, 0.01, 14, 0.008);
  Renderer r;
  r.add({&bin, Transform::Identity(), -1, 0});
  for (int i = 0; i < 8; ++i)
    r.add({i % 2 ? &gear : &sphere,
           pose({1, std::cos(i), 0.2 * i}, 0.7 * i, {0.04 * (i % 4) - 0.06, 0.05 * (i / 4), 0.05}), i + 1, i % 3});
  r.build();
  const Intrinsics k = smallCamera(101, 73, 95);
  const Transform T_W_C = lookAt({0.25, -0.35, 0.6}, {0, 0, 0.03});
  std::vector<SimdLevel> levels{SimdLevel::Scalar, SimdLevel::Sse2, SimdLevel::Avx2};
  for (auto mode : kModes) {
    r.setRayMode(mode);
    setSimdLevelCap(SimdLevel::Scalar);
    const RenderedView scalar = r.render(k, T_W_C, 0.7);  // max depth cuts the bin floor
    int hits = 0;
    for (float d : scalar.depth.pixels()) hits += d > 0;
    EXPECT_GT(hits, 1000);
    for (SimdLevel level : levels) {
      setSimdLevelCap(level);
      if (simdLevel() != level) continue;  // the CPU lacks it
      const RenderedView v = r.render(k, T_W_C, 0.7);
      EXPECT_TRUE(v.depth == scalar.depth) << simdLevelName(level);
      EXPECT_TRUE(v.normal_C == scalar.normal_C) << simdLevelName(level);
      EXPECT_TRUE(v.object_id == scalar.object_id) << simdLevelName(level);
      EXPECT_TRUE(v.incidence_rad == scalar.incidence_rad) << simdLevelName(level);
      EXPECT_TRUE(v.material == scalar.material) << simdLevelName(level);
    }
  }
  setSimdLevelCap(cpuSimdLevel());
}

TEST(Renderer, RejectsMisuse) {
  Renderer r;
  EXPECT_THROW(r.add({nullptr}), UsageError);
  EXPECT_THROW(r.render(smallCamera(), Transform::Identity()), UsageError);
  TriangleMesh bad = makePlane(1.0);
  bad.triangles.emplace_back(0, 1, 9);
  EXPECT_THROW(r.add({&bad}), DataError);
  r.build();  // an empty scene renders all misses
  const RenderedView view = r.render(smallCamera(), Transform::Identity());
  for (float z : view.depth.pixels()) ASSERT_EQ(z, 0.0f);
  EXPECT_THROW(r.render(smallCamera(), Transform::Identity(), -1.0), UsageError);
  Intrinsics k = smallCamera();
  k.fx = 0;
  EXPECT_THROW(r.render(k, Transform::Identity()), DataError);
}

}  // namespace
}  // namespace probgrasp::geometry
