// Extraction thresholds (eq 53-54, note 5), thread-count invariance, volume files (round
// trip, truncated, foreign, corrupt), PLY round trip, ray casting.
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>

#include <gtest/gtest.h>

#include "analytic_scenes.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/parallel.hpp"
#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/fusion/mesh.hpp"
#include "probgrasp/fusion/raycast.hpp"
#include "probgrasp/fusion/surface_io.hpp"
#include "probgrasp/fusion/volume_file.hpp"
#include "probgrasp/sensor/noise_model.hpp"

using namespace probgrasp;
using namespace probgrasp::fusion;
namespace fs = std::filesystem;

namespace {
fs::path tmpDir() {
  const fs::path d = fs::path(PROBGRASP_TEST_TMP) / "fusion";
  fs::create_directories(d);
  return d;
}

std::string readAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

TsdfVolume pairVolume() {
  return TsdfVolume(Eigen::AlignedBox3d(Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(0.016)), 0.001, 0.003,
                    {0.f, 0.f}, 1e9, false);
}

FusionParams thresholds(double sigma_thr, double w_thr) {
  FusionParams p;
  p.sigma_threshold = sigma_thr;
  p.weight_threshold = w_thr;
  return p;
}

std::unique_ptr<Integrator> fusedSphere(Variant v) {
  static const sensor::AhnD435Model noise;
  const Intrinsics k = scenes::smallIntrinsics(64, 48, 100);
  const Eigen::Vector3d c(0, 0, 0.3);
  FusionParams p;
  p.variant = v;
  p.voxel_size_m = 0.002;
  p.truncation_m = 0.006;
  p.bounds = Eigen::AlignedBox3d(c - Eigen::Vector3d::Constant(0.04), c + Eigen::Vector3d::Constant(0.04));
  p.allocation = "sparse";
  auto integ = makeIntegrator(p, noise);
  for (int i = 0; i < 5; ++i) {
    const double phi = 1.3 * i;
    const Eigen::Vector3d eye = c + 0.22 * Eigen::Vector3d(std::cos(phi), 0.5, std::sin(phi)).normalized();
    integ->integrate(scenes::makeFrame(k, scenes::lookAt(eye, c), scenes::sphereHit(c, 0.025), i), k);
  }
  return integ;
}
}  // namespace

TEST(Extraction, Eq54InterpolationSigmaAndWeight) {
  TsdfVolume vol = pairVolume();
  const Eigen::Vector3i i1(4, 5, 6), i2(5, 5, 6);
  vol.setVoxel(i1, {0.25f, 3.f});
  vol.setVoxel(i2, {-0.75f, 5.f});
  const auto pts = extractSurface(vol, Variant::Traditional, thresholds(-1, 3.0), {});
  ASSERT_EQ(pts.size(), 1u);
  const Eigen::Vector3d want = 0.75 * vol.voxelCenter(i1) + 0.25 * vol.voxelCenter(i2);
  EXPECT_LT((pts[0].position.cast<double>() - want).norm(), 1e-7);
  EXPECT_FLOAT_EQ(pts[0].weight, 3.f);
  EXPECT_FLOAT_EQ(pts[0].sigma, std::sqrt(1.f / 3.f));
  EXPECT_FLOAT_EQ(pts[0].w1, 3.f);
  EXPECT_FLOAT_EQ(pts[0].w2, 5.f);
  EXPECT_NEAR(pts[0].normal.x(), -1.f, 1e-6) << "gradient points from negative to positive mu";
}

TEST(Extraction, WeightAndSigmaThresholds) {
  TsdfVolume vol = pairVolume();
  const Eigen::Vector3i i1(4, 5, 6), i2(4, 6, 6);
  vol.setVoxel(i2, {-0.5f, 5.f});
  // W >= W_thr (note 6): W = 3 passes, 2.9 does not; without threshold both pass
  vol.setVoxel(i1, {0.5f, 3.f});
  EXPECT_EQ(extractSurface(vol, Variant::BylowExp, thresholds(-1, 3.0), {}).size(), 1u);
  vol.setVoxel(i1, {0.5f, 2.9f});
  EXPECT_EQ(extractSurface(vol, Variant::BylowExp, thresholds(-1, 3.0), {}).size(), 0u);
  ExtractionParams all;
  all.apply_threshold = false;
  EXPECT_EQ(extractSurface(vol, Variant::BylowExp, thresholds(-1, 3.0), all).size(), 1u);
  // sigma_i = sqrt(1/W_i) < sigma_thr = 0.5  <=>  W_i > 4
  vol.setVoxel(i1, {0.5f, 4.f});
  EXPECT_EQ(extractSurface(vol, Variant::Proposed, thresholds(0.5, 3.0), {}).size(), 0u);
  vol.setVoxel(i1, {0.5f, 4.5f});
  EXPECT_EQ(extractSurface(vol, Variant::Proposed, thresholds(0.5, 3.0), {}).size(), 1u);
  // a free (NaN) or unknown neighbour, or the same sign: no point
  vol.setVoxel(i1, {std::numeric_limits<float>::quiet_NaN(), 0.f});
  EXPECT_EQ(extractSurface(vol, Variant::Proposed, thresholds(0.5, 3.0), all).size(), 0u);
  vol.setVoxel(i1, {0.5f, 0.f});
  EXPECT_EQ(extractSurface(vol, Variant::Proposed, thresholds(0.5, 3.0), all).size(), 0u);
  vol.setVoxel(i1, {-0.1f, 9.f});
  EXPECT_EQ(extractSurface(vol, Variant::Proposed, thresholds(0.5, 3.0), all).size(), 0u);
  // crop
  vol.setVoxel(i1, {0.5f, 9.f});
  ExtractionParams crop;
  crop.crop = Eigen::AlignedBox3d(Eigen::Vector3d::Constant(0.01), Eigen::Vector3d::Constant(0.02));
  EXPECT_EQ(extractSurface(vol, Variant::Proposed, thresholds(0.5, 3.0), crop).size(), 0u);
}

TEST(Extraction, ProposedDefaultSigmaThresholdIsAboutThreeMeasurements) {
  FusionParams p;
  p.variant = Variant::Proposed;
  const sensor::ConstantModel noise(0.0003);
  const double s2 = std::pow(0.0003 / p.truncation_m, 2);
  const double thr = resolveSigmaThreshold(p, noise);
  // three prior-weighted measurements reach W = 3 / (tau0^2 + s^2): just at the threshold
  EXPECT_NEAR(1.0 / (thr * thr), 3.0 / (0.8 + s2), 1e-9);
}

TEST(Determinism, BitIdenticalForAnyThreadCount) {
  const fs::path d = tmpDir();
  for (Variant v : {Variant::Proposed, Variant::Traditional}) {
    setThreadCount(1);
    auto a = fusedSphere(v);
    saveVolume(a->volume(), d / "t1.pgv");
    ExtractionParams all;
    all.apply_threshold = false;
    const auto pa = a->extractSurface(all);
    setThreadCount(2);
    auto b = fusedSphere(v);
    saveVolume(b->volume(), d / "t2.pgv");
    const auto pb = b->extractSurface(all);
    setThreadCount(0);
    EXPECT_EQ(readAll(d / "t1.pgv"), readAll(d / "t2.pgv")) << variantName(v);
    ASSERT_EQ(pa.size(), pb.size());
    ASSERT_GT(pa.size(), 100u);
    for (size_t i = 0; i < pa.size(); ++i) {
      ASSERT_EQ(pa[i].position, pb[i].position);
      ASSERT_EQ(pa[i].weight, pb[i].weight);
    }
  }
}

TEST(VolumeFile, RoundTripKeepsEveryVoxelAndTheHeader) {
  auto integ = fusedSphere(Variant::Proposed);
  const fs::path f = tmpDir() / "sphere.pgv";
  saveVolume(integ->volume(), f);
  const auto vol = loadVolume(f);
  const TsdfVolume& src = integ->volume();
  EXPECT_EQ(vol->blockCount(), src.blockCount());
  EXPECT_EQ(vol->channels(), 4);
  EXPECT_EQ(vol->voxelSize(), src.voxelSize());
  EXPECT_EQ(vol->truncation(), src.truncation());
  EXPECT_TRUE(vol->box().isApprox(src.box()));
  EXPECT_EQ(vol->metadata.at("variant"), "proposed");
  EXPECT_EQ(vol->metadata.at("parameters").at("tau0_sq_normalized"), 0.8);
  for (int32_t id = 0; id < static_cast<int32_t>(src.blockCount()); ++id) {
    const int32_t other = vol->blockId(src.blockCoord(id));
    ASSERT_GE(other, 0);
    for (int c = 0; c < 4; ++c)
      ASSERT_EQ(0, std::memcmp(src.channel(id, c), vol->channel(other, c), kBlockVoxels * sizeof(float)));
  }
  const auto a = integ->extractSurface({});
  const auto b = extractSurface(*vol, Variant::Proposed, integ->params(), {});
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].position, b[i].position);
}

TEST(VolumeFile, TruncatedForeignAndCorruptFilesAreClearErrors) {
  auto integ = fusedSphere(Variant::Traditional);
  const fs::path d = tmpDir();
  saveVolume(integ->volume(), d / "good.pgv");
  const std::string bytes = readAll(d / "good.pgv");
  auto expectError = [&](const std::string& content, const std::string& what) {
    const fs::path p = d / "bad.pgv";
    std::ofstream(p, std::ios::binary) << content;
    try {
      loadVolume(p);
      ADD_FAILURE() << "no error for " << what;
    } catch (const DataError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("bad.pgv"), std::string::npos) << msg;
      EXPECT_NE(msg.find(what), std::string::npos) << msg;
    }
  };
  expectError(bytes.substr(0, bytes.size() / 2), "truncated");
  expectError(bytes.substr(0, 30), "truncated");
  expectError("\x89PNG\r\n\x1a\n and then some more bytes", "not a probgrasp volume");
  std::string flipped = bytes;
  flipped[bytes.size() - 100] ^= 0x5a;
  expectError(flipped, "checksum");
  std::string version = bytes;
  version[8] = 9;
  expectError(version, "version");
}

TEST(SurfacePly, BinaryAndAsciiRoundTrip) {
  auto integ = fusedSphere(Variant::BylowConst);
  const auto pts = integ->extractSurface({});
  ASSERT_GT(pts.size(), 10u);
  for (bool ascii : {false, true}) {
    const fs::path f = tmpDir() / (ascii ? "a.ply" : "b.ply");
    writeSurfacePly(f, pts, ascii);
    const std::string text = readAll(f);
    EXPECT_NE(text.find("property float sigma\nproperty float weight\n"), std::string::npos);
    EXPECT_NE(text.find("sigma in truncation units"), std::string::npos);  // the header names its unit
    const auto back = readSurfacePly(f);
    ASSERT_EQ(back.size(), pts.size());
    for (size_t i = 0; i < pts.size(); ++i) {
      EXPECT_NEAR((back[i].position - pts[i].position).norm(), 0.f, ascii ? 1e-6f : 0.f);
      EXPECT_NEAR(back[i].sigma, pts[i].sigma, 1e-5f);
      EXPECT_NEAR(back[i].weight, pts[i].weight, 1e-4f);
    }
  }
}

TEST(Raycast, DepthOfAFusedSphereMatchesTheAnalyticDepth) {
  auto integ = fusedSphere(Variant::Traditional);
  const Intrinsics k = scenes::smallIntrinsics(48, 36, 80);
  const Eigen::Vector3d c(0, 0, 0.3);
  const Eigen::Vector3d eye = c + 0.22 * Eigen::Vector3d(std::cos(2.0), 0.5, std::sin(2.0)).normalized();
  const Transform T = scenes::lookAt(eye, c);
  const DepthFrame truth = scenes::makeFrame(k, T, scenes::sphereHit(c, 0.025));
  const RaycastResult r = raycast(integ->volume(), k, T);
  size_t truth_hits = 0, both = 0;
  double err = 0, ndot = 0;
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      if (truth.depth(u, v) > 0) ++truth_hits;
      if (truth.depth(u, v) > 0 && r.depth(u, v) > 0) {
        ++both;
        err += std::abs(truth.depth(u, v) - r.depth(u, v));
        const Eigen::Vector3d P((u - k.cx) / k.fx * truth.depth(u, v), (v - k.cy) / k.fy * truth.depth(u, v),
                                truth.depth(u, v));
        ndot += r.normals(u, v).cast<double>().dot((P - T.inverse() * c).normalized());
      }
    }
  ASSERT_GT(truth_hits, 100u);
  EXPECT_GT(both, truth_hits * 8 / 10);
  EXPECT_LE(r.hits - both, truth_hits / 20) << "few hits where the sphere is absent";
  EXPECT_LT(err / both, 0.5 * 0.002);
  EXPECT_GT(ndot / both, 0.9) << "normals: outward TSDF gradient in the camera frame";
}

// RaycastParams::near_image / far_image: a window spanning the whole range is the plain
// cast bit for bit; a window around the plain hit finds it again within a sampling step
// (the lattice starts at the window: on this thin band, 3 voxels of truncation, its phase
// misses a few crossings); far <= 0 casts nothing; a window that ends in front of the
// surface finds nothing; an image of the wrong size is refused.
TEST(Raycast, PerPixelWindowsKeepThePlainHits) {
  auto integ = fusedSphere(Variant::Traditional);
  const Intrinsics k = scenes::smallIntrinsics(48, 36, 80);
  const Eigen::Vector3d c(0, 0, 0.3);
  const Transform T = scenes::lookAt(c + 0.22 * Eigen::Vector3d(std::cos(2.0), 0.5, std::sin(2.0)).normalized(), c);
  RaycastParams plain;
  const RaycastResult r0 = raycast(integ->volume(), k, T, plain);
  ASSERT_GT(r0.hits, 100u);

  DepthImage near(k.width, k.height, static_cast<float>(plain.min_depth_m));
  DepthImage far(k.width, k.height, static_cast<float>(plain.max_depth_m));
  RaycastParams whole = plain;
  whole.near_image = &near, whole.far_image = &far;
  const RaycastResult r1 = raycast(integ->volume(), k, T, whole);
  EXPECT_EQ(r1.depth, r0.depth);
  EXPECT_EQ(r1.normals, r0.normals);

  // Columns u % 3: 0 a 2 cm window around the plain hit, 1 not cast, 2 ending 1 cm in front.
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const float z = r0.depth(u, v);
      if (!(z > 0)) continue;
      near(u, v) = u % 3 == 0 ? z - 0.01f : 0.05f;
      far(u, v) = u % 3 == 0 ? z + 0.01f : (u % 3 == 1 ? 0.0f : z - 0.01f);
    }
  const RaycastResult r2 = raycast(integ->volume(), k, T, whole);
  const double step = plain.step_voxels * integ->volume().voxelSize();
  size_t windowed = 0, kept = 0;
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const float z = r0.depth(u, v);
      if (!(z > 0)) continue;
      if (u % 3 == 0) {
        ++windowed;
        if (!(r2.depth(u, v) > 0)) continue;
        EXPECT_NEAR(r2.depth(u, v), z, step) << u << "," << v;
        ++kept;
      } else {
        EXPECT_EQ(r2.depth(u, v), 0.f) << u << "," << v;
      }
    }
  EXPECT_GT(windowed, 30u);
  EXPECT_GE(kept, windowed * 9 / 10);

  DepthImage small(k.width - 1, k.height, 1.0f);
  RaycastParams bad = plain;
  bad.far_image = &small;
  EXPECT_THROW(raycast(integ->volume(), k, T, bad), UsageError);
}

TEST(Mesh, MarchingCubesOfAFusedSphereLiesOnTheSphere) {
  auto integ = fusedSphere(Variant::Traditional);
  ExtractionParams all;
  all.apply_threshold = false;
  const MeshResult m = extractMesh(integ->volume(), integ->params(), all);
  ASSERT_GT(m.mesh.triangleCount(), 200u);
  ASSERT_EQ(m.normals.size(), m.mesh.vertexCount());
  const Eigen::Vector3d c(0, 0, 0.3);
  double err = 0, ndot = 0, wind = 0;
  for (size_t i = 0; i < m.mesh.vertexCount(); ++i) {
    const Eigen::Vector3d q = m.mesh.vertices[i].cast<double>();
    err += std::abs((q - c).norm() - 0.025);
    ndot += m.normals[i].cast<double>().dot((q - c).normalized());
  }
  for (size_t t = 0; t < m.mesh.triangleCount(); ++t) {
    const Eigen::Vector3d ctr = (m.mesh.vertices[m.mesh.triangles[t][0]].cast<double>() +
                                 m.mesh.vertices[m.mesh.triangles[t][1]].cast<double>() +
                                 m.mesh.vertices[m.mesh.triangles[t][2]].cast<double>()) /
                                3;
    wind += m.mesh.faceNormal(t).cast<double>().dot((ctr - c).normalized()) > 0 ? 1 : 0;
  }
  EXPECT_LT(err / m.mesh.vertexCount(), 0.25 * 0.002);
  // every mesh vertex is an eq 54 zero crossing of an N6 pair: it coincides with a point of
  // extractSurface (same voxels, same interpolation)
  const auto pts = integ->extractSurface(all);
  size_t matched = 0;
  for (const auto& v : m.mesh.vertices) {
    float best = 1e9f;
    for (const auto& sp : pts) best = std::min(best, (sp.position - v).norm());
    if (best < 1e-5f) ++matched;
  }
  EXPECT_EQ(matched, m.mesh.vertexCount());
  EXPECT_GT(ndot / m.mesh.vertexCount(), 0.95) << "vertex normals point out of the surface";
  EXPECT_GT(wind / m.mesh.triangleCount(), 0.95) << "counter-clockwise seen from outside";
  // only measured voxels: with the W >= 3 threshold the mesh can only shrink
  const MeshResult thr = extractMesh(integ->volume(), integ->params(), {});
  EXPECT_LE(thr.mesh.triangleCount(), m.mesh.triangleCount());
  const fs::path f = tmpDir() / "mesh.ply";
  writeMeshPly(f, m.mesh, m.normals, true);
  EXPECT_NE(readAll(f).find("element face " + std::to_string(m.mesh.triangleCount())), std::string::npos);
}
