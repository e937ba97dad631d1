// TrackedFrame JSON, the TUM trajectory text, and whether a sequence carries poses.
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "probgrasp/fusion/tracking.hpp"

namespace probgrasp::fusion {

nlohmann::json TrackedFrame::toJson() const {
  const Eigen::Quaterniond q(T_W_C.linear());
  const Eigen::Vector3d t = T_W_C.translation();
  return {{"frame", frame},
          {"timestamp_s", timestamp_s},
          {"status", status},
          {"tracked", tracked},
          {"integrated", integrated},
          {"samples", samples},
          {"inliers", inliers},
          {"inlier_fraction", inlier_fraction},
          {"rms_initial_m", rms_initial_m},
          {"rms_m", rms_m},
          {"iterations", iterations},
          {"time_ms", time_ms},
          {"cpu_ms", cpu_ms},
          {"cast_cpu_ms", cast_cpu_ms},
          {"t_m", {t.x(), t.y(), t.z()}},
          {"q_xyzw", {q.x(), q.y(), q.z(), q.w()}}};
}

std::string tumTrajectory(const std::vector<TrackedFrame>& frames) {
  std::string s = "# camera in world T_W_C (probgrasp --track icp): timestamp tx ty tz qx qy qz qw [s, m]\n";
  for (const auto& f : frames) {
    if (!f.tracked) continue;
    const Eigen::Quaterniond q(f.T_W_C.linear());
    const auto& t = f.T_W_C.translation();
    s += fmt::format("{:.6f} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g}\n", f.timestamp_s, t.x(), t.y(), t.z(),
                     q.x(), q.y(), q.z(), q.w());
  }
  return s;
}

bool sequenceHasPoses(const Sequence& seq) {
  const auto& extra = seq.metadata().extra;
  const auto it = extra.find("poses");
  return it == extra.end() || it->second.rfind("none", 0) != 0;
}

}  // namespace probgrasp::fusion
