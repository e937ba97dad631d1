// Eq 96 neighbours from the marching-cubes case table (default) against the reference that
// meshes the region with fusion::extractMesh (vtkFlyingEdges3D) and matches the vertices
// back to the crossings: the same contacts and counts on analytic volumes, on volumes with
// noise, holes (never observed voxels), known-free voxels and low weights, with and without
// the extraction threshold. (Where several crossings sit on one voxel centre, the
// reference's vertex matching is ambiguous; the test keeps crossings off the voxels.)
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "grasp_test_volumes.hpp"
#include "probgrasp/grasp/contacts.hpp"

using namespace probgrasp;
using namespace probgrasp::grasp;
namespace tv = probgrasp::grasp::testvol;

namespace {

void expectSameContacts(const ContactSet& want, const ContactSet& got, const std::string& what) {
  EXPECT_EQ(want.stats.crossings, got.stats.crossings) << what;
  EXPECT_EQ(want.stats.rejected_neighbours, got.stats.rejected_neighbours) << what;
  EXPECT_EQ(want.stats.rejected_up, got.stats.rejected_up) << what;
  EXPECT_EQ(want.stats.kept, got.stats.kept) << what;
  ASSERT_EQ(want.contacts.size(), got.contacts.size()) << what;
  for (size_t i = 0; i < want.contacts.size(); ++i) {
    ASSERT_EQ(want.contacts[i].voxel, got.contacts[i].voxel) << what << " contact " << i;
    ASSERT_EQ(want.contacts[i].axis, got.contacts[i].axis) << what << " contact " << i;
  }
}

}  // namespace

TEST(ContactNeighbours, CaseTableEqualsTheMeshReference) {
  const Eigen::AlignedBox3d grid(Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(0.08));
  const std::vector<tv::Sdf> shapes = {
      tv::sphereSdf(Eigen::Vector3d(0.04, 0.041, 0.039), 0.021),
      tv::boxSdf(Eigen::Vector3d(0.0401, 0.0397, 0.0403), Eigen::Vector3d(0.012, 0.02, 0.025)),
      tv::cylinderSdf(Eigen::Vector3d(0.04, 0.04, 0.04), 0.017, 0.024),
  };
  size_t rejected = 0, kept = 0;
  for (size_t s = 0; s < shapes.size(); ++s)
    for (int variant = 0; variant < 4; ++variant) {
      fusion::TsdfVolume vol = tv::makeVolume(grid, 0.002, 0.006);
      std::mt19937 rng(static_cast<unsigned>(17 + 4 * s + variant));
      std::uniform_real_distribution<double> u(0.0, 1.0);
      // Variant 0: exact, uniform weights; 1: noisy distances; 2: noise plus holes and
      // scattered weights around the threshold; 3: coarse noise, many holes.
      const double noise = variant == 0 ? 0.0 : (variant == 3 ? 0.5 : 0.15);
      const double holes = variant >= 2 ? (variant == 3 ? 0.15 : 0.04) : 0.0;
      tv::fill(vol, shapes[s], [&](const Eigen::Vector3i&, const Eigen::Vector3d&) {
        return variant >= 2 ? static_cast<float>(0.5 + 8.0 * u(rng)) : 10.f;
      });
      const Eigen::Vector3i dims = vol.voxelDims();
      for (int z = 0; z < dims.z(); ++z)
        for (int y = 0; y < dims.y(); ++y)
          for (int x = 0; x < dims.x(); ++x) {
            const auto value = vol.voxel({x, y, z});
            if (!value || !(value->W > 0.f)) continue;
            fusion::VoxelValue v = *value;
            if (u(rng) < holes) {
              v.mu = 0.f;
              v.W = 0.f;  // never observed
            } else {
              v.mu = static_cast<float>(std::clamp(v.mu + noise * (2.0 * u(rng) - 1.0), -1.0, 1.0));
              // Keep every crossing a hundredth of a voxel away from its voxels: the
              // reference matches mesh vertices to edges by position (1e-3 voxel), which
              // is ambiguous where several edges' crossings sit on one voxel centre; the
              // case table names the edge itself.
              if (std::abs(v.mu) < 0.01f) v.mu = v.mu < 0.f ? -0.01f : 0.01f;
            }
            vol.setVoxel({x, y, z}, v);
          }
      for (const bool threshold : {true, false}) {
        ContactParams ref;
        ref.apply_threshold = threshold;
        ref.neighbours_from_mesh = true;
        ContactParams fast = ref;
        fast.neighbours_from_mesh = false;
        // A large box (all crossings) and a small one cut through the surface.
        for (const Eigen::AlignedBox3d& box :
             {grid, Eigen::AlignedBox3d(Eigen::Vector3d(0.03, 0.02, 0.025), Eigen::Vector3d(0.07, 0.05, 0.06))}) {
          const fusion::FusionParams fp = tv::handParams(vol, 0.5);
          const ContactSet want = extractContacts(vol, fp, box, ref);
          const ContactSet got = extractContacts(vol, fp, box, fast);
          expectSameContacts(want, got, "shape " + std::to_string(s) + " variant " + std::to_string(variant));
          rejected += want.stats.rejected_neighbours;
          kept += want.stats.kept;
        }
      }
    }
  EXPECT_GT(rejected, 500u);  // the noisy volumes exercise the filter
  EXPECT_GT(kept, 2000u);
}
