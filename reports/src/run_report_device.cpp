// run_report_device.cpp — the per-device charts of the run report: bias and scale-factor
// error against temperature per thermal branch with the fitted curve, residuals against
// temperature with the acceptance band; raw outputs when there is no fit.
#include "ats/reports/display_units.hpp"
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

namespace {

/// Readings ordered by the temperature shown on x (NaN temperatures left out).
std::vector<std::size_t> by_temperature(const std::vector<double>& temp_c) {
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < temp_c.size(); ++i)
    if (std::isfinite(temp_c[i])) order.push_back(i);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return temp_c[a] < temp_c[b]; });
  return order;
}

/// "model temperature T (°C, device sensor)" — the words for the fit's temperature source.
std::string model_temperature_label(const fit::FitResult& f) {
  const std::string& s = f.temperature_source;
  const std::string what = s == "device_sensor" ? "device sensor" : s == "case_lagged" ? "case through lag τ" : s;
  return "model temperature T (°C, " + what + ")";
}

ChartSeries branch_points(const char* label, const char* color, const std::string& unit) {
  return ChartSeries{.label = label, .unit = unit, .color = color, .points = true, .point_size_px = 3.5};
}

/// Heating / cooling / soak points of `value` and the curve, against the model temperature.
ChartSpec error_chart(const RunDeviceView& d, const std::string& what, const std::vector<std::size_t>& order,
                      double ModelPoint::*value, double ModelPoint::*curve, const std::string& unit,
                      double branch_offset, const RunReportOptions& options) {
  ChartSpec c;
  c.id = chart_id(d.device.id, what.c_str(), 0);
  c.x_label = model_temperature_label(*d.fit);
  c.max_points = options.max_points_per_series;
  c.half_width = true;
  c.height_px = 340;
  ChartSeries heat = branch_points("heating", kHeatingColor, unit), cool = branch_points("cooling", kCoolingColor, unit),
              soak = branch_points("soak", kSoakColor, unit);
  ChartSeries fitted{.label = "fit", .unit = unit, .color = kModelColor, .span_gaps = true};
  ChartSeries up{.label = "fit, heating branch", .unit = unit, .color = kHeatingColor, .dashed = true, .span_gaps = true};
  ChartSeries down{.label = "fit, cooling branch", .unit = unit, .color = kCoolingColor, .dashed = true, .span_gaps = true};
  std::size_t values = 0;
  for (std::size_t i : order) {
    const ModelPoint& p = d.model[i];
    const double v = p.*value;
    c.x.push_back(p.model_temp_c);
    heat.y.push_back(p.branch > 0 ? v : kNaN);
    cool.y.push_back(p.branch < 0 ? v : kNaN);
    soak.y.push_back(p.branch == 0 ? v : kNaN);
    fitted.y.push_back(p.*curve);
    up.y.push_back(p.*curve + branch_offset);
    down.y.push_back(p.*curve - branch_offset);
    values += std::isfinite(v) ? 1 : 0;
  }
  // The curve first, so the points are drawn over it (uPlot draws series in order).
  for (ChartSeries* s : {&fitted, &heat, &cool, &soak}) c.series.push_back(std::move(*s));
  if (branch_offset != 0.0) {
    c.series.push_back(std::move(up));
    c.series.push_back(std::move(down));
  }
  if (values == 0) {  // nothing measured to show (e.g. no reading at |a_i| ≥ 0.5 g): a note instead
    c.x.clear();
    for (auto& s : c.series) s.y.clear();
  }
  return c;
}

/// The firmware residual as stored with the fit (rms and max |r| per model-temperature bin of
/// what the exported blob makes a unit deliver, through the C99 reference: fit JSON
/// "firmware_residual.bins") and the full model's residual of every reading per thermal
/// branch, against the model temperature, with the acceptance band (an rms limit).
ChartSpec residual_chart(const RunDeviceView& d, const std::vector<std::size_t>& order, const PlanLimits& limits,
                         const RunReportOptions& options) {
  ChartSpec r;
  r.id = chart_id(d.device.id, "res", 0);
  r.title = d.device.serial + " \u2014 residuals against temperature";
  r.x_label = model_temperature_label(*d.fit);
  r.y_label = "residual (µg)";
  r.max_points = options.max_points_per_series;
  r.height_px = 300;
  const nlohmann::json& fw = member_of(d.fit_doc, "firmware_residual");
  const nlohmann::json& bins = member_of(fw, "bins");
  std::string terms;
  for (const auto& t : member_of(fw, "terms"))
    if (t.is_string()) terms += (terms.empty() ? "" : ", ") + t.get<std::string>();
  // One x per reading and one per stored bin (its centre), in temperature order.
  struct Row {
    double x;
    const ModelPoint* reading;      // nullptr: a bin
    const nlohmann::json* bin;
  };
  std::vector<Row> rows;
  for (std::size_t i : order) rows.push_back({d.model[i].model_temp_c, &d.model[i], nullptr});
  if (bins.is_array())
    for (const auto& b : bins)
      if (b.is_object() && b.value("n", 0) > 0)
        rows.push_back({0.5 * (b.value("temp_lo_c", kNaN) + b.value("temp_hi_c", kNaN)), nullptr, &b});
  std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.x < b.x; });
  const int format = fw.is_object() ? fw.value("format_version", 0) : 0;
  const std::string fw_label = "firmware (format " + std::to_string(format) + ": " + terms + ")";
  ChartSeries fw_rms{.label = fw_label + ", rms per bin", .unit = "µg", .color = "#6f42c1", .span_gaps = true,
                     .with_markers = true, .point_size_px = 6.0};
  ChartSeries fw_max{.label = fw_label + ", max |r| per bin", .unit = "µg", .color = "#6f42c1", .dashed = true,
                     .span_gaps = true, .with_markers = true, .point_size_px = 4.0};
  ChartSeries heat = branch_points("full model, heating", kHeatingColor, "µg"),
              cool = branch_points("full model, cooling", kCoolingColor, "µg"),
              soak = branch_points("full model, soak", kSoakColor, "µg");
  for (const Row& row : rows) {
    r.x.push_back(row.x);
    const double v = row.reading ? row.reading->full_residual_ug : kNaN;
    const int branch = row.reading ? row.reading->branch : 2;
    heat.y.push_back(branch == 1 ? v : kNaN);
    cool.y.push_back(branch == -1 ? v : kNaN);
    soak.y.push_back(branch == 0 ? v : kNaN);
    fw_rms.y.push_back(row.bin ? row.bin->value("rms_ug", kNaN) : kNaN);
    fw_max.y.push_back(row.bin ? row.bin->value("max_abs_ug", kNaN) : kNaN);
  }
  for (ChartSeries* s : {&heat, &cool, &soak}) r.series.push_back(std::move(*s));
  if (bins.is_array() && !bins.empty()) {
    r.series.push_back(std::move(fw_rms));
    r.series.push_back(std::move(fw_max));
  }
  if (const auto band = limits.find("acceptance", "max_residual_ug")) {
    r.bands.push_back(ChartBand{.axis = BandAxis::y, .from = -*band, .to = *band,
                                .label = "acceptance: firmware rms \u2264 " + format_number(*band, 3) + " µg",
                                .color = kAcceptanceBand});
  }
  r.bands.push_back(ChartBand{.axis = BandAxis::y, .from = 0.0, .to = 0.0, .color = "#57606a", .in_range = false});
  return r;
}

/// Without a fit: the raw output against the device temperature, one chart per angle.
void add_raw_output_charts(HtmlPage& page, const RunDeviceView& d, const RunReportOptions& options) {
  std::map<double, std::vector<std::size_t>> by_angle;
  for (std::size_t i = 0; i < d.samples.size(); ++i) by_angle[angle_key(d.samples[i].position_deg)].push_back(i);
  auto shown_temp = [&](std::size_t i) {
    const db::Sample& s = d.samples[i];
    return s.dut_temp_c ? *s.dut_temp_c : s.fixture_temp_c ? *s.fixture_temp_c : s.air_temp_c;
  };
  std::size_t k = 0;
  for (const auto& [angle, idx] : by_angle) {
    std::vector<std::size_t> order = idx;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return shown_temp(a) < shown_temp(b); });
    ChartSpec c;
    c.id = chart_id(d.device.id, "out", k++);
    c.title = d.device.serial + " \u2014 output vs temperature at \u03b8 = " + angle_text(angle) + "\u00b0";
    c.x_label = "device temperature (°C)";
    c.y_label = "output (" + d.output_unit + ")";
    c.max_points = options.max_points_per_series;
    c.half_width = true;
    ChartSeries raw{.label = "reading", .unit = d.output_unit, .color = "#1f77b4", .points = true};
    for (std::size_t i : order) {
      c.x.push_back(shown_temp(i));
      raw.y.push_back(d.inputs[i].output);
    }
    c.series.push_back(std::move(raw));
    page.add_chart(std::move(c));
  }
}

}  // namespace

void add_device_charts(HtmlPage& page, const RunDeviceView& d, const RunView& view, const RunReportOptions& options) {
  const std::string& serial = d.device.serial;
  if (d.samples.empty()) {
    page.add_note("No readings of " + serial + " in this run.");
    return;
  }
  const bool with_model = d.fit.has_value() && d.model.size() == d.samples.size();
  if (!d.fit_record) {
    page.add_note("No fit stored for this run \u2014 run `ats fit --run " + std::to_string(view.run.id) +
                  "` to see bias and scale-factor errors and the residuals after compensation.");
  } else if (!d.fit) {
    page.add_note("The stored fit " + std::to_string(d.fit_record->id) + " could not be read: " + d.fit_error, "fail");
  }
  if (!with_model) {
    add_raw_output_charts(page, d, options);
    return;
  }
  const fit::FitResult& f = *d.fit;
  std::vector<double> temps;
  for (const auto& p : d.model) temps.push_back(p.model_temp_c);
  const std::vector<std::size_t> order = by_temperature(temps);
  constexpr double kMicro = 1e6;
  const double h_ug = coefficient_or_zero(f.hysteresis_g) * kMicro;

  ChartSpec bias = error_chart(d, "bias", order, &ModelPoint::bias_error_ug, &ModelPoint::bias_curve_ug, "µg", h_ug, options);
  bias.title = serial + " \u2014 bias error (b0 " + coefficient_display(f.bias.empty() ? fit::Coefficient{} : f.bias[0]) + ")";
  bias.y_label = "bias \u2212 b0 (µg)";
  page.add_chart(std::move(bias));
  if (f.scale_factor_determined) {
    // Hysteresis is input-referred: it moves the bias, not the scale factor (no branch offset here).
    ChartSpec sf = error_chart(d, "sf", order, &ModelPoint::sf_error_ppm, &ModelPoint::sf_curve_ppm, "ppm", 0.0, options);
    sf.title = serial + " \u2014 scale-factor error (K1_ref " + coefficient_display(f.k1_ref) + ")";
    sf.y_label = "K1/K1_ref \u2212 1 (ppm)";
    page.add_chart(std::move(sf));
  } else {
    page.add_note("Scale factor not determined (one orientation): no scale-factor chart; the bias uses the nominal K1.");
  }
  page.add_chart(residual_chart(d, order, view.limits, options));
  page.add_paragraph(d.device.serial + " firmware residual (stored with fit " + std::to_string(d.fit_record->id) +
                     "): " + firmware_residual_text(d.fit_doc) + "; full model: " +
                     format_number(f.residual_rms_ug, 3) + " / " + format_number(f.residual_max_ug, 3) + " µg rms / max.");
}

}  // namespace ats::reports::detail
