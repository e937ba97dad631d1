#pragma once
// Fig 36 of the thesis (4.3) for one simulated trial, as an ASCII PLY: the camera path
// (the camera centre of every sensor frame, joined by edges, blue), the camera frustum at
// every `frustum_every_steps`-th policy step (apex and the four image corners at
// `frustum_depth_m`, 8 edges, light blue), the chosen grasp as the thesis's U shape (two
// fingers along the approach at the opening, the palm between them and a stem back along
// the approach, green), the target's mesh (red faces) and the other objects (dark grey).
// Vertices come in that order; header comments give each part's counts and the policy
// steps of the frusta, so a reader can split the elements without the colours.
// Rendered by eval/plots/sim_fig36.py.
#include <filesystem>
#include <string>
#include <vector>

#include "probgrasp/core/intrinsics.hpp"
#include "probgrasp/sim/loop.hpp"
#include "probgrasp/sim/scene.hpp"

namespace probgrasp::sim {

struct TrialFigureParams {
  int frustum_every_steps = 10;   ///< thesis: "the corresponding frustum is displayed every ten steps"
  double frustum_depth_m = 0.05;  ///< distance of the drawn image rectangle from the apex
  double finger_length_m = 0.05;  ///< U shape: finger length along the approach
  double stem_length_m = 0.05;    ///< U shape: stem behind the palm
};

/// The policy steps whose frusta are drawn: 0, every, 2 every, ... below `steps`.
std::vector<int> figureFrustumSteps(int steps, int every);

/// The PLY text (see above). UsageError for frustum_every_steps < 1 or non-positive lengths.
std::string trialFigurePly(const SimScene& scene, const TrialResult& r, const Intrinsics& k,
                           const TrialFigureParams& p = {});

/// Writes trialFigurePly atomically to `path` (DataError naming the file when it cannot).
void writeTrialFigure(const std::filesystem::path& path, const SimScene& scene, const TrialResult& r,
                      const Intrinsics& k, const TrialFigureParams& p = {});

}  // namespace probgrasp::sim
