#pragma once
// Library errors name parameter fields ("CollisionMapParams::step_rad: must be > 0"); the
// CLI shows the user the flag that sets the field instead ("--step-deg: must be > 0").
#include <string>
#include <utility>
#include <vector>

#include "probgrasp/core/error.hpp"

namespace probgrasp::cli {

/// Field name -> flag, e.g. {"CollisionMapParams::step_rad", "--step-deg"}.
using FieldFlags = std::vector<std::pair<std::string, std::string>>;

/// Runs f(); a UsageError whose message starts with "<field>: " for a field of `flags`
/// is rethrown with the flag in its place (other errors pass unchanged).
template <class F>
auto withFlagNames(const FieldFlags& flags, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const UsageError& e) {
    const std::string what = e.what();
    for (const auto& [field, flag] : flags)
      if (what.rfind(field + ": ", 0) == 0) throw UsageError(flag + what.substr(field.size()));
    throw;
  }
}

/// The fields of the libraries' parameter structs that a flag of the same meaning sets in
/// every command that has it (main.cpp applies this table to every command's errors, after
/// a command's own table such as robotFlags()).
inline const FieldFlags& libraryFieldFlags() {
  static const FieldFlags flags = {{"FusionParams::variant", "--variant"},
                                   {"FusionParams::bounds", "--bounds"},
                                   {"FusionParams::refine_poses", "--refine-poses"},
                                   {"TsdfVolume::box", "--bounds"},
                                   {"TsdfVolume::voxel_size_m", "--voxel-size"},
                                   {"TsdfVolume::truncation_m", "--truncation"},
                                   {"fuseSequence::frames", "--frames"},
                                   {"shard", "--shard"},
                                   {"AtomicDirectory::target", "--out"},
                                   {"AtomicDirectory::overwrite", "--overwrite"},
                                   {"sensor", "--sensor"},
                                   {"gripper", "--gripper"},
                                   {"evaluator", "--evaluator"},
                                   {"ReportParams::out_dir", "--out"},
                                   {"ReportParams::max_points", "--max-points"},
                                   {"TableKind", "--kind"},
                                   {"TableFormat", "--format"},
                                   {"Aggregate", "--aggregate"},
                                   {"trials", "--trials"},
                                   {"trace_trials", "--trace-trials"},
                                   {"trace_cells", "--trace"},
                                   {"planGrasps::box", "--bbox"},
                                   {"GraspParams::max_grasps", "--top"},
                                   {"Reachability::robot", "--robot"}};
  return flags;
}

}  // namespace probgrasp::cli
