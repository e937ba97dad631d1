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

}  // namespace probgrasp::cli
