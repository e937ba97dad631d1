// Buffers and sections of the report under construction.
#include "builder.hpp"

#include <set>

#include <boost/archive/iterators/base64_from_binary.hpp>
#include <boost/archive/iterators/transform_width.hpp>

namespace probgrasp::report {

std::string base64(const void* data, size_t bytes) {
  using namespace boost::archive::iterators;
  using It = base64_from_binary<transform_width<const char*, 6, 8>>;
  const char* p = static_cast<const char*>(data);
  std::string out(It(p), It(p + bytes));
  out.append((3 - bytes % 3) % 3, '=');
  return out;
}

std::string ReportBuilder::add(const void* data, size_t bytes, const char* dtype) {
  Buffer b;
  b.id = "b" + std::to_string(buffers_.size());
  b.dtype = dtype;
  b.bytes = bytes;
  b.base64 = base64(data, bytes);
  buffers_.push_back(std::move(b));
  return buffers_.back().id;
}

nlohmann::json& ReportBuilder::addSection(const std::string& type, const std::string& source,
                                          const std::string& title) {
  sections_.push_back({{"type", type},
                       {"id", "s" + std::to_string(sections_.size())},
                       {"source", source},
                       {"title", title},
                       {"notes", nlohmann::json::array()},
                       {"commands", nlohmann::json::array({reportCommand(source)})}});
  return sections_.back();
}

void ReportBuilder::hideExtraClouds() {
  std::set<std::string> shown;
  for (auto& l : layers_)
    if (l["kind"] == "points" && !shown.insert(l.value("role", "")).second) l["visible"] = false;
}

std::string reportCommand(const std::string& input) { return "probgrasp report '" + input + "' --out REPORT_DIR"; }

}  // namespace probgrasp::report
