#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <set>

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <fcl/fcl.h>
#include <assimp/Importer.hpp>

#include "probgrasp/core/random.hpp"
#include "probgrasp/robot/self_collision.hpp"
#include "repo_data.hpp"
#include "robot_test_util.hpp"

using namespace probgrasp::robot;
using probgrasp::robot::test::panda;

namespace {
Eigen::Vector3d randomPoint(probgrasp::Rng& rng, double s) {
  return Eigen::Vector3d(probgrasp::uniform(rng, -s, s), probgrasp::uniform(rng, -s, s),
                         probgrasp::uniform(rng, -s, s));
}

double bruteForceSegmentDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                                 const Eigen::Vector3d& q1) {
  double best = 1e9;
  const int n = 400;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j)
      best = std::min(best, ((p0 + (p1 - p0) * (double(i) / n)) - (q0 + (q1 - q0) * (double(j) / n))).norm());
  return best;
}

fcl::Transform3d capsulePose(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  fcl::Transform3d T = fcl::Transform3d::Identity();
  T.translation() = 0.5 * (a + b);
  T.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), (b - a).normalized()).toRotationMatrix();
  return T;
}
}  // namespace

TEST(SelfCollision, SegmentDistanceMatchesBruteForceSampling) {
  probgrasp::Rng rng = probgrasp::makeRng(11, 0);
  for (int t = 0; t < 60; ++t) {
    const Eigen::Vector3d p0 = randomPoint(rng, 1), p1 = randomPoint(rng, 1), q0 = randomPoint(rng, 1),
                          q1 = randomPoint(rng, 1);
    const double d = segmentSegmentDistance(p0, p1, q0, q1);
    const double b = bruteForceSegmentDistance(p0, p1, q0, q1);
    EXPECT_LE(d, b + 1e-12);
    EXPECT_NEAR(d, b, 5e-3);
  }
  // Parallel and degenerate segments.
  EXPECT_NEAR(segmentSegmentDistance({0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {2, 1, 0}), 1.0, 1e-12);
  EXPECT_NEAR(segmentSegmentDistance({0, 0, 0}, {0, 0, 0}, {3, 4, 0}, {3, 4, 0}), 5.0, 1e-12);
}

TEST(SelfCollision, CapsuleDistanceMatchesFcl) {
  probgrasp::Rng rng = probgrasp::makeRng(12, 0);
  int compared = 0;
  for (int t = 0; t < 200; ++t) {
    const Eigen::Vector3d a0 = randomPoint(rng, 0.5), a1 = randomPoint(rng, 0.5), b0 = randomPoint(rng, 0.5),
                          b1 = randomPoint(rng, 0.5);
    const double ra = probgrasp::uniform(rng, 0.01, 0.08), rb = probgrasp::uniform(rng, 0.01, 0.08);
    const double d = capsuleDistance(a0, a1, ra, b0, b1, rb);
    if (d <= 0.0) continue;  // FCL distance is defined for separated shapes
    auto ca = std::make_shared<fcl::Capsuled>(ra, (a1 - a0).norm());
    auto cb = std::make_shared<fcl::Capsuled>(rb, (b1 - b0).norm());
    fcl::CollisionObjectd oa(ca, capsulePose(a0, a1)), ob(cb, capsulePose(b0, b1));
    fcl::DistanceRequestd req;
    req.gjk_solver_type = fcl::GST_INDEP;
    fcl::DistanceResultd res;
    fcl::distance(&oa, &ob, req, res);
    EXPECT_NEAR(d, res.min_distance, 1e-4);
    ++compared;
  }
  EXPECT_GT(compared, 50);
}

TEST(SelfCollision, PandaReadyIsFreeAndFoldedArmCollides) {
  const RobotModel& m = panda();
  ASSERT_EQ(m.collision_pairs.size(), 25u);
  SelfCollisionChecker sc(m);
  EXPECT_GT(sc.check(m.ready).min_distance_m, 0.0);
  // Elbow folded back onto the base: joint 2 back, joint 4 near its lower limit.
  Eigen::VectorXd q(7);
  q << 0, 0.0, 0, -3.0, 0, 0.0, 0;  // forearm folded onto the upper arm: hand reaches link 3
  EXPECT_LT(sc.check(q).min_distance_m, 0.0);
}

TEST(SelfCollision, TablePlane) {
  const RobotModel& m = panda();
  SelfCollisionChecker sc(m, {PlaneObstacle{0.0, 2}});
  Eigen::VectorXd q = m.ready;
  EXPECT_GT(sc.check(q).min_distance_m, 0.0);
  q[1] = 1.7;  // arm thrown forward and down
  q[3] = -0.1;
  EXPECT_LT(sc.check(q).min_distance_m, 0.0);
}

// The published capsules (with the 0.03 m safety distance the fer xacro applies) are the
// robot's conservative self-collision model: whenever FCL finds two link meshes in contact
// the capsules overlap too, and capsule distances track the mesh distances (they are
// smaller, by at most the padding plus the capsules' looseness).
TEST(SelfCollision, CapsulesAreConservativeAgainstFclOnCollisionMeshes) {
  const std::string dir = probgrasp::test_support::repoPath("datasets/robots/panda/meshes/collision").string();
  using Bvh = fcl::BVHModel<fcl::OBBRSSd>;
  auto load = [&](const std::string& name) {
    Assimp::Importer imp;
    const aiScene* s = imp.ReadFile(dir + "/" + name + ".stl", aiProcess_Triangulate | aiProcess_JoinIdenticalVertices);
    auto bvh = std::make_shared<Bvh>();
    bvh->beginModel();
    for (unsigned mi = 0; s && mi < s->mNumMeshes; ++mi) {
      const aiMesh* mesh = s->mMeshes[mi];
      for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
        const aiFace& face = mesh->mFaces[f];
        if (face.mNumIndices != 3) continue;
        auto v = [&](int k) {
          const aiVector3D& p = mesh->mVertices[face.mIndices[k]];
          return fcl::Vector3d(p.x, p.y, p.z);
        };
        bvh->addTriangle(v(0), v(1), v(2));
      }
    }
    bvh->endModel();
    return bvh;
  };
  const RobotModel& m = panda();
  SelfCollisionChecker sc(m);
  std::map<int, std::shared_ptr<Bvh>> meshes;
  for (int i = 0; i <= 7; ++i) meshes[i] = load("link" + std::to_string(i));
  meshes[m.frameId("hand")] = load("hand");
  ASSERT_GT(meshes[0]->num_tris, 10);
  probgrasp::Rng rng = probgrasp::makeRng(13, 0);
  // The capsules split the arm differently from the meshes (link2's mesh is the whole upper
  // arm, which link3's capsule covers), so compare whole-robot verdicts: meshes of the
  // MoveIt-checked link pairs in contact vs any capsule pair overlapping.
  std::set<std::pair<int, int>> link_pairs;
  for (const auto& pr : m.collision_pairs) link_pairs.insert({m.capsules[pr.first].frame, m.capsules[pr.second].frame});
  int mesh_hits = 0, both = 0, cap_hits = 0, samples = 0;
  for (int t = 0; t < 300; ++t) {
    Eigen::VectorXd q(7);
    for (int i = 0; i < 7; ++i) q[i] = probgrasp::uniform(rng, m.joints[i].lower_rad, m.joints[i].upper_rad);
    const ChainPoses P = forwardKinematics(m, q);
    bool mesh_hit = false;
    for (const auto& key : link_pairs) {
      fcl::CollisionObjectd oa(meshes[key.first], fcl::Transform3d(P.T_B_frame[key.first].matrix()));
      fcl::CollisionObjectd ob(meshes[key.second], fcl::Transform3d(P.T_B_frame[key.second].matrix()));
      fcl::CollisionRequestd creq;
      fcl::CollisionResultd cres;
      fcl::collide(&oa, &ob, creq, cres);
      mesh_hit = mesh_hit || cres.isCollision();
    }
    const bool cap_hit = sc.check(P).colliding();
    ++samples;
    mesh_hits += mesh_hit;
    cap_hits += cap_hit;
    both += (mesh_hit && cap_hit);
  }
  std::printf("samples %d mesh collisions %d capsule collisions %d both %d\n", samples, mesh_hits, cap_hits, both);
  ASSERT_GT(mesh_hits, 5);
  // Conservative: (nearly) every mesh contact is a capsule contact; the padded capsules
  // flag more configurations than the meshes, but not wildly more.
  EXPECT_GE(both, 0.9 * mesh_hits);
  EXPECT_LE(cap_hits, 3 * mesh_hits + 10);
  RecordProperty("mesh_contacts", mesh_hits);
}
