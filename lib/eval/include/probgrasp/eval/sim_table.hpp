#pragma once
// Table 10 of the thesis (5.4) from `probgrasp sim` trial lines (`table --kind sim`): one
// row per (setup, policy), in order of first appearance; columns trials, SR, FR, AR
// (rates of success / failure / abort among the trials that are not `no-path`, which
// the thesis removed; their count is a column of its own), ST [s] and D [m] (means over
// the success and failure trials, the ones that chose a grasp), each with a 95 %
// confidence interval: Wilson score intervals for the rates, mean +- 1.96 s / sqrt(n)
// (normal approximation) for ST and D, and the analytic check's agreement with the
// physics among executed grasps.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "probgrasp/eval/table.hpp"

namespace probgrasp::eval {

struct Interval {
  double value = 0, lo = 0, hi = 0;
};
/// Wilson score interval of k successes in n trials at z (1.96 = 95 %); n = 0 gives 0s.
Interval wilsonInterval(size_t k, size_t n, double z = 1.96);
/// Mean and mean +- z s / sqrt(n) (sample standard deviation; n < 2 gives lo = hi = mean).
Interval meanInterval(const std::vector<double>& v, double z = 1.96);

/// Reads JSON lines (`source` names the file in errors; DataError for a bad line).
std::vector<nlohmann::json> readJsonLines(const std::string& path);

/// Renders the table; DataError when there are no trials or a line lacks a field.
std::string renderSimTable(const std::vector<nlohmann::json>& trials, TableFormat format);

}  // namespace probgrasp::eval
