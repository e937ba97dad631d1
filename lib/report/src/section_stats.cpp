// `probgrasp montecarlo`: the Table 6 grid (ME, WE per (tau0^2, v0) cell; heat maps as
// Fig 29-30) and the Fig 31 traces, passed through as stored.
#include "builder.hpp"
#include "probgrasp/core/error.hpp"

namespace probgrasp::report {

void addMonteCarloSection(const DetectedInput& in, ReportBuilder& b) {
  const auto& j = in.json;
  if (!j.contains("cells") || !j["cells"].is_array() || j["cells"].empty())
    throwDataError(in.source, "cells", "missing or empty: not a probgrasp montecarlo result");
  auto& s = b.addSection("montecarlo", in.source, "Monte Carlo prior search (thesis 3.3.2, Table 6, Fig 29-31)");
  nlohmann::json cells = nlohmann::json::array();
  for (const auto& c : j["cells"]) {
    for (const char* k : {"l", "m", "me", "we"})
      if (!c.contains(k)) throwDataError(in.source, std::string("cells[].") + k, "missing");
    cells.push_back({{"l", c["l"]},
                     {"m", c["m"]},
                     {"me", c["me"]},
                     {"we", c["we"]},
                     {"tau0_sq", c.value("tau0_sq", nlohmann::json(nullptr))},
                     {"v0", c.value("v0", nlohmann::json(nullptr))}});
  }
  s["cells"] = cells;
  s["argmin"] = j.value("argmin", nlohmann::json::object());
  s["parameters"] = j.value("parameters", nlohmann::json::object());
  if (j.contains("traces") && j["traces"].is_array() && !j["traces"].empty()) {
    s["traces"] = j["traces"];
    s["commands"].push_back("/usr/bin/python3 eval/plots/montecarlo_trace.py '" + in.source + "' --out fig31.png");
  } else {
    s["notes"].push_back("no traces in the result (run montecarlo --trace L,M): Fig 31 is not drawn");
  }
  s["commands"].push_back("/usr/bin/python3 eval/plots/montecarlo_heatmaps.py '" + in.source + "' --out fig29_30.png");
}

}  // namespace probgrasp::report
