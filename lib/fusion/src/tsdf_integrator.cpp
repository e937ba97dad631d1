// The projective TSDF integrators (eq 23-25, notes 1-3, 6): proposed (Alg 2), sensor-model
// (eq 33-34), bylow-exp/lin/const (eq 55) and traditional (eq 27-28, t clamped to 1).
//
// Per frame: (1) depth range filter and, for the sensor-model variants, per-pixel sigma_t^2
// from sigma_z(z, theta) with theta from the local normal; (2) blocks touched by the
// truncation band of a valid pixel (p +- xi, axis-aligned) are allocated (serially, in a
// fixed order); (3) every voxel of every touched block is projected (eq 23, nearest pixel
// centre) and updated in parallel. Each voxel is written by exactly one task and frames are
// applied in order, so the result is bit-identical for any thread count.
#include "tsdf_integrator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/parallel.hpp"
#include "probgrasp/fusion/probabilistic_update.hpp"
#include "probgrasp/fusion/weights.hpp"
#include "probgrasp/sensor/noise_model.hpp"

namespace probgrasp::fusion::detail {
namespace {

inline int fastFloor(double x) {
  const int i = static_cast<int>(x);
  return i - (x < i ? 1 : 0);
}

std::vector<float> initialChannels(const FusionParams& p) {
  if (p.variant == Variant::Proposed)
    return {0.f, 0.f, static_cast<float>(p.tau0_sq), static_cast<float>(p.v0)};
  return {0.f, 0.f};
}

bool chooseDense(const FusionParams& p) {
  if (p.allocation == "dense") return true;
  if (p.allocation == "sparse") return false;
  const Eigen::Vector3d n = (p.bounds->sizes() / p.voxel_size_m).array().ceil();
  return n.prod() <= p.dense_auto_max_voxels;
}

struct Camera {
  float fx, fy, cx, cy;
  int w, h;
  Eigen::Matrix3f R_C_W;
  Eigen::Vector3f t_C_W;
};

// The variant-specific measurement update of one voxel. psi = z_measured - z_voxel [m].
template <Variant V>
struct Update;

template <>
struct Update<Variant::Traditional> {
  static constexpr bool kNeedsSigma = false;
  // Every psi >= -xi fused with t clamped to 1, weight 1 (note 1): carves free space.
  static inline void apply(float* const* ch, int i, float psi, float inv_xi, float, float, float) {
    const float t = std::min(psi * inv_xi, 1.f);
    weightedAverageUpdate(ch[0][i], ch[1][i], t, 1.f);
  }
};

// Band-limited variants: |psi| > xi is not fused; psi > xi marks a never-measured voxel
// known-free (mu = NaN, note 1) until a measurement with |t| <= 1 arrives.
template <Variant V>
struct BandUpdate {
  static inline void apply(float* const* ch, int i, float psi, float inv_xi, float sigma_sq, float tau0,
                           float v0) {
    float& mu = ch[0][i];
    float& W = ch[1][i];
    const float t = psi * inv_xi;
    if (t > 1.f) {
      if (W == 0.f) mu = std::numeric_limits<float>::quiet_NaN();
      return;
    }
    if constexpr (V == Variant::Proposed) {
      if (std::isnan(mu)) {  // leaving the free mark: start from the prior
        mu = 0.f;
        W = 0.f;
        ch[2][i] = tau0;
        ch[3][i] = v0;
      }
      ProbabilisticState<float> s{mu, ch[2][i], ch[3][i], W};
      probabilisticUpdate(s, t, sigma_sq);
      mu = s.mu;
      ch[2][i] = s.tau_sq;
      ch[3][i] = s.v;
      W = s.W;
    } else if constexpr (V == Variant::SensorModel) {
      if (std::isnan(mu)) mu = 0.f, W = 0.f;
      inverseVarianceUpdate(mu, W, t, sigma_sq);
    } else {
      float w;
      if constexpr (V == Variant::BylowExp) w = bylowExpWeight(t);
      else if constexpr (V == Variant::BylowLin) w = bylowLinWeight(t);
      else w = bylowConstWeight(t);
      if (!(w > 0.f)) return;
      if (std::isnan(mu)) mu = 0.f, W = 0.f;
      weightedAverageUpdate(mu, W, t, w);
    }
    (void)tau0;
    (void)v0;
  }
};
template <>
struct Update<Variant::Proposed> : BandUpdate<Variant::Proposed> {
  static constexpr bool kNeedsSigma = true;
};
template <>
struct Update<Variant::SensorModel> : BandUpdate<Variant::SensorModel> {
  static constexpr bool kNeedsSigma = true;
};
template <>
struct Update<Variant::BylowExp> : BandUpdate<Variant::BylowExp> {
  static constexpr bool kNeedsSigma = false;
};
template <>
struct Update<Variant::BylowLin> : BandUpdate<Variant::BylowLin> {
  static constexpr bool kNeedsSigma = false;
};
template <>
struct Update<Variant::BylowConst> : BandUpdate<Variant::BylowConst> {
  static constexpr bool kNeedsSigma = false;
};

template <Variant V>
void integrateBlocks(TsdfVolume& vol, const std::vector<int32_t>& ids, const Camera& cam, const PreparedFrame& f,
                     float xi, float tau0, float v0) {
  using U = Update<V>;
  const float vs = static_cast<float>(vol.voxelSize());
  const Eigen::Vector3d origin = vol.origin();
  const float inv_xi = 1.f / xi;
  const Eigen::Vector3f dx = cam.R_C_W.col(0) * vs, dy = cam.R_C_W.col(1) * vs, dz = cam.R_C_W.col(2) * vs;
  const int nch = vol.channels();
  parallelForChunks(ids.size(), 8, [&](size_t b0, size_t b1) {
    for (size_t b = b0; b < b1; ++b) {
      const int32_t id = ids[b];
      float* ch[4] = {nullptr, nullptr, nullptr, nullptr};
      for (int c = 0; c < nch; ++c) ch[c] = vol.channel(id, c);
      const Eigen::Vector3i bc = vol.blockCoord(id);
      const Eigen::Vector3d c0_W =
          origin + ((bc * kBlockSide).cast<double>() + Eigen::Vector3d::Constant(0.5)) * vol.voxelSize();
      const Eigen::Vector3f c0 = cam.R_C_W * c0_W.cast<float>() + cam.t_C_W;
      for (int z = 0; z < kBlockSide; ++z)
        for (int y = 0; y < kBlockSide; ++y) {
          const Eigen::Vector3f row = c0 + dy * float(y) + dz * float(z);
          const int base = voxelOffset(0, y, z);
          // Projection of the 8 voxels of the row first, branch-free so that it vectorizes
          // (same float operations as before, per voxel), then the updates.
          float pz[kBlockSide], ufs[kBlockSide], vfs[kBlockSide];
          for (int x = 0; x < kBlockSide; ++x) {
            const float px = row.x() + dx.x() * float(x), py = row.y() + dx.y() * float(x);
            pz[x] = row.z() + dx.z() * float(x);
            const float inv_z = 1.f / pz[x];
            // eq 23: nearest pixel centre, floor(x + 0.5)
            ufs[x] = cam.fx * px * inv_z + cam.cx + 0.5f;
            vfs[x] = cam.fy * py * inv_z + cam.cy + 0.5f;
          }
          for (int x = 0; x < kBlockSide; ++x) {
            if (!(pz[x] > 0.f)) continue;
            const float uf = ufs[x], vf = vfs[x];
            // the truncating cast is a floor here because negative values were rejected first
            if (!(uf >= 0.f && vf >= 0.f && uf < float(cam.w) && vf < float(cam.h))) continue;
            const size_t pix = static_cast<size_t>(static_cast<int>(vf)) * cam.w + static_cast<size_t>(static_cast<int>(uf));
            const float zm = f.depth[pix];
            if (!(zm > 0.f)) continue;
            const float psi = zm - pz[x];  // eq 24, note 1: positive in front
            if (psi < -xi) continue;       // hidden behind the surface: untouched
            float s2 = 0.f;
            if constexpr (U::kNeedsSigma) {
              s2 = f.sigma_sq[pix];
              if (!(s2 > 0.f)) continue;  // rejected pixel (no normal, or theta > 85 deg)
            }
            U::apply(ch, base + x, psi, inv_xi, s2, tau0, v0);
          }
        }
    }
  });
}

}  // namespace

TsdfIntegrator::TsdfIntegrator(const FusionParams& params, const sensor::NoiseModel& noise)
    : params_(params), noise_(&noise) {
  if (!params_.bounds) throwUsageError("--bounds", "the TSDF integrator needs resolved bounds");
  if (params_.variant == Variant::Open3D || params_.variant == Variant::Open3DScalable)
    throwUsageError("--variant", "not a TSDF variant of this integrator");
  if (!(params_.max_depth_m > params_.min_depth_m)) throwUsageError("--max-depth", "must exceed the minimum depth");
  if (usesSigmaThreshold(params_.variant)) params_.sigma_threshold = resolveSigmaThreshold(params_, noise);
  volume_ = std::make_unique<TsdfVolume>(*params_.bounds, params_.voxel_size_m, params_.truncation_m,
                                         initialChannels(params_), params_.memory_limit_bytes, chooseDense(params_));
  params_.bounds = volume_->box();
  params_.allocation = volume_->dense() ? "dense" : "sparse";
  volume_->metadata = {{"variant", variantName(params_.variant)}, {"parameters", params_.toJson()},
                       {"noise_model", noise.name()}, {"noise_parameters", noise.parameters()}};
  stamp_.assign(static_cast<size_t>(volume_->blockDims().prod()), 0u);
}

std::vector<int32_t> TsdfIntegrator::touchedBlocks(const PreparedFrame& f, const Intrinsics& k,
                                                   const Transform& T_W_C) {
  TsdfVolume& vol = *volume_;
  if (vol.dense()) {
    // Every block whose box is (partly) in front of the camera and projects into the image.
    std::vector<int32_t> ids;
    const Transform T_C_W = T_W_C.inverse();
    const double blen = vol.voxelSize() * kBlockSide;
    for (int32_t id : vol.sortedBlockIds()) {
      const Eigen::Vector3d lo = vol.origin() + vol.blockCoord(id).cast<double>() * blen;
      bool any_front = false;
      double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
      bool behind = false;
      for (int c = 0; c < 8; ++c) {
        const Eigen::Vector3d corner = lo + Eigen::Vector3d(c & 1, (c >> 1) & 1, (c >> 2) & 1) * blen;
        const Eigen::Vector3d pc = T_C_W * corner;
        if (pc.z() <= 1e-9) {
          behind = true;
          continue;
        }
        any_front = true;
        const double u = k.fx * pc.x() / pc.z() + k.cx, v = k.fy * pc.y() / pc.z() + k.cy;
        umin = std::min(umin, u), umax = std::max(umax, u), vmin = std::min(vmin, v), vmax = std::max(vmax, v);
      }
      if (!any_front) continue;
      if (!behind && (umax < -0.5 || vmax < -0.5 || umin > k.width - 0.5 || vmin > k.height - 0.5)) continue;
      ids.push_back(id);
    }
    return ids;
  }
  // Sparse: blocks within +-xi (axis-aligned) of every valid back-projected pixel.
  ++frame_stamp_;
  const Eigen::Matrix3d R = T_W_C.linear();
  const Eigen::Vector3d t = T_W_C.translation();
  const double blen = vol.voxelSize() * kBlockSide;
  const Eigen::Vector3d org = vol.origin();
  const Eigen::Vector3i bd = vol.blockDims();
  const double xi = params_.truncation_m;
  const bool need_sigma = !f.sigma_sq.empty();
  const size_t grain = 8;
  const size_t chunks = (static_cast<size_t>(f.height) + grain - 1) / grain;
  std::vector<std::vector<int64_t>>& found = found_;  // reused: no fresh pages per frame
  found.resize(std::max(found.size(), chunks));
  for (auto& list : found) list.clear();
  parallelForChunks(static_cast<size_t>(f.height), grain, [&](size_t v0, size_t v1) {
    std::vector<int64_t>& out = found[v0 / grain];
    Eigen::Vector3i last_lo(-1, -1, -1), last_hi(-2, -2, -2);
    for (int v = static_cast<int>(v0); v < static_cast<int>(v1); ++v)
      for (int u = 0; u < f.width; ++u) {
        const size_t i = static_cast<size_t>(v) * f.width + u;
        const double z = f.depth[i];
        if (!(z > 0)) continue;
        if (need_sigma && !(f.sigma_sq[i] > 0)) continue;
        const Eigen::Vector3d pc((u - k.cx) * z / k.fx, (v - k.cy) * z / k.fy, z);
        const Eigen::Vector3d g = (R * pc + t - org) / blen;
        Eigen::Vector3i lo, hi;
        bool outside = false;
        for (int a = 0; a < 3; ++a) {
          lo[a] = std::max(0, fastFloor(g[a] - xi / blen));
          hi[a] = std::min(bd[a] - 1, fastFloor(g[a] + xi / blen));
          if (lo[a] > hi[a] || g[a] + xi / blen < 0) outside = true;
        }
        if (outside) continue;
        if (lo == last_lo && hi == last_hi) continue;
        last_lo = lo;
        last_hi = hi;
        for (int bz = lo.z(); bz <= hi.z(); ++bz)
          for (int by = lo.y(); by <= hi.y(); ++by)
            for (int bx = lo.x(); bx <= hi.x(); ++bx) out.push_back(vol.linearBlock({bx, by, bz}));
      }
  });
  std::vector<int32_t> ids;
  for (const auto& list : found)
    for (int64_t l : list) {
      uint32_t& s = stamp_[static_cast<size_t>(l)];
      if (s == frame_stamp_) continue;
      s = frame_stamp_;
      ids.push_back(vol.allocate(l));
    }
  return ids;
}

void TsdfIntegrator::integrate(const DepthFrame& frame, const Intrinsics& k) {
  const bool need_sigma = usesSigmaThreshold(params_.variant);
  PreparedFrame& f = prepared_;
  prepareFrame(frame, k, params_.min_depth_m, params_.max_depth_m, need_sigma ? noise_ : nullptr, params_.truncation_m,
               params_.max_incidence_rad, params_.normal_max_depth_jump_rel, params_.normal_radius_px, f);
  const std::vector<int32_t> ids = touchedBlocks(f, k, frame.T_W_C);
  const Transform T_C_W = frame.T_W_C.inverse();
  Camera cam{static_cast<float>(k.fx), static_cast<float>(k.fy), static_cast<float>(k.cx), static_cast<float>(k.cy),
             k.width, k.height, T_C_W.linear().cast<float>(), T_C_W.translation().cast<float>()};
  const float xi = static_cast<float>(params_.truncation_m);
  const float tau0 = static_cast<float>(params_.tau0_sq), v0 = static_cast<float>(params_.v0);
  switch (params_.variant) {
    case Variant::Proposed: integrateBlocks<Variant::Proposed>(*volume_, ids, cam, f, xi, tau0, v0); break;
    case Variant::SensorModel: integrateBlocks<Variant::SensorModel>(*volume_, ids, cam, f, xi, tau0, v0); break;
    case Variant::BylowExp: integrateBlocks<Variant::BylowExp>(*volume_, ids, cam, f, xi, tau0, v0); break;
    case Variant::BylowLin: integrateBlocks<Variant::BylowLin>(*volume_, ids, cam, f, xi, tau0, v0); break;
    case Variant::BylowConst: integrateBlocks<Variant::BylowConst>(*volume_, ids, cam, f, xi, tau0, v0); break;
    case Variant::Traditional: integrateBlocks<Variant::Traditional>(*volume_, ids, cam, f, xi, tau0, v0); break;
    default: throwUsageError("--variant", "not a TSDF variant");
  }
  ++frames_;
}

std::vector<SurfacePoint> TsdfIntegrator::extractSurface(const ExtractionParams& p) const {
  return fusion::extractSurface(*volume_, params_.variant, params_, p);
}

}  // namespace probgrasp::fusion::detail
