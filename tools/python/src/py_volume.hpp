#pragma once
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "probgrasp/fusion/fusion.hpp"
#include "py_common.hpp"

namespace probgrasp::python {

/// A fused (fuse) or loaded (load_volume) volume with the fusion parameters it was fused
/// with (the planner and extraction need them).
struct PyVolume {
  std::unique_ptr<fusion::Integrator> integrator;  ///< set by fuse
  std::unique_ptr<fusion::TsdfVolume> owned;       ///< set by load_volume
  fusion::FusionParams params;
  std::string source;                              ///< the spec or file it came from (messages)
  nlohmann::json info = nlohmann::json::object();  ///< fuse: frames, bounds_source, noise_model
  const fusion::TsdfVolume& vol() const { return integrator ? integrator->volume() : *owned; }
};

}  // namespace probgrasp::python
