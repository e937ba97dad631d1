#include "frame_prep.hpp"

#include <cmath>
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

/// The valid pixels of one row with a normal: index, depth, cos theta; then theta and
/// sigma (working buffers, reused row to row).
struct RowSigma {
  std::vector<size_t> index;
  std::vector<double> z, cos, theta, sigma;
  size_t n = 0;
  void reset(int width) {
    const size_t w = static_cast<size_t>(width);
    if (index.size() < w) {
      index.resize(w);
      for (auto* a : {&z, &cos, &theta, &sigma}) a->resize(w);
    }
    n = 0;
  }
  void push(size_t i, float zz, float c) {
    index[n] = i;
    z[n] = zz;
    cos[n] = c;
    ++n;
  }
};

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
  const float c = cosTheta<simd::Scalar, 0>(win, window.radius_px, static_cast<float>(window.max_depth_jump_rel));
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
  for (size_t i = 0; i < f.depth.size(); ++i) {
    const float z = src[i];
    f.depth[i] = (std::isfinite(z) && z >= p.min_depth_m && z <= p.max_depth_m) ? z : 0.f;
  }
  if (!p.noise) {
    f.sigma_sq.clear();
    return;
  }
  const FramePrepKernels kernels = framePrepKernels(simdLevel());
  f.sigma_sq.assign(f.depth.size(), std::numeric_limits<float>::quiet_NaN());  // reuses the buffer
  const double inv_xi = 1.0 / p.truncation_m;
  const int w = f.width, h = f.height, r = p.normal.radius_px;
  // Back-projected x, y once per frame (the expressions of CheckedWindow), instead of 4r
  // times per pixel.
  HugeVector<float>& xs = f.scratch_x;
  HugeVector<float>& ys = f.scratch_y;
  xs.resize(f.depth.size());
  ys.resize(f.depth.size());
  const CheckedWindow any = checkedWindow(f.depth.data(), k, {0, 0});
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const size_t i = static_cast<size_t>(v) * w + u;
      xs[i] = (static_cast<float>(u) - any.cx) * any.ifx * f.depth[i];
      ys[i] = (static_cast<float>(v) - any.cy) * any.ify * f.depth[i];
    }
  const float jump_rel = static_cast<float>(p.normal.max_depth_jump_rel);
  parallelForChunks(static_cast<size_t>(h), 16, [&](size_t v0, size_t v1) {
    std::vector<float> cos_row(static_cast<size_t>(w), -1.f);
    RowSigma rs;
    for (int v = static_cast<int>(v0); v < static_cast<int>(v1); ++v) {
      const bool rows_inside = v >= r && v + r < h && w > 2 * r;
      const size_t row = static_cast<size_t>(v) * w;
      if (rows_inside) kernels.cosRow({f.depth.data() + row, xs.data() + row, ys.data() + row, w, r, jump_rel}, cos_row.data());
      // cos theta of the row's valid pixels, then theta and sigma of all of them in one
      // batch (vectorized acos and noise model, one virtual call per row)
      rs.reset(w);
      for (int u = 0; u < w; ++u) {
        const size_t i = row + u;
        const float z = f.depth[i];
        if (!(z > 0)) continue;  // invalid pixels need no normal
        const bool interior = rows_inside && u >= r && u + r < w;
        const float c = interior ? cos_row[static_cast<size_t>(u)]
                                 : cosTheta<simd::Scalar, 0>(checkedWindow(f.depth.data(), k, {u, v}), r, jump_rel);
        if (c < 0) continue;
        rs.push(i, z, c);
      }
      const size_t n = rs.n;
      kernels.acosUnit(rs.cos.data(), n, rs.theta.data());
      p.noise->sigmaBatch(rs.z.data(), rs.theta.data(), n, rs.sigma.data());
      for (size_t j = 0; j < n; ++j) {
        if (rs.theta[j] > p.max_incidence_rad) continue;  // rejected (3.3.2: > 85 deg)
        const double s = rs.sigma[j] * inv_xi;
        if (std::isfinite(s) && s > 0) f.sigma_sq[rs.index[j]] = static_cast<float>(s * s);
      }
    }
  });
}

}  // namespace probgrasp::fusion::detail
