// run_report_device.cpp — the per-device charts of the run report.
#include "run_report_parts.hpp"
#include "numbers.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numeric>

namespace ats::reports::detail {
namespace {

constexpr double kSecondsPerHour = 3600.0;

/// Angles rounded to 1e-3 deg so that readings at the same commanded angle group together.
double angle_key(double position_deg) { return std::round(position_deg * 1000.0) / 1000.0; }

std::string angle_text(double deg) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", deg);
  return buf;
}

std::string chart_id(db::RowId device_id, const char* what, std::size_t k) {
  return "dev" + std::to_string(device_id) + "-" + what + "-" + std::to_string(k);
}

}  // namespace

double output_of(const db::Sample& s, const db::RunDevice& placement) {
  if (s.raw_unit == "mA") return s.raw_value;
  if (s.raw_unit == "V" && placement.load_ohm && *placement.load_ohm > 0.0)
    return s.raw_value / *placement.load_ohm * 1000.0;  // output_ma = volts / R_load · 1000
  return s.raw_value;
}

std::string output_unit_of(const db::Sample& s, const db::RunDevice& placement) {
  if (s.raw_unit == "mA") return "mA";
  if (s.raw_unit == "V" && placement.load_ohm && *placement.load_ohm > 0.0) return "mA";
  return s.raw_unit;
}

std::string format_run_time(double time_s) {
  if (!std::isfinite(time_s)) return "—";
  const long long t = std::llround(std::max(0.0, time_s));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%02lld:%02lld:%02lld", t / 3600, (t / 60) % 60, t % 60);
  return buf;
}

void add_device_charts(HtmlPage& page, const RunDeviceView& d, db::RowId run_id, const RunReportOptions& options) {
  const std::string& serial = d.device.serial;
  if (d.samples.empty()) {
    page.add_note("No samples of " + serial + " in this run.");
    return;
  }
  const bool with_model = d.fit.has_value() && d.model.size() == d.samples.size();
  if (!d.fit_record) {
    page.add_note("No fit stored for this run \u2014 run `ats fit --run " + std::to_string(run_id) +
                  "` to see the model and the residuals after compensation.");
  } else if (!d.fit) {
    page.add_note("The stored fit " + std::to_string(d.fit_record->id) + " could not be read: " + d.fit_error, "fail");
  }

  // Group sample indices by commanded angle.
  std::map<double, std::vector<std::size_t>> by_angle;
  for (std::size_t i = 0; i < d.samples.size(); ++i) by_angle[angle_key(d.samples[i].position_deg)].push_back(i);

  // Temperature shown on the x axis: the fit's model temperature when there is a fit
  // (that is what the model is a function of), else DUT sensor, else fixture, else air.
  auto shown_temp = [&](std::size_t i) {
    if (with_model) return d.model[i].model_temp_c;
    const db::Sample& s = d.samples[i];
    return s.dut_temp_c ? *s.dut_temp_c : s.fixture_temp_c ? *s.fixture_temp_c : s.air_temp_c;
  };
  const std::string temp_label = with_model ? "model temperature T (°C, " + d.fit->temperature_source + ")"
                                            : "device temperature (°C)";

  std::size_t k = 0;
  for (const auto& [angle, idx] : by_angle) {
    std::vector<std::size_t> order;
    for (std::size_t i : idx)
      if (std::isfinite(shown_temp(i))) order.push_back(i);
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return shown_temp(a) < shown_temp(b); });
    ChartSpec c;
    c.id = chart_id(d.device.id, "out", k);
    c.title = serial + " \u2014 output vs temperature at \u03b8 = " + angle_text(angle) + "\u00b0";
    c.x_label = temp_label;
    c.y_label = "output (" + d.output_unit + ")";
    c.max_points = options.max_points_per_series;
    ChartSeries raw{.label = "reading", .unit = d.output_unit, .points = true};
    ChartSeries model{.label = "fitted model", .unit = d.output_unit, .color = "#d62728", .span_gaps = true};
    for (std::size_t i : order) {
      c.x.push_back(shown_temp(i));
      raw.y.push_back(d.inputs[i].output);
      if (with_model) model.y.push_back(d.model[i].model_output);
    }
    raw.color = "#1f77b4";
    c.series.push_back(std::move(raw));
    if (with_model) c.series.push_back(std::move(model));
    page.add_chart(std::move(c));
    ++k;
  }

  if (!with_model) return;
  ChartSpec r;
  r.id = chart_id(d.device.id, "res", 0);
  r.title = serial + " \u2014 residual after compensation (output/K1(T) \u2212 K0(T) \u2212 a_i)";
  r.x_label = "time since start (h)";
  r.y_label = "residual (µg)";
  r.max_points = options.max_points_per_series;
  std::size_t a = 0;
  std::vector<std::size_t> index_of_angle(d.samples.size(), 0);
  for (const auto& [angle, idx] : by_angle) {
    for (std::size_t i : idx) index_of_angle[i] = a;
    r.series.push_back(ChartSeries{.label = "\u03b8 = " + angle_text(angle) + "\u00b0", .unit = "µg", .points = true});
    ++a;
  }
  // Samples are in seq order, hence in time order: one row per sample, the angle's
  // series carries the value, the others a gap.
  for (auto& s : r.series) s.y.assign(d.samples.size(), kNaN);
  for (std::size_t i = 0; i < d.samples.size(); ++i) {
    r.x.push_back(d.samples[i].time_s / kSecondsPerHour);
    r.series[index_of_angle[i]].y[i] = d.model[i].residual_ug;
  }
  page.add_chart(std::move(r));
}

}  // namespace ats::reports::detail
