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

/// Range checks for numeric flags (CLI11's own Range / PositiveNumber let NaN through
/// because every comparison with NaN is false). Each rejects NaN and +-Inf and names the
/// bound; CLI11 prefixes the message with the flag.
CLI::Validator finiteNumber();
CLI::Validator positiveNumber();                     ///< finite, > 0
CLI::Validator nonNegativeNumber();                  ///< finite, >= 0
CLI::Validator numberInRange(double lo, double hi);  ///< finite, lo <= v <= hi
CLI::Validator numberAbove(double lo, double hi);    ///< finite, lo < v <= hi

/// The safety net under the per-flag ranges: every floating-point option of `app` and
/// its subcommands refuses NaN/Inf, and every unsigned one refuses a leading '-' (CLI11
/// 2.1 wraps "-1" to 2^64-1). Called once after every subcommand registered itself.
void addNumericSafetyChecks(CLI::App& app);

/// Refuses (exit 2) the same file named by two output flags, e.g. --out-cloud and
/// --out-volume: the second write would silently replace the first. Empty paths are skipped.
void refuseSameOutputs(const std::vector<std::pair<std::string, std::string>>& flag_paths);

/// Refuses (exit 2) `hi` <= `lo` for a flag pair such as --min-depth / --max-depth.
void refuseInvertedRange(const std::string& lo_flag, double lo, const std::string& hi_flag, double hi);

using Registrar = void (*)(CLI::App& app, GlobalOptions& g);
struct RegisterCommand {
  RegisterCommand(const char* name, Registrar registrar);
};
std::vector<std::pair<std::string, Registrar>>& registrars();

}  // namespace probgrasp::cli

/// In a cmd_*.cpp: PROBGRASP_REGISTER_COMMAND(dataset, registerDatasetCommands);
#define PROBGRASP_REGISTER_COMMAND(name, fn) \
  static const ::probgrasp::cli::RegisterCommand probgrasp_register_##name(#name, fn)
