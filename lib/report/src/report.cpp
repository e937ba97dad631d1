// writeReport: detect every input, build the sections and the 3D scene, then write the
// folder atomically (report.hpp).
#include "probgrasp/report/report.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <spdlog/spdlog.h>

#include "builder.hpp"
#include "probgrasp/core/atomic_file.hpp"
#include "probgrasp/core/error.hpp"

namespace fs = std::filesystem;

namespace probgrasp::report {
namespace assets {
extern const char* const k_report_js;
extern const char* const k_report_css;
}  // namespace assets

namespace {

// The two files of libjs-three the page needs: the UMD build (global THREE, a classic
// script, so file:// works) and the non-module OrbitControls of the same release.
const char* const kThreeFiles[][2] = {{"three.min.js", "three.min.js"},
                                      {"examples/js/controls/OrbitControls.js", "OrbitControls.js"}};

void dispatch(const DetectedInput& in, ReportBuilder& b) {
  switch (in.kind) {
    case InputKind::EvalResults:
      return addEvalSection(in, b);
    case InputKind::MonteCarlo:
      return addMonteCarloSection(in, b);
    case InputKind::Fig41:
      return addFig41Section(in, b);
    case InputKind::CollisionBench:
      return addCollisionBenchSection(in, b);
    case InputKind::Grasp:
      return addGraspSection(in, b);
    case InputKind::Replay:
      return addReplaySection(in, b);
    case InputKind::Nbv:
      return addNbvSection(in, b);
    case InputKind::SimTrials:
      return addSimSection(in, b);
    case InputKind::Fuse:
      return addFuseSection(in, b);
    case InputKind::Ply:
      return addPlySection(in, b);
    case InputKind::Volume:
      return addVolumeSection(in, b);
    case InputKind::Dataset:
      return addDatasetSection(in, b);
  }
}

std::string htmlEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '&')
      o += "&amp;";
    else if (c == '"')
      o += "&quot;";
    else
      o += c;
  }
  return o;
}

/// The page: the status line the tests read, the error trap (before any other script),
/// three.js, the data files, then the page script.
std::string indexHtml(const ReportParams& p, const ReportBuilder& b) {
  std::ostringstream o;
  o << "<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" << htmlEscape(p.title)
    << "</title>\n<link rel=\"stylesheet\" href=\"assets/report.css\">\n</head>\n<body>\n"
    << "<header><h1>" << htmlEscape(p.title) << "</h1><div id=\"status\" data-errors=\"0\">loading</div></header>\n"
    << "<noscript>This report needs JavaScript.</noscript>\n<nav id=\"toc\"></nav>\n<main id=\"main\"></main>\n"
    << "<script>window.PG = {buffers: {}, errors: []};\n"
       "PG.fail = function (msg) { PG.errors.push(String(msg)); var s = document.getElementById('status');\n"
       "  s.dataset.errors = PG.errors.length; s.className = 'error'; s.textContent = 'error: ' + PG.errors.join(' | "
       "'); };\n"
       "window.addEventListener('error', function (e) { PG.fail(e.message + ' (' + (e.filename || '') + ':' + "
       "(e.lineno || 0) + ')'); });\n"
       "(function () { var ce = console.error; console.error = function () { "
       "PG.fail(Array.prototype.join.call(arguments, ' ')); ce.apply(console, arguments); }; })();\n"
       "</script>\n";
  for (const auto& f : kThreeFiles) o << "<script src=\"assets/" << f[1] << "\"></script>\n";
  o << "<script src=\"data/report.js\"></script>\n";
  for (const auto& buf : b.buffers()) o << "<script src=\"data/" << buf.id << ".js\"></script>\n";
  o << "<script src=\"assets/report.js\"></script>\n</body>\n</html>\n";
  return o.str();
}

void writeText(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throwDataError(path.string(), "", "cannot write");
}

/// A previous report may be replaced; any other non-empty folder is refused.
void checkTarget(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return;
  if (!fs::is_directory(dir, ec))
    throwUsageError("ReportParams::out_dir", dir.string() + " exists and is not a folder");
  if (fs::is_empty(dir, ec)) return;
  if (fs::exists(dir / "index.html") && fs::exists(dir / "data" / "report.js")) return;
  throwUsageError("ReportParams::out_dir",
                  dir.string() + " is a non-empty folder that is not a probgrasp report (refusing to replace it)");
}

}  // namespace

nlohmann::json writeReport(const ReportParams& p) {
  if (p.inputs.empty() && p.documents.empty() && p.clouds.empty())
    throwUsageError("INPUT", "at least one input file or dataset spec is required");
  if (p.out_dir.empty()) throwUsageError("ReportParams::out_dir", "the report folder is required");
  if (p.max_points == 0) throwUsageError("ReportParams::max_points", "must be > 0");
  for (const auto& f : kThreeFiles) {
    const fs::path src = fs::path(p.three_dir) / f[0];
    if (!fs::is_regular_file(src))
      throwDataError(src.string(), "", "three.js not found (install Debian's libjs-three, or set --three-dir)");
  }
  checkTarget(p.out_dir);

  // Detect everything first, so a bad input fails before any heavy loading.
  std::vector<DetectedInput> inputs;
  for (const auto& d : p.documents) inputs.push_back(detectDocument(d.source, d.json));
  for (const auto& s : p.inputs) inputs.push_back(detectInput(s));
  ReportBuilder b(p);
  for (const auto& c : p.clouds) addMemoryCloudSection(c, b);
  for (const auto& in : inputs) {
    spdlog::info("report: {} ({})", in.source, kindName(in.kind));
    dispatch(in, b);
  }
  b.hideExtraClouds();

  nlohmann::json page = {{"title", p.title},
                         {"sections", b.sections()},
                         {"layers", b.layers()},
                         {"max_points", p.max_points},
                         {"inputs", nlohmann::json::array()}};
  for (const auto& d : p.documents) page["inputs"].push_back(d.source);
  for (const auto& c : p.clouds) page["inputs"].push_back(c.name);
  for (const auto& s : p.inputs) page["inputs"].push_back(s);
  AtomicDirectory dir(p.out_dir, true);
  const fs::path root = dir.staging();
  fs::create_directories(root / "assets");
  fs::create_directories(root / "data");
  for (const auto& f : kThreeFiles) fs::copy_file(fs::path(p.three_dir) / f[0], root / "assets" / f[1]);
  writeText(root / "assets" / "report.js", assets::k_report_js);
  writeText(root / "assets" / "report.css", assets::k_report_css);
  // ensure_ascii: the JSON is then also a valid JavaScript literal (no U+2028 issues).
  writeText(root / "data" / "report.js", "PG.report = " + page.dump(-1, ' ', true) + ";\n");
  size_t bytes = 0;
  for (const auto& buf : b.buffers()) {
    writeText(root / "data" / (buf.id + ".js"), "PG.buffers." + buf.id + " = {dtype: '" + buf.dtype + "', bytes: " +
                                                    std::to_string(buf.bytes) + ", b64: '" + buf.base64 + "'};\n");
    bytes += buf.bytes;
  }
  writeText(root / "index.html", indexHtml(p, b));
  dir.commit();

  nlohmann::json sections = nlohmann::json::array();
  for (const auto& s : b.sections())
    sections.push_back({{"type", s["type"]}, {"source", s["source"]}, {"notes", s["notes"]}});
  return {{"command", "report"},           {"index", (p.out_dir / "index.html").string()},
          {"sections", sections},          {"layers", b.layers().size()},
          {"buffers", b.buffers().size()}, {"buffer_bytes", bytes}};
}

}  // namespace probgrasp::report
