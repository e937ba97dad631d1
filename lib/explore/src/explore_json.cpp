// Parameters from configs/explore/*.yaml and the JSON of a result (CLI.md `nbv`).
#include <cmath>
#include <set>

#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"
#include "probgrasp/explore/next_best_view.hpp"

namespace probgrasp::explore {
namespace {
constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

double number(const nlohmann::json& v, const std::string& source, const std::string& key) {
  if (!v.is_number()) throwDataError(source, key, "must be a number");
  const double x = v.get<double>();
  if (!std::isfinite(x)) throwDataError(source, key, "must be finite");
  return x;
}

// Library range checks (UsageError naming the key) become DataErrors naming the file.
template <class F>
void rethrowAsData(const std::string& source, F&& f) {
  try {
    f();
  } catch (const UsageError& e) {
    throwDataError(source, "", e.what());
  }
}
}  // namespace

nlohmann::json PlannerParams::toJson() const {
  return {{"candidates", candidates.toJson()},
          {"bbox_padding_m", bbox_padding_m},
          {"resolution_factor", resolution_factor},
          {"gamma", gamma},
          {"prior_variance_normalized", prior_variance},
          {"step_voxels", step_voxels},
          {"check_all_reachability", check_all_reachability}};
}

void applyExploreConfig(PlannerParams& p, Intrinsics& sensor, const nlohmann::json& j, const std::string& source) {
  if (!j.is_object()) throwDataError(source, "", "expected a map of explore parameters");
  for (const auto& [key, v] : j.items()) {
    if (key == "theta_deg") {
      if (!v.is_array() || v.empty()) throwDataError(source, key, "must be a non-empty list of angles [deg]");
      p.candidates.theta_deg.clear();
      for (size_t i = 0; i < v.size(); ++i)
        p.candidates.theta_deg.push_back(number(v[i], source, key + "[" + std::to_string(i) + "]"));
    } else if (key == "phi_count") {
      const double x = number(v, source, key);
      if (x != std::floor(x) || x < 1 || x > 360) throwDataError(source, key, "must be an integer in [1, 360]");
      p.candidates.phi_count = static_cast<int>(x);
    } else if (key == "phi_offset_deg") {
      p.candidates.phi_offset_deg = number(v, source, key);
    } else if (key == "min_range_m") {
      p.candidates.min_range_m = number(v, source, key);
    } else if (key == "range_margin_m") {
      p.candidates.range_margin_m = number(v, source, key);
    } else if (key == "radius_m") {
      p.candidates.radius_m = number(v, source, key);
    } else if (key == "bbox_padding_m") {
      p.bbox_padding_m = number(v, source, key);
    } else if (key == "resolution_factor") {
      p.resolution_factor = number(v, source, key);
    } else if (key == "gamma") {
      p.gamma = number(v, source, key);
    } else if (key == "prior_variance_normalized") {
      p.prior_variance = number(v, source, key);
    } else if (key == "step_voxels") {
      p.step_voxels = number(v, source, key);
    } else if (key == "check_all_reachability") {
      if (!v.is_boolean()) throwDataError(source, key, "must be true or false");
      p.check_all_reachability = v.get<bool>();
    } else if (key == "sensor") {
      if (!v.is_object())
        throwDataError(source, key, "must be a map {width_px, height_px, fx_px, fy_px, cx_px, cy_px}");
      nlohmann::json k = toJson(sensor);
      static const std::set<std::string> known{"width_px", "height_px", "fx_px", "fy_px", "cx_px", "cy_px"};
      for (const auto& [sk, sv] : v.items()) {
        if (!known.count(sk)) throwDataError(source, "sensor." + sk, "unknown key");
        k[sk.substr(0, sk.size() - 3)] = number(sv, source, "sensor." + sk);
      }
      k["width"] = static_cast<int>(k["width"].get<double>());
      k["height"] = static_cast<int>(k["height"].get<double>());
      sensor = intrinsicsFromJson(k, source + ": sensor");
    } else {
      throwDataError(source, key, "unknown explore parameter");
    }
  }
  rethrowAsData(source, [&] {
    // The same checks the planner makes, at load time so the file is named.
    makeCandidates(Eigen::AlignedBox3d(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()), p.candidates);
    if (!(p.resolution_factor > 0 && p.resolution_factor <= 1))
      throwUsageError("resolution_factor", "must lie in (0, 1]");
    if (!(p.gamma >= 0 && p.gamma <= 1)) throwUsageError("gamma", "must lie in [0, 1]");
    if (!(p.step_voxels > 0 && p.step_voxels <= 4)) throwUsageError("step_voxels", "must lie in (0, 4] voxels");
    if (!(p.prior_variance > 0)) throwUsageError("prior_variance_normalized", "must be > 0");
  });
}

nlohmann::json toJson(const NbvResult& r, fusion::Variant variant) {
  nlohmann::json cands = nlohmann::json::array();
  for (const CandidateResult& c : r.candidates) {
    const Eigen::Vector3d p = c.view.T_W_C.translation();
    nlohmann::json q = nlohmann::json::array();
    for (int i = 0; i < c.q.size(); ++i) q.push_back(c.q[i]);
    cands.push_back({{"index", c.view.index},
                     {"theta_deg", c.view.theta_rad * kRadToDeg},
                     {"phi_deg", c.view.phi_rad * kRadToDeg},
                     {"radius_m", c.view.radius_m},
                     {"position_m", {p.x(), p.y(), p.z()}},
                     {"pose", probgrasp::toJson(c.view.T_W_C)},
                     {"rays", c.rays},
                     {"visible_voxels", c.visible_voxels},
                     {"gain", c.gain},
                     {"cost_rad", c.cost_rad},
                     {"utility", c.utility},
                     {"reach_checked", c.reach_checked},
                     {"reachable", c.reachable},
                     {"q_rad", q},
                     {"reach_note", c.reach_note}});
  }
  nlohmann::json j = {{"gain", gainName(r.gain)},
                      {"gain_meaning", gainMeaning(r.gain, variant)},
                      {"candidates", cands},
                      {"ranking", r.ranking}};
  j["chosen"] = r.chosen >= 0 ? nlohmann::json(r.chosen) : nlohmann::json(nullptr);
  j["chosen_pose"] =
      r.chosen >= 0 ? probgrasp::toJson(r.candidates[size_t(r.chosen)].view.T_W_C) : nlohmann::json(nullptr);
  return j;
}

}  // namespace probgrasp::explore
