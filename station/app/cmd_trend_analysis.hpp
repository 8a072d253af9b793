// cmd_trend_analysis.hpp — what `ats trend` computes from a parameter series:
// I-MR chart, Nelson and MR flags, repeatability, spec margin / capability and group
// comparisons, as one JSON document (the --json output; text, CSV and HTML render it).
// Statistics come from ats::fit::spc; rows from ats::db::parameter_series. Every number
// in the documents is in the parameter's stored unit (`unit`); display units are for the
// text and HTML renderings only.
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
  std::optional<ParameterLimits> spec;         ///< the model's spec limits of the parameter
  std::string spec_source;                     ///< file it came from ('' none)
  /// Lot / station charts: chart each value minus its device's mean over the selection
  /// (x_i − x̄_device), so the device spread does not enter the I-MR limits; the devices'
  /// means get their own table (device_means) and the spec is judged on them.
  bool centre_by_device = false;
};
inline constexpr std::size_t kDefaultBaselineRuns = 20;

/// Chart document of a series (>= 2 points). On failure returns nullopt and
/// sets `error` (baseline outside the series, too few runs, spec unit mismatch).
///   device scope: the values; spec_margin = distance of the unit's mean to the spec
///                 limits; no Cp/Cpk (the spec applies to units, not to one unit's runs);
///   centred (lot / station): charted_value = value − device mean; device_means; Pp/Ppk of
///                 the device means against the spec ("applies_to": "device_means").
std::optional<nlohmann::json> chart_document(const std::vector<db::TrendPoint>& points,
                                             const ChartOptions& options, std::string& error);

/// Compare groups ("lot" or "station") of a series. Observation = a device's mean over its
/// runs in the group.
///   lot (lots hold different devices): Welch t (2 lots) or Welch ANOVA (more; the classic
///       ANOVA too); groups with < 2 devices are listed but left out of the test;
///   station (the same devices on several stations): a block ANOVA with devices as blocks
///       over the devices measured on every station (paired t for two stations), and the
///       unblocked Welch test beside it for contrast; fewer than 2 such devices: the
///       Welch test, with a note.
/// Every comparison carries the offset it detects with 80 % power at `alpha`
/// (detectable_offset, in `unit`). "differ" when p < alpha.
std::optional<nlohmann::json> compare_document(const std::vector<db::TrendPoint>& points,
                                               const std::string& by, double alpha,
                                               std::string& error);

/// Statistical power the detectable offset is quoted for.
inline constexpr double kDetectionPower = 0.8;

}  // namespace ats::app::trend
