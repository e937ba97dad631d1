#include "probgrasp/control/fig41.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "probgrasp/core/atomic_file.hpp"
#include "probgrasp/robot/kinematics.hpp"

namespace probgrasp::control {

namespace {
// Every n-th recorded sample with n = json_sample_s / (recorded period), and the last one.
nlohmann::json trajectoryJson(const Simulation& s, double sample_s) {
  nlohmann::json t = nlohmann::json::array(), cam = nlohmann::json::array(), qd = nlohmann::json::array();
  const double recorded = s.t.size() > 1 ? s.t[1] - s.t[0] : sample_s;
  const size_t every = std::max<size_t>(1, static_cast<size_t>(std::llround(sample_s / std::max(recorded, 1e-12))));
  for (size_t i = 0; i < s.t.size(); ++i) {
    if (i % every != 0 && i + 1 != s.t.size()) continue;
    t.push_back(s.t[i]);
    cam.push_back({s.camera[i].x(), s.camera[i].y(), s.camera[i].z()});
    qd.push_back(std::vector<double>(s.qdot[i].data(), s.qdot[i].data() + s.qdot[i].size()));
  }
  return {{"t_s", t}, {"camera_m", cam}, {"qdot_rad_s", qd}};
}
}  // namespace

nlohmann::json runFig41(const robot::RobotModel& m, const robot::CollisionMap& map, const Fig41Params& p) {
  nlohmann::json runs = nlohmann::json::array();
  const Eigen::Vector3d start_cam = robot::framePose(m, m.ready, m.frameId("camera")).translation();
  if (!p.csv_dir.empty()) std::filesystem::create_directories(p.csv_dir);
  for (Law law : {Law::kPotentialField, Law::kProposed}) {
    for (double alpha : p.alphas) {
      ControllerParams cp;
      cp.law = law;
      cp.alpha = alpha;
      cp.beta = p.beta;
      cp.d_thr_rad = p.d_thr_rad;
      cp.k = p.k;
      cp.knn_cache = p.knn_cache;
      cp.dt_s = p.dt_s;
      cp.linear_speed_m_s = p.linear_speed_m_s;
      cp.scan_target = p.scan_target;
      cp.goal_position = p.goal_position;
      cp.view_radius_m = std::min((p.goal_position - p.scan_target).norm(), (start_cam - p.scan_target).norm());
      Controller c(m, &map, cp);
      const Simulation s = simulate(m, c, m.ready, p.sim);
      const double final_err = (s.camera.back() - p.goal_position).norm();
      spdlog::info("fig41 {} alpha {:.2f}: {} after {} steps, min distance {:.3f} rad", lawName(law), alpha,
                   outcomeName(s.outcome), s.steps, s.min_distance_rad);
      nlohmann::json r = {
          {"law", lawName(law)},
          {"alpha", alpha},
          {"outcome", outcomeName(s.outcome)},
          {"steps", s.steps},
          {"min_distance_rad", s.min_distance_rad},
          {"final_goal_error_m", final_err},
          {"mean_step_ms", s.mean_step_seconds * 1e3},
          {"max_step_ms", s.max_step_seconds * 1e3},
          {"mean_step_cpu_ms", s.mean_step_cpu_seconds * 1e3},
          {"median_step_cpu_ms", s.median_step_cpu_seconds * 1e3},
          {"p99_step_cpu_ms", s.p99_step_cpu_seconds * 1e3},
          {"max_step_cpu_ms", s.max_step_cpu_seconds * 1e3},
          {"knn_queries", s.knn_queries},
          {"knn_cache_hits", s.knn_cache_hits},
          {"knn_cache_hit_rate", s.knn_queries ? double(s.knn_cache_hits) / double(s.knn_queries) : 0.0}};
      r["trajectory"] = trajectoryJson(s, p.json_sample_s);
      if (!p.csv_dir.empty()) {
        const std::string file = fmt::format("{}/fig41_{}_alpha{:.2f}.csv", p.csv_dir, lawName(law), alpha);
        std::ostringstream os;
        os << "t_s";
        for (int j = 0; j < m.dof(); ++j) os << ",q" << j + 1 << "_rad";
        for (int j = 0; j < m.dof(); ++j) os << ",qdot" << j + 1 << "_rad_s";
        os << ",cam_x_m,cam_y_m,cam_z_m\n";
        for (size_t i = 0; i < s.t.size(); ++i) {
          os << fmt::format("{:.4f}", s.t[i]);
          for (int j = 0; j < m.dof(); ++j) os << fmt::format(",{:.6f}", s.q[i][j]);
          for (int j = 0; j < m.dof(); ++j) os << fmt::format(",{:.6f}", s.qdot[i][j]);
          os << fmt::format(",{:.6f},{:.6f},{:.6f}\n", s.camera[i].x(), s.camera[i].y(), s.camera[i].z());
        }
        writeFileAtomically(file, os.str());
        r["csv"] = file;
      }
      runs.push_back(r);
    }
  }
  return {{"setup",
           {{"start", "ready"},
            {"start_camera_m", {start_cam.x(), start_cam.y(), start_cam.z()}},
            {"goal_camera_m", {p.goal_position.x(), p.goal_position.y(), p.goal_position.z()}},
            {"scan_target_m", {p.scan_target.x(), p.scan_target.y(), p.scan_target.z()}},
            {"beta", p.beta},
            {"d_thr_rad", p.d_thr_rad},
            {"k", p.k},
            {"dt_s", p.dt_s},
            {"map_cells", map.size()},
            {"map_step_rad", map.grid().step}}},
          {"runs", runs}};
}

}  // namespace probgrasp::control
