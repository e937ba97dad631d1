// The fast paths of the voxel loop must compute exactly what the plain definitions compute,
// on every instruction set the CPU has (scalar, SSE2, AVX2 lanes: the same body, so the
// same floats):
//  - the row kernels (update_lanes_kernel.hpp) against the scalar per-voxel update of each
//    variant, bit for bit, on random and edge-case states (free, unknown, negative tau^2,
//    t beyond the band, masked-off voxels);
//  - a whole dense integration (block kernels: projection, gather, updates) against a
//    per-voxel loop written the plain way (project, test, update one voxel at a time), bit
//    for bit;
//  - the sparse volume's blocks against the per-pixel band definition (p +- xi);
//  - the row kernel of Alg 2 against the independent golden states (tests/data/golden);
//  - NoiseModel::sigmaBatch against sigma(), bit for bit (odd lengths: the scalar tail).
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <set>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "analytic_scenes.hpp"
#include "band_blocks_kernel.hpp"
#include "frame_prep.hpp"
#include "probgrasp/core/cpu_dispatch.hpp"
#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/sensor/noise_model.hpp"
#include "repo_data.hpp"
#include "update_kernel.hpp"

using namespace probgrasp;
using namespace probgrasp::fusion;

namespace {

/// Every level this CPU can run, lowest first.
std::vector<SimdLevel> levels() {
  std::vector<SimdLevel> out;
  for (int l = 0; l <= static_cast<int>(cpuSimdLevel()); ++l) out.push_back(static_cast<SimdLevel>(l));
  return out;
}

/// Restores the process's SIMD level at scope exit.
struct LevelCap {
  explicit LevelCap(SimdLevel l) { setSimdLevelCap(l); }
  ~LevelCap() { setSimdLevelCap(cpuSimdLevel()); }
};

uint32_t bits(float x) {
  uint32_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}
uint64_t bits(double x) {
  uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

/// Random voxel channels (4 per voxel, 8 voxels) covering the update's cases.
struct RowState {
  float ch[4][kBlockSide];
};

RowState randomState(std::mt19937& rng) {
  std::uniform_real_distribution<float> U(0.f, 1.f);
  RowState s;
  for (int x = 0; x < kBlockSide; ++x) {
    const float kind = U(rng);
    if (kind < 0.15f) {  // known-free
      s.ch[0][x] = std::numeric_limits<float>::quiet_NaN();
      s.ch[1][x] = 0.f;
    } else if (kind < 0.3f) {  // unknown
      s.ch[0][x] = 0.f;
      s.ch[1][x] = 0.f;
    } else {  // measured
      s.ch[0][x] = 2.f * U(rng) - 1.f;
      s.ch[1][x] = 50.f * U(rng) + 1e-3f;
    }
    s.ch[2][x] = 2.f * U(rng) - 0.7f;  // tau^2: signed, sometimes negative
    s.ch[3][x] = U(rng) < 0.1f ? 0.f : 3.f * U(rng);
  }
  return s;
}

detail::RowMeasurements randomMeasurements(std::mt19937& rng, float xi) {
  std::uniform_real_distribution<float> U(0.f, 1.f);
  detail::RowMeasurements m;
  for (int x = 0; x < kBlockSide; ++x) {
    m.psi[x] = (4.f * U(rng) - 1.5f) * xi;  // behind, in the band, beyond it
    if (U(rng) < 0.05f) m.psi[x] = xi;      // t == 1 exactly: still fused
    m.sigma_sq[x] = U(rng) < 0.05f ? 1e-6f : 2.f * U(rng) + 1e-4f;
    m.use[x] = (U(rng) < 0.8f && m.psi[x] >= -xi) ? ~0u : 0u;
  }
  return m;
}

template <Variant V>
void expectRowKernelEqualsScalar() {
  using U = detail::Update<V>;
  for (SimdLevel level : levels()) {
    const detail::RowKernel row = detail::updateKernels(V, level).row;
    std::mt19937 rng(1234);
    const float xi = 0.0015f;
    const detail::UpdateConstants k{1.f / xi, 0.8f, 0.8f};
    int updated = 0;
    for (int trial = 0; trial < 4000; ++trial) {
      RowState a = randomState(rng);
      RowState b = a;
      const detail::RowMeasurements m = randomMeasurements(rng, xi);
      float* cha[4] = {a.ch[0], a.ch[1], a.ch[2], a.ch[3]};
      float* chb[4] = {b.ch[0], b.ch[1], b.ch[2], b.ch[3]};
      row(cha, 0, m, k);
      for (int x = 0; x < kBlockSide; ++x)
        if (m.use[x]) U::apply(chb, x, {m.psi[x], m.sigma_sq[x]}, k);
      for (int c = 0; c < 4; ++c)
        for (int x = 0; x < kBlockSide; ++x) {
          ASSERT_EQ(bits(a.ch[c][x]), bits(b.ch[c][x]))
              << variantName(V) << " " << simdLevelName(level) << " trial " << trial << " channel " << c << " voxel "
              << x << ": " << a.ch[c][x] << " vs " << b.ch[c][x];
          updated += c == 1 && m.use[x] && a.ch[1][x] != 0.f;
        }
    }
    EXPECT_GT(updated, 1000) << simdLevelName(level);  // the trials did exercise updates, not only masked lanes
  }
}

}  // namespace

TEST(UpdateKernel, ProposedRowEqualsScalarAlg2BitForBit) { expectRowKernelEqualsScalar<Variant::Proposed>(); }
TEST(UpdateKernel, SensorModelRowEqualsScalarBitForBit) { expectRowKernelEqualsScalar<Variant::SensorModel>(); }
TEST(UpdateKernel, TraditionalRowEqualsScalarBitForBit) { expectRowKernelEqualsScalar<Variant::Traditional>(); }
TEST(UpdateKernel, BylowRowsEqualScalarBitForBit) {
  expectRowKernelEqualsScalar<Variant::BylowExp>();
  expectRowKernelEqualsScalar<Variant::BylowLin>();
  expectRowKernelEqualsScalar<Variant::BylowConst>();
}

TEST(UpdateKernel, ProposedRowMatchesGoldenAlg2States) {
  // The kernel the volume runs, fed the golden sequences directly (t in normalized units:
  // psi = t with 1/xi = 1), one sequence per lane, lanes of shorter sequences masked off.
  const nlohmann::json j = probgrasp::test_support::goldenJson("alg2_updates.json");
  const auto& seqs = j["sequences"];
  ASSERT_GE(seqs.size(), 5u);
  ASSERT_LE(seqs.size(), size_t(kBlockSide));
  for (SimdLevel level : levels()) {
    SCOPED_TRACE(simdLevelName(level));
    const detail::RowKernel row = detail::updateKernels(Variant::Proposed, level).row;
    RowState st{};
    for (size_t x = 0; x < seqs.size(); ++x) {
      st.ch[0][x] = 0.f, st.ch[1][x] = 0.f;
      st.ch[2][x] = seqs[x]["tau0_sq"].get<float>(), st.ch[3][x] = seqs[x]["v0"].get<float>();
    }
    float* ch[4] = {st.ch[0], st.ch[1], st.ch[2], st.ch[3]};
    const detail::UpdateConstants k{1.f, 0.f, 0.f};
    size_t checked = 0;
    for (size_t i = 0;; ++i) {
      detail::RowMeasurements m{};
      bool any = false;
      for (size_t x = 0; x < seqs.size(); ++x)
        if (i < seqs[x]["t"].size()) {
          m.psi[x] = seqs[x]["t"][i].get<float>();
          m.sigma_sq[x] = seqs[x]["sigma_sq"][i].get<float>();
          m.use[x] = ~0u;
          any = true;
        }
      if (!any) break;
      row(ch, 0, m, k);
      for (size_t x = 0; x < seqs.size(); ++x) {
        if (!m.use[x]) continue;
        const auto& ref = seqs[x]["states"][i];
        int c = 0;
        for (const char* name : {"mu", "W", "tau_sq", "v"}) {
          const double want = ref[name];
          EXPECT_NEAR(st.ch[c++][x], want, 2e-5 * std::max(1.0, std::abs(want)))
              << seqs[x]["name"] << " step " << i << " " << name;
        }
        ++checked;
      }
    }
    EXPECT_GE(checked, 150u);
  }
}

namespace {

struct KernelScene {
  Intrinsics k = scenes::smallIntrinsics(80, 60, 70);
  Eigen::AlignedBox3d box{Eigen::Vector3d(-0.032, -0.032, -0.032), Eigen::Vector3d(0.032, 0.032, 0.032)};
  std::vector<DepthFrame> frames;
  KernelScene() {
    // A sphere on a plane seen from three poses, with seeded depth noise and holes, the
    // whole 64 mm cube inside every view (so a dense volume updates every block).
    const Eigen::Vector3d c(0.004, -0.003, -0.01);
    auto sphere = scenes::sphereHit(c, 0.018);
    auto plane = scenes::planeHit(Eigen::Vector3d(0, 0, 1), -0.02);
    auto hit = [&](const Eigen::Vector3d& o, const Eigen::Vector3d& d) -> std::optional<double> {
      const auto a = sphere(o, d), b = plane(o, d);
      if (a && (!b || *a < *b)) return a;
      return b;
    };
    std::mt19937 rng(7);
    std::normal_distribution<float> N(0.f, 0.0004f);
    std::uniform_real_distribution<float> U(0.f, 1.f);
    const Eigen::Vector3d eyes[3] = {{0.02, 0.01, 0.25}, {-0.06, 0.03, 0.22}, {0.05, -0.07, 0.2}};
    for (int i = 0; i < 3; ++i) {
      DepthFrame f = scenes::makeFrame(k, scenes::lookAt(eyes[i], Eigen::Vector3d::Zero()), hit, i);
      for (int v = 0; v < k.height; ++v)
        for (int u = 0; u < k.width; ++u) {
          if (U(rng) < 0.03f)
            f.depth(u, v) = 0.f;
          else if (f.depth(u, v) > 0)
            f.depth(u, v) += N(rng);
        }
      frames.push_back(std::move(f));
    }
  }
};

FusionParams sceneParams(const KernelScene& s, Variant v, const char* allocation) {
  FusionParams p;
  p.variant = v;
  p.voxel_size_m = 0.002;
  p.truncation_m = 0.006;
  p.bounds = s.box;
  p.allocation = allocation;
  p.sensor = "ensenso";
  return p;
}

/// The per-voxel loop written out the plain way: every voxel of the (dense) grid projected
/// with the integrator's float expressions, tested and updated one at a time.
template <Variant V>
std::vector<std::array<float, 4>> plainIntegration(const KernelScene& s, const FusionParams& p, const TsdfVolume& like,
                                                   const sensor::NoiseModel& noise) {
  using U = detail::Update<V>;
  const Eigen::Vector3i n = like.voxelDims();
  const std::vector<float>& init = like.initialValues();
  std::array<float, 4> init4{init[0], init[1], init.size() > 2 ? init[2] : 0.f, init.size() > 3 ? init[3] : 0.f};
  std::vector<std::array<float, 4>> grid(static_cast<size_t>(n.prod()), init4);
  const float xi = static_cast<float>(p.truncation_m), inv_xi = 1.f / xi;
  const float vs = static_cast<float>(like.voxelSize());
  detail::PreparedFrame pf;
  for (const DepthFrame& fr : s.frames) {
    detail::prepareFrame(fr, s.k, detail::framePrepParams(p, U::kNeedsSigma ? &noise : nullptr), pf);
    const Transform T_C_W = fr.T_W_C.inverse();
    const Eigen::Matrix3f R = T_C_W.linear().cast<float>();
    const Eigen::Vector3f t = T_C_W.translation().cast<float>();
    const Eigen::Vector3f dx = R.col(0) * vs, dy = R.col(1) * vs, dz = R.col(2) * vs;
    const float fx = float(s.k.fx), fy = float(s.k.fy), cx = float(s.k.cx), cy = float(s.k.cy);
    for (int gz = 0; gz < n.z(); ++gz)
      for (int gy = 0; gy < n.y(); ++gy)
        for (int gx = 0; gx < n.x(); ++gx) {
          const Eigen::Vector3i bc(gx / kBlockSide, gy / kBlockSide, gz / kBlockSide);
          const int x = gx % kBlockSide, y = gy % kBlockSide, z = gz % kBlockSide;
          const Eigen::Vector3d c0_W =
              like.origin() + ((bc * kBlockSide).cast<double>() + Eigen::Vector3d::Constant(0.5)) * like.voxelSize();
          const Eigen::Vector3f c0 = R * c0_W.cast<float>() + t;
          const Eigen::Vector3f row = c0 + dy * float(y) + dz * float(z);
          const float px = row.x() + dx.x() * float(x), py = row.y() + dx.y() * float(x);
          const float pz = row.z() + dx.z() * float(x);
          if (!(pz > 0.f)) continue;
          const float inv_z = 1.f / pz;
          const float uf = fx * px * inv_z + cx + 0.5f, vf = fy * py * inv_z + cy + 0.5f;
          if (!(uf >= 0.f && vf >= 0.f && uf < float(s.k.width) && vf < float(s.k.height))) continue;
          const size_t pix = size_t(int(vf)) * s.k.width + size_t(int(uf));
          const float zm = pf.depth[pix];
          if (!(zm > 0.f)) continue;
          const float psi = zm - pz;
          if (psi < -xi) continue;
          float s2 = 1.f;
          if (U::kNeedsSigma) {
            s2 = pf.sigma_sq[pix];
            if (!(s2 > 0.f)) continue;
          }
          std::array<float, 4>& g = grid[size_t(gx + n.x() * (gy + size_t(n.y()) * gz))];
          float* ch[4] = {&g[0], &g[1], &g[2], &g[3]};
          U::apply(ch, 0, {psi, s2}, {inv_xi, float(p.tau0_sq), float(p.v0)});
        }
  }
  return grid;
}

template <Variant V>
void expectDenseIntegrationEqualsPlainLoopNow() {
  const KernelScene s;
  const auto noise = sensor::makeNoiseModel("ensenso");
  const FusionParams p = sceneParams(s, V, "dense");
  auto integ = makeIntegrator(p, *noise);
  for (const DepthFrame& f : s.frames) integ->integrate(f, s.k);
  const TsdfVolume& vol = integ->volume();
  ASSERT_TRUE(vol.dense());
  // every block corner in front of and inside every view: all blocks were updated
  for (const DepthFrame& f : s.frames)
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d corner(c & 1 ? s.box.max().x() : s.box.min().x(), c & 2 ? s.box.max().y() : s.box.min().y(),
                                   c & 4 ? s.box.max().z() : s.box.min().z());
      const Eigen::Vector3d q = f.T_W_C.inverse() * corner;
      ASSERT_GT(q.z(), 0);
      ASSERT_GT(s.k.fx * q.x() / q.z() + s.k.cx, -0.5);
      ASSERT_LT(s.k.fx * q.x() / q.z() + s.k.cx, s.k.width - 0.5);
      ASSERT_GT(s.k.fy * q.y() / q.z() + s.k.cy, -0.5);
      ASSERT_LT(s.k.fy * q.y() / q.z() + s.k.cy, s.k.height - 0.5);
    }
  const auto want = plainIntegration<V>(s, integ->params(), vol, *noise);
  const Eigen::Vector3i n = vol.voxelDims();
  size_t measured = 0, n_free = 0;
  for (int z = 0; z < n.z(); ++z)
    for (int y = 0; y < n.y(); ++y)
      for (int x = 0; x < n.x(); ++x) {
        const auto got = vol.voxel({x, y, z});
        ASSERT_TRUE(got);
        const auto& w = want[size_t(x + n.x() * (y + size_t(n.y()) * z))];
        ASSERT_EQ(bits(got->mu), bits(w[0])) << variantName(V) << " voxel " << x << " " << y << " " << z;
        ASSERT_EQ(bits(got->W), bits(w[1])) << variantName(V) << " voxel " << x << " " << y << " " << z;
        if (vol.channels() > 2) {
          ASSERT_EQ(bits(got->tau_sq), bits(w[2])) << variantName(V) << " voxel " << x << " " << y << " " << z;
          ASSERT_EQ(bits(got->v), bits(w[3])) << variantName(V) << " voxel " << x << " " << y << " " << z;
        }
        measured += got->state() == VoxelState::Measured;
        n_free += got->state() == VoxelState::Free;
      }
  EXPECT_GT(measured, 2000u);  // the comparison covered real updates
  if (V != Variant::Traditional) {
    EXPECT_GT(n_free, 2000u);
  }
}

template <Variant V>
void expectDenseIntegrationEqualsPlainLoop() {
  for (SimdLevel level : levels()) {
    SCOPED_TRACE(simdLevelName(level));
    const LevelCap cap(level);
    expectDenseIntegrationEqualsPlainLoopNow<V>();
  }
}

}  // namespace

TEST(UpdateKernel, DenseProposedIntegrationEqualsPlainLoop) {
  expectDenseIntegrationEqualsPlainLoop<Variant::Proposed>();
}
TEST(UpdateKernel, DenseSensorModelIntegrationEqualsPlainLoop) {
  expectDenseIntegrationEqualsPlainLoop<Variant::SensorModel>();
}
TEST(UpdateKernel, DenseTraditionalIntegrationEqualsPlainLoop) {
  expectDenseIntegrationEqualsPlainLoop<Variant::Traditional>();
}
TEST(UpdateKernel, DenseBylowExpIntegrationEqualsPlainLoop) {
  expectDenseIntegrationEqualsPlainLoop<Variant::BylowExp>();
}

TEST(UpdateKernel, SparseBlocksAreTheBandOfEveryValidPixel) {
  // The per-pixel definition: blocks within +-xi (axis-aligned) of each back-projected
  // valid pixel (with sigma^2 > 0 for the sigma variants), accumulated over the frames.
  const KernelScene s;
  const auto noise = sensor::makeNoiseModel("ensenso");
  for (Variant v : {Variant::Proposed, Variant::Traditional}) {
    const FusionParams p = sceneParams(s, v, "sparse");
    auto integ = makeIntegrator(p, *noise);
    std::set<std::array<int, 3>> want;
    detail::PreparedFrame pf;
    const bool sig = v == Variant::Proposed;
    for (const DepthFrame& f : s.frames) {
      integ->integrate(f, s.k);
      const TsdfVolume& vol = integ->volume();
      detail::prepareFrame(f, s.k, detail::framePrepParams(p, sig ? noise.get() : nullptr), pf);
      const double blen = vol.voxelSize() * kBlockSide;
      for (int y = 0; y < s.k.height; ++y)
        for (int x = 0; x < s.k.width; ++x) {
          const size_t i = size_t(y) * s.k.width + x;
          const double z = pf.depth[i];
          if (!(z > 0) || (sig && !(pf.sigma_sq[i] > 0))) continue;
          const Eigen::Vector3d P = f.T_W_C * Eigen::Vector3d((x - s.k.cx) * z / s.k.fx, (y - s.k.cy) * z / s.k.fy, z);
          const Eigen::Vector3d g = (P - vol.origin()) / blen;
          const double r = p.truncation_m / blen;
          Eigen::Vector3i lo, hi;
          for (int a = 0; a < 3; ++a) {
            lo[a] = std::max(0, int(std::floor(g[a] - r)));
            hi[a] = std::min(vol.blockDims()[a] - 1, int(std::floor(g[a] + r)));
          }
          for (int bz = lo.z(); bz <= hi.z(); ++bz)
            for (int by = lo.y(); by <= hi.y(); ++by)
              for (int bx = lo.x(); bx <= hi.x(); ++bx) want.insert({bx, by, bz});
        }
    }
    const TsdfVolume& vol = integ->volume();
    std::set<std::array<int, 3>> got;
    for (size_t id = 0; id < vol.blockCount(); ++id) {
      const Eigen::Vector3i b = vol.blockCoord(int32_t(id));
      got.insert({b.x(), b.y(), b.z()});
    }
    EXPECT_GT(want.size(), 20u);
    EXPECT_EQ(got, want) << variantName(v);
  }
}

namespace {

/// Boxes of a row held in vectors (BandBoxOut points into them).
struct Boxes {
  std::vector<int32_t> lo[3], hi[3];
  explicit Boxes(int w) {
    for (auto& a : lo) a.assign(size_t(w), 0);
    for (auto& a : hi) a.assign(size_t(w), 0);
  }
  detail::BandBoxOut out() {
    return {{lo[0].data(), lo[1].data(), lo[2].data()}, {hi[0].data(), hi[1].data(), hi[2].data()}};
  }
};

}  // namespace

TEST(UpdateKernel, BandBoxesOfEveryLaneTypeEqualTheScalarPath) {
  // Random camera rows (depths, holes, rays reaching outside the grid on both sides) and
  // band widths, odd row lengths (the scalar tail), boxes near grid faces.
  for (SimdLevel level : levels()) {
    std::mt19937 rng(99);
    std::uniform_real_distribution<double> U(-1.0, 1.0);
    size_t inside = 0, outside = 0;
    for (int trial = 0; trial < 200; ++trial) {
      detail::BandRow row;
      for (int a = 0; a < 3; ++a) {
        row.A[a] = 0.05 * U(rng);
        row.B[a] = 30.0 * U(rng);
        row.C[a] = 10.0 + 10.0 * U(rng);
        row.hi_max[a] = 37;
      }
      row.xr = 0.3 + 0.2 * U(rng);
      const int w = 61 + trial % 7;
      std::vector<float> z(static_cast<size_t>(w));
      for (auto& d : z) d = U(rng) < -0.8 ? 0.f : static_cast<float>(0.6 + 0.5 * U(rng));
      Boxes simd(w), scalar(w);
      detail::bandKernels(level).boxes(row, z.data(), w, simd.out());
      detail::bandKernels(SimdLevel::Scalar).boxes(row, z.data(), w, scalar.out());
      for (int a = 0; a < 3; ++a) {
        ASSERT_EQ(simd.lo[a], scalar.lo[a]) << simdLevelName(level) << " trial " << trial << " axis " << a;
        ASSERT_EQ(simd.hi[a], scalar.hi[a]) << simdLevelName(level) << " trial " << trial << " axis " << a;
      }
      // The pixels to list: by definition, valid ones whose predecessor is not valid with
      // the same box (with and without a sigma^2 image; NaN = rejected).
      std::vector<float> s2(z.size());
      for (auto& x : s2) x = U(rng) < -0.7 ? std::numeric_limits<float>::quiet_NaN() : 1.f;
      for (const float* sig : {static_cast<const float*>(nullptr), static_cast<const float*>(s2.data())}) {
        auto valid = [&](size_t u) {
          return z[u] > 0 && (!sig || sig[u] > 0) && simd.lo[0][u] <= simd.hi[0][u] && simd.lo[1][u] <= simd.hi[1][u] &&
                 simd.lo[2][u] <= simd.hi[2][u];
        };
        auto same = [&](size_t u) {
          for (int a = 0; a < 3; ++a)
            if (simd.lo[a][u] != simd.lo[a][u - 1] || simd.hi[a][u] != simd.hi[a][u - 1]) return false;
          return true;
        };
        std::vector<int32_t> want, got(z.size());
        for (size_t u = 0; u < z.size(); ++u)
          if (valid(u) && !(u > 0 && valid(u - 1) && same(u))) want.push_back(int32_t(u));
        got.resize(size_t(detail::bandKernels(level).changes(simd.out(), z.data(), sig, w, got.data())));
        ASSERT_EQ(got, want) << simdLevelName(level) << " trial " << trial;
      }
      for (size_t u = 0; u < z.size(); ++u) {
        const bool in =
            simd.lo[0][u] <= simd.hi[0][u] && simd.lo[1][u] <= simd.hi[1][u] && simd.lo[2][u] <= simd.hi[2][u];
        (in ? inside : outside) += z[u] > 0;
      }
    }
    EXPECT_GT(inside, 1000u);  // both cases occur
    EXPECT_GT(outside, 1000u);
  }
  // the scalar path against floor() itself, negative coordinates included
  detail::BandRow row{{0.01, 0.0, 0.0}, {-0.3, 0.2, 1.0}, {0.0, -1.7, 0.0}, 0.25, {37, 37, 37}};
  std::vector<float> z = {0.5f, 1.0f, 2.0f, 0.75f};
  Boxes b(4);
  detail::bandKernels(SimdLevel::Scalar).boxes(row, z.data(), 4, b.out());
  for (int u = 0; u < 4; ++u)
    for (int a = 0; a < 3; ++a) {
      const double g = double(z[size_t(u)]) * (row.A[a] * u + row.B[a]) + row.C[a];
      EXPECT_EQ(b.lo[a][size_t(u)], std::max(0, int(std::floor(g - row.xr))));
      EXPECT_EQ(b.hi[a][size_t(u)], std::min(37, int(std::floor(g + row.xr))));
    }
}

TEST(NoiseModelBatch, SigmaBatchEqualsSigmaBitForBit) {
  std::vector<double> z, theta;
  for (double zz = 0.1; zz < 2.0; zz += 0.0731)
    for (double th = 0.0; th < 1.55; th += 0.0377) z.push_back(zz), theta.push_back(th);
  z.push_back(0.5), theta.push_back(0.3);  // odd count: the scalar tail is used too
  ASSERT_EQ(z.size() % 2, 1u);
  for (const char* name : {"d435", "ensenso", "kinect", "constant"}) {
    const auto m = sensor::makeNoiseModel(name);
    std::vector<double> out(z.size());
    m->sigmaBatch(z.data(), theta.data(), z.size(), out.data());
    for (size_t i = 0; i < z.size(); ++i)
      ASSERT_EQ(bits(out[i]), bits(m->sigma(z[i], theta[i]))) << name << " z " << z[i] << " theta " << theta[i];
  }
  // z^1.5 as z sqrt(z): the closed form at exact squares
  const auto d = sensor::makeNoiseModel("d435");
  const double th = M_PI / 4, ang = th / ((M_PI / 2 - th) * (M_PI / 2 - th));
  EXPECT_NEAR(d->sigma(0.25, th) - d->sigma(0.25, 0.0), 0.022 * 0.125 * ang, 1e-16);
}
