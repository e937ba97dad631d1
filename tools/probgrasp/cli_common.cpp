#include "cli_common.hpp"

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>

#include <unistd.h>

#include "probgrasp/core/atomic_file.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/version.hpp"

namespace fs = std::filesystem;

namespace probgrasp::cli {
namespace {
Action g_action;
}

void setAction(Action action) { g_action = std::move(action); }
Action& currentAction() { return g_action; }

const YAML::Node& GlobalOptions::config() const {
  if (!config_) {
    if (config_path.empty()) {
      config_ = YAML::Node(YAML::NodeType::Map);
    } else {
      if (!fs::exists(config_path)) throwDataError(config_path, "", "config file not found");
      try {
        config_ = YAML::LoadFile(config_path);
      } catch (const YAML::Exception& e) {
        throwDataError(config_path, "line " + std::to_string(e.mark.line + 1), "invalid YAML: " + e.msg);
      }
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
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throwUsageError(option, "'" + item + "' is not a number");
    }
  }
  if (expected && values.size() != expected)
    throwUsageError(option, "expected " + std::to_string(expected) + " comma-separated numbers, got " +
                                std::to_string(values.size()));
  return values;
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
