#pragma once
// Random procedural parts of a characteristic size (largest extent) in [min, max].
#include <string>

#include "probgrasp/core/random.hpp"
#include "probgrasp/core/triangle_mesh.hpp"

namespace probgrasp::synth::detail {

struct Part {
  std::string type;     ///< gear | hex_screw | superquadric | cylinder | box
  TriangleMesh mesh;    ///< object frame, metres
  double radius_m = 0;  ///< bounding-sphere radius about the frame origin
};

/// One part; the type is drawn uniformly from the five kinds.
Part makeRandomPart(Rng& rng, double min_size_m, double max_size_m);

double boundingRadius(const TriangleMesh& mesh);

}  // namespace probgrasp::synth::detail
