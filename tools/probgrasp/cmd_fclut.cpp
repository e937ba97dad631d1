// `probgrasp fc-lut`: build the force-closure probability look-up table (thesis 5.2,
// eq 102-106, THESIS-NOTES note 16) or look one value up in a table file.
#include <cmath>
#include <memory>
#include <optional>

#include "cli_common.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/stats/fc_lut.hpp"

namespace probgrasp::cli {
namespace {

struct FcLutOptions {
  std::string out, table, query;
  std::optional<std::uint64_t> trials;
  std::optional<double> friction_deg;
  std::optional<int> angles, ratios;
};

void registerFcLut(CLI::App& app, GlobalOptions& g) {
  auto o = std::make_shared<FcLutOptions>();
  auto* cmd = app.add_subcommand(
      "fc-lut",
      "Build the force-closure probability table P(angle(g, contact line) <= friction angle) over the expected "
      "angle [0, pi/4] rad and ||mu_g||/sigma_m (0, 10] (--out), or query one (--table with --query)");
  cmd->add_option("--out", o->out, "Table file to write (binary: magic, version, JSON header, float32 values)");
  cmd->add_option("--trials", o->trials, "Seeded samples per grid node, in [1, 1e9] (default 100000)")
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{1000000000}));
  cmd->add_option("--friction-deg", o->friction_deg, "Friction angle theta_f [deg] (default 25)")
      ->check(CLI::Range(0.0, 90.0));
  cmd->add_option("--angles", o->angles, "Grid nodes over the expected angle [0, pi/4] rad (default 90)")
      ->check(CLI::Range(2, 100000));
  cmd->add_option("--ratios", o->ratios, "Grid nodes over the ratio (0, 10] (default 200)")
      ->check(CLI::Range(2, 100000));
  cmd->add_option("--table", o->table, "Table file to read for --query");
  cmd->add_option("--query", o->query,
                  "ANGLE_RAD,RATIO: expected angle [rad] between the gradient mean and the contact line, and "
                  "||mu_g||/sigma_m; prints {\"p\": ...} (ratios above 10 read as 10; an angle beyond pi/4 or a ratio "
                  "<= 0 gives 0; NaN is a usage error)");
  cmd->callback([o, &g] {
    setAction([o, &g] {
      if (!o->query.empty()) {
        if (o->table.empty()) throwUsageError("--query", "needs --table FILE");
        if (!o->out.empty() || o->trials || o->friction_deg || o->angles || o->ratios)
          throwUsageError("--query", "cannot be combined with building options (--out, --trials, ...)");
        const auto q = parseNumberList(o->query, "--query", 2);
        if (std::isnan(q[0]) || std::isnan(q[1]))
          throwUsageError("--query", "ANGLE_RAD and RATIO must be numbers, not NaN");
        std::optional<stats::FcLut> lut;
        {
          auto timing = g.timer.scope("fc_lut.load");
          lut.emplace(stats::FcLut::load(o->table));
        }
        nlohmann::json j;
        j["command"] = "fc-lut";
        j["table"] = o->table;
        j["angle_rad"] = q[0];
        j["ratio"] = q[1];
        j["p"] = lut->probability(q[0], q[1]);
        j["friction_angle_deg"] = lut->params().friction_angle_deg;
        emitResult(j, "", g);
        return;
      }
      if (o->out.empty()) throwUsageError("--out", "give --out FILE to build a table, or --table FILE --query A,R");
      if (!o->table.empty()) throwUsageError("--table", "only used with --query");
      stats::FcLutParams p;
      p.seed = g.seed;
      if (o->trials) p.trials = *o->trials;
      if (o->friction_deg) p.friction_angle_deg = *o->friction_deg;
      if (o->angles) p.n_angle = *o->angles;
      if (o->ratios) p.n_ratio = *o->ratios;
      p.validate();
      std::optional<stats::FcLut> lut;
      {
        auto timing = g.timer.scope("fc_lut.build");
        lut.emplace(stats::FcLut::build(p));
      }
      {
        auto timing = g.timer.scope("fc_lut.save");
        lut->save(o->out);
      }
      nlohmann::json j;
      j["command"] = "fc-lut";
      j["file"] = o->out;
      j["header"] = lut->header();
      emitResult(j, "", g);
    });
  });
}

}  // namespace
}  // namespace probgrasp::cli

PROBGRASP_REGISTER_COMMAND(fc_lut, probgrasp::cli::registerFcLut);
