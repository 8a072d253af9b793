// html_trend.hpp — the trend page of the report family: one offline HTML file
// (HtmlPage, uPlot inlined) with the I-MR chart of a parameter series, its
// limits and the runs flagged by Nelson rules, the summary (repeatability, Cpk)
// and, when given, the lot/station comparison.
//
// Input is the JSON document `ats trend --json` prints (docs/spc.md "JSON"):
//   chart:   {parameter, unit, scope, key, runs, points[{index, serial, started_at,
//             value, sigma, moving_range, flags[]}], baseline{first_run,last_run},
//             limits{centre,ucl,lcl,mr_bar,mr_ucl,sigma_within}, summary{...},
//             capability|null, spec|null}
//   compare: {by, unit, groups[{group, devices, values, device_mean,
//             device_mean_stddev, repeatability_pooled, in_test}], test{...}, verdict}
#pragma once

#include <nlohmann/json.hpp>

#include <string>

namespace ats::reports {

/// Render the trend page. `chart` may be null (comparison only) and `compare`
/// may be null (chart only); not both. Throws std::invalid_argument when a
/// document lacks a field listed above (programmer error: the caller builds it).
std::string render_trend_page(const nlohmann::json& chart, const nlohmann::json& compare);

}  // namespace ats::reports
