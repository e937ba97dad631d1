#include "parts.hpp"

#include <algorithm>
#include <cmath>

#include "probgrasp/geometry/procedural.hpp"

namespace probgrasp::synth::detail {

double boundingRadius(const TriangleMesh& mesh) {
  double r2 = 0;
  for (const auto& v : mesh.vertices) r2 = std::max(r2, static_cast<double>(v.squaredNorm()));
  return std::sqrt(r2);
}

// Proportions loosely follow ROBI's industrial parts (gears, screws, fittings); the size s
// is the largest extent of the part.
Part makeRandomPart(Rng& rng, double min_size, double max_size) {
  static const char* kTypes[] = {"gear", "hex_screw", "superquadric", "cylinder", "box"};
  Part part;
  const int type = static_cast<int>(uniform01(rng) * 5.0);
  part.type = kTypes[std::min(type, 4)];
  const double s = uniform(rng, min_size, max_size);
  if (part.type == "gear") {
    const double tip = 0.5 * s;
    const double root = tip * uniform(rng, 0.75, 0.85);
    const double thickness = s * uniform(rng, 0.2, 0.35);
    const int teeth = 8 + static_cast<int>(uniform01(rng) * 9.0);  // 8..16
    const double bore = root * uniform(rng, 0.25, 0.45);
    part.mesh = geometry::makeGear(root, tip, thickness, teeth, bore);
  } else if (part.type == "hex_screw") {
    const double af = s * uniform(rng, 0.3, 0.45);
    const double head = af * uniform(rng, 0.55, 0.7);
    const double shank_r = 0.5 * af * uniform(rng, 0.5, 0.7);
    part.mesh = geometry::makeHexScrew(af, head, shank_r, s - head, 24);
    // Centre the screw along its axis so the frame origin is near the centre of mass.
    const double shift = 0.5 * (head - (s - head));
    for (auto& v : part.mesh.vertices) v.z() -= static_cast<float>(shift);
  } else if (part.type == "superquadric") {
    const double a = 0.5 * s;
    const Eigen::Vector3d half(a, a * uniform(rng, 0.45, 1.0), a * uniform(rng, 0.4, 1.0));
    part.mesh = geometry::makeSuperquadric(half, uniform(rng, 0.3, 1.2), uniform(rng, 0.3, 1.2), 24);
  } else if (part.type == "cylinder") {
    // Rods (height s) or discs (diameter s).
    const bool rod = uniform01(rng) < 0.5;
    const double f = uniform(rng, 0.3, 1.0);
    part.mesh =
        rod ? geometry::makeCylinder(0.25 * s * f + 0.25 * s * 0.3, s, 32) : geometry::makeCylinder(0.5 * s, s * f, 32);
  } else {
    part.mesh = geometry::makeBox(Eigen::Vector3d(s, s * uniform(rng, 0.35, 1.0), s * uniform(rng, 0.2, 0.7)));
  }
  part.radius_m = boundingRadius(part.mesh);
  return part;
}

}  // namespace probgrasp::synth::detail
