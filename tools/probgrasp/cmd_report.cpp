// `probgrasp report INPUT... --out DIR` (CLI.md): a static HTML report with tables, SVG
// plots and a three.js viewer from any mix of the toolkit's outputs (lib/report).
#include <iostream>

#include "cli_common.hpp"
#include "probgrasp/report/report.hpp"

namespace probgrasp::cli {
namespace {

struct ReportOptions {
  std::vector<std::string> inputs;
  std::string out, title = "probgrasp report", three_dir = "/usr/share/javascript/three";
  size_t max_points = 1000000, max_frusta = 60;
};

void registerReport(CLI::App& app, GlobalOptions& g) {
  auto o = std::make_shared<ReportOptions>();
  auto* sub = app.add_subcommand(
      "report",
      "Write a self-contained HTML report (index.html, data/, assets/ with three.js from Debian's libjs-three) that "
      "opens from file:// or a static web server. Inputs are detected by content: eval results, montecarlo, control "
      "fig41, robot collision-map bench, grasp, replay, nbv and fuse JSON, sim JSONL, PLY clouds and meshes, .pgv "
      "volumes, and dataset specs (camera path and frusta). Prints a JSON summary on stdout.");
  sub->add_option("inputs", o->inputs, "Result files or dataset specs (KIND:PATH?...)")->required();
  sub->add_option("--out", o->out, "Report folder (created; a previous report there is replaced)")->required();
  sub->add_option("--max-points", o->max_points,
                  "Clouds with more points are decimated to at most this many (every k-th point)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_option("--max-frusta", o->max_frusta, "Camera frusta drawn per dataset spec (the path uses every frame)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_option("--title", o->title, "Page title")->capture_default_str();
  sub->add_option("--three-dir", o->three_dir,
                  "Folder of libjs-three (three.min.js, examples/js/controls/OrbitControls.js)")
      ->capture_default_str();
  sub->callback([o, &g] {
    setAction([o, &g] {
      report::ReportParams p;
      p.inputs = o->inputs;
      p.out_dir = o->out;
      p.max_points = o->max_points;
      p.max_frusta = o->max_frusta;
      p.title = o->title;
      p.three_dir = o->three_dir;
      p.config_dir = configDir();
      emitResult(report::writeReport(p), "", g);
    });
  });
}

}  // namespace
PROBGRASP_REGISTER_COMMAND(report, registerReport);
}  // namespace probgrasp::cli
