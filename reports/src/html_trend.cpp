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

const nlohmann::json& need(const nlohmann::json& j, const char* key) {
  if (!j.is_object() || !j.contains(key)) {
    throw std::invalid_argument(std::string("trend page: document lacks '") + key + "'");
  }
  return j.at(key);
}

double num_or_nan(const nlohmann::json& v) { return v.is_number() ? v.get<double>() : kNaN; }

std::string cell(const nlohmann::json& v, int digits = 6) {
  return v.is_number() ? format_number(v.get<double>(), digits) : std::string("—");
}

std::string rules_text(const nlohmann::json& flags) {
  std::string s;
  for (const auto& r : flags) s += (s.empty() ? "" : ", ") + std::to_string(r.get<int>());
  return s;
}

void add_chart_section(HtmlPage& page, const nlohmann::json& d) {
  const std::string unit = need(d, "unit").get<std::string>();
  const std::string param = need(d, "parameter").get<std::string>();
  const auto& points = need(d, "points");
  const auto& l = need(d, "limits");
  const auto& b = need(d, "baseline");
  page.add_heading("Control chart (individuals and moving range)");
  page.add_paragraph("Limits from baseline runs " + std::to_string(b.at("first_run").get<int>()) + "–" +
                     std::to_string(b.at("last_run").get<int>()) +
                     ": centre = mean, UCL/LCL = centre ± 2.66·MR̄, MR UCL = 3.267·MR̄. "
                     "Red markers: runs flagged by a Nelson rule (rule numbers in the table below).");
  const std::size_t n = points.size();
  std::vector<double> x(n), v(n), flagged(n, kNaN), mr(n), centre(n), ucl(n), lcl(n), mrbar(n), mrucl(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = points[i];
    x[i] = need(p, "index").get<double>();
    v[i] = need(p, "value").get<double>();
    if (!need(p, "flags").empty()) flagged[i] = v[i];
    mr[i] = num_or_nan(need(p, "moving_range"));
    centre[i] = l.at("centre").get<double>();
    ucl[i] = l.at("ucl").get<double>();
    lcl[i] = l.at("lcl").get<double>();
    mrbar[i] = l.at("mr_bar").get<double>();
    mrucl[i] = l.at("mr_ucl").get<double>();
  }
  ChartSpec ic{.id = "i-chart", .title = param + " by run", .x_label = "run (in the selection)",
               .y_label = param + " (" + unit + ")"};
  ic.x = x;
  ic.series.push_back(ChartSeries{.label = param, .unit = unit, .y = v, .color = "#1f5fa8"});
  ic.series.push_back(ChartSeries{.label = "flagged", .unit = unit, .y = flagged, .color = "#d62728", .points = true});
  ic.series.push_back(ChartSeries{.label = "centre", .unit = unit, .y = centre, .color = "#2ca02c", .dashed = true});
  ic.series.push_back(ChartSeries{.label = "UCL", .unit = unit, .y = ucl, .color = "#ff7f0e", .dashed = true});
  ic.series.push_back(ChartSeries{.label = "LCL", .unit = unit, .y = lcl, .color = "#ff7f0e", .dashed = true});
  page.add_chart(std::move(ic));
  ChartSpec mc{.id = "mr-chart", .title = "Moving range", .x_label = "run (in the selection)",
               .y_label = "moving range (" + unit + ")"};
  mc.x = x;
  mc.height_px = 220;
  mc.series.push_back(ChartSeries{.label = "MR", .unit = unit, .y = mr, .color = "#1f5fa8"});
  mc.series.push_back(ChartSeries{.label = "MR-bar", .unit = unit, .y = mrbar, .color = "#2ca02c", .dashed = true});
  mc.series.push_back(ChartSeries{.label = "MR UCL", .unit = unit, .y = mrucl, .color = "#ff7f0e", .dashed = true});
  page.add_chart(std::move(mc));

  const auto& s = need(d, "summary");
  std::vector<std::pair<std::string, std::string>> kv = {
      {"runs", std::to_string(n)},
      {"mean (" + unit + ")", cell(s.at("mean"), 8)},
      {"repeatability σ, all runs (" + unit + ")", cell(s.at("stddev"), 4)},
      {"repeatability σ, last " + std::to_string(s.at("last_n").get<int>()) + " runs (" + unit + ")",
       cell(s.at("stddev_last"), 4)},
      {"centre / UCL / LCL (" + unit + ")", cell(l.at("centre"), 8) + " / " + cell(l.at("ucl"), 8) + " / " +
                                                 cell(l.at("lcl"), 8)},
      {"MR̄ / MR UCL (" + unit + ")", cell(l.at("mr_bar"), 4) + " / " + cell(l.at("mr_ucl"), 4)},
      {"σ within = MR̄/1.128 (" + unit + ")", cell(l.at("sigma_within"), 4)},
  };
  if (d.contains("capability") && d["capability"].is_object()) {
    const auto& c = d["capability"];
    const auto& sp = d["spec"];
    kv.push_back({"spec limits (" + unit + ")", cell(sp.at("lower")) + " … " + cell(sp.at("upper"))});
    kv.push_back({"Cp / Cpk", cell(c.at("cp"), 3) + " / " + cell(c.at("cpk"), 3)});
    kv.push_back({"Pp / Ppk", cell(c.at("pp"), 3) + " / " + cell(c.at("ppk"), 3)});
  }
  page.add_heading("Summary", 3);
  page.add_key_values(kv);

  HtmlTable t;
  t.caption = "Runs flagged by Nelson rules";
  t.columns = {"run", "serial", "started at", "value (" + unit + ")", "MR (" + unit + ")", "rules"};
  for (const auto& p : points) {
    if (p.at("flags").empty()) continue;
    t.rows.push_back({std::to_string(p.at("index").get<int>()), p.at("serial").get<std::string>(),
                      p.at("started_at").get<std::string>(), cell(p.at("value"), 8), cell(p.at("moving_range"), 4),
                      rules_text(p.at("flags"))});
  }
  if (t.rows.empty()) page.add_note("No run is flagged by any Nelson rule.", "");
  else page.add_table(std::move(t));
}

void add_compare_section(HtmlPage& page, const nlohmann::json& d) {
  const std::string by = need(d, "by").get<std::string>();
  const std::string unit = need(d, "unit").get<std::string>();
  page.add_heading("Comparison by " + by);
  page.add_paragraph("Observation = a device's mean over its runs in the " + by +
                     ". Two groups: Welch t-test; more: Welch ANOVA.");
  HtmlTable t;
  t.columns = {by, "devices", "values", "device mean (" + unit + ")", "σ of device means (" + unit + ")",
               "repeatability σ (" + unit + ")", "in test"};
  for (const auto& g : need(d, "groups")) {
    t.rows.push_back({g.at("group").get<std::string>(), std::to_string(g.at("devices").get<int>()),
                      std::to_string(g.at("values").get<int>()), cell(g.at("device_mean"), 8),
                      cell(g.at("device_mean_stddev"), 4), cell(g.at("repeatability_pooled"), 4),
                      g.at("in_test").get<bool>() ? "yes" : "no (< 2 devices)"});
  }
  page.add_table(std::move(t));
  const auto& test = need(d, "test");
  page.add_note(need(d, "verdict").get<std::string>() + " (" + test.at("method").get<std::string>() +
                    ", statistic " + format_number(test.at("statistic").get<double>(), 4) + ")",
                d.value("differ", false) ? "warn" : "");
}

}  // namespace

std::string render_trend_page(const nlohmann::json& chart, const nlohmann::json& compare) {
  if (chart.is_null() && compare.is_null()) {
    throw std::invalid_argument("trend page: neither a chart nor a comparison document");
  }
  const nlohmann::json& head = chart.is_null() ? compare : chart;
  std::string title = "Trend — " + need(head, "parameter").get<std::string>();
  if (!chart.is_null()) title += " — " + chart.value("scope", std::string()) + " " + chart.value("key", std::string());
  HtmlPage page(title);
  if (!chart.is_null()) add_chart_section(page, chart);
  if (!compare.is_null()) add_compare_section(page, compare);
  return page.render();
}

}  // namespace ats::reports
