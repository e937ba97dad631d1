// probgrasp: the command-line front end. Parses global flags, lets every registered
// subcommand add itself, runs the chosen action, and maps errors to exit codes:
// 0 success, 1 runtime failure (bad data), 2 usage error (CLI.md).
#include <algorithm>
#include <iostream>

#include <spdlog/cfg/helpers.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "cli_common.hpp"
#include "dataset_kinds.hpp"
#include "field_flags.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/interrupt.hpp"
#include "probgrasp/core/parallel.hpp"
#include "probgrasp/core/progress.hpp"
#include "probgrasp/version.hpp"

namespace probgrasp::cli {
Action& currentAction();
}

int main(int argc, char** argv) {
  using namespace probgrasp;
  using namespace probgrasp::cli;
  // Before any thread starts: an interrupt removes the temporary outputs (interrupt.hpp).
  installInterruptHandler();
  // Logs go to stderr: stdout carries results only.
  auto logger = spdlog::stderr_color_mt("probgrasp");
  logger->set_pattern("probgrasp: %l: %v");
  spdlog::set_default_logger(logger);

  CLI::App app{"probgrasp: probabilistic TSDF fusion and assistive 6-DOF grasping of unknown objects"};
  app.set_version_flag("--version", std::string("probgrasp ") + kVersion);
  app.require_subcommand(1);
  app.fallthrough();
  GlobalOptions g;
  app.add_option("--config", g.config_path, "YAML file with parameter values (command-line flags win)");
  app.add_option("--seed", g.seed, "Seed of every random process")->capture_default_str();
  app.add_option("--threads", g.threads, "Worker threads (0 = all cores)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--log-level", g.log_level, "Log level")
      ->check(CLI::IsMember({"error", "warn", "info", "debug"}))
      ->capture_default_str();
  app.add_flag("--quiet", g.quiet, "No progress bars or human messages on stderr");
  app.add_flag("--timing", g.timing, "Add a per-stage \"timing\" object to JSON results");
  app.add_subcommand("help", "Show this help")->callback([&] { throw CLI::CallForHelp(); });

  registerDatasetKinds();
  auto& list = registrars();
  std::sort(list.begin(), list.end());
  for (auto& [name, reg] : list) reg(app, g);
  addNumericSafetyChecks(app);
  // CLI11's errors read like ours ("probgrasp: error: ...", exit 2, CLI.md).
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return std::string("probgrasp: error: ") + e.what() + "\n(run with --help for the flags)\n";
  });

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // A misspelt flag must be named even when CLI11 first found a required flag missing
    // (`fuse --bogus x` answered "--out-cloud is required"): unparsed arguments win.
    if (e.get_name() == "RequiredError" && app.remaining_size(true) > 0)
      app.exit(CLI::ExtrasError(app.get_name(), app.remaining(true)));
    else
      app.exit(e);
    return 2;
  } catch (const probgrasp::Error& e) {
    spdlog::error("{}", e.what());
    return e.exitCode();
  }

  spdlog::set_level(spdlog::level::from_str(g.log_level));
  if (g.quiet) spdlog::set_level(spdlog::level::err);
  Progress::setEnabled(!g.quiet);
  setThreadCount(g.threads);

  try {
    // The --config file is read and checked (YAML, duplicate keys, known sections) before
    // any command starts, whether or not the command reads a section of it.
    g.config();
    if (!currentAction()) {
      std::cerr << app.help();
      return 2;
    }
    withFlagNames(libraryFieldFlags(), currentAction());
  } catch (const probgrasp::Error& e) {
    spdlog::error("{}", e.what());
    return e.exitCode();
  } catch (const std::bad_alloc&) {
    spdlog::error("out of memory");
    return 1;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  return 0;
}
