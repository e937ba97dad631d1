#pragma once
// The simulated experiment of thesis 4.5.3 (Fig 41-43): from the "ready" configuration to
// a camera goal whose straight path crosses the self-collision region, the camera kept on
// a fixed scan target; alpha swept, beta fixed, both laws (eq 89 and eq 90).
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "probgrasp/control/controller.hpp"
#include "probgrasp/robot/collision_map.hpp"

namespace probgrasp::control {

struct Fig41Params {
  std::vector<double> alphas = {0, 0.02, 0.04, 0.06, 0.08, 0.1, 0.12, 0.14, 0.16, 0.18, 0.2};
  double beta = 10.0;
  double d_thr_rad = 0.3;
  size_t k = 500;
  size_t knn_cache = 2000;  ///< ControllerParams::knn_cache (0: tree query every step)
  double dt_s = 0.001;
  double linear_speed_m_s = 0.05;
  Eigen::Vector3d scan_target{0.35, 0.30, 0.10};
  Eigen::Vector3d goal_position{-0.15, 0.35, 0.45};  ///< camera position goal [m]
  SimulationParams sim;
  std::string csv_dir;  ///< write fig41_<law>_alpha<a>.csv here (empty: none)
  /// Period [s] of the trajectory samples in the JSON (camera position, joint velocities)
  /// from which eval/plots/control_fig41.py draws the figures; the CSVs keep every
  /// recorded sample (SimulationParams::record_every).
  double json_sample_s = 0.1;
};

/// Runs every (law, alpha); returns {"runs": [...], "setup": {...}} and writes the CSVs.
/// Each run holds "trajectory": {"t_s": [...], "camera_m": [[x, y, z], ...],
/// "qdot_rad_s": [[...], ...]} sampled every json_sample_s (and the last state).
nlohmann::json runFig41(const robot::RobotModel& m, const robot::CollisionMap& map, const Fig41Params& p);

}  // namespace probgrasp::control
