#include "probgrasp/core/sequence.hpp"

#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/progress.hpp"

namespace probgrasp {

InMemorySequence::InMemorySequence(SequenceMetadata meta, Intrinsics k, std::vector<DepthFrame> frames, Scene scene)
    : meta_(std::move(meta)), k_(k), frames_(std::move(frames)), scene_(std::move(scene)) {}

DepthFrame InMemorySequence::frame(size_t i) const {
  if (i >= frames_.size())
    throwDataError(meta_.spec, "frame",
                   "index " + std::to_string(i) + " out of range (" + std::to_string(frames_.size()) + " frames)");
  return frames_[i];
}

namespace {

/// One `extra` value as JSON: readers keep their facts as text (SequenceMetadata), and a
/// script wants numbers as numbers. Text that is an integer becomes a JSON integer, a
/// decimal number a JSON number, comma-separated numbers (boxes x0,y0,z0,x1,y1,z1) a JSON
/// array; anything else stays a string.
nlohmann::json extraValue(const std::string& text) {
  const auto number = [](const std::string& t, nlohmann::json& out) {
    if (t.empty() || t.find_first_not_of("0123456789+-.eE") != std::string::npos) return false;
    size_t used = 0;
    try {
      if (t.find_first_of(".eE") == std::string::npos) {
        const long long v = std::stoll(t, &used);
        out = v;
      } else {
        const double v = std::stod(t, &used);
        out = v;
      }
    } catch (const std::exception&) {
      return false;
    }
    return used == t.size();
  };
  nlohmann::json single;
  if (number(text, single)) return single;
  if (text.find(',') == std::string::npos) return text;
  nlohmann::json list = nlohmann::json::array();
  size_t start = 0;
  while (true) {
    const size_t end = text.find(',', start);
    nlohmann::json v;
    if (!number(text.substr(start, end == std::string::npos ? std::string::npos : end - start), v)) return text;
    list.push_back(v.is_number_integer() ? nlohmann::json(v.get<double>()) : v);
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return list;
}

}  // namespace

nlohmann::json describeSequence(const Sequence& seq) {
  const auto& k = seq.intrinsics();
  const auto& meta = seq.metadata();
  nlohmann::json j;
  j["spec"] = meta.spec;
  j["kind"] = meta.kind;
  j["name"] = meta.name;
  if (!meta.sensor.empty()) j["sensor"] = meta.sensor;
  if (!meta.category.empty()) j["category"] = meta.category;
  j["frames"] = seq.size();
  j["width"] = k.width;
  j["height"] = k.height;
  j["intrinsics"] = {{"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy}};
  j["depth_unit_m"] = k.depth_unit_m;
  Eigen::AlignedBox3d positions;
  double t0 = 0, t1 = 0;
  size_t valid_pixels = 0, pixels = 0;
  Progress progress("read frames", seq.size());
  for (size_t i = 0; i < seq.size(); ++i) {
    const DepthFrame f = seq.frame(i);
    progress.advance();
    positions.extend(f.T_W_C.translation());
    if (i == 0) t0 = f.timestamp_s;
    t1 = f.timestamp_s;
    pixels += f.depth.size();
    for (float d : f.depth.pixels()) valid_pixels += d > 0 ? 1 : 0;
  }
  if (seq.size() > 0) {
    j["pose_bounds"] = {{"min", {positions.min().x(), positions.min().y(), positions.min().z()}},
                        {"max", {positions.max().x(), positions.max().y(), positions.max().z()}}};
    j["duration_s"] = t1 - t0;
    j["valid_pixel_fraction"] = pixels ? static_cast<double>(valid_pixels) / static_cast<double>(pixels) : 0.0;
  }
  nlohmann::json objects = nlohmann::json::array();
  for (const auto& o : seq.scene().objects) objects.push_back(toJson(o));
  j["objects"] = objects;
  if (!meta.extra.empty()) {
    nlohmann::json extra = nlohmann::json::object();
    for (const auto& [key, text] : meta.extra) extra[key] = extraValue(text);
    j["extra"] = extra;
  }
  return j;
}

}  // namespace probgrasp
