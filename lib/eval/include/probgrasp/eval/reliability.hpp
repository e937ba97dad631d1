#pragma once
// Is P_fc a probability? Calibration of grasp scores against executed outcomes (issue 17,
// "beyond the thesis"): the reliability diagram (equal-width bins on [0, 1]: mean forecast
// against the observed success frequency with its Wilson 95 % interval) and the Brier
// score with Murphy's (1973) decomposition BS = REL - RES + UNC. Murphy's identity is
// exact only when every forecast equals its bin's mean; for forecasts spread inside the
// bins Stephenson, Coelho and Jolliffe (2008) add the within-bin variance WBV and
// covariance WBC, so that BS = REL - RES + UNC + WBV - WBC holds exactly:
//   BS  = 1/N sum_i (f_i - o_i)^2
//   REL = 1/N sum_k n_k (fbar_k - obar_k)^2      RES = 1/N sum_k n_k (obar_k - obar)^2
//   UNC = obar (1 - obar)
//   WBV = 1/N sum_k sum_{i in k} (f_i - fbar_k)^2
//   WBC = 2/N sum_k sum_{i in k} (o_i - obar_k)(f_i - fbar_k)
// `within` below is WBV - WBC. The AUC (Mann-Whitney, ties count 1/2) measures
// discrimination alone and is unchanged by any increasing map of the scores, so it
// compares P_fc with the heuristics' scores without calibrating them.
#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "probgrasp/eval/sim_table.hpp"
#include "probgrasp/eval/table.hpp"

namespace probgrasp::eval {

struct ReliabilityBin {
  double lo = 0, hi = 0;     ///< forecast range [lo, hi) ([lo, 1] for the last bin)
  size_t n = 0;              ///< forecasts in the bin
  size_t successes = 0;      ///< of those, outcomes 1
  double mean_forecast = 0;  ///< fbar_k (0 when empty)
  Interval observed;         ///< obar_k with its Wilson 95 % interval
};

struct BrierDecomposition {
  size_t n = 0;
  double brier = 0, reliability = 0, resolution = 0, uncertainty = 0;
  double within = 0;  ///< WBV - WBC: brier == reliability - resolution + uncertainty + within
  double base_rate = 0;
  double mean_forecast = 0;
  double auc = 0.5;  ///< P(score of a success > score of a failure); 0.5 when one class is empty
};

struct Reliability {
  std::vector<ReliabilityBin> bins;
  BrierDecomposition brier;
};

/// Bin of forecast f in [0, 1] among `bins` equal-width bins: min(floor(f bins), bins - 1).
size_t reliabilityBin(double f, size_t bins);

/// Reliability diagram and Brier decomposition of forecasts f in [0, 1] with outcomes o.
/// DataError (naming `source`) when the sizes differ, a forecast is outside [0, 1] or
/// not finite, or there are no forecasts.
Reliability computeReliability(const std::vector<double>& forecast, const std::vector<bool>& outcome, size_t bins = 10,
                               const std::string& source = "forecasts");

/// Mann-Whitney AUC of scores (any scale) against outcomes.
double rocAuc(const std::vector<double>& score, const std::vector<bool>& outcome);

/// Scores (any scale, higher = better) mapped to (0, 1) by their mid-ranks: (rank - 1/2) / n
/// with rank 1 the lowest and ties sharing the mean of their ranks. A documented, monotone
/// map for the heuristics' scores, which are not probabilities: the result says where a
/// grasp lies among the others, not how likely it holds.
std::vector<double> rankNormalise(const std::vector<double>& score);

/// `table --kind reliability`: per (setup, evaluator) over the executed grasps (outcome
/// success or failure) of `probgrasp sim` trial lines, one row per bin and one summary row
/// (bin "all": n, mean forecast, base rate, Brier, REL, RES, UNC, within, AUC). The forecast
/// is the executed grasp's P_fc for the probabilistic evaluator and the rank-normalised
/// score (grasp.score: 1/E_g or the eq 20 quality) for antipodal-energy and cluster. CSV
/// has one number per column (for eval/plots/sim_reliability.py). DataError when no trial
/// executed a grasp or a line lacks a field.
std::string renderReliabilityTable(const std::vector<nlohmann::json>& trials, TableFormat format, size_t bins = 10);

}  // namespace probgrasp::eval
