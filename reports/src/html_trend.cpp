// html_trend.cpp — trend page (see ats/reports/html_trend.hpp).
#include "ats/reports/html_trend.hpp"

#include "ats/reports/html_page.hpp"
#include "numbers.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace ats::reports {
namespace {

constexpr const char* kValueColor = "#1f5fa8";
constexpr const char* kFlagColor = "#d62728";
constexpr const char* kCentreColor = "#2ca02c";
constexpr const char* kLimitColor = "#ff7f0e";
constexpr const char* kBaselineBand = "rgba(31,95,168,0.08)";
// Zones about the centre, innermost first: within 1σ, 1–2σ, 2–3σ.
constexpr const char* kZoneColor[3] = {"rgba(44,160,44,0.10)", "rgba(255,193,7,0.13)", "rgba(255,127,14,0.13)"};

const nlohmann::json& need(const nlohmann::json& j, const char* key) {
  if (!j.is_object() || !j.contains(key)) {
    throw std::invalid_argument(std::string("trend page: document lacks '") + key + "'");
  }
  return j.at(key);
}

double num_or_nan(const nlohmann::json& v) { return v.is_number() ? v.get<double>() : kNaN; }

std::string rules_text(const nlohmann::json& flags, const char* sep) {
  std::string s;
  for (const auto& r : flags) s += (s.empty() ? "" : sep) + std::to_string(r.get<int>());
  return s;
}

/// "2026-02-25T18:50:00.000Z" → "2026-02-25 18:50".
std::string short_time(const std::string& iso) {
  return iso.size() >= 16 ? iso.substr(0, 10) + " " + iso.substr(11, 5) : iso;
}

struct ChartNumbers {
  SeriesDisplay sd;
  double sigma = 0.0;  ///< σ_within in display units (digits follow it)
  std::string text(double stored_value) const { return format_like_sigma(sd.value(stored_value), sigma); }
  std::string spread(double stored_spread) const { return format_like_sigma(sd.spread(stored_spread), sigma); }
};

/// Baseline window, 1σ/2σ/3σ zones about the centre (display units) of the I chart.
void add_zones(ChartSpec& c, double centre, double sigma, const nlohmann::json& baseline) {
  const double first = need(baseline, "first_run").get<double>(), last = need(baseline, "last_run").get<double>();
  c.bands.push_back(ChartBand{.axis = BandAxis::x, .from = first - 0.5, .to = last + 0.5,
                              .label = "baseline runs " + format_number(first) + "\u2013" + format_number(last),
                              .color = kBaselineBand});
  const char* names[3] = {"1\u03c3", "2\u03c3", "3\u03c3"};
  for (int k = 0; k < 3; ++k) {
    const double inner = k * sigma, outer = (k + 1) * sigma;
    if (k == 0) {
      c.bands.push_back(ChartBand{.from = centre - outer, .to = centre + outer, .label = "\u00b11\u03c3",
                                  .color = kZoneColor[0]});
      continue;
    }
    c.bands.push_back(ChartBand{.from = centre + inner, .to = centre + outer, .label = std::string("+") + names[k],
                                .color = kZoneColor[k]});
    c.bands.push_back(ChartBand{.from = centre - outer, .to = centre - inner, .label = std::string("\u2212") + names[k],
                                .color = kZoneColor[k]});
  }
}

void add_chart_section(HtmlPage& page, const nlohmann::json& d) {
  const std::string param = need(d, "parameter").get<std::string>();
  const std::string unit = need(d, "unit").get<std::string>();
  const ParameterDisplay pd = parameter_display(param, unit);
  const auto& points = need(d, "points");
  const auto& l = need(d, "limits");
  const auto& b = need(d, "baseline");
  const bool centred = d.value("centred", false);
  ChartNumbers n{trend_display(d), 0.0};
  n.sigma = n.sd.spread(num_or_nan(l.at("sigma_within")));
  const std::string shown_unit = n.sd.note.empty() ? n.sd.unit : n.sd.note;  // "µg", or "ppm of 1.2634 mA/g"
  const std::string what = centred ? pd.title + " \u2212 device mean" : pd.title;

  page.add_heading("Control chart (individuals and moving range)");
  page.add_paragraph(
      std::string(centred ? "Each run's value minus its own device's mean over the selection, so the chart shows "
                            "run-to-run variation and not the spread between devices (that is the device-to-device "
                            "chart below). "
                          : "") +
      "Limits from baseline runs " + std::to_string(b.at("first_run").get<int>()) + "\u2013" +
      std::to_string(b.at("last_run").get<int>()) +
      " (shaded): centre = mean, UCL/LCL = centre \u00b1 2.66\u00b7MR\u0304 (3\u03c3), zones at 1\u03c3 and 2\u03c3; "
      "MR UCL = 3.267\u00b7MR\u0304. Red: runs flagged by a Nelson rule (R = rule number) and moving ranges above "
      "their UCL. Hover a point for the run; click to pin the line and follow its link to the run report.");

  const std::size_t count = points.size();
  std::vector<double> x(count), v(count), flagged(count, kNaN), mr(count), mr_flagged(count, kNaN);
  std::vector<std::string> labels(count), mr_labels(count), info(count), links(count);
  for (std::size_t i = 0; i < count; ++i) {
    const auto& p = points[i];
    x[i] = need(p, "index").get<double>();
    v[i] = n.sd.value(need(p, "charted_value").get<double>());
    mr[i] = n.sd.spread(num_or_nan(need(p, "moving_range")));
    const long long run = need(p, "run_id").get<long long>();
    std::string line = "run " + std::to_string(run) + " (#" + std::to_string(i + 1) + ") \u00b7 " +
                       short_time(need(p, "started_at").get<std::string>()) + " \u00b7 " +
                       (p.value("station", std::string()).empty() ? "no station" : p["station"].get<std::string>()) +
                       " \u00b7 " + p.value("serial", std::string()) + " \u00b7 " + format_like_sigma(v[i], n.sigma) +
                       " " + n.sd.unit;
    if (!need(p, "flags").empty()) {
      flagged[i] = v[i];
      labels[i] = "R" + rules_text(p["flags"], ",");
      line += " \u00b7 Nelson rule " + rules_text(p["flags"], ", ");
    }
    if (p.value("mr_flag", false)) {
      mr_flagged[i] = mr[i];
      mr_labels[i] = "MR>UCL";
      line += " \u00b7 moving range above its UCL";
    }
    info[i] = line;
    links[i] = "run-" + std::to_string(run) + ".html";
  }
  const double centre = n.sd.value(l.at("centre").get<double>());
  auto constant = [&](double value) { return std::vector<double>(count, value); };
  // both charts: one point per run of the selection (never decimated), hover text and link per run
  auto by_run = [&](std::string id, std::string title, std::string y_label, int height_px) {
    return ChartSpec{.id = std::move(id), .title = std::move(title), .x_label = "run in the selection (#)",
                     .y_label = std::move(y_label), .x = x, .height_px = height_px, .max_points = 0,
                     .x_integer = true, .row_info = info, .row_links = links};
  };
  ChartSpec ic = by_run("i-chart", what + " by run", what + " (" + shown_unit + ")", 380);
  ic.series.push_back(ChartSeries{.label = what, .unit = n.sd.unit, .y = v, .color = kValueColor, .with_markers = true,
                                  .point_size_px = 5});
  ic.series.push_back(ChartSeries{.label = "flagged (Nelson rule)", .unit = n.sd.unit, .y = flagged, .color = kFlagColor,
                                  .points = true, .point_size_px = 11, .point_labels = labels});
  ic.series.push_back(ChartSeries{.label = "centre", .unit = n.sd.unit, .y = constant(centre), .color = kCentreColor,
                                  .dashed = true});
  ic.series.push_back(ChartSeries{.label = "UCL", .unit = n.sd.unit, .y = constant(n.sd.value(l.at("ucl").get<double>())),
                                  .color = kLimitColor, .dashed = true});
  ic.series.push_back(ChartSeries{.label = "LCL", .unit = n.sd.unit, .y = constant(n.sd.value(l.at("lcl").get<double>())),
                                  .color = kLimitColor, .dashed = true});
  add_zones(ic, centre, n.sigma, b);
  page.add_chart(std::move(ic));

  ChartSpec mc = by_run("mr-chart", "Moving range |x\u1d62 \u2212 x\u1d62\u208b\u2081|",
                        "moving range (" + n.sd.unit + ")", 240);
  mc.series.push_back(ChartSeries{.label = "MR", .unit = n.sd.unit, .y = mr, .color = kValueColor, .with_markers = true,
                                  .point_size_px = 4});
  mc.series.push_back(ChartSeries{.label = "above MR UCL", .unit = n.sd.unit, .y = mr_flagged, .color = kFlagColor,
                                  .points = true, .point_size_px = 11, .point_labels = mr_labels});
  mc.series.push_back(ChartSeries{.label = "MR\u0304", .unit = n.sd.unit, .y = constant(n.sd.spread(l.at("mr_bar").get<double>())),
                                  .color = kCentreColor, .dashed = true});
  mc.series.push_back(ChartSeries{.label = "MR UCL", .unit = n.sd.unit,
                                  .y = constant(n.sd.spread(l.at("mr_ucl").get<double>())), .color = kLimitColor,
                                  .dashed = true});
  mc.bands.push_back(ChartBand{.axis = BandAxis::x, .from = b.at("first_run").get<double>() - 0.5,
                               .to = b.at("last_run").get<double>() + 0.5, .label = "baseline", .color = kBaselineBand});
  page.add_chart(std::move(mc));

  // Summary, in display units.
  const auto& s = need(d, "summary");
  std::vector<std::pair<std::string, std::string>> kv = {
      {"runs / devices", std::to_string(count) + " / " + std::to_string(d.value("devices", 0))},
      {"centre / UCL / LCL", n.text(l.at("centre").get<double>()) + " / " + n.text(l.at("ucl").get<double>()) + " / " +
                                 n.text(l.at("lcl").get<double>()) + " " + shown_unit},
      {"σ within = MR\u0304/1.128", n.spread(l.at("sigma_within").get<double>()) + " " + n.sd.unit},
      {"MR\u0304 / MR UCL", n.spread(l.at("mr_bar").get<double>()) + " / " + n.spread(l.at("mr_ucl").get<double>()) + " " +
                               n.sd.unit},
  };
  if (centred && s.contains("pooled_repeatability") && s["pooled_repeatability"].is_number())
    kv.push_back({"repeatability σ, pooled over devices", n.spread(s["pooled_repeatability"].get<double>()) + " " + n.sd.unit});
  else
    kv.push_back({"repeatability σ, all runs", n.spread(s.at("stddev").get<double>()) + " " + n.sd.unit});
  kv.push_back({"repeatability σ, last " + std::to_string(s.at("last_n").get<int>()) + " runs",
                n.spread(s.at("stddev_last").get<double>()) + " " + n.sd.unit});
  const double ref = trend_values_mean(d);
  auto text = [&](const nlohmann::json& x, bool spread) {
    return x.is_number() ? parameter_text(pd, unit, x.get<double>(), spread, ref) : std::string("—");
  };
  if (d.contains("spec") && d["spec"].is_object()) {
    const auto& sp = d["spec"];
    kv.push_back({"spec limits", text(sp.at("lower"), false) + " \u2026 " + text(sp.at("upper"), false) + " (" +
                                     sp.value("file", std::string()) + ")"});
    if (d.contains("spec_margin")) {
      const auto& m = d["spec_margin"];
      kv.push_back({"this unit's mean, and its distance to the limits",
                    text(m.at("mean"), false) + "; " + text(m.at("to_lower"), true) + " above the lower, " +
                        text(m.at("to_upper"), true) + " below the upper limit"});
    }
    if (d.contains("capability") && d["capability"].is_object()) {
      const auto& c = d["capability"];
      kv.push_back({"Pp / Ppk of the " + std::to_string(c.value("n", 0)) + " device means",
                    (c.at("pp").is_number() ? format_fixed(c["pp"].get<double>(), 2) : "—") + " / " +
                        (c.at("ppk").is_number() ? format_fixed(c["ppk"].get<double>(), 2) : "—")});
    }
  }
  if (d.contains("capability_note")) kv.push_back({"capability", d["capability_note"].get<std::string>()});
  else if (d.contains("spec_note")) kv.push_back({"capability", d["spec_note"].get<std::string>()});
  page.add_heading("Summary", 3);
  page.add_key_values(kv);

  if (centred && d.contains("device_means")) {
    const auto& dm = d["device_means"];
    const SeriesDisplay abs = series_display(pd, ref, unit, false);
    ChartSpec dc{.id = "device-means", .title = "Device to device: each device's mean over its runs",
                 .x_label = "device (#, in order of its first run)",
                 .y_label = pd.title + " (" + (abs.note.empty() ? abs.unit : abs.note) + ")"};
    dc.x_integer = true;
    dc.max_points = 0;
    dc.height_px = 300;
    ChartSeries means{.label = "device mean", .unit = abs.unit, .color = kValueColor, .points = true, .point_size_px = 7};
    for (std::size_t k = 0; k < dm.size(); ++k) {
      dc.x.push_back(static_cast<double>(k + 1));
      means.y.push_back(abs.value(dm[k].at("mean").get<double>()));
      dc.row_info.push_back(dm[k].value("serial", std::string()) + " \u00b7 " + std::to_string(dm[k].value("runs", 0)) +
                            " runs \u00b7 mean " + format_number(means.y.back(), 6) + " " + abs.unit);
    }
    dc.series.push_back(std::move(means));
    if (d.contains("spec") && d["spec"].is_object())
      for (const char* side : {"lower", "upper"})
        if (d["spec"].at(side).is_number()) {
          const double at = abs.value(d["spec"][side].get<double>());
          dc.bands.push_back(ChartBand{.from = at, .to = at, .label = std::string("spec ") + side + " " +
                                                                      format_number(at, 4) + " " + abs.unit,
                                       .color = kFlagColor});
        }
    page.add_chart(std::move(dc));
  }

  HtmlTable t;
  t.caption = "Runs flagged by Nelson rules or a moving range above its UCL";
  t.columns = {"#", "run", "serial", "started (UTC)", "station", what + " (" + n.sd.unit + ")", "MR (" + n.sd.unit + ")",
               "flags"};
  t.numeric_columns = {0, 1, 5, 6};
  for (std::size_t i = 0; i < count; ++i) {
    const auto& p = points[i];
    const bool mr_flag = p.value("mr_flag", false);
    if (p.at("flags").empty() && !mr_flag) continue;
    std::string flags = p.at("flags").empty() ? "" : "rule " + rules_text(p["flags"], ", ");
    if (mr_flag) flags += std::string(flags.empty() ? "" : "; ") + "MR > UCL";
    t.rows.push_back({std::to_string(i + 1), std::to_string(p.at("run_id").get<long long>()), p.value("serial", std::string()),
                      short_time(p.at("started_at").get<std::string>()), p.value("station", std::string()),
                      format_like_sigma(v[i], n.sigma), format_like_sigma(mr[i], n.sigma), flags});
  }
  if (t.rows.empty()) page.add_note("No run is flagged by any Nelson rule, and no moving range is above its UCL.", "");
  else page.add_table(std::move(t));
}

void add_compare_section(HtmlPage& page, const nlohmann::json& d) {
  const std::string by = need(d, "by").get<std::string>();
  const std::string unit = need(d, "unit").get<std::string>();
  const ParameterDisplay pd = parameter_display(d.value("parameter", std::string()), unit);
  page.add_heading("Comparison by " + by);
  const bool blocked = d.value("design", std::string()) == "blocked";
  page.add_paragraph(blocked ? "The same devices were measured on every station, so each device is a block: the test "
                               "compares the stations within each device (block ANOVA; paired t for two stations) and "
                               "the spread between devices does not hide a station offset."
                             : "Observation = a device's mean over its runs in the " + by +
                                   ". Two groups: Welch t-test; more: Welch ANOVA.");
  HtmlTable t;
  t.columns = {by, "devices", "values", "device mean", "σ of device means", "repeatability σ", "in test"};
  t.numeric_columns = {1, 2, 3, 4, 5};
  for (const auto& g : need(d, "groups")) {
    const double ref = num_or_nan(g.at("device_mean"));
    auto text = [&](const nlohmann::json& x, bool spread) {
      return x.is_number() ? parameter_text(pd, unit, x.get<double>(), spread, ref) : std::string("—");
    };
    t.rows.push_back({g.at("group").get<std::string>(), std::to_string(g.at("devices").get<int>()),
                      std::to_string(g.at("values").get<int>()), text(g.at("device_mean"), false),
                      text(g.at("device_mean_stddev"), true), text(g.at("repeatability_pooled"), true),
                      g.at("in_test").get<bool>() ? "yes" : "no (< 2 devices)"});
  }
  page.add_table(std::move(t));
  page.add_note(need(d, "verdict").get<std::string>(), d.value("differ", false) ? "warn" : "");
  if (d.contains("unblocked") && d["unblocked"].is_object())
    page.add_paragraph("For contrast, the same data as independent groups (" +
                       d["unblocked"].value("method", std::string()) + " on device means): p = " +
                       format_number(num_or_nan(d["unblocked"].at("p_value")), 4) +
                       " \u2014 the device spread hides what the pairing finds.");
}

}  // namespace

double trend_values_mean(const nlohmann::json& chart) {
  const auto& points = need(chart, "points");
  if (points.empty()) return kNaN;
  double sum = 0.0;
  for (const auto& p : points) sum += num_or_nan(need(p, "value"));
  return sum / static_cast<double>(points.size());
}

SeriesDisplay trend_display(const nlohmann::json& chart) {
  const std::string unit = need(chart, "unit").get<std::string>();
  const ParameterDisplay pd = parameter_display(chart.value("parameter", std::string()), unit);
  const bool centred = chart.value("centred", false);
  const double reference = centred ? trend_values_mean(chart) : num_or_nan(need(chart, "limits").at("centre"));
  return series_display(pd, reference, unit, centred);
}

std::string render_trend_page(const nlohmann::json& chart, const nlohmann::json& compare) {
  if (chart.is_null() && compare.is_null()) {
    throw std::invalid_argument("trend page: neither a chart nor a comparison document");
  }
  const nlohmann::json& head = chart.is_null() ? compare : chart;
  const std::string param = need(head, "parameter").get<std::string>();
  const ParameterDisplay pd = parameter_display(param, need(head, "unit").get<std::string>());
  std::string title = "Trend \u2014 " + pd.title + " (" + param + ")";
  if (!chart.is_null()) title += " \u2014 " + chart.value("scope", std::string()) + " " + chart.value("key", std::string());
  HtmlPage page(title);
  if (!chart.is_null()) add_chart_section(page, chart);
  if (!compare.is_null()) add_compare_section(page, compare);
  return page.render();
}

}  // namespace ats::reports
