#include "cli_common.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>

#include <unistd.h>

#include "probgrasp/core/atomic_file.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/yaml_file.hpp"
#include "probgrasp/version.hpp"

namespace fs = std::filesystem;

namespace probgrasp::cli {
namespace {
Action g_action;

/// The top-level sections a --config file may have (each read by the commands named):
/// a misspelt one (`fusoin:`) would otherwise be ignored without a word.
void refuseUnknownConfigSections(const YAML::Node& root, const std::string& path) {
  static const char* const kSections[] = {"fusion",  // fuse, replay, eval (via scene lists)
                                          "montecarlo", "handeye", "eval", "explore", "description"};  // documentation
  if (root.IsNull()) return;
  if (!root.IsMap()) throwDataError(path, "", "expected a map of sections (fusion:, montecarlo:, ...)");
  for (const auto& kv : root) {
    const std::string key = kv.first.Scalar();
    bool known = false;
    std::string all;
    for (const char* k : kSections) {
      known = known || key == k;
      all += std::string(all.empty() ? "" : ", ") + k;
    }
    if (!known)
      throwDataError(path, "line " + std::to_string(kv.first.Mark().line + 1) + ": " + key,
                     "unknown section (expected one of " + all + ")");
  }
}
}  // namespace

void setAction(Action action) { g_action = std::move(action); }
Action& currentAction() { return g_action; }

const YAML::Node& GlobalOptions::config() const {
  if (!config_) {
    if (config_path.empty()) {
      config_ = YAML::Node(YAML::NodeType::Map);
    } else {
      if (!fs::exists(config_path)) throwDataError(config_path, "", "config file not found");
      config_ = loadYamlFile(config_path);
      refuseUnknownConfigSections(*config_, config_path);
    }
  }
  return *config_;
}

std::optional<YAML::Node> configValue(const GlobalOptions& g, const std::string& dotted_path) {
  YAML::Node node = YAML::Clone(g.config());
  std::stringstream ss(dotted_path);
  std::string key;
  while (std::getline(ss, key, '.')) {
    if (!node.IsMap() || !node[key]) return std::nullopt;
    node = node[key];
  }
  return node;
}

void emitResult(nlohmann::json result, const std::string& out, const GlobalOptions& g) {
  result["probgrasp_version"] = kVersion;
  result["seed"] = g.seed;
  if (g.timing) result["timing"] = g.timer.toJson();
  const std::string text = result.dump(2) + "\n";
  if (out.empty()) {
    std::cout << text << std::flush;
  } else {
    writeFileAtomically(out, text);
  }
}

std::vector<double> parseNumberList(const std::string& text, const std::string& option, size_t expected) {
  std::vector<double> values;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t used = 0;
      values.push_back(std::stod(item, &used));
      if (used != item.size() || !std::isfinite(values.back())) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throwUsageError(option, "'" + item + "' is not a finite number");
    }
  }
  if (expected && values.size() != expected)
    throwUsageError(option, "expected " + std::to_string(expected) + " comma-separated numbers, got " +
                                std::to_string(values.size()));
  return values;
}

namespace {

/// The number in `text`, or nullopt when it is not one (CLI11's conversion then reports it).
/// NaN, Inf and overflowing literals ("1e400") come back as non-finite values.
std::optional<double> numberIn(const std::string& text) {
  const char* begin = text.c_str();
  char* end = nullptr;
  const double v = std::strtod(begin, &end);
  if (end == begin || *end != '\0') return std::nullopt;
  return v;
}

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

CLI::Validator numberCheck(std::string description, std::function<bool(double)> ok, std::string requirement) {
  return CLI::Validator(
      [ok = std::move(ok), requirement = std::move(requirement)](std::string& text) -> std::string {
        const auto v = numberIn(text);
        if (!v) return {};
        if (!std::isfinite(*v)) return "'" + text + "' is not a finite number";
        if (!ok(*v)) return "'" + text + "' must be " + requirement;
        return {};
      },
      std::move(description));
}

}  // namespace

CLI::Validator finiteNumber() {
  return numberCheck(
      "FINITE", [](double) { return true; }, "finite");
}
CLI::Validator positiveNumber() {
  return numberCheck(
      "> 0", [](double v) { return v > 0; }, "> 0");
}
CLI::Validator nonNegativeNumber() {
  return numberCheck(
      ">= 0", [](double v) { return v >= 0; }, ">= 0");
}
CLI::Validator numberInRange(double lo, double hi) {
  const std::string r = "in [" + fmt(lo) + ", " + fmt(hi) + "]";
  return numberCheck(
      r, [lo, hi](double v) { return v >= lo && v <= hi; }, r);
}
CLI::Validator numberAbove(double lo, double hi) {
  const std::string r = "in (" + fmt(lo) + ", " + fmt(hi) + "]";
  return numberCheck(
      r, [lo, hi](double v) { return v > lo && v <= hi; }, r);
}

void addNumericSafetyChecks(CLI::App& app) {
  for (CLI::Option* opt : app.get_options()) {
    const std::string type = opt->get_type_name();
    if (type.find("FLOAT") != std::string::npos) {
      opt->check(finiteNumber().description(""));
    } else if (type.find("UINT") != std::string::npos) {
      opt->check(CLI::Validator(
          [](std::string& text) -> std::string {
            return text.find('-') != std::string::npos ? "'" + text + "' must be a non-negative integer"
                                                       : std::string();
          },
          ""));
    }
  }
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) addNumericSafetyChecks(*sub);
}

void refuseSameOutputs(const std::vector<std::pair<std::string, std::string>>& flag_paths) {
  for (size_t i = 0; i < flag_paths.size(); ++i) {
    if (flag_paths[i].second.empty()) continue;
    std::error_code ec;
    // Absolute first: weakly_canonical leaves a relative name of a missing file relative.
    const fs::path a = fs::weakly_canonical(fs::absolute(flag_paths[i].second), ec);
    for (size_t k = i + 1; k < flag_paths.size(); ++k) {
      if (flag_paths[k].second.empty()) continue;
      const fs::path b = fs::weakly_canonical(fs::absolute(flag_paths[k].second), ec);
      if (a == b)
        throwUsageError(flag_paths[k].first,
                        "names the same file as " + flag_paths[i].first + " (" + flag_paths[k].second + ")");
    }
  }
}

void refuseInvertedRange(const std::string& lo_flag, double lo, const std::string& hi_flag, double hi) {
  if (!(hi > lo)) throwUsageError(hi_flag, "(" + fmt(hi) + ") must exceed " + lo_flag + " (" + fmt(lo) + ")");
}

std::string configDir() {
  if (const char* env = std::getenv("PROBGRASP_CONFIG_DIR")) return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "probgrasp" / "configs";
    if (fs::is_directory(installed)) return installed.string();
  }
  return (fs::path(kSourceDir) / "configs").string();
}

RegisterCommand::RegisterCommand(const char* name, Registrar registrar) { registrars().emplace_back(name, registrar); }

std::vector<std::pair<std::string, Registrar>>& registrars() {
  static std::vector<std::pair<std::string, Registrar>> list;
  return list;
}

}  // namespace probgrasp::cli
