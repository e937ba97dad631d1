#include <cmath>
#include <fstream>
#include <iterator>
#include <set>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "io_test_util.hpp"
#include "probgrasp/core/random.hpp"
#include "probgrasp/io/dataset_spec.hpp"
#include "probgrasp/io/depth_png.hpp"
#include "probgrasp/io/robi.hpp"
#include "robi_expect.hpp"

using namespace probgrasp;
using namespace probgrasp::io;
namespace fx = probgrasp::test::robi_tiny;
namespace fs = std::filesystem;

namespace {
std::string fixtureScene() { return (probgrasp::test::fixtureRoot() / "Tiny" / "Scene_1").string(); }

void expectPose(const Transform& T, const Eigen::Matrix4d& expected, double tol = 1e-9) {
  EXPECT_LT((T.matrix() - expected).cwiseAbs().maxCoeff(), tol) << T.matrix() << "\nvs\n" << expected;
}
}  // namespace

// The toolkit README's table, written out view by view.
TEST(RobiViewMapping, MatchesToolkitReadme) {
  for (int scene : {1, 2, 3}) {
    for (int j = 0; j <= 16; ++j) EXPECT_EQ(robiGtViewToSensorView(scene, j), 71 + j);
    EXPECT_EQ(robiGtViewToSensorView(scene, 17), -1);
  }
  const std::vector<int> scene67 = {12, 13, 14, 16, 18, 22, 24, 25, 26, 27, 28, 29,
                                    30, 31, 32, 33, 34, 35, 36, 37, 38, 39, 40, 41};
  for (int scene : {6, 7}) {
    for (size_t j = 0; j < scene67.size(); ++j)
      EXPECT_EQ(robiGtViewToSensorView(scene, static_cast<int>(j)), scene67[j]);
    EXPECT_EQ(robiGtViewToSensorView(scene, 24), -1);
  }
  for (int scene : {4, 5}) {
    EXPECT_EQ(robiGtViewToSensorView(scene, 0), 0);
    EXPECT_EQ(robiGtViewToSensorView(scene, 105), 105);
    EXPECT_EQ(robiGtViewToSensorView(scene, 106), -1);
  }
  for (int scene : {8, 9}) {
    EXPECT_EQ(robiGtViewToSensorView(scene, 33), 33);
    EXPECT_EQ(robiGtViewToSensorView(scene, 67), 67);
    EXPECT_EQ(robiGtViewToSensorView(scene, 68), -1);
  }
  EXPECT_EQ(robiGtViewToSensorView(1, -1), -1);
  EXPECT_EQ(robiGtViewToSensorView(10, 0), -1);
  EXPECT_EQ(robiGtViewToSensorView(0, 0), -1);
}

TEST(RobiReader, ReadsTheFixture) {
  auto seq = openDataset("robi:" + fixtureScene());
  ASSERT_EQ(seq->size(), 3u);
  const Intrinsics& k = seq->intrinsics();
  EXPECT_EQ(k.width, fx::kWidth);
  EXPECT_EQ(k.height, fx::kHeight);
  EXPECT_EQ(k.fx, 10.0);
  EXPECT_EQ(k.cx, 3.5);
  EXPECT_DOUBLE_EQ(k.depth_unit_m, fx::kUnitM);
  EXPECT_EQ(seq->metadata().kind, "robi");
  EXPECT_EQ(seq->metadata().sensor, "ensenso");
  EXPECT_EQ(seq->metadata().name, "Tiny/Scene_1");
  EXPECT_EQ(seq->metadata().extra.at("pose_unit"), "mm (auto)");
  const int views[] = {71, 72, 73};
  for (size_t i = 0; i < 3; ++i) {
    const DepthFrame f = seq->frame(i);
    EXPECT_EQ(f.index, static_cast<int>(i));
    expectPose(f.T_W_C, fx::camPose(views[i]), 1e-9);
    for (int v = 0; v < fx::kHeight; ++v)
      for (int u = 0; u < fx::kWidth; ++u)
        EXPECT_FLOAT_EQ(f.depth(u, v), static_cast<float>(fx::ensensoCounts(views[i], u, v) * fx::kUnitM));
    EXPECT_NE(f.source.find("DEPTH_view_" + std::to_string(views[i]) + ".png"), std::string::npos);
  }
  // Objects: poses in metres, meshes from models/Tiny.ply (mm), world boxes.
  const auto& objects = seq->scene().objects;
  ASSERT_EQ(objects.size(), 2u);
  EXPECT_EQ(objects[0].name, "Object_1");
  EXPECT_EQ(objects[0].id, 1);
  EXPECT_EQ(objects[1].id, 2);
  EXPECT_LT((objects[0].T_W_O.translation() - Eigen::Vector3d(0.010, 0.020, 0.030)).norm(), 1e-12);
  ASSERT_TRUE(objects[0].mesh);
  const auto b0 = objects[0].worldBounds();
  ASSERT_TRUE(b0);
  EXPECT_LT((b0->min() - Eigen::Vector3d(0.0, 0.015, 0.0275)).norm(), 1e-7);
  EXPECT_LT((b0->max() - Eigen::Vector3d(0.020, 0.025, 0.0325)).norm(), 1e-7);
  const auto b1 = objects[1].worldBounds();  // rotated 90 deg about z: the 20 mm side lies along y
  ASSERT_TRUE(b1);
  EXPECT_LT((b1->min() - Eigen::Vector3d(-0.020, -0.005, 0.0275)).norm(), 1e-7);
  EXPECT_LT((b1->max() - Eigen::Vector3d(-0.010, 0.015, 0.0325)).norm(), 1e-7);
}

TEST(RobiReader, GroundTruthUsesTheViewMapping) {
  auto seq = openDataset("robi:" + fixtureScene() + "?gt=1");
  ASSERT_EQ(seq->size(), 2u);
  for (size_t j = 0; j < 2; ++j) {
    const DepthFrame f = seq->frame(j);
    // Scene 1: GT view j is Ensenso view 71 + j, whose JSON holds the pose.
    expectPose(f.T_W_C, fx::camPose(robiGtViewToSensorView(1, static_cast<int>(j))));
    EXPECT_FLOAT_EQ(f.depth(3, 2), static_cast<float>(fx::gtCounts(3, 2) * fx::kUnitM));
    EXPECT_NE(f.source.find("GT_Depth_Raw"), std::string::npos);
  }
  auto subset = openDataset("robi:" + fixtureScene() + "?gt_subset=1");
  ASSERT_EQ(subset->size(), 2u);
  expectPose(subset->frame(1).T_W_C, fx::camPose(72));
  EXPECT_FLOAT_EQ(subset->frame(1).depth(1, 1), static_cast<float>(fx::ensensoCounts(72, 1, 1) * fx::kUnitM));
}

TEST(RobiReader, OtherSensorAndOverrides) {
  auto rs = openDataset("robi:" + fixtureScene() + "?sensor=RealSense");
  ASSERT_EQ(rs->size(), 1u);
  EXPECT_EQ(rs->intrinsics().fx, 8.0);
  EXPECT_EQ(rs->metadata().sensor, "d435");
  EXPECT_FLOAT_EQ(rs->frame(0).depth(5, 0), static_cast<float>((12000 + 5) * fx::kUnitM));
  EXPECT_THROW(openDataset("robi:" + fixtureScene() + "?sensor=RealSense&gt=1"), UsageError);

  auto metres = openDataset("robi:" + fixtureScene() + "?pose_unit=m");
  EXPECT_DOUBLE_EQ(metres->frame(0).T_W_C.translation().z(), 500.0);
  EXPECT_THROW(openDataset("robi:" + fixtureScene() + "?pose_unit=cm"), UsageError);

  const auto cam = probgrasp::test::fixtureRoot() / "cam" / "RealSense_DEPTH.yml";
  auto explicit_cam = openDataset("robi:" + fixtureScene() + "?cam=" + cam.string());
  EXPECT_EQ(explicit_cam->intrinsics().fx, 8.0);

  auto category = openDataset("robi:" + fixtureScene() + "?category=high_gloss");
  EXPECT_EQ(category->metadata().category, "high_gloss");
  EXPECT_EQ(category->scene().objects[0].category, "high_gloss");
}

TEST(RobiReader, ModelsFolder) {
  const fs::path root = probgrasp::test::copyFixture();
  const std::string scene = (root / "Tiny" / "Scene_1").string();
  const fs::path elsewhere = root.parent_path() / "cad";
  fs::create_directories(elsewhere);
  fs::rename(root / "models" / "Tiny.ply", elsewhere / "Tiny.ply");
  auto none = openDataset("robi:" + scene);
  ASSERT_EQ(none->scene().objects.size(), 2u);
  EXPECT_FALSE(none->scene().objects[0].mesh);
  EXPECT_NE(none->metadata().extra.at("models").find("not found"), std::string::npos);
  auto given = openDataset("robi:" + scene + "?models=" + elsewhere.string());
  EXPECT_TRUE(given->scene().objects[1].mesh);
  probgrasp::test::expectError<DataError>(
      [&] { openDataset("robi:" + scene + "?models=" + (root / "models").string()); }, {"Tiny.{ply,stl,obj}"});
}

namespace {

// An in-memory scene with quantised depth so that the round trip is exact.
RobiSceneData makeScene(std::uint64_t seed) {
  RobiSceneData d;
  d.object_name = "Synth";
  d.scene_number = 2;
  d.category = "glossy";
  d.intrinsics.width = 7;
  d.intrinsics.height = 5;
  d.intrinsics.fx = d.intrinsics.fy = 9.5;
  d.intrinsics.cx = 3.0;
  d.intrinsics.cy = 2.0;
  d.intrinsics.depth_unit_m = 3.125e-5;
  Rng rng = makeRng(seed);
  for (int i = 0; i < 3; ++i) {
    DepthFrame f;
    f.index = i;
    f.timestamp_s = 0.25 * i;
    f.depth = DepthImage(7, 5, 0.0f);
    for (float& z : f.depth.pixels()) {
      const double counts = std::round(uniform(rng, 12000, 40000));
      z = static_cast<float>(counts * d.intrinsics.depth_unit_m);
    }
    f.depth(1, 1) = 0.0f;
    const Eigen::Vector3d axis = Eigen::Vector3d(uniform(rng, -1, 1), uniform(rng, -1, 1), 1).normalized();
    f.T_W_C = Transform::Identity();
    f.T_W_C.linear() = Eigen::AngleAxisd(uniform(rng, 0, 3), axis).toRotationMatrix();
    f.T_W_C.translation() = Eigen::Vector3d(uniform(rng, -0.3, 0.3), uniform(rng, -0.3, 0.3), uniform(rng, 0.3, 0.8));
    d.frames.push_back(f);
    DepthFrame g = f;
    g.depth(2, 2) = static_cast<float>(20000 * d.intrinsics.depth_unit_m);
    d.gt_frames.push_back(g);
  }
  auto mesh = std::make_shared<TriangleMesh>();
  mesh->vertices = {{0, 0, 0}, {0.01f, 0, 0}, {0, 0.02f, 0}, {0, 0, 0.005f}};
  mesh->triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  for (int i = 0; i < 2; ++i) {
    ObjectInstance o;
    o.name = "part_" + std::to_string(i);
    o.id = i + 1;
    o.category = i ? "chrome" : "matte";
    o.mesh = mesh;  // shared: written once
    o.T_W_O = Transform::Identity();
    o.T_W_O.linear() = Eigen::AngleAxisd(0.3 * (i + 1), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    o.T_W_O.translation() = Eigen::Vector3d(0.05 * i, -0.02, 0.01);
    d.scene.objects.push_back(o);
  }
  ObjectInstance bin;
  bin.name = "bin";
  bin.mesh = std::make_shared<TriangleMesh>(*mesh);
  bin.T_W_O.translation() = Eigen::Vector3d(0, 0, -0.01);
  d.scene.fixtures.push_back(bin);
  return d;
}

}  // namespace

TEST(RobiWriter, RoundTripIsExact) {
  const RobiSceneData d = makeScene(11);
  const fs::path root = probgrasp::test::scratch();
  writeRobiScene(d, root);
  EXPECT_TRUE(fs::exists(root / "cam" / "Ensenso_DEPTH.yml"));
  EXPECT_TRUE(fs::exists(root / "models" / "part_0.ply"));
  EXPECT_FALSE(fs::exists(root / "models" / "part_1.ply"));  // shares part_0's mesh
  {  // The model file says what it holds: millimetres (the ROBI convention), also in the metadata.
    std::ifstream in(root / "models" / "part_0.ply");
    std::string header((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    header = header.substr(0, header.find("end_header"));
    EXPECT_NE(header.find("comment probgrasp mesh, millimetres"), std::string::npos) << header;
  }
  const std::string scene = (root / "Synth" / "Scene_2").string();
  for (bool gt : {false, true}) {
    auto seq = openDataset("robi:" + scene + (gt ? "?gt=1" : ""));
    EXPECT_TRUE(seq->intrinsics() == d.intrinsics);
    ASSERT_EQ(seq->size(), d.frames.size());
    const auto& frames = gt ? d.gt_frames : d.frames;
    for (size_t i = 0; i < frames.size(); ++i) {
      const DepthFrame f = seq->frame(i);
      EXPECT_TRUE(f.depth == frames[i].depth) << "frame " << i;
      EXPECT_LT((f.T_W_C.matrix() - frames[i].T_W_C.matrix()).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_DOUBLE_EQ(f.timestamp_s, frames[i].timestamp_s);
    }
    EXPECT_EQ(seq->metadata().category, "glossy");
    EXPECT_EQ(seq->metadata().extra.at("model_unit"), "mm");
    const auto& objects = seq->scene().objects;
    ASSERT_EQ(objects.size(), 2u);
    for (size_t i = 0; i < 2; ++i) {
      EXPECT_EQ(objects[i].name, d.scene.objects[i].name);
      EXPECT_EQ(objects[i].id, d.scene.objects[i].id);
      EXPECT_EQ(objects[i].category, d.scene.objects[i].category);
      EXPECT_LT((objects[i].T_W_O.matrix() - d.scene.objects[i].T_W_O.matrix()).cwiseAbs().maxCoeff(), 1e-12);
      ASSERT_TRUE(objects[i].mesh);
      ASSERT_EQ(objects[i].mesh->vertexCount(), 4u);
      for (size_t v = 0; v < 4; ++v)
        EXPECT_LT((objects[i].mesh->vertices[v] - d.scene.objects[i].mesh->vertices[v]).norm(), 1e-7);
    }
    ASSERT_EQ(seq->scene().fixtures.size(), 1u);
    EXPECT_EQ(seq->scene().fixtures[0].name, "bin");
    EXPECT_LT((seq->scene().fixtures[0].T_W_O.translation() - Eigen::Vector3d(0, 0, -0.01)).norm(), 1e-12);
  }
  // Same indices for GT: gt_subset keeps every view (identity mapping from scene_info.json).
  EXPECT_EQ(openDataset("robi:" + scene + "?gt_subset=1")->size(), 3u);
}

TEST(RobiWriter, SameSceneSameBytes) {
  const RobiSceneData d = makeScene(5);
  const fs::path a = probgrasp::test::scratch("_a"), b = probgrasp::test::scratch("_b");
  writeRobiScene(d, a);
  writeRobiScene(d, b);
  size_t files = 0;
  for (const auto& e : fs::recursive_directory_iterator(a)) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), a);
    EXPECT_EQ(probgrasp::test::readBytes(e.path()), probgrasp::test::readBytes(b / rel)) << rel;
    ++files;
  }
  EXPECT_GT(files, 10u);
  // A different seed gives different depth bytes (the comparison above can fail).
  const fs::path c = probgrasp::test::scratch("_c");
  writeRobiScene(makeScene(6), c);
  EXPECT_NE(probgrasp::test::readBytes(a / "Synth/Scene_2/Ensenso/Depth/DEPTH_view_0.png"),
            probgrasp::test::readBytes(c / "Synth/Scene_2/Ensenso/Depth/DEPTH_view_0.png"));
}

TEST(RobiWriter, RefusesConflictsAndBadData) {
  RobiSceneData d = makeScene(1);
  const fs::path root = probgrasp::test::scratch();
  writeRobiScene(d, root);
  RobiSceneData other = d;
  other.scene_number = 3;
  other.intrinsics.fx = 20;
  probgrasp::test::expectError<DataError>([&] { writeRobiScene(other, root); },
                                          {"Ensenso_DEPTH.yml", "different intrinsics"});
  RobiSceneData dup = makeScene(1);
  dup.scene.objects[1].name = dup.scene.objects[0].name;
  probgrasp::test::expectError<DataError>([&] { writeRobiScene(dup, probgrasp::test::scratch("_dup")); },
                                          {"duplicate", "part_0"});
  RobiSceneData wrong = makeScene(1);
  wrong.frames[1].depth = DepthImage(3, 3, 0.5f);
  probgrasp::test::expectError<DataError>([&] { writeRobiScene(wrong, probgrasp::test::scratch("_size")); },
                                          {"3x3", "7x5"});
}

TEST(RobiWriter, ScenesSharingARootKeepTheirOwnModels) {
  const fs::path root = probgrasp::test::scratch();
  RobiSceneData a = makeScene(1);
  RobiSceneData b = makeScene(1);
  b.scene_number = 3;
  auto bigger = std::make_shared<TriangleMesh>(*a.scene.objects[0].mesh);
  for (auto& v : bigger->vertices) v *= 2.0f;
  for (auto& o : b.scene.objects) o.mesh = bigger;  // same names, different mesh
  writeRobiScene(a, root);
  writeRobiScene(b, root);
  writeRobiScene(a, root);  // rewriting an identical scene reuses its files
  EXPECT_TRUE(fs::exists(root / "models" / "part_0_2.ply"));
  EXPECT_FALSE(fs::exists(root / "models" / "part_0_3.ply"));
  auto sa = openDataset("robi:" + (root / "Synth" / "Scene_2").string());
  auto sb = openDataset("robi:" + (root / "Synth" / "Scene_3").string());
  const float ya = sa->scene().objects[0].mesh->vertices[2].y(), yb = sb->scene().objects[0].mesh->vertices[2].y();
  EXPECT_NEAR(ya, 0.02f, 1e-7);
  EXPECT_NEAR(yb, 0.04f, 1e-7);
  for (const auto& e : fs::directory_iterator(root / "models"))
    EXPECT_NE(e.path().filename().string().rfind(".incoming", 0), 0u) << e.path();
}
