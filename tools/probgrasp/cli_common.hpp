#pragma once
// Shared by every subcommand: global flags, result output (JSON, atomic), config lookup,
// and the registrar through which cmd_*.cpp files add their subcommands.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "probgrasp/core/stage_timer.hpp"
#include "probgrasp/io/yaml_json.hpp"

namespace probgrasp::cli {

struct GlobalOptions {
  std::string config_path;  ///< --config FILE.yaml
  std::uint64_t seed = 1;   ///< --seed
  int threads = 0;          ///< --threads (0 = all cores)
  std::string log_level = "warn";
  bool quiet = false;
  bool timing = false;  ///< --timing: add a "timing" object to results
  StageTimer timer;     ///< stages recorded by the running command

  /// The --config file, loaded once (empty node when none was given).
  const YAML::Node& config() const;

 private:
  mutable std::optional<YAML::Node> config_;
};

/// Subcommands run after parsing so errors map to exit codes in one place.
using Action = std::function<void()>;
void setAction(Action action);

/// Adds probgrasp_version, seed and (with --timing) timing, then writes pretty JSON to
/// `out` atomically, or to stdout when `out` is empty.
void emitResult(nlohmann::json result, const std::string& out, const GlobalOptions& g);

/// `--config` value at a dotted path ("fusion.voxel_size_m"), if present.
std::optional<YAML::Node> configValue(const GlobalOptions& g, const std::string& dotted_path);

/// YAML -> JSON for the libraries' JSON parameter readers (lib/io: the scalar rules).
using io::yamlToJson;

/// Splits "a,b,c" into numbers; throws UsageError naming `option` on a bad list.
std::vector<double> parseNumberList(const std::string& text, const std::string& option, size_t expected = 0);

/// The configs/ folder: $PROBGRASP_CONFIG_DIR, next to the binary's share/, or the source tree.
std::string configDir();

using Registrar = void (*)(CLI::App& app, GlobalOptions& g);
struct RegisterCommand {
  RegisterCommand(const char* name, Registrar registrar);
};
std::vector<std::pair<std::string, Registrar>>& registrars();

}  // namespace probgrasp::cli

/// In a cmd_*.cpp: PROBGRASP_REGISTER_COMMAND(dataset, registerDatasetCommands);
#define PROBGRASP_REGISTER_COMMAND(name, fn) \
  static const ::probgrasp::cli::RegisterCommand probgrasp_register_##name(#name, fn)
