#pragma once
// The report under construction: page sections (JSON the page script renders), the 3D
// scene's layers, and the binary buffers they reference by id.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "probgrasp/report/base64.hpp"
#include "probgrasp/report/inputs.hpp"
#include "probgrasp/report/report.hpp"

namespace probgrasp::report {

class ReportBuilder {
 public:
  explicit ReportBuilder(const ReportParams& params) : params_(params) {}
  const ReportParams& params() const { return params_; }

  /// Stores a typed buffer ("f32" | "u32" | "u8"); returns its id for layer JSON.
  std::string addFloats(const std::vector<float>& v) { return add(v.data(), v.size() * 4, "f32"); }
  std::string addUints(const std::vector<std::uint32_t>& v) { return add(v.data(), v.size() * 4, "u32"); }
  std::string addBytes(const std::vector<std::uint8_t>& v) { return add(v.data(), v.size(), "u8"); }

  /// A page section: {"type", "source", "title", "notes": [], "commands": []} plus content.
  nlohmann::json& addSection(const std::string& type, const std::string& source, const std::string& title);
  /// A layer of the one 3D scene (world frame): {"name", "kind": points|mesh|lines|labels, ...}.
  void addLayer(nlohmann::json layer) { layers_.push_back(std::move(layer)); }

  /// Overlapping clouds hide each other: only the first point layer of each role (the
  /// reconstruction, the ground truth) starts visible; the page lists the rest to toggle.
  void hideExtraClouds();

  const nlohmann::json& sections() const { return sections_; }
  const nlohmann::json& layers() const { return layers_; }
  struct Buffer {
    std::string id, dtype, base64;
    size_t bytes = 0;
  };
  const std::vector<Buffer>& buffers() const { return buffers_; }

 private:
  std::string add(const void* data, size_t bytes, const char* dtype);
  const ReportParams& params_;
  nlohmann::json sections_ = nlohmann::json::array();
  nlohmann::json layers_ = nlohmann::json::array();
  std::vector<Buffer> buffers_;
};

/// The command lines shown under a plot: how to regenerate it.
std::string reportCommand(const std::string& input);

// One function per input kind (section_*.cpp); each adds sections and layers.
void addEvalSection(const DetectedInput& in, ReportBuilder& b);
void addMonteCarloSection(const DetectedInput& in, ReportBuilder& b);
void addFig41Section(const DetectedInput& in, ReportBuilder& b);
void addCollisionBenchSection(const DetectedInput& in, ReportBuilder& b);
void addGraspSection(const DetectedInput& in, ReportBuilder& b);
void addReplaySection(const DetectedInput& in, ReportBuilder& b);
void addNbvSection(const DetectedInput& in, ReportBuilder& b);
void addSimSection(const DetectedInput& in, ReportBuilder& b);
void addFuseSection(const DetectedInput& in, ReportBuilder& b);
void addPlySection(const DetectedInput& in, ReportBuilder& b);
void addVolumeSection(const DetectedInput& in, ReportBuilder& b);
void addDatasetSection(const DetectedInput& in, ReportBuilder& b);
void addMemoryCloudSection(const ReportCloud& cloud, ReportBuilder& b);

}  // namespace probgrasp::report
