#pragma once
// configs/sim/<setup>.yaml: sections `loop` (LoopParams), `physics` (PhysicsParams),
// `scene` (SceneParams), `start_view` (StartView), `arm` (ArmParams); the `fusion` section is read by the
// fusion config reader (fusion::applyFusionConfig) and ignored here. Every key names its
// unit; unknown keys are errors.
#include <string>

#include "probgrasp/sim/arm_motion.hpp"
#include "probgrasp/sim/execution.hpp"
#include "probgrasp/sim/loop.hpp"
#include "probgrasp/sim/scene.hpp"

namespace probgrasp::sim {

struct SimConfig {
  LoopParams loop;
  PhysicsParams physics;
  SceneParams scene;
  StartView start;
  ArmParams arm;  ///< section `arm`: the simulated arm and its path planner (with a robot)
};

/// Reads `path` over `defaults`. Throws DataError naming the file and key.
SimConfig loadSimConfig(const std::string& path, const SimConfig& defaults = {});

/// The next-best-view policies' planner (TrialInputs::nbv) from configs/explore/nbv.yaml
/// (explore::applyExploreConfig's keys) over `defaults`; its `sensor` section is checked but
/// not used (the loop plans with its own camera). Throws DataError naming the file and key.
explore::PlannerParams loadNbvConfig(const std::string& path, const explore::PlannerParams& defaults = {});

}  // namespace probgrasp::sim
