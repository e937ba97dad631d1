// Fig 36 as PLY: the loop records one camera pose per sensor frame and per policy step; the
// figure has the path, a frustum every 10 policy steps, the grasp's U and the meshes, with
// the counts its header states, and frusta whose corners lie on the image corners' rays.
#include <gtest/gtest.h>

#include <sstream>

#include "probgrasp/core/error.hpp"
#include "probgrasp/sim/trial_figure.hpp"
#include "sim_test_inputs.hpp"

namespace probgrasp::sim {
namespace {

struct ParsedPly {
  std::map<std::string, size_t> counts;
  std::map<std::string, std::string> comments;
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 2>> edges;
  size_t faces = 0;
};

ParsedPly parse(const std::string& text) {
  ParsedPly p;
  std::istringstream in(text);
  std::string line;
  std::vector<std::string> order;
  while (std::getline(in, line) && line != "end_header") {
    std::istringstream ls(line);
    std::string w, name;
    ls >> w;
    if (w == "element") {
      size_t n = 0;
      ls >> name >> n;
      p.counts[name] = n;
      order.push_back(name);
    } else if (w == "comment") {
      ls >> name;
      std::string rest;
      std::getline(ls, rest);
      p.comments[name] = rest.empty() ? rest : rest.substr(1);
    }
  }
  for (size_t i = 0; i < p.counts["vertex"]; ++i) {
    Eigen::Vector3d v;
    int r, g, b;
    in >> v.x() >> v.y() >> v.z() >> r >> g >> b;
    p.vertices.push_back(v);
  }
  for (size_t i = 0; i < p.counts["edge"]; ++i) {
    int a, b, r, g, bl;
    in >> a >> b >> r >> g >> bl;
    p.edges.push_back({a, b});
  }
  for (size_t i = 0; i < p.counts["face"]; ++i) {
    int n, a, b, c, r, g, bl;
    if (in >> n >> a >> b >> c >> r >> g >> bl) ++p.faces;
  }
  return p;
}

TEST(TrialFigure, FrustumStepsEveryTen) {
  EXPECT_EQ(figureFrustumSteps(0, 10), std::vector<int>{});
  EXPECT_EQ(figureFrustumSteps(1, 10), std::vector<int>{0});
  EXPECT_EQ(figureFrustumSteps(21, 10), (std::vector<int>{0, 10, 20}));
  EXPECT_EQ(figureFrustumSteps(5, 2), (std::vector<int>{0, 2, 4}));
  EXPECT_THROW(figureFrustumSteps(5, 0), UsageError);
}

// A scripted trial: 25 frames, 23 policy steps (frusta at 0, 10, 20), a grasp.
TEST(TrialFigure, ScriptedTrialHasThePathFrustaGraspAndMeshes) {
  SimScene s = test::boxScene(Eigen::Vector3d(0.05, 0.06, 0.12), 0.1);
  LoopParams lp;
  const Intrinsics k = lp.intrinsics();
  TrialResult r;
  r.outcome = "success";
  for (int i = 0; i < 25; ++i)
    r.camera_path.push_back(lookAt(Eigen::Vector3d(0.1 + 0.01 * i, 0.2, 0.4), Eigen::Vector3d(0.5, 0, 0.05)));
  for (int i = 0; i < 23; ++i)
    r.policy_poses.push_back(lookAt(Eigen::Vector3d(0.1, 0.2 + 0.01 * i, 0.4), Eigen::Vector3d(0.5, 0, 0.05)));
  r.grasp = grasp::Grasp{};
  r.grasp->T_W_tcp.translation() = Eigen::Vector3d(0.5, 0, 0.06);
  r.opening_m = 0.07;
  TrialFigureParams fp;
  const ParsedPly p = parse(trialFigurePly(s, r, k, fp));
  const size_t mesh_vertices = s.targetObject().mesh->vertices.size();
  EXPECT_EQ(p.counts.at("vertex"), 25u + 3u * 5u + 6u + mesh_vertices);
  EXPECT_EQ(p.counts.at("edge"), 24u + 3u * 8u + 5u);
  EXPECT_EQ(p.counts.at("face"), s.targetObject().mesh->triangles.size());
  EXPECT_EQ(p.faces, p.counts.at("face"));
  EXPECT_EQ(p.comments.at("path_vertices"), "25");
  EXPECT_EQ(p.comments.at("frusta").rfind("3 ", 0), 0u);
  EXPECT_NE(p.comments.at("frusta").find("steps 0 10 20"), std::string::npos);
  EXPECT_EQ(p.comments.at("grasp").rfind("1", 0), 0u);
  // Path vertices are the frames' camera centres (float precision of the text).
  for (int i = 0; i < 25; ++i) EXPECT_LT((p.vertices[i] - r.camera_path[i].translation()).norm(), 1e-5);
  // Frustum of step 10: the apex is the pose's centre; corner (w, h) lies on the ray of
  // the pixel corner (w - 0.5, h - 0.5) at the drawn depth along the optical axis.
  const Transform& T = r.policy_poses[10];
  const size_t apex = 25 + 5;
  EXPECT_LT((p.vertices[apex] - T.translation()).norm(), 1e-5);
  const Eigen::Vector3d c = T.inverse() * p.vertices[apex + 3];
  EXPECT_NEAR(c.z(), fp.frustum_depth_m, 1e-5);
  EXPECT_NEAR(c.x() / c.z() * k.fx + k.cx, k.width - 0.5, 0.02);  // 1 um text precision at 5 cm: 0.006 px
  EXPECT_NEAR(c.y() / c.z() * k.fy + k.cy, k.height - 0.5, 0.02);
  // The U's fingers are the opening apart.
  const size_t u0 = 25 + 15;
  EXPECT_NEAR((p.vertices[u0] - p.vertices[u0 + 3]).norm(), 0.07, 1e-5);
  fp.frustum_every_steps = 0;
  EXPECT_THROW(trialFigurePly(s, r, k, fp), UsageError);
}

TEST(TrialFigure, TheLoopRecordsOnePosePerFrameAndPolicyStep) {
  SimScene s = test::boxScene(Eigen::Vector3d(0.12, 0.12, 0.12), 0.2);  // never graspable
  test::placeStartCamera(s, 50, 180, 0.45);
  test::LoopFixture fx;
  fx.in.loop.max_views = 12;
  const TrialResult r = runTrial(s, parsePolicy("circular"), fx.in, 7, true);
  ASSERT_EQ(r.outcome, "abort");
  ASSERT_EQ(r.camera_path.size(), static_cast<size_t>(r.frames_fused));
  ASSERT_EQ(r.policy_poses.size(), static_cast<size_t>(r.views));
  EXPECT_EQ(r.frames_fused, 72);
  for (size_t i = 0; i < r.frames.size(); ++i) EXPECT_TRUE(r.camera_path[i].isApprox(r.frames[i].T_W_C, 0.0));
  const ParsedPly p = parse(trialFigurePly(s, r, fx.in.loop.intrinsics()));
  EXPECT_EQ(p.comments.at("frusta").rfind("2 ", 0), 0u);  // steps 0 and 10 of 12
  EXPECT_EQ(p.counts.at("edge"), 71u + 2u * 8u);
  EXPECT_EQ(p.comments.at("grasp").rfind("0", 0), 0u);
}

}  // namespace
}  // namespace probgrasp::sim
