// `probgrasp montecarlo`: the Monte Carlo grid search for the priors (tau0^2, v0) of the
// proposed voxel update (thesis 3.3.2, Table 6, Fig 29-31). Parses flags into
// stats::MonteCarloParams, calls stats::runMonteCarlo, writes the JSON.
#include <memory>
#include <optional>

#include <spdlog/spdlog.h>

#include "cli_common.hpp"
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
  std::string out;
  std::string shard = "1/1";
};

void registerMonteCarlo(CLI::App& app, GlobalOptions& g) {
  auto o = std::make_shared<MonteCarloOptions>();
  auto* cmd = app.add_subcommand(
      "montecarlo",
      "Monte Carlo grid search for the priors (tau0^2 [m^2], v0 [m^4]) of the proposed update (thesis 3.3.2, "
      "Table 6); grid and ranges from the --config section 'montecarlo:' (see configs/montecarlo.yaml)");
  cmd->add_option("--trials", o->trials, "Trials N per grid cell (default 100000)")->check(CLI::PositiveNumber);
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
  cmd->add_option("--shard", o->shard,
                  "Simulate only shard i of n (contiguous blocks of the 1000-trial chunks; shard 1 also traces the "
                  "Fig 31 trials) and write a shard file; `probgrasp merge` of all n gives the bytes of one run")
      ->capture_default_str();
  cmd->callback([o, &g] {
    setAction([o, &g] {
      stats::MonteCarloParams p;
      p.seed = g.seed;
      if (auto section = configValue(g, "montecarlo")) stats::applyMonteCarloConfig(*section, g.config_path, p);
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
      emitResult(j, o->out, g);
    });
  });
}

}  // namespace
}  // namespace probgrasp::cli

PROBGRASP_REGISTER_COMMAND(montecarlo, probgrasp::cli::registerMonteCarlo);
