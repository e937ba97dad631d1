// Coloured PLY clouds (error / sigma) for MeshLab and CloudCompare.
#include "probgrasp/eval/ply_export.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "probgrasp/core/atomic_file.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/stage_timer.hpp"

namespace probgrasp::eval {

Eigen::Matrix<unsigned char, 3, 1> jetColour(double t) {
  t = std::isfinite(t) ? std::clamp(t, 0.0, 1.0) : 1.0;
  const auto ch = [](double x) { return static_cast<unsigned char>(std::lround(255.0 * std::clamp(x, 0.0, 1.0))); };
  // Piecewise-linear jet: blue -> cyan -> yellow -> red.
  const double r = 1.5 - std::abs(4.0 * t - 3.0);
  const double g = 1.5 - std::abs(4.0 * t - 2.0);
  const double b = 1.5 - std::abs(4.0 * t - 1.0);
  return {ch(r), ch(g), ch(b)};
}

void writeColouredPly(const std::filesystem::path& path, const ColouredCloud& c, ColourBy by, double error_max_m,
                      double sigma_max) {
  const size_t n = c.points.size();
  if (c.sigma.size() != n || c.error_m.size() != n || (!c.normals.empty() && c.normals.size() != n))
    throwDataError(path.string(), "cloud", "points, normals, sigma and error differ in length");
  if (by == ColourBy::Sigma && !(sigma_max > 0)) {
    std::vector<double> finite;
    for (double s : c.sigma)
      if (std::isfinite(s)) finite.push_back(s);
    sigma_max = finite.empty() ? 1.0 : quantile(finite, 0.95);
    if (!(sigma_max > 0)) sigma_max = 1.0;
  }
  writeFileAtomically(path, [&](std::ostream& o) {
    o << "ply\nformat binary_little_endian 1.0\ncomment probgrasp eval: coloured by "
      << (by == ColourBy::Error ? "error (jet 0..max, dark red beyond)" : "sigma (jet 0..max)") << "\n"
      << "element vertex " << n << "\n"
      << "property float x\nproperty float y\nproperty float z\n"
      << "property float nx\nproperty float ny\nproperty float nz\n"
      << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      << "property float sigma\nproperty float error_mm\nend_header\n";
    for (size_t i = 0; i < n; ++i) {
      float f[6];
      const Eigen::Vector3f nrm = c.normals.empty() ? Eigen::Vector3f::Zero() : c.normals[i];
      for (int k = 0; k < 3; ++k) {
        f[k] = c.points[i][k];
        f[3 + k] = nrm[k];
      }
      o.write(reinterpret_cast<const char*>(f), sizeof f);
      Eigen::Matrix<unsigned char, 3, 1> rgb;
      if (by == ColourBy::Error)
        rgb = c.error_m[i] >= error_max_m ? Eigen::Matrix<unsigned char, 3, 1>(128, 0, 0)
                                          : jetColour(c.error_m[i] / error_max_m);
      else
        rgb = jetColour(c.sigma[i] / sigma_max);
      o.write(reinterpret_cast<const char*>(rgb.data()), 3);
      const float s[2] = {static_cast<float>(c.sigma[i]), static_cast<float>(c.error_m[i] * 1e3)};
      o.write(reinterpret_cast<const char*>(s), sizeof s);
    }
  });
}

}  // namespace probgrasp::eval
