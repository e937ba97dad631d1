// synth:tabletop: parameters, layout (objects resting on the table, no overlaps), cameras
// on the hemisphere looking at the target, the noise-free recording against the analytic
// table plane, determinism, the repository's YCB models, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"
#include "probgrasp/io/dataset_spec.hpp"
#include "probgrasp/synth/synth.hpp"
#include "probgrasp/synth/tabletop_scene.hpp"
#include "probgrasp/synth/ycb_model.hpp"
#include "repo_data.hpp"
#include "synth_test_cache.hpp"

namespace fs = std::filesystem;
using namespace probgrasp;
using namespace probgrasp::synth;

namespace {

TabletopParams fromSpec(const std::string& s) { return tabletopParamsFromSpec(io::parseDatasetSpec(s)); }

fs::path freshDir(const std::string& name) { return test_support::freshDir("tabletop", name); }

class Tabletop : public test_support::SynthCacheTest {};

using test_support::readTree;

// Numbers equal to 1e-9 relative (degrees in the YAML vs radians in the code), the rest exactly.
void expectJsonNear(const nlohmann::json& a, const nlohmann::json& b, const std::string& path) {
  if (a.is_number() && b.is_number()) {
    const double x = a.get<double>(), y = b.get<double>();
    EXPECT_NEAR(x, y, 1e-9 * std::max(1.0, std::abs(y))) << path;
  } else if (a.is_object() && b.is_object()) {
    EXPECT_EQ(a.size(), b.size()) << path;
    for (auto it = b.begin(); it != b.end(); ++it) {
      ASSERT_TRUE(a.contains(it.key())) << path << "." << it.key();
      expectJsonNear(a.at(it.key()), it.value(), path + "." + it.key());
    }
  } else if (a.is_array() && b.is_array()) {
    ASSERT_EQ(a.size(), b.size()) << path;
    for (size_t i = 0; i < a.size(); ++i) expectJsonNear(a[i], b[i], path + "[" + std::to_string(i) + "]");
  } else {
    EXPECT_EQ(a, b) << path;
  }
}

std::vector<double> parseBox(const std::string& s) {
  std::vector<double> v;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) v.push_back(std::stod(item));
  return v;
}

// Slab test: does the segment p + t d, t in [t0, t1], cross the box?
bool segmentHitsBox(const Eigen::Vector3d& p, const Eigen::Vector3d& d, double t0, double t1,
                    const Eigen::AlignedBox3d& b) {
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-15) {
      if (p[k] < b.min()[k] || p[k] > b.max()[k]) return false;
      continue;
    }
    double a = (b.min()[k] - p[k]) / d[k], c = (b.max()[k] - p[k]) / d[k];
    if (a > c) std::swap(a, c);
    t0 = std::max(t0, a);
    t1 = std::min(t1, c);
    if (t0 > t1) return false;
  }
  return true;
}

}  // namespace

TEST(TabletopParams, SpecKeysDefaultsAndConfigFile) {
  const TabletopParams d = fromSpec("synth:tabletop");
  EXPECT_EQ(d.object, "cylinder");
  EXPECT_EQ(d.views, 16);
  EXPECT_EQ(d.objects, 1);
  EXPECT_EQ(d.sensor, "d435");
  const Intrinsics k = d.intrinsics();
  EXPECT_EQ(k.width, 640);
  EXPECT_EQ(k.height, 480);
  EXPECT_DOUBLE_EQ(k.fx, 615.0);
  EXPECT_DOUBLE_EQ(k.fy, 615.0);
  EXPECT_DOUBLE_EQ(fromSpec("synth:tabletop?resolution=1280x720").intrinsics().fx, 922.5);

  const TabletopParams p = fromSpec("synth:tabletop?object=box&views=5&seed=7&objects=3&sensor=realsense&gt=1");
  EXPECT_EQ(p.object, "box");
  EXPECT_EQ(p.views, 5);
  EXPECT_EQ(p.seed, 7u);
  EXPECT_EQ(p.objects, 3);
  EXPECT_EQ(p.sensor, "d435");
  EXPECT_EQ(canonicalTabletopSpec(p),
            "synth:tabletop?object=box&objects=3&resolution=640x480&seed=7&sensor=d435&views=5");

  // configs/synth/tabletop.yaml holds exactly the compiled-in defaults.
  const TabletopParams file = loadTabletopParams(std::string(PROBGRASP_SOURCE_DIR) + "/configs/synth/tabletop.yaml");
  expectJsonNear(toJson(file), toJson(TabletopParams{}), "tabletop");
}

TEST(TabletopParams, BadInputNamesTheKey) {
  for (const char* bad :
       {"synth:tabletop?object=pyramid", "synth:tabletop?object=Ycb../x", "synth:tabletop?views=0",
        "synth:tabletop?objects=0", "synth:tabletop?seed=-1", "synth:tabletop?sensor=lidar",
        "synth:tabletop?resolution=800x600", "synth:tabletop?colour=red", "synth:tabletop?frames_per_view=0",
        "synth:tabletop?frames_per_view=301", "synth:tabletop?views=100&frames_per_view=31"}) {
    EXPECT_THROW(fromSpec(bad), UsageError) << bad;
  }
  try {
    fromSpec("synth:tabletop?object=pyramid");
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("object"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("pyramid"), std::string::npos) << e.what();
  }
  const fs::path cfg = freshDir("badcfg.yaml");
  std::ofstream(cfg) << "cameras:\n  theta_max_deg: 95\n";
  try {
    loadTabletopParams(cfg.string());
    FAIL();
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("theta"), std::string::npos) << e.what();
  }
  fs::remove(cfg);
}

TEST(TabletopLayout, ObjectsRestOnTheTableWithoutOverlap) {
  for (const char* object : {"box", "cylinder", "sphere", "superquadric"}) {
    TabletopParams p = fromSpec(std::string("synth:tabletop?objects=5&seed=4&object=") + object);
    const TabletopLayout l = makeTabletopLayout(p);
    ASSERT_EQ(l.scene.objects.size(), 5u) << object;
    ASSERT_EQ(l.scene.fixtures.size(), 1u);
    // The table's top face is the plane z = 0.
    const auto table = *l.scene.fixtures[0].worldBounds();
    EXPECT_NEAR(table.max().z(), p.table_top_z_m, 1e-6);
    // Target: bbox centre at (0.5, 0) in x-y.
    EXPECT_NEAR(l.target_bounds.center().x(), 0.5, 1e-6) << object;
    EXPECT_NEAR(l.target_bounds.center().y(), 0.0, 1e-6) << object;
    std::vector<Eigen::Vector2d> centre;
    std::vector<double> radius;
    for (const auto& o : l.scene.objects) {
      // Lowest vertex of the posed mesh on the table top (within 1 mm).
      double zmin = 1e9;
      Eigen::Vector2d c = (o.T_W_O * Eigen::Vector3d::Zero()).head<2>();
      if (o.id == 1) c = l.target_bounds.center().head<2>();
      double r = 0;
      for (const auto& v : o.mesh->vertices) {
        const Eigen::Vector3d w = o.T_W_O * v.cast<double>();
        zmin = std::min(zmin, w.z());
        r = std::max(r, (w.head<2>() - c).norm());
      }
      EXPECT_NEAR(zmin, p.table_top_z_m, 1e-3) << o.name;
      // On the table.
      EXPECT_GE(c.x() - r, table.min().x()) << o.name;
      EXPECT_LE(c.x() + r, table.max().x()) << o.name;
      centre.push_back(c);
      radius.push_back(r);
    }
    // Footprint circles (from the posed vertices, independent of the placement code)
    // keep apart: the objects cannot overlap.
    for (size_t i = 0; i < centre.size(); ++i)
      for (size_t j = i + 1; j < centre.size(); ++j)
        EXPECT_GE((centre[i] - centre[j]).norm(), radius[i] + radius[j]) << object << " " << i << " " << j;
  }
}

TEST(TabletopLayout, WorkspaceIsTheTable9CubeAroundTheTarget) {
  const TabletopParams p = fromSpec("synth:tabletop?object=box");
  const TabletopLayout l = makeTabletopLayout(p);
  const Eigen::Vector3d size = l.workspace.sizes();
  EXPECT_NEAR(size.x(), 0.3, 1e-12);
  EXPECT_NEAR(size.y(), 0.3, 1e-12);
  EXPECT_NEAR(size.z(), 0.3, 1e-12);
  EXPECT_TRUE(l.workspace.contains(l.target_bounds));
  EXPECT_LT(l.workspace.min().z(), p.table_top_z_m);  // the table top is inside
  EXPECT_NEAR(l.workspace.center().x(), l.target_bounds.center().x(), 1e-12);
}

TEST(TabletopCameras, LookAtTheTargetFromTheHemisphere) {
  const TabletopParams p = fromSpec("synth:tabletop?views=24&seed=9");
  const TabletopLayout l = makeTabletopLayout(p);
  const auto views = makeTabletopCameraViews(p, l.look_at);
  ASSERT_EQ(views.size(), 24u);
  const Intrinsics k = p.intrinsics();
  const double deg = M_PI / 180;
  for (const auto& v : views) {
    const Eigen::Vector3d pos = v.T_W_C.translation();
    const Eigen::Vector3d rel = pos - l.target_bounds.center();
    const double r = rel.norm();
    EXPECT_GE(r, p.distance_min_m - 1e-9);
    EXPECT_LE(r, p.distance_max_m + 1e-9);
    const double theta = std::acos(rel.z() / r);  // polar angle from the vertical (note 9)
    EXPECT_GE(theta, p.theta_min_deg * deg - 1e-9);
    EXPECT_LE(theta, p.theta_max_deg * deg + 1e-9);
    // The target's bbox centre projects onto the principal point.
    const Eigen::Vector3d c_C = v.T_W_C.inverse() * l.target_bounds.center();
    EXPECT_GT(c_C.z(), 0);
    EXPECT_NEAR(k.fx * c_C.x() / c_C.z() + k.cx, k.cx, 1e-6);
    EXPECT_NEAR(k.fy * c_C.y() / c_C.z() + k.cy, k.cy, 1e-6);
    // Image x along increasing phi: moving the camera by +dphi moves it along +x_C.
    const double phi = std::atan2(rel.y(), rel.x());
    const Eigen::Vector3d dpos(-std::sin(phi), std::cos(phi), 0.0);
    EXPECT_GT(v.T_W_C.linear().col(0).dot(dpos), 0.99);
    EXPECT_NEAR(v.T_W_C.linear().determinant(), 1.0, 1e-9);
  }
}

TEST_F(Tabletop, NoiseFreeDepthMatchesTheAnalyticTablePlane) {
  auto gt = io::openDataset("synth:tabletop?object=cylinder&views=3&seed=2&gt=1");
  auto noisy = io::openDataset("synth:tabletop?object=cylinder&views=3&seed=2");
  ASSERT_EQ(gt->size(), 3u);
  const Intrinsics k = gt->intrinsics();
  const TabletopParams p = fromSpec("synth:tabletop?object=cylinder&views=3&seed=2");
  const Eigen::AlignedBox3d target = *gt->scene().objects.at(0).worldBounds();
  int checked = 0, n_noisy = 0;
  double sum_z = 0, sum_z2 = 0;
  for (size_t i = 0; i < gt->size(); ++i) {
    const DepthFrame f = gt->frame(i);
    const DepthFrame g = noisy->frame(i);
    EXPECT_NEAR(f.timestamp_s, 0.2 * static_cast<double>(i), 1e-12);
    EXPECT_TRUE(f.T_W_C.isApprox(g.T_W_C, 1e-9));
    for (int v = 5; v < k.height; v += 13)
      for (int u = 5; u < k.width; u += 17) {
        // The analytic ray through the pixel centre and its hit with the plane z = 0.
        const Eigen::Vector3d d_C((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
        const Eigen::Vector3d d = f.T_W_C.linear() * d_C, o = f.T_W_C.translation();
        const double t = (p.table_top_z_m - o.z()) / d.z();  // z depth = t (d_C.z = 1)
        if (!(t > 0)) continue;
        const Eigen::Vector3d hit = o + t * d;
        if (std::abs(hit.x() - 0.5) > 0.45 || std::abs(hit.y()) > 0.45) continue;  // well inside the table
        Eigen::AlignedBox3d grown = target;
        grown.extend(target.min() - Eigen::Vector3d::Constant(0.01))
            .extend(target.max() + Eigen::Vector3d::Constant(0.01));
        if (segmentHitsBox(o, d, 0.0, t, grown)) continue;           // the object may occlude or smear it
        const double theta = std::acos(std::abs(d.z()) / d.norm());  // incidence on the plane
        const float z = f.depth(u, v);
        if (theta > 85 * M_PI / 180) {
          EXPECT_EQ(z, 0.0f);  // thesis 3.3.2: rejected beyond 85 deg
          continue;
        }
        ASSERT_GT(z, 0.0f) << "view " << i << " pixel " << u << "," << v;
        EXPECT_NEAR(z, t, 0.5 * k.depth_unit_m + 1e-6) << "view " << i << " pixel " << u << "," << v;
        ++checked;
        if (g.depth(u, v) > 0 && theta < 60 * M_PI / 180) {
          // Ahn et al. 2019 (THESIS-NOTES 4), written out here independently of lib/sensor.
          const double sigma = 0.001063 + 0.0007278 * t + 0.003949 * t * t +
                               0.022 * std::pow(t, 1.5) * theta / std::pow(M_PI / 2 - theta, 2);
          const double zn = (g.depth(u, v) - t) / sigma;
          sum_z += zn;
          sum_z2 += zn * zn;
          ++n_noisy;
        }
      }
  }
  EXPECT_GT(checked, 500);
  // The sensor recording scatters around the same plane with the D435 model's sigma:
  // normalized residuals have mean ~0 and rms ~1.
  ASSERT_GT(n_noisy, 500);
  const double mean = sum_z / n_noisy, rms = std::sqrt(sum_z2 / n_noisy);
  EXPECT_LT(std::abs(mean), 0.15) << n_noisy;
  EXPECT_NEAR(rms, 1.0, 0.1) << n_noisy;
}

// Sensor-rate recording: K frames per view at the view's pose, each with its own noise
// draw (stream = frame index), timestamps 1 / sensor_rate_hz apart within a view and views
// dwell max(frame_period_s, K / rate) apart; the ground truth repeats the view's exact frame.
TEST_F(Tabletop, FramesPerViewRecordsIndependentDrawsAtEachView) {
  const std::string one = "synth:tabletop?object=cylinder&views=2&seed=2";
  const std::string three = one + "&frames_per_view=3";
  const TabletopParams p = fromSpec(three);
  EXPECT_EQ(p.frames_per_view, 3);
  EXPECT_EQ(canonicalTabletopSpec(p),
            "synth:tabletop?frames_per_view=3&object=cylinder&objects=1&resolution=640x480&seed=2&sensor=d435&views=2");
  EXPECT_NE(cacheEntryName(io::parseDatasetSpec(three)).find("_n2x3_"), std::string::npos);
  EXPECT_EQ(cacheEntryName(io::parseDatasetSpec(one)).find("x1"), std::string::npos);

  auto a = io::openDataset(one), a_gt = io::openDataset(one + "&gt=1");
  auto b = io::openDataset(three), b_gt = io::openDataset(three + "&gt=1");
  ASSERT_EQ(a->size(), 2u);
  ASSERT_EQ(b->size(), 6u);
  ASSERT_EQ(b_gt->size(), 6u);
  auto same = [](const DepthImage& x, const DepthImage& y) { return x == y; };
  const double dwell = std::max(p.frame_period_s, 3 / p.sensor_rate_hz);
  for (size_t n = 0; n < 6; ++n) {
    const size_t view = n / 3, j = n % 3;
    const DepthFrame f = b->frame(n), g = b_gt->frame(n);
    EXPECT_NEAR(f.timestamp_s, view * dwell + j / p.sensor_rate_hz, 1e-12) << n;
    EXPECT_TRUE(f.T_W_C.isApprox(a->frame(view).T_W_C, 1e-12)) << n;
    EXPECT_TRUE(same(g.depth, a_gt->frame(view).depth)) << "gt frame " << n << " is the view's exact frame";
    if (j > 0) EXPECT_FALSE(same(f.depth, b->frame(n - 1).depth)) << "frame " << n << ": a new noise draw";
  }
  // Frame 0 uses noise stream 0 at view 0 in both recordings.
  EXPECT_TRUE(same(b->frame(0).depth, a->frame(0).depth));
}

TEST_F(Tabletop, SameSeedSameBytesAndDatasetInfoFacts) {
  const char* spec = "synth:tabletop?object=box&views=2&seed=5&objects=3";
  const fs::path a = cache_ / "a", b = cache_ / "b";
  const nlohmann::json summary = writeSynthDataset(io::parseDatasetSpec(spec), a, false);
  writeSynthDataset(io::parseDatasetSpec(spec), b, false);
  EXPECT_EQ(summary.at("objects"), 3);
  const auto ta = readTree(a), tb = readTree(b);
  ASSERT_FALSE(ta.empty());
  EXPECT_EQ(ta.size(), tb.size());
  EXPECT_TRUE(ta == tb);
  EXPECT_TRUE(ta.count("Tabletop/Scene_1/RealSense/list.txt"));
  EXPECT_TRUE(ta.count("Tabletop/Scene_1/GT_Depth_Raw/DEPTH_view_1.png"));
  const fs::path c = cache_ / "c";
  writeSynthDataset(io::parseDatasetSpec("synth:tabletop?object=box&views=2&seed=6&objects=3"), c, false);
  EXPECT_FALSE(readTree(c) == ta);

  // Through the dataset kind (cache): objects with world bboxes, the workspace in the metadata.
  auto seq = io::openDataset(spec);
  EXPECT_EQ(seq->size(), 2u);
  EXPECT_EQ(seq->scene().objects.size(), 3u);
  const ObjectInstance* target_obj = nullptr;
  for (const auto& o : seq->scene().objects)
    if (o.name == "target_box") target_obj = &o;
  ASSERT_NE(target_obj, nullptr);
  const auto ws = parseBox(seq->metadata().extra.at("workspace_bounds_m"));
  const auto tb_box = parseBox(seq->metadata().extra.at("target_bbox_m"));
  ASSERT_EQ(ws.size(), 6u);
  ASSERT_EQ(tb_box.size(), 6u);
  EXPECT_NEAR(ws[3] - ws[0], 0.3, 1e-9);
  EXPECT_NEAR(ws[2], -0.03, 1e-9);
  const Eigen::AlignedBox3d target = *target_obj->worldBounds();
  EXPECT_NEAR(tb_box[5], target.max().z(), 1e-4);  // models are stored in mm (float)
  EXPECT_NEAR(tb_box[5], 0.12, 1e-6);              // the box is 0.12 m tall, on z = 0
  EXPECT_TRUE(fs::path(cacheEntryName(io::parseDatasetSpec(spec))).string().rfind("tabletop_box_s5_k3", 0) == 0);
  // Bin cache names keep their form.
  EXPECT_TRUE(cacheEntryName(io::parseDatasetSpec("synth:bin?fill=low")).rfind("bin_low_matte_s1", 0) == 0);
}

TEST(TabletopYcb, MissingObjectNamesTheFoldersTried) {
  try {
    (void)findYcbObject("YcbNoSuchThing", "/nonexistent/ycb");
    FAIL();
  } catch (const DataError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("YcbNoSuchThing"), std::string::npos) << m;
    EXPECT_NE(m.find("/nonexistent/ycb/YcbNoSuchThing"), std::string::npos) << m;
  }
  EXPECT_THROW(makeTabletopLayout(fromSpec("synth:tabletop?object=YcbNoSuchThing&ycb_root=/nonexistent")), DataError);
}

TEST(TabletopYcb, MustardBottleStandsOnTheTable) {
  const fs::path root = probgrasp::test_support::repoPath("datasets/ycb");
  const YcbModel m = loadYcbModel(findYcbObject("YcbMustardBottle", root.string()));
  EXPECT_EQ(m.mesh_path.filename(), "textured_simple_reoriented.obj");
  // The YCB mustard bottle is about 19 cm tall and 9.5 x 5.5 cm wide (Calli et al. 2015).
  const Eigen::Vector3d size = m.mesh.bounds().sizes();
  EXPECT_NEAR(size.z(), 0.19, 0.015);
  EXPECT_NEAR(std::max(size.x(), size.y()), 0.095, 0.015);
  const TabletopLayout l =
      makeTabletopLayout(fromSpec("synth:tabletop?object=YcbMustardBottle&ycb_root=" + root.string()));
  EXPECT_NEAR(l.target_bounds.min().z(), 0.0, 1e-3);
  EXPECT_NEAR(l.target_bounds.center().x(), 0.5, 1e-6);

  // A scaled model without the visual mesh: YcbChipsCan (collision_vhacd.obj, scale 0.95 0.95 1).
  const YcbModel c = loadYcbModel(findYcbObject("YcbChipsCan", root.string()));
  EXPECT_EQ(c.mesh_path.filename(), "collision_vhacd.obj");
  EXPECT_NEAR(c.scale.x(), 0.95, 1e-12);
  EXPECT_NEAR(c.scale.z(), 1.0, 1e-12);
}
