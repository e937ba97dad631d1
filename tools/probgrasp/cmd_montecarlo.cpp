// `probgrasp montecarlo`: the Monte Carlo grid search for the priors (tau0^2, v0) of the
// proposed voxel update (thesis 3.3.2, Table 6, Fig 29-31). Parses flags into
// stats::MonteCarloParams, calls stats::runMonteCarlo, writes the JSON.
#include <filesystem>
#include <memory>
#include <optional>

#include <spdlog/spdlog.h>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "cli_common.hpp"
#include "fuse_options.hpp"
#include "probgrasp/core/atomic_file.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/eval/pipeline.hpp"
#include "probgrasp/sensor/noise_model.hpp"
#include "probgrasp/stats/montecarlo.hpp"

namespace probgrasp::cli {
namespace {

struct MonteCarloOptions {
  std::optional<std::uint64_t> trials, trace_trials;
  std::optional<std::string> draw, precision, sensor;
  std::vector<std::string> trace;
  std::string out, out_config, choose = "me";
  std::optional<double> truncation_m;
  std::string shard = "1/1";
};

/// The truncation distance xi that normalizes the priors: --truncation, else the ROBI /
/// synth:bin fusion config's (configs/fusion/robi.yaml, Table 3).
double priorTruncation(const MonteCarloOptions& o) {
  if (o.truncation_m) return *o.truncation_m;
  fusion::FusionParams fp;
  const std::filesystem::path cfg = std::filesystem::path(configDir()) / "fusion" / "robi.yaml";
  if (std::filesystem::exists(cfg)) applyFusionYamlFile(fp, cfg);
  return fp.truncation_m;
}

/// `--out-config FILE.yaml`: the chosen cell's priors as a fusion config that `fuse --config`
/// reads. Monte Carlo runs in metres (tau0^2 [m^2], v0 [m^4], Table 6); the fusion takes them
/// in truncation units (THESIS-NOTES note 2): tau0_sq_normalized = tau0^2 / xi^2,
/// v0_normalized = v0 / xi^4. truncation_m is written too, so the pair stays consistent.
void writePriorsConfig(const std::string& path, const stats::MonteCarloCell& c, const std::string& choose, double xi) {
  YAML::Emitter y;
  y.SetDoublePrecision(17);
  y << YAML::Comment("Fusion priors chosen by probgrasp montecarlo: the argmin of " +
                     std::string(choose == "me" ? "ME" : "WE") + " at grid cell (l, m) = (" + std::to_string(c.l) +
                     ", " + std::to_string(c.m) + "), tau0^2 = " + fmt::format("{}", c.tau0_sq) +
                     " m^2, v0 = " + fmt::format("{}", c.v0) +
                     " m^4, normalized by truncation_m (THESIS-NOTES note 2). Use: probgrasp --config FILE fuse ...");
  y << YAML::BeginMap << YAML::Key << "fusion" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "truncation_m" << YAML::Value << xi;
  y << YAML::Key << "tau0_sq_normalized" << YAML::Value << c.tau0_sq / (xi * xi);
  y << YAML::Key << "v0_normalized" << YAML::Value << c.v0 / (xi * xi * xi * xi);
  y << YAML::EndMap << YAML::EndMap;
  writeFileAtomically(path, std::string(y.c_str()) + "\n");
}

void registerMonteCarlo(CLI::App& app, GlobalOptions& g) {
  auto o = std::make_shared<MonteCarloOptions>();
  auto* cmd = app.add_subcommand(
      "montecarlo",
      "Monte Carlo grid search for the priors (tau0^2 [m^2], v0 [m^4]: in metres, as Table 6; the fusion configs "
      "take them normalized by the truncation xi as tau0_sq_normalized = tau0^2/xi^2, v0_normalized = v0/xi^4, "
      "which --out-config writes) of the proposed update (thesis 3.3.2); grid and ranges from the --config "
      "section 'montecarlo:' (see configs/montecarlo.yaml)");
  cmd->add_option("--trials", o->trials, "Trials N per grid cell, in [1, 1e9] (default 100000)")
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{1000000000}));
  cmd->add_option("--draw", o->draw,
                  "Depth and incidence angle drawn once per trial (a static camera) or for every measurement "
                  "(default per-trial)")
      ->check(CLI::IsMember({"per-trial", "per-measurement"}));
  cmd->add_option("--precision", o->precision, "Arithmetic of the cell updates (default float)")
      ->check(CLI::IsMember({"float", "double"}));
  cmd->add_option("--sensor", o->sensor, "Noise model: d435|ensenso|kinect|constant or a YAML file (default d435)");
  cmd->add_option("--trace", o->trace,
                  "Cell L,M whose per-step median and IQR of mu_hat [m] and tau_hat^2 [m^2] are reported (Fig 31); "
                  "repeatable (default 3,3)");
  cmd->add_option("--trace-trials", o->trace_trials,
                  "How many trials (the first ones) enter the Fig 31 quantiles (default 20000)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--out", o->out, "JSON result file (default: stdout)");
  cmd->add_option("--out-config", o->out_config,
                  "Also write the chosen cell's priors as a fusion config YAML (fusion: truncation_m, "
                  "tau0_sq_normalized, v0_normalized) for `probgrasp --config FILE fuse` [none]");
  cmd->add_option("--choose", o->choose, "Cell written by --out-config: me (argmin ME, eq 59) | we (argmin WE, eq 60)")
      ->check(CLI::IsMember({"me", "we"}))
      ->capture_default_str();
  cmd->add_option("--truncation", o->truncation_m,
                  "Truncation distance xi [m] that normalizes the --out-config priors, in (0, 1] (default: "
                  "configs/fusion/robi.yaml's truncation_m, 0.0015)")
      ->check(numberAbove(0, 1));
  cmd->add_option("--shard", o->shard,
                  "Simulate only shard i of n (contiguous blocks of the 1000-trial chunks; shard 1 also traces the "
                  "Fig 31 trials) and write a shard file; `probgrasp merge` of all n gives the bytes of one run")
      ->capture_default_str();
  cmd->callback([o, &g] {
    setAction([o, &g] {
      refuseSameOutputs({{"--out", o->out}, {"--out-config", o->out_config}});
      stats::MonteCarloParams p;
      p.seed = g.seed;
      if (auto section = configValue(g, "montecarlo")) {
        stats::applyMonteCarloConfig(*section, g.config_path, p);
        // Values from the file are the file's fault (exit 1, naming it), before any flag applies.
        try {
          p.validate();
        } catch (const UsageError& e) {
          throwDataError(g.config_path, "montecarlo", e.what());
        }
      }
      if (o->trials) p.trials = *o->trials;
      if (o->trace_trials) p.trace_trials = *o->trace_trials;
      if (o->draw) p.draw = stats::parseDrawMode(*o->draw, "--draw");
      if (o->precision) p.precision = stats::parsePrecision(*o->precision, "--precision");
      if (o->sensor) p.sensor = *o->sensor;
      if (!o->trace.empty()) {
        p.trace_cells.clear();
        for (const auto& t : o->trace) {
          const auto v = parseNumberList(t, "--trace", 2);
          p.trace_cells.emplace_back(static_cast<int>(v[0]), static_cast<int>(v[1]));
          if (v[0] != p.trace_cells.back().first || v[1] != p.trace_cells.back().second)
            throwUsageError("--trace", "'" + t + "': L and M are integer grid indices");
        }
      }
      const auto model = sensor::resolveNoiseModel(p.sensor, configDir());
      int shard_index = 1, shard_count = 1;
      eval::parseShard(o->shard, shard_index, shard_count);
      if (shard_count > 1 && !o->out_config.empty())
        throwUsageError("--out-config", "a shard has no argmin: write the config from the merged run");
      if (shard_count > 1) {
        const auto s = stats::simulateMonteCarloShard(p, *model, shard_index, shard_count, &g.timer);
        nlohmann::json j = stats::toJson(s);
        j["sensor_parameters"] = model->parameters();
        spdlog::info("montecarlo: shard {}/{}: chunks [{}, {}) of {}", shard_index, shard_count, s.chunk_begin,
                     s.chunk_end, stats::monteCarloChunks(p));
        emitResult(j, o->out, g);
        return;
      }
      const stats::MonteCarloResult r = stats::runMonteCarlo(p, *model, &g.timer);
      nlohmann::json j = stats::toJson(r);
      j["sensor"] = model->parameters();
      const auto& a = r.cells[r.argmin_me];
      const auto& b = r.cells[r.argmin_we];
      spdlog::info(
          "montecarlo: {} trials/cell, {:.3g} updates in {:.2f} s ({:.3g} updates/s); argmin ME ({},{}) "
          "{:.4g} m, argmin WE ({},{}) {:.4g} m",
          p.trials, r.updates, r.wall_s, r.updates / r.wall_s, a.l, a.m, a.me, b.l, b.m, b.we);
      const double xi = o->out_config.empty() ? 0.0 : priorTruncation(*o);
      emitResult(j, o->out, g);
      if (!o->out_config.empty()) writePriorsConfig(o->out_config, o->choose == "me" ? a : b, o->choose, xi);
    });
  });
}

}  // namespace
}  // namespace probgrasp::cli

PROBGRASP_REGISTER_COMMAND(montecarlo, probgrasp::cli::registerMonteCarlo);
