#include "frame_prep.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "frame_prep_kernel.hpp"
#include "probgrasp/core/cpu_dispatch.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/parallel.hpp"
#include "probgrasp/fusion/fusion.hpp"
#include "probgrasp/sensor/noise_model.hpp"

namespace probgrasp::fusion::detail {
namespace {

/// The window of one pixel anywhere in the image: neighbours outside the image read as
/// depth 0 (unusable), x and y back-projected on the fly with the expressions of the x, y
/// images of prepareFrame (eq 1 in float), so both give the same floats.
struct CheckedWindow {
  const float* depth;
  int width, height, u, v;
  float cx, cy, ifx, ify;
  int uAt(int axis, int j) const { return axis == 0 ? u + j : u; }
  int vAt(int axis, int j) const { return axis == 0 ? v : v + j; }
  bool inside(int uu, int vv) const { return uu >= 0 && vv >= 0 && uu < width && vv < height; }
  float zAt(int axis, int j) const {
    const int uu = uAt(axis, j), vv = vAt(axis, j);
    return inside(uu, vv) ? depth[static_cast<size_t>(vv) * width + uu] : 0.f;
  }
  float xAt(int axis, int j) const {
    const int uu = uAt(axis, j);
    return (static_cast<float>(uu) - cx) * ifx * zAt(axis, j);
  }
  float yAt(int axis, int j) const {
    const int vv = vAt(axis, j);
    return (static_cast<float>(vv) - cy) * ify * zAt(axis, j);
  }
};

CheckedWindow checkedWindow(const float* depth, const Intrinsics& k, Pixel px) {
  return {depth,
          k.width,
          k.height,
          px.u,
          px.v,
          static_cast<float>(k.cx),
          static_cast<float>(k.cy),
          static_cast<float>(1.0 / k.fx),
          static_cast<float>(1.0 / k.fy)};
}

/// Per-row working buffers (reused row to row): depth, cos theta, theta and sigma in double.
struct RowSigma {
  std::vector<double> z, cos, theta, sigma;
  explicit RowSigma(int width) {
    for (auto* a : {&z, &cos, &theta, &sigma}) a->resize(static_cast<size_t>(width));
  }
};

/// The smallest float f with double(f) >= x, and the largest with double(f) <= x: the
/// double comparisons of a float z with x as float comparisons (same outcome for every z).
float floatAtLeast(double x) {
  float f = static_cast<float>(x);
  if (static_cast<double>(f) < x) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return f;
}
float floatAtMost(double x) {
  float f = static_cast<float>(x);
  if (static_cast<double>(f) > x) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}

}  // namespace

FramePrepParams framePrepParams(const FusionParams& p, const sensor::NoiseModel* noise) {
  FramePrepParams f;
  f.min_depth_m = p.min_depth_m;
  f.max_depth_m = p.max_depth_m;
  f.noise = noise;
  f.truncation_m = p.truncation_m;
  f.max_incidence_rad = p.max_incidence_rad;
  f.normal.radius_px = p.normal_radius_px;
  f.normal.max_depth_jump_rel = p.normal_max_depth_jump_rel;
  f.common_mask = p.pixel_mask == PixelMask::Common;
  return f;
}

double incidenceAngle(const float* depth, const Intrinsics& k, Pixel px, const NormalWindow& window) {
  // Least-squares tangent along each image axis over offsets j in [-r, r]: the slope of
  // the back-projected points against j is sum_j j (P_j - P_0) / sum_j j^2 (the scale does
  // not matter for the normal's direction). With depth noise sigma and pixel footprint s,
  // a +-1 px difference has slope noise ~ sigma / s (0.5 rad for the Ensenso at 0.5 m);
  // the window reduces it by about r^1.5, which is what makes theta usable (note 4).
  const CheckedWindow win = checkedWindow(depth, k, px);
  if (!(win.zAt(0, 0) > 0)) return -1;
  const float c = cosTheta<simd::Scalar, 0>(win, {window.radius_px, static_cast<float>(window.max_depth_jump_rel)});
  if (c < 0) return -1;
  return acosUnitLanes<simd::Scalar>(c);
}

PreparedFrame prepareFrame(const DepthFrame& frame, const Intrinsics& k, const FramePrepParams& p) {
  PreparedFrame f;
  prepareFrame(frame, k, p, f);
  return f;
}

void prepareFrame(const DepthFrame& frame, const Intrinsics& k, const FramePrepParams& p, PreparedFrame& f) {
  if (frame.depth.width() != k.width || frame.depth.height() != k.height)
    throwDataError(frame.source.empty() ? "frame " + std::to_string(frame.index) : frame.source, "depth",
                   "image is " + std::to_string(frame.depth.width()) + "x" + std::to_string(frame.depth.height()) +
                       " but the intrinsics say " + std::to_string(k.width) + "x" + std::to_string(k.height));
  f.width = k.width;
  f.height = k.height;
  f.depth.resize(frame.depth.size());
  const float* src = frame.depth.data();
  PixelCounts& counts = f.counts;
  counts = PixelCounts{};
  counts.total = f.depth.size();
  if (std::isnan(p.min_depth_m) || std::isnan(p.max_depth_m)) {
    std::fill(f.depth.begin(), f.depth.end(), 0.f);  // no depth passes a NaN bound
    for (size_t i = 0; i < f.depth.size(); ++i) {
      const bool measured = std::isfinite(src[i]) && src[i] > 0;
      (measured ? counts.beyond_max_depth : counts.no_depth) += 1;
    }
  } else {
    const float lo = floatAtLeast(p.min_depth_m), hi = floatAtMost(p.max_depth_m);
    for (size_t i = 0; i < f.depth.size(); ++i) {
      const float z = src[i];
      f.depth[i] = (std::isfinite(z) && z >= lo && z <= hi) ? z : 0.f;
      if (!(std::isfinite(z) && z > 0))
        ++counts.no_depth;
      else if (z < lo)
        ++counts.below_min_depth;
      else if (z > hi)
        ++counts.beyond_max_depth;
    }
  }
  if (!p.noise && !p.common_mask) {
    f.sigma_sq.clear();
    return;
  }
  const FramePrepKernels kernels = framePrepKernels(simdLevel());
  if (p.noise)
    f.sigma_sq.resize(f.depth.size());
  else
    f.sigma_sq.clear();
  const double inv_xi = 1.0 / p.truncation_m;
  const int w = f.width, h = f.height, r = std::max(0, p.normal.radius_px);
  // Depth and back-projected x, y once per frame (the expressions of CheckedWindow), with
  // a border of r pixels of depth 0, so that the row kernel serves every pixel: outside
  // neighbours are unusable, as CheckedWindow reads them.
  const int pw = w + 2 * r, ph = h + 2 * r;
  const size_t padded = static_cast<size_t>(pw) * static_cast<size_t>(ph);
  HugeVector<float>& zs = f.scratch_z;
  HugeVector<float>& xs = f.scratch_x;
  HugeVector<float>& ys = f.scratch_y;
  for (auto* a : {&zs, &xs, &ys}) a->assign(padded, 0.f);
  const CheckedWindow any = checkedWindow(f.depth.data(), k, {0, 0});
  for (int v = 0; v < h; ++v) {
    const size_t row = static_cast<size_t>(v) * w, prow = static_cast<size_t>(v + r) * pw + r;
    for (int u = 0; u < w; ++u) {
      const float z = f.depth[row + u];
      zs[prow + u] = z;
      xs[prow + u] = (static_cast<float>(u) - any.cx) * any.ifx * z;
      ys[prow + u] = (static_cast<float>(v) - any.cy) * any.ify * z;
    }
  }
  const float jump_rel = static_cast<float>(p.normal.max_depth_jump_rel);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::atomic<std::uint64_t> no_normal{0}, beyond_incidence{0}, sigma_unusable{0};
  parallelForChunks(static_cast<size_t>(h), 16, [&](size_t v0, size_t v1) {
    std::vector<float> cos_row(static_cast<size_t>(pw), -1.f);
    RowSigma rs(w);
    std::uint64_t chunk_no_normal = 0, chunk_beyond = 0, chunk_sigma = 0;
    for (int v = static_cast<int>(v0); v < static_cast<int>(v1); ++v) {
      const size_t prow = static_cast<size_t>(v + r) * pw;
      kernels.cosRow({zs.data() + prow, xs.data() + prow, ys.data() + prow, pw, r, jump_rel}, cos_row.data());
      // theta and sigma of the whole row in batches (vectorized acos and noise model, one
      // virtual call per row), then sigma^2 where the pixel has a depth and a normal
      // (cos >= 0), theta is at most max_incidence (3.3.2: 85 deg) and sigma is usable.
      float* z = f.depth.data() + static_cast<size_t>(v) * w;
      const float* c = cos_row.data() + r;
      for (int u = 0; u < w; ++u) rs.z[u] = z[u], rs.cos[u] = c[u];
      kernels.acosUnit(rs.cos.data(), static_cast<size_t>(w), rs.theta.data());
      if (p.noise) p.noise->sigmaBatch(rs.z.data(), rs.theta.data(), static_cast<size_t>(w), rs.sigma.data());
      float* out = p.noise ? f.sigma_sq.data() + static_cast<size_t>(v) * w : nullptr;
      for (int u = 0; u < w; ++u) {
        // The first failing cut names the reason (pixel_mask.hpp); pixels without depth
        // were counted by the range cut.
        bool ok = z[u] > 0;
        if (ok && !(c[u] >= 0)) ok = false, ++chunk_no_normal;
        if (ok && rs.theta[u] > p.max_incidence_rad) ok = false, ++chunk_beyond;
        if (!p.noise) {
          if (!ok) z[u] = 0.f;  // common mask: the count-weighted variants skip the pixel too
          continue;
        }
        const double s = rs.sigma[u] * inv_xi;
        if (ok && !(std::isfinite(s) && s > 0)) ok = false, ++chunk_sigma;
        out[u] = ok ? static_cast<float>(s * s) : nan;
      }
    }
    no_normal += chunk_no_normal;
    beyond_incidence += chunk_beyond;
    sigma_unusable += chunk_sigma;
  });
  counts.no_normal = no_normal.load();
  counts.beyond_max_incidence = beyond_incidence.load();
  counts.sigma_unusable = sigma_unusable.load();
}

}  // namespace probgrasp::fusion::detail
