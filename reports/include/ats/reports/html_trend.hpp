// html_trend.hpp — the trend page of the report family: one offline HTML file
// (HtmlPage, uPlot inlined) with the I-MR chart of a parameter series, its limits, the
// 1σ/2σ/3σ zones and the baseline window, the runs flagged by Nelson rules (large, with
// their rule) and the moving ranges above their UCL, a hover line per run (run id, date,
// station, serial, value, link to run-<ID>.html beside the page), the summary
// (repeatability, spec margin or Pp/Ppk of the device means), and, for a lot or station,
// the device-to-device chart of each device's mean; when given, the lot/station comparison.
//
// Input is the JSON document `ats trend --json` prints (docs/spc.md "Output formats"):
//   chart:   {parameter, unit, scope, key, runs, devices, centred, points[{index, run_id,
//             serial, station, started_at, value, sigma, charted_value, moving_range,
//             flags[], mr_flag}], baseline{first_run,last_run},
//             limits{centre,ucl,lcl,mr_bar,mr_ucl,sigma_within}, summary{...},
//             device_means?[…], capability|null, spec|null, spec_margin?, capability_note?}
//   compare: {parameter, by, unit, design, groups[{group, devices, values, device_mean,
//             device_mean_stddev, repeatability_pooled, in_test}], test{...}, blocks?,
//             detectable_offset, verdict}
// Numbers are in the document's stored `unit`; the page shows them in display units
// (display_units.hpp): µg for g, ppm of the centre line for a scale factor in mA/g.
#pragma once

#include "ats/reports/display_units.hpp"

#include <nlohmann/json.hpp>

#include <string>

namespace ats::reports {

/// Render the trend page. `chart` may be null (comparison only) and `compare`
/// may be null (chart only); not both. Throws std::invalid_argument when a
/// document lacks a field listed above (programmer error: the caller builds it).
std::string render_trend_page(const nlohmann::json& chart, const nlohmann::json& compare);

/// How the charted values of a chart document are shown: display units of its parameter;
/// a scale factor as ppm of the centre line (one device) or of the mean of all values
/// (centred lot / station charts, whose values are differences already).
SeriesDisplay trend_display(const nlohmann::json& chart);

/// Mean of the stored values (points[].value) of a chart document; NaN when it has none.
double trend_values_mean(const nlohmann::json& chart);

}  // namespace ats::reports
