#pragma once
// Tables 4 and 5 of the thesis from evaluation results (`probgrasp table`).
//
// Table 4 (kind reconstruction): one row per (bin, category) present, ordered
// full, low, other bins and ROBI categories (Large Size, Complex Shape, High Gloss),
// then material classes (matte, glossy, chrome), then others alphabetically; then a
// Total row. Column groups point distance (mm, 2 decimals) / outliers (%, 1 decimal) /
// completeness (%, 1 decimal) / F-score (%, 1 decimal), one column per variant present
// (CLI.md order). Table 5 (kind uncertainty): one row per variant, ME (mm), WE (mm),
// WE/ME, 3 decimals each, pooled over every scene.
//
// Aggregation of a row over several scenes (and of Total over all scenes):
//  * pooled (default): the raw counts are summed and the metric is computed from the
//    sums: point distance = sum of inlier distances / number of inliers, o = sum of
//    outliers / sum of |S|, sc = sum of GT inliers / sum of |S|, F = eq 56 of the pooled
//    sc and o; ME = sum of errors / number of points, WE = sum e/sigma / sum 1/sigma.
//    Bigger scenes weigh more, like the thesis's Total row (which is not the mean of its
//    category rows).
//  * scene-mean: the unweighted mean over scenes of each scene's value (F is then the
//    mean of the scenes' F, not eq 56 of the means); scenes where the value is undefined
//    (no points) are skipped.
// Undefined cells print "n/a". The output depends only on the results (same bytes for
// the same inputs, in any input order).
#include <string>
#include <vector>

#include "probgrasp/eval/results.hpp"

namespace probgrasp::eval {

enum class TableKind { Reconstruction, Uncertainty };
enum class TableFormat { Markdown, Csv, Latex };
enum class Aggregation { Pooled, SceneMean };

TableKind parseTableKind(const std::string& s);      ///< reconstruction | uncertainty (UsageError otherwise)
TableFormat parseTableFormat(const std::string& s);  ///< md | csv | latex
Aggregation parseAggregation(const std::string& s);  ///< pooled | scene-mean

struct TableOptions {
  TableKind kind = TableKind::Reconstruction;
  TableFormat format = TableFormat::Markdown;
  Aggregation aggregation = Aggregation::Pooled;
};

/// Aggregates the reconstruction metrics of several scene results.
ReconstructionMetrics aggregateReconstruction(const std::vector<const SceneVariantResult*>& rs, Aggregation a);
/// Aggregates ME / WE of several scene results.
UncertaintyMetrics aggregateUncertainty(const std::vector<const SceneVariantResult*>& rs, Aggregation a);

/// Renders the table. Throws DataError when `results` is empty.
std::string renderTable(const std::vector<SceneVariantResult>& results, const TableOptions& options);

/// A table with one header row and `label_columns` left-aligned label columns, in the
/// layout of Tables 4-5 ("n/a" cells are empty in CSV and "--" in LaTeX).
std::string renderPlainTable(const std::vector<std::string>& columns, const std::vector<std::vector<std::string>>& rows,
                             size_t label_columns, TableFormat format);

/// "large_size" -> "Large Size", "full" -> "Full".
std::string displayName(const std::string& key);

}  // namespace probgrasp::eval
