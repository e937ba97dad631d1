#include "renderer_rays.hpp"

#include <cmath>
#include <limits>

namespace probgrasp::geometry::detail {

FrameRays::FrameRays(const Intrinsics& k, const Transform& T_W_C, double max_depth_m)
    : width(k.width), height(k.height), max_depth(max_depth_m) {
  const Eigen::Matrix3d rot = T_W_C.linear();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) R[i][j] = rot(i, j);
    o[i] = T_W_C.translation()[i];
    org[i] = static_cast<float>(o[i]);
  }
  tfar = std::nextafter(static_cast<float>(max_depth), std::numeric_limits<float>::infinity());
  const double inv_fx = 1.0 / k.fx, inv_fy = 1.0 / k.fy;
  x_C.resize(width + kPad);
  x_sq.resize(width + kPad);
  col_x.resize(width + kPad);
  col_y.resize(width + kPad);
  col_z.resize(width + kPad);
  for (int u = 0; u < width + kPad; ++u) {
    const double x = (u - k.cx) * inv_fx;
    x_C[u] = x;
    x_sq[u] = x * x;
    col_x[u] = R[0][0] * x;
    col_y[u] = R[1][0] * x;
    col_z[u] = R[2][0] * x;
  }
  y_C.resize(height + kPad);
  y_sq.resize(height + kPad);
  row_x.resize(height + kPad);
  row_y.resize(height + kPad);
  row_z.resize(height + kPad);
  for (int v = 0; v < height + kPad; ++v) {
    const double y = (v - k.cy) * inv_fy;
    y_C[v] = y;
    y_sq[v] = y * y;
    row_x[v] = R[0][1] * y;
    row_y[v] = R[1][1] * y;
    row_z[v] = R[2][1] * y + R[2][2];
  }
}

}  // namespace probgrasp::geometry::detail
