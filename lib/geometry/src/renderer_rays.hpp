#pragma once
// Private to the renderer: the primary rays of one frame.
//
// Camera rays use the unnormalised direction d_C = ((u - cx) / fx, (v - cy) / fy, 1)
// (eq 1 with z = 1), so the ray parameter t of a hit *is* its z depth. The world direction
// is d_W = R_W_C d_C in double. Its components are summed in exactly the order in which
// Eigen 3.4 evaluates `Matrix3d * Vector3d` (x and y as one SSE2 packet, (p0 + p1) + p2;
// z as a scalar reduction, p0 + (p1 + p2)), so renders are bit-identical to those of the
// Eigen-based renderer before it (synth:bin output bytes depend on them;
// bench/geometry/render_digest checks). The per-column and per-row products are
// tabulated once per frame: a pixel's direction then costs five additions.
#include <vector>

#include "probgrasp/core/intrinsics.hpp"
#include "probgrasp/core/transform.hpp"

namespace probgrasp::geometry::detail {

struct FrameRays {
  int width = 0, height = 0;
  double R[3][3];                  ///< R_W_C, R[i][j] = row i, column j
  double o[3];                     ///< camera centre in world
  float org[3];                    ///< the same in float, for Embree
  double max_depth;                ///< [m]
  float tfar;                      ///< Embree's tfar: max_depth rounded up to float
  std::vector<double> x_C, y_C;    ///< d_C components per column u / row v
  std::vector<double> x_sq, y_sq;  ///< their squares (for |d_C|)
  /// Per column u: R.col(0) * x_C[u]; per row v: R.col(1) * y_C[v] (z already plus
  /// R(2, 2), the z-row sum order). One array per component, so that a tile row's
  /// directions are plain vector additions.
  std::vector<double> col_x, col_y, col_z, row_x, row_y, row_z;

  /// The tables reach kPad pixels past the right and bottom edges: the masked-out lanes of
  /// a packet at the border get the directions they always had (Embree ignores them, but
  /// this keeps even its lane-set-up bit-for-bit as before).
  static constexpr int kPad = 4;

  FrameRays(const Intrinsics& k, const Transform& T_W_C, double max_depth_m);

  /// World ray direction through pixel (u, v) (u < width + kPad, v < height + kPad),
  /// bit-identical to R * d_C in Eigen.
  void directionW(int u, int v, double d[3]) const {
    d[0] = (col_x[u] + row_x[v]) + R[0][2];
    d[1] = (col_y[u] + row_y[v]) + R[1][2];
    d[2] = col_z[u] + row_z[v];
  }
};

}  // namespace probgrasp::geometry::detail
