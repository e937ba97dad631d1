// Scenes: same seed same scene; YCB physics from the URDF with a computed inertia;
// clutter objects without overlap, the least visible one as target; bad names.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"
#include "probgrasp/sim/scene.hpp"

namespace probgrasp::sim {
namespace {

TEST(Scene, SingleIsDeterministicAndUsesTheUrdfMass) {
  const SimScene a = makeSimScene(Setup::Single, 5, SceneParams{});
  const SimScene b = makeSimScene(Setup::Single, 5, SceneParams{});
  EXPECT_EQ(toJson(a).dump(), toJson(b).dump());
  ASSERT_EQ(a.objects.size(), 1u);
  const SimObject& o = a.objects[0];
  EXPECT_EQ(o.kind.rfind("Ycb", 0), 0u);
  EXPECT_GT(o.mass_kg, 0.0);
  EXPECT_NE(o.mass_kg, 0.1);
  // Not the URDF's placeholder 1e-3 I: a few-cm object has inertia ~1e-5..1e-3 kg m^2,
  // symmetric positive definite.
  EXPECT_FALSE(o.inertia_kg_m2.isApprox(1e-3 * Eigen::Matrix3d::Identity()));
  EXPECT_TRUE(o.inertia_kg_m2.isApprox(o.inertia_kg_m2.transpose()));
  EXPECT_GT(o.inertia_kg_m2.eigenvalues().real().minCoeff(), 0.0);
  // Resting on the table after settling.
  EXPECT_NEAR(o.worldBounds().min().z(), 0.0, 0.003);
  const SimScene c = makeSimScene(Setup::Single, 6, SceneParams{});
  EXPECT_NE(toJson(a).dump(), toJson(c).dump());
}

TEST(Scene, EveryListedYcbObjectLoads) {
  SceneParams p;
  for (const std::string& name : SceneParams{}.ycb_objects) {
    p.ycb_objects = {name};
    const SimScene s = makeSimScene(Setup::Single, 1, p);
    EXPECT_EQ(s.objects[0].kind, name);
  }
}

TEST(Scene, YcbCollisionShapeIsTheVhacdDecomposition) {
  // The mustard bottle's collision_vhacd.obj has 4 convex parts ('o' lines, 57 vertices):
  // the Bullet body is their compound, not the hull of the whole (concave) visual mesh.
  // Each part lies on the visual mesh's bounds (the decomposition approximates it within a
  // few mm), and together they span it.
  SceneParams p;
  p.ycb_objects = {"YcbMustardBottle"};
  const SimObject o = makeSimScene(Setup::Single, 1, p).objects[0];
  ASSERT_EQ(o.collision_parts_O.size(), 4u);
  size_t n = 0;
  Eigen::AlignedBox3d parts;
  Eigen::AlignedBox3d mesh = o.mesh->bounds();
  mesh.extend(mesh.min() - Eigen::Vector3d::Constant(0.005));
  mesh.extend(mesh.max() + Eigen::Vector3d::Constant(0.005));
  for (const auto& part : o.collision_parts_O) {
    EXPECT_GE(part.size(), 4u);
    for (const Eigen::Vector3d& v : part) {
      EXPECT_TRUE(mesh.contains(v)) << v.transpose();
      parts.extend(v);
    }
    n += part.size();
  }
  EXPECT_EQ(n, 57u);
  EXPECT_LT((parts.sizes() - o.mesh->bounds().sizes()).cwiseAbs().maxCoeff(), 0.01);
  // Procedural objects are convex: no parts.
  EXPECT_TRUE(makeSimScene(Setup::Clutter, 1, SceneParams{}).objects[0].collision_parts_O.empty());
}

TEST(Scene, ClutterHasFourSeparatedObjectsAndTheLeastVisibleTarget) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const SimScene s = makeSimScene(Setup::Clutter, seed, SceneParams{});
    ASSERT_EQ(s.objects.size(), 4u);
    for (size_t i = 0; i < s.objects.size(); ++i)
      for (size_t j = i + 1; j < s.objects.size(); ++j) {
        const auto bi = s.objects[i].worldBounds(), bj = s.objects[j].worldBounds();
        EXPECT_FALSE(bi.intersects(bj) && bi.intersection(bj).volume() > 1e-7) << seed << " " << i << " " << j;
      }
    for (const SimObject& o : s.objects) {
      EXPECT_TRUE(o.kind == "box" || o.kind == "cylinder");
      EXPECT_LT(std::min(o.size_m.x(), o.size_m.y()), 0.08);
    }
    ASSERT_EQ(s.start_visible_px.size(), 4u);
    for (int v : s.start_visible_px) EXPECT_GE(v, s.start_visible_px[static_cast<size_t>(s.target)]);
  }
}

TEST(Scene, BadNamesAreErrors) {
  SceneParams p;
  p.ycb_objects = {"YcbNoSuchThing"};
  EXPECT_THROW(makeSimScene(Setup::Single, 1, p), DataError);
  p = SceneParams{};
  p.ycb_objects.clear();
  EXPECT_THROW(makeSimScene(Setup::Single, 1, p), UsageError);
  p = SceneParams{};
  p.radius_max_m = 0.001;
  EXPECT_THROW(makeSimScene(Setup::Clutter, 1, p), UsageError);
}

}  // namespace
}  // namespace probgrasp::sim
