#pragma once
// Valid files of the project's binary formats, with an edited header: the starting point of
// the declared-size and reproducer tests.
#include <cstring>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "fuzz_test_util.hpp"
#include "probgrasp/fusion/volume.hpp"
#include "probgrasp/fusion/volume_file.hpp"

namespace probgrasp::fuzz_test {

// A saved 1-block volume whose header is edited by `edit`.
inline std::string editedVolume(const std::function<void(nlohmann::json&)>& edit) {
  probgrasp::fusion::TsdfVolume vol(Eigen::AlignedBox3d(Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(0.08)), 0.01,
                                    0.03, {1.0f, 0.0f}, 1e9, false);
  const auto p = writeBytes("base.pgv", "");
  probgrasp::fusion::saveVolume(vol, p);
  const std::string bytes = readBytes(p);
  std::uint32_t n = 0;
  std::memcpy(&n, bytes.data() + 12, 4);
  nlohmann::json h = nlohmann::json::parse(bytes.substr(16, n));
  edit(h);
  const std::string head = h.dump();
  return bytes.substr(0, 12) + le32(static_cast<std::uint32_t>(head.size())) + head + bytes.substr(16 + n);
}

/// A collision-map header line (6 joints, 4 cells each) declaring `cells` cells.
inline std::string mapHeader(std::uint64_t cells) {
  nlohmann::json h = {{"format", "PGCMAP1"},
                      {"lower_rad", {0, 0, 0, 0, 0, 0}},
                      {"counts", {4, 4, 4, 4, 4, 4}},
                      {"step_rad", 0.5},
                      {"cells", cells}};
  return h.dump() + "\n";
}

}  // namespace probgrasp::fuzz_test
