// Tables 4 and 5 (thesis 3.3.1) in Markdown, CSV and LaTeX.
#include "probgrasp/eval/table.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include <fmt/format.h>

#include "probgrasp/core/error.hpp"

namespace probgrasp::eval {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double meanOfFinite(const std::vector<const SceneVariantResult*>& rs,
                    const std::function<double(const SceneVariantResult&)>& f) {
  double s = 0;
  size_t n = 0;
  for (const auto* r : rs) {
    const double v = f(*r);
    if (std::isfinite(v)) {
      s += v;
      ++n;
    }
  }
  return n ? s / static_cast<double>(n) : kNaN;
}

std::string cell(double v, int decimals) {
  if (!std::isfinite(v)) return "n/a";
  std::string s = fmt::format("{:.{}f}", v, decimals);
  if (s.find_first_not_of("-0.") == std::string::npos && s[0] == '-') s.erase(0, 1);  // no "-0.0"
  return s;
}

std::string latexEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '_' || c == '%' || c == '&' || c == '#') o += '\\';
    o += c;
  }
  return o;
}

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) {
    if (c == '"') o += '"';
    o += c;
  }
  return o + "\"";
}

struct Grid {
  std::vector<std::string> header_groups;  ///< group name per column group (empty = none)
  std::vector<std::string> columns;        ///< leaf header per column
  std::vector<int> group_of;               ///< group index per column, -1 for the row-label columns
  std::vector<std::vector<std::string>> rows;
  size_t label_columns = 0;
  bool group_rows = false;  ///< blank repeated first-column labels (md, latex)
};

/// Markdown and LaTeX leave a grouping label (the bin) blank when it repeats the row above.
bool repeatsAbove(const Grid& g, size_t row, size_t col) {
  return g.group_rows && col == 0 && row > 0 && g.rows[row][0] == g.rows[row - 1][0];
}

std::string renderGrid(const Grid& g, TableFormat f) {
  std::ostringstream o;
  const size_t nc = g.columns.size();
  if (f == TableFormat::Markdown) {
    o << "|";
    for (size_t c = 0; c < nc; ++c) {
      std::string h = g.columns[c];
      if (g.group_of[c] >= 0) h = g.header_groups[static_cast<size_t>(g.group_of[c])] + ": " + h;
      o << " " << h << " |";
    }
    o << "\n|";
    for (size_t c = 0; c < nc; ++c) o << (c < g.label_columns ? "---|" : "---:|");
    o << "\n";
    for (size_t i = 0; i < g.rows.size(); ++i) {
      o << "|";
      for (size_t c = 0; c < g.rows[i].size(); ++c) o << " " << (repeatsAbove(g, i, c) ? "" : g.rows[i][c]) << " |";
      o << "\n";
    }
  } else if (f == TableFormat::Csv) {
    for (size_t c = 0; c < nc; ++c) {
      std::string h = g.columns[c];
      if (g.group_of[c] >= 0) h = g.header_groups[static_cast<size_t>(g.group_of[c])] + ":" + h;
      o << (c ? "," : "") << csvField(h);
    }
    o << "\n";
    for (const auto& r : g.rows) {
      for (size_t c = 0; c < r.size(); ++c) o << (c ? "," : "") << csvField(r[c] == "n/a" ? "" : r[c]);
      o << "\n";
    }
  } else {
    o << "\\begin{tabular}{" << std::string(g.label_columns, 'l') << std::string(nc - g.label_columns, 'r') << "}\n";
    o << "\\hline\n";
    // Group header row with \multicolumn spans.
    bool any_group = std::any_of(g.group_of.begin(), g.group_of.end(), [](int x) { return x >= 0; });
    if (any_group) {
      std::vector<std::string> parts(g.label_columns, "");
      for (size_t c = g.label_columns; c < nc;) {
        size_t e = c;
        while (e < nc && g.group_of[e] == g.group_of[c]) ++e;
        parts.push_back(fmt::format("\\multicolumn{{{}}}{{c}}{{{}}}", e - c,
                                    latexEscape(g.header_groups[static_cast<size_t>(g.group_of[c])])));
        c = e;
      }
      for (size_t i = 0; i < parts.size(); ++i) o << (i ? " & " : "") << parts[i];
      o << " \\\\\n";
    }
    for (size_t c = 0; c < nc; ++c) o << (c ? " & " : "") << latexEscape(g.columns[c]);
    o << " \\\\\n\\hline\n";
    for (size_t i = 0; i < g.rows.size(); ++i) {
      const auto& r = g.rows[i];
      if (!r.empty() && r[0] == "Total") o << "\\hline\n";
      for (size_t c = 0; c < r.size(); ++c)
        o << (c ? " & " : "") << (repeatsAbove(g, i, c) ? "" : latexEscape(r[c] == "n/a" ? "--" : r[c]));
      o << " \\\\\n";
    }
    o << "\\hline\n\\end{tabular}\n";
  }
  return o.str();
}

std::vector<std::string> variantsOf(const std::vector<SceneVariantResult>& results) {
  std::set<std::tuple<int, std::string>> vs;
  for (const auto& r : results) vs.emplace(variantRank(r.variant), r.variant);
  std::vector<std::string> out;
  for (const auto& v : vs) out.push_back(std::get<1>(v));
  return out;
}

std::string renderReconstruction(const std::vector<SceneVariantResult>& results, const TableOptions& opt) {
  const std::vector<std::string> variants = variantsOf(results);
  using RowKey = std::tuple<int, std::string, int, std::string>;
  std::map<RowKey, std::map<std::string, std::vector<const SceneVariantResult*>>> rows;
  std::map<std::string, std::vector<const SceneVariantResult*>> total;
  for (const auto& r : results) {
    rows[{binRank(r.bin), r.bin, categoryRank(r.category), r.category}][r.variant].push_back(&r);
    total[r.variant].push_back(&r);
  }
  Grid g;
  g.header_groups = {"Point distance (mm)", "Outliers (%)", "Completeness (%)", "F-score (%)"};
  g.columns = {"Bin", "Category"};
  g.group_of = {-1, -1};
  g.label_columns = 2;
  for (int grp = 0; grp < 4; ++grp)
    for (const auto& v : variants) {
      g.columns.push_back(v);
      g.group_of.push_back(grp);
    }
  const auto addRow = [&](const std::string& bin, const std::string& cat,
                          const std::map<std::string, std::vector<const SceneVariantResult*>>& per_variant) {
    std::vector<std::string> row = {bin, cat};
    std::vector<ReconstructionMetrics> m;
    for (const auto& v : variants) {
      auto it = per_variant.find(v);
      m.push_back(it == per_variant.end() ? reconstructionFromCounts({})
                                          : aggregateReconstruction(it->second, opt.aggregation));
    }
    for (const auto& x : m) row.push_back(cell(x.point_distance_m * 1e3, 2));
    for (const auto& x : m) row.push_back(cell(x.outlier_fraction * 100, 1));
    for (const auto& x : m) row.push_back(cell(x.completeness * 100, 1));
    for (const auto& x : m) row.push_back(cell(x.fscore * 100, 1));
    g.rows.push_back(row);
  };
  g.group_rows = true;
  for (const auto& [key, per_variant] : rows) {
    const std::string& bin = std::get<1>(key);
    addRow(bin.empty() ? "-" : displayName(bin), displayName(std::get<3>(key)), per_variant);
  }
  addRow("Total", "", total);
  return renderGrid(g, opt.format);
}

std::string renderUncertainty(const std::vector<SceneVariantResult>& results, const TableOptions& opt) {
  Grid g;
  g.columns = {"Variant", "ME (mm)", "WE (mm)", "WE/ME"};
  g.group_of = {-1, -1, -1, -1};
  g.label_columns = 1;
  // No column groups: mark every column as a label column for the header logic, but
  // right-align numbers.
  g.group_of = {-1, -1, -1, -1};
  for (const auto& v : variantsOf(results)) {
    std::vector<const SceneVariantResult*> rs;
    for (const auto& r : results)
      if (r.variant == v) rs.push_back(&r);
    const UncertaintyMetrics u = aggregateUncertainty(rs, opt.aggregation);
    g.rows.push_back({v, cell(u.me_m * 1e3, 3), cell(u.we_m * 1e3, 3), cell(u.we_over_me, 3)});
  }
  return renderGrid(g, opt.format);
}
}  // namespace

TableKind parseTableKind(const std::string& s) {
  if (s == "reconstruction") return TableKind::Reconstruction;
  if (s == "uncertainty") return TableKind::Uncertainty;
  throwUsageError("TableKind", "'" + s + "' is not one of reconstruction, uncertainty");
}
TableFormat parseTableFormat(const std::string& s) {
  if (s == "md" || s == "markdown") return TableFormat::Markdown;
  if (s == "csv") return TableFormat::Csv;
  if (s == "latex" || s == "tex") return TableFormat::Latex;
  throwUsageError("TableFormat", "'" + s + "' is not one of md, csv, latex");
}
Aggregation parseAggregation(const std::string& s) {
  if (s == "pooled") return Aggregation::Pooled;
  if (s == "scene-mean") return Aggregation::SceneMean;
  throwUsageError("Aggregate", "'" + s + "' is not one of pooled, scene-mean");
}

ReconstructionMetrics aggregateReconstruction(const std::vector<const SceneVariantResult*>& rs, Aggregation a) {
  ReconstructionCounts sum;
  for (const auto* r : rs) sum += r->reconstruction.counts;
  ReconstructionMetrics m = reconstructionFromCounts(sum);
  if (a == Aggregation::SceneMean) {
    m.point_distance_m = meanOfFinite(rs, [](const auto& r) { return r.reconstruction.point_distance_m; });
    m.outlier_fraction = meanOfFinite(rs, [](const auto& r) { return r.reconstruction.outlier_fraction; });
    m.completeness = meanOfFinite(rs, [](const auto& r) { return r.reconstruction.completeness; });
    m.fscore = meanOfFinite(rs, [](const auto& r) { return r.reconstruction.fscore; });
  }
  return m;
}

UncertaintyMetrics aggregateUncertainty(const std::vector<const SceneVariantResult*>& rs, Aggregation a) {
  UncertaintyCounts sum;
  for (const auto* r : rs) sum += r->uncertainty.counts;
  UncertaintyMetrics m = uncertaintyFromCounts(sum);
  if (a == Aggregation::SceneMean) {
    m.me_m = meanOfFinite(rs, [](const auto& r) { return r.uncertainty.me_m; });
    m.we_m = meanOfFinite(rs, [](const auto& r) { return r.uncertainty.we_m; });
    m.we_over_me = meanOfFinite(rs, [](const auto& r) { return r.uncertainty.we_over_me; });
  }
  return m;
}

std::string renderTable(const std::vector<SceneVariantResult>& results, const TableOptions& options) {
  if (results.empty()) throwDataError("", "results", "no results to tabulate");
  // Canonical order first, so the output does not depend on the input order.
  std::vector<SceneVariantResult> sorted = mergeResults({results}, {"results"});
  return options.kind == TableKind::Reconstruction ? renderReconstruction(sorted, options)
                                                   : renderUncertainty(sorted, options);
}

std::string displayName(const std::string& key) {
  std::string o;
  bool start = true;
  for (char c : key) {
    if (c == '_' || c == '-') {
      o += ' ';
      start = true;
      continue;
    }
    o += start ? static_cast<char>(std::toupper(static_cast<unsigned char>(c))) : c;
    start = false;
  }
  return o;
}

std::string renderPlainTable(const std::vector<std::string>& columns, const std::vector<std::vector<std::string>>& rows,
                             size_t label_columns, TableFormat format) {
  Grid g;
  g.columns = columns;
  g.group_of.assign(columns.size(), -1);
  g.rows = rows;
  g.label_columns = label_columns;
  return renderGrid(g, format);
}

}  // namespace probgrasp::eval
