// `probgrasp grasp` (the ranked grasp list, gripper wireframes coloured by P_fc),
// `probgrasp replay` (P_fc over time) and `probgrasp nbv` (view candidates by utility).
#include <algorithm>
#include <cmath>
#include <map>

#include "builder.hpp"
#include "probgrasp/core/error.hpp"
#include "scene_geometry.hpp"

namespace probgrasp::report {
namespace {

/// The box [x0,y0,z0,x1,y1,z1] as a wireframe layer.
void addBoxLayer(ReportBuilder& b, const std::string& name, const nlohmann::json& box, const std::string& group) {
  if (!box.is_array() || box.size() != 6) return;
  const Eigen::Vector3d lo(box[0].get<double>(), box[1].get<double>(), box[2].get<double>());
  const Eigen::Vector3d hi(box[3].get<double>(), box[4].get<double>(), box[5].get<double>());
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = (lo + hi) / 2;
  Wireframe w;
  addBoxEdges(w, T, hi - lo, 0.5);
  addLinesLayer(b, name, w, "", 0, 1, group);
}

}  // namespace

void addGraspSection(const DetectedInput& in, ReportBuilder& b) {
  const auto& j = in.json;
  if (!j.contains("grasps") || !j["grasps"].is_array())
    throwDataError(in.source, "grasps", "missing: not a grasp result");
  auto& s = b.addSection("grasp", in.source, "Grasps ranked by the planner (thesis 5.1-5.3)");
  nlohmann::json rows = nlohmann::json::array();
  size_t rank = 0;
  for (const auto& g : j["grasps"]) {
    ++rank;
    const auto pos =
        g.contains("pose") ? g["pose"].value("position_m", nlohmann::json(nullptr)) : nlohmann::json(nullptr);
    rows.push_back({rank, g.value("p_fc", nlohmann::json(nullptr)), g.value("score", nlohmann::json(nullptr)),
                    g.value("width_m", nlohmann::json(nullptr)), g.value("clearance_m", nlohmann::json(nullptr)),
                    g.value("collision_free", nlohmann::json(nullptr)), g.value("ik_ok", nlohmann::json(nullptr)),
                    g.value("feasible", nlohmann::json(nullptr)), pos});
  }
  s["grasps"] = {
      {"columns",
       {"rank", "p_fc", "score", "width_m", "clearance_m", "collision_free", "ik_ok", "feasible", "position_m"}},
      {"rows", rows}};
  s["stats"] = j.value("stats", nlohmann::json::object());
  s["facts"] = {{"evaluator", j.value("parameters", nlohmann::json::object()).value("evaluator", "")},
                {"gripper", j.value("gripper", "")},
                {"volume", j.value("volume", "")},
                {"variant", j.value("variant", "")}};
  if (j["grasps"].empty()) s["notes"].push_back("the planner returned no grasps");
  const std::string note = addGraspLayers(b, "grasps " + in.source, j["grasps"], j.value("gripper", ""),
                                          j.value("parameters", nlohmann::json::object()));
  if (!note.empty()) s["notes"].push_back(note);
  addBoxLayer(b, "target box " + in.source, j.value("bbox_m", nlohmann::json()), "grasps " + in.source);
  s["commands"].push_back(
      "/usr/bin/python3 eval/plots/grasp_scene.py CLOUD.ply " +
      (j.contains("mesh") ? "'" + j["mesh"].get<std::string>() + "'" : std::string("GRIPPER_MESH.ply")) +
      " --grasps '" + in.source + "' --out grasps.png");
}

void addReplaySection(const DetectedInput& in, ReportBuilder& b) {
  const auto& j = in.json;
  if (!j.contains("steps") || !j["steps"].is_array())
    throwDataError(in.source, "steps", "missing: not a replay timeline");
  auto& s = b.addSection("replay", in.source, "Replay timeline: best P_fc over sequence time");
  nlohmann::json t = nlohmann::json::array(), p = t, fused = t, avail = t, eval = t;
  for (const auto& st : j["steps"]) {
    t.push_back(st.value("time_s", 0.0));
    p.push_back(st.value("best_p_fc", nlohmann::json(nullptr)));
    fused.push_back(st.value("frames_fused", 0));
    avail.push_back(st.value("grasp_available", false));
    eval.push_back(st.value("evaluated", false));
  }
  s["timeline"] = {
      {"time_s", t}, {"best_p_fc", p}, {"frames_fused", fused}, {"grasp_available", avail}, {"evaluated", eval}};
  s["summary"] = j.value("summary", nlohmann::json::object());
  const nlohmann::json params = j.value("parameters", nlohmann::json::object());
  s["p_threshold"] = params.value("pairs", nlohmann::json::object()).value("p_threshold", nlohmann::json(nullptr));
  s["facts"] = {{"dataset", j.value("dataset", "")},
                {"rate_hz", j.value("rate_hz", nlohmann::json(nullptr))},
                {"integrate", j.value("integrate", "")},
                {"evaluator", j.value("evaluator", "")}};
  if (j["steps"].empty()) s["notes"].push_back("the timeline has no steps");
  // The top grasp of the last evaluated step, in the 3D scene.
  for (auto it = j["steps"].rbegin(); it != j["steps"].rend(); ++it) {
    if (it->contains("top_grasp") && (*it)["top_grasp"].is_object()) {
      const std::string note =
          addGraspLayers(b, "final top grasp " + in.source, nlohmann::json::array({(*it)["top_grasp"]}),
                         j.value("gripper", ""), params);
      if (!note.empty()) s["notes"].push_back(note);
      break;
    }
  }
  addBoxLayer(b, "target box " + in.source, j.value("bbox_m", nlohmann::json()), "final top grasp " + in.source);
  s["commands"].push_back("/usr/bin/python3 eval/plots/replay_timeline.py '" + in.source + "' --out timeline.png");
}

void addNbvSection(const DetectedInput& in, ReportBuilder& b) {
  const auto& j = in.json;
  if (!j.contains("candidates") || !j["candidates"].is_array())
    throwDataError(in.source, "candidates", "missing: not an nbv result");
  auto& s = b.addSection("nbv", in.source, "Next-best-view candidates coloured by utility (thesis 4.3, Fig 34)");
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& c : j["candidates"]) {
    const auto u = c.value("utility", nlohmann::json(nullptr));
    if (u.is_number()) {
      lo = std::min(lo, u.get<double>());
      hi = std::max(hi, u.get<double>());
    }
  }
  if (!(hi >= lo)) lo = 0, hi = 1;
  // `probgrasp nbv` writes each candidate's own index, its angles, gain, cost_rad and
  // utility, and `ranking` (indices by utility, best first); `chosen` is a candidate index.
  std::map<size_t, size_t> rank_of;
  if (j.contains("ranking") && j["ranking"].is_array())
    for (size_t r = 0; r < j["ranking"].size(); ++r)
      if (j["ranking"][r].is_number_integer()) rank_of[j["ranking"][r].get<size_t>()] = r + 1;
  const auto field = [](const nlohmann::json& c, const char* key, const char* fallback = nullptr) {
    if (c.contains(key)) return c[key];
    return fallback && c.contains(fallback) ? c[fallback] : nlohmann::json(nullptr);
  };
  Wireframe w, chosen, current;
  size_t unposed = 0;
  nlohmann::json rows = nlohmann::json::array();
  for (size_t i = 0; i < j["candidates"].size(); ++i) {
    const auto& c = j["candidates"][i];
    const auto T = poseFromJson(c);
    const auto u = c.value("utility", nlohmann::json(nullptr));
    const size_t index = c.value("index", i);
    rows.push_back({index, rank_of.count(index) ? nlohmann::json(rank_of[index]) : nlohmann::json(nullptr),
                    field(c, "theta_deg"), field(c, "phi_deg"), u, c.value("gain", nlohmann::json(nullptr)),
                    field(c, "cost_rad", "cost"), field(c, "visible_voxels"), field(c, "reachable")});
    if (!T) {
      ++unposed;
      continue;
    }
    // A small square frustum (53 deg) marks the view direction.
    addFrustum(w, *T, 1, 1, 0, 0, 1, 1, 0.03, u.is_number() ? u.get<double>() : lo);
  }
  if (j.contains("chosen") && !j["chosen"].is_null()) {
    const auto& ch = j["chosen"];
    const nlohmann::json* cj = &ch;
    if (ch.is_number_integer() && ch.get<size_t>() < j["candidates"].size()) cj = &j["candidates"][ch.get<size_t>()];
    if (const auto T = poseFromJson(*cj)) addFrustum(chosen, *T, 1, 1, 0, 0, 1, 1, 0.06, hi);
    s["notes"].push_back("chosen view: candidate " + ch.dump() + " (gain " + j.value("gain", std::string("?")) + ")");
  } else if (j.contains("chosen")) {
    s["notes"].push_back("no view was chosen (chosen is null)");
  }
  if (j.contains("camera_pose"))
    if (const auto T = poseFromJson(j["camera_pose"])) addFrustum(current, *T, 1, 1, 0, 0, 1, 1, 0.06, lo);
  s["candidates"] = {
      {"columns",
       {"index", "rank", "theta_deg", "phi_deg", "utility", "gain", "cost_rad", "visible_voxels", "reachable"}},
      {"rows", rows}};
  if (unposed) s["notes"].push_back(std::to_string(unposed) + " candidates without a readable pose are not drawn");
  addBoxLayer(b, "target box " + in.source, j.value("bbox_m", nlohmann::json()), "nbv " + in.source);
  addLinesLayer(b, "current view " + in.source, current, "utility", lo, hi, "nbv " + in.source);
  addLinesLayer(b, "view candidates " + in.source, w, "utility", lo, hi, "nbv " + in.source);
  addLinesLayer(b, "chosen view " + in.source, chosen, "utility", lo, hi, "nbv " + in.source);
}

}  // namespace probgrasp::report
