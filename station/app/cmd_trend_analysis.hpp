// cmd_trend_analysis.hpp — what `ats trend` computes from a parameter series:
// I-MR chart, Nelson flags, repeatability, capability and group comparisons,
// as one JSON document (the --json output; text, CSV and HTML render it).
// Statistics come from ats::fit::spc; rows from ats::db::parameter_series.
#pragma once

#include "cmd_trend_spec.hpp"

#include "ats/db/trend.hpp"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace ats::app::trend {

struct ChartOptions {
  /// Baseline as 1-based inclusive run indexes of the series; nullopt = the first
  /// min(kDefaultBaselineRuns, n) runs.
  std::optional<std::size_t> baseline_first, baseline_last;
  std::size_t last_n = 5;                      ///< runs for "repeatability of the last N"
  std::optional<ParameterLimits> spec;         ///< for Cp/Cpk
  std::string spec_source;                     ///< file it came from ('' none)
};
inline constexpr std::size_t kDefaultBaselineRuns = 20;

/// Chart document of a series (>= 2 points). On failure returns nullopt and
/// sets `error` (baseline outside the series, too few runs, spec unit mismatch).
std::optional<nlohmann::json> chart_document(const std::vector<db::TrendPoint>& points,
                                             const ChartOptions& options, std::string& error);

/// Compare groups ("lot" or "station") of a series. Observation = a device's
/// mean over its runs in the group. 2 groups: Welch t; more: Welch ANOVA (plus
/// the classic ANOVA). Groups with < 2 devices are listed but left out of the
/// test. `alpha` decides the wording ("differ" when p < alpha).
std::optional<nlohmann::json> compare_document(const std::vector<db::TrendPoint>& points,
                                               const std::string& by, double alpha,
                                               std::string& error);

}  // namespace ats::app::trend
