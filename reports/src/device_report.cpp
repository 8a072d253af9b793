// device_report.cpp — build_device_report(): a unit's runs, parameter history, repeatability,
// latest coefficients and exported sets.
#include "ats/reports/device_report.hpp"

#include "ats/fit/stability.hpp"
#include "ats/reports/html_page.hpp"
#include "ats/reports/run_report_model.hpp"
#include "ats/reports/run_report_verdict.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace ats::reports {
namespace {

/// Display scale of a stored unit: values in g (and g/°C^k) are shown in µg.
struct DisplayUnit {
  double scale = 1.0;
  std::string unit;
};
DisplayUnit display_unit(const std::string& unit) {
  constexpr double kUgPerG = 1e6;
  if (unit == "g" || unit.rfind("g/", 0) == 0) return {kUgPerG, "µ" + unit};
  return {1.0, unit};
}

bool is_scale_factor_unit(const std::string& unit) {
  return unit.size() > 2 && unit.compare(unit.size() - 2, 2, "/g") == 0;
}

std::string coefficient_row_value(const fit::Coefficient& c) {
  return c.status == fit::TermStatus::estimated && c.value ? format_number(*c.value, 8) : "—";
}

std::string status_text(fit::TermStatus s) {
  return s == fit::TermStatus::estimated ? "estimated" : s == fit::TermStatus::undetermined ? "undetermined" : "not modelled";
}

db::Result<std::vector<std::string>> parameter_names(db::StoreReader& store, db::RowId device_id) {
  auto stored = store.parameter_names(device_id);
  if (!stored) return std::unexpected(stored.error());
  std::vector<std::string> names = std::move(stored.value());
  // bias and scale factor at T_ref first: they are what repeatability is about.
  std::stable_sort(names.begin(), names.end(), [](const std::string& a, const std::string& b) {
    auto rank = [](const std::string& n) { return n == "bias_tref_g" ? 0 : n == "sf_tref" ? 1 : 2; };
    return rank(a) < rank(b);
  });
  return names;
}

void add_coefficients(HtmlPage& page, db::StoreReader& store, const db::FitRecord& rec) {
  auto parsed = fit_result_from_json_text(rec.result_json);
  auto runs = store.fit_run_ids(rec.id);
  std::string run_text;
  if (runs)
    for (auto id : runs.value()) run_text += (run_text.empty() ? "" : ", ") + std::to_string(id);
  page.add_paragraph("Fit " + std::to_string(rec.id) + " (" + rec.model + "), the device's current fit (the one "
                     "`ats export` exports), created " + rec.created_at_utc + " by ATS " + rec.software_version +
                     ", from run(s) " + (run_text.empty() ? "—" : run_text) + ".");
  if (!parsed) {
    page.add_note("The stored fit could not be read: " + parsed.error().message, "fail");
    return;
  }
  const fit::FitResult& f = parsed.value();
  page.add_key_values({{"T_ref", format_number(f.t_ref_c) + " °C"},
                       {"calibrated range", format_number(f.temp_min_c, 4) + " … " + format_number(f.temp_max_c, 4) + " °C"},
                       {"model temperature", f.temperature_source},
                       {"orders (bias n / scale factor m)", std::to_string(f.bias_order) + " / " + std::to_string(f.sf_order)},
                       {"residual rms / max after compensation", format_number(f.residual_rms_ug, 4) + " / " +
                                                                     format_number(f.residual_max_ug, 4) + " µg"}});
  HtmlTable t{{"coefficient", "value", "σ", "unit", "status", "reason"}, {}, "Coefficients", {}};
  auto row = [&](const fit::Coefficient& c) {
    t.rows.push_back({c.name, coefficient_row_value(c), c.sigma ? format_number(*c.sigma, 3) : "—", c.unit,
                      status_text(c.status), c.reason});
    t.row_tones.push_back(c.status == fit::TermStatus::undetermined ? "warn" : "");
  };
  for (const auto& c : f.bias) row(c);
  row(f.k1_ref);
  for (const auto& c : f.sf) row(c);
  for (const auto* c : {&f.k2, &f.delta_o, &f.delta_p, &f.tau_s, &f.hysteresis_g})
    if (!c->name.empty()) row(*c);
  page.add_table(std::move(t));
}

}  // namespace

db::Result<DeviceReport> build_device_report(db::Database& db, std::string_view serial,
                                             const DeviceReportOptions& options) {
  db::SqliteStoreReader store(db);
  return build_device_report(store, serial, options);
}

db::Result<DeviceReport> build_device_report(db::StoreReader& store, std::string_view serial,
                                             const DeviceReportOptions& options) {
  auto dev_r = store.find_device(serial);
  if (!dev_r) {
    if (dev_r.error().code == db::ErrorCode::not_found)
      return std::unexpected(db::Error{db::ErrorCode::not_found,
                                       "device " + std::string(serial) + " not found in " + store.name()});
    return std::unexpected(dev_r.error());
  }
  const db::DeviceRecord& dev = dev_r.value();
  auto runs = store.runs_for_device(dev.id);
  if (!runs) return std::unexpected(runs.error());
  auto names = parameter_names(store, dev.id);
  if (!names) return std::unexpected(names.error());
  auto fits = store.fits_for_device(dev.id);
  if (!fits) return std::unexpected(fits.error());
  auto current = store.current_fit(dev.id);
  if (!current) return std::unexpected(current.error());
  auto sets = store.coefficient_sets_for_device(dev.id);
  if (!sets) return std::unexpected(sets.error());

  DeviceReport out;
  out.runs = runs.value().size();
  out.parameters = names.value().size();
  HtmlPage page{"ATS device report \u2014 " + dev.serial};
  page.add_heading("Device");
  page.add_key_values({{"serial", dev.serial},
                       {"model", dev.model.empty() ? "—" : dev.model},
                       {"lot", dev.lot.empty() ? "—" : dev.lot},
                       {"runs", std::to_string(out.runs)},
                       {"database", store.name()}});

  page.add_heading("Runs");
  if (runs.value().empty()) page.add_paragraph("The device has not taken part in any run.");
  HtmlTable rt{{"#", "run", "GUID", "station", "status", "started (UTC)", "ended (UTC)", "station verdict"}, {}, "", {}};
  for (std::size_t i = 0; i < runs.value().size(); ++i) {
    const db::RunRecord& r = runs.value()[i];
    std::string verdict = "—";
    auto events = store.events_for_run(r.id);
    if (!events) return std::unexpected(events.error());
    for (const auto& e : events.value())
      if (auto v = parse_verdict_event(e.message); v && v->serial == dev.serial) verdict = v->overall;
    rt.rows.push_back({std::to_string(i + 1), std::to_string(r.id), r.guid, r.station.empty() ? "—" : r.station,
                       std::string(db::to_string(r.status)), r.started_at_utc, r.ended_at_utc.value_or("—"), verdict});
    rt.row_tones.push_back(verdict == "PASS" ? "pass" : verdict == "FAIL" ? "fail" : verdict == "—" ? "" : "warn");
  }
  if (!rt.rows.empty()) page.add_table(std::move(rt));

  page.add_heading("Parameters over runs");
  if (names.value().empty())
    page.add_note("No fitted parameters stored for this device \u2014 run `ats fit --device " + dev.serial + "`.");
  HtmlTable st{{"parameter", "unit", "runs", "mean", "std-dev (all runs)",
                "std-dev (last " + std::to_string(options.repeatability_last_n) + ")", "mean σ", "drift per run",
                "std-dev (all) ppm", "std-dev (last) ppm"},
               {}, "Run-to-run repeatability (sample standard deviation over runs)", {}};
  std::size_t chart_k = 0;
  for (const auto& name : names.value()) {
    auto hist = store.parameter_history(dev.id, name);
    if (!hist) return std::unexpected(hist.error());
    const auto& h = hist.value();
    if (h.empty()) continue;
    const DisplayUnit du = display_unit(h.front().unit);
    std::vector<double> x, v, lo, hi, values, sigmas;
    bool all_sigma = true;
    for (std::size_t i = 0; i < h.size(); ++i) {
      x.push_back(static_cast<double>(i + 1));
      v.push_back(h[i].value * du.scale);
      values.push_back(h[i].value * du.scale);
      lo.push_back(h[i].sigma ? (h[i].value - *h[i].sigma) * du.scale : NAN);
      hi.push_back(h[i].sigma ? (h[i].value + *h[i].sigma) * du.scale : NAN);
      if (h[i].sigma) sigmas.push_back(*h[i].sigma * du.scale);
      else all_sigma = false;
    }
    ChartSpec c;
    c.id = "param-" + std::to_string(chart_k++);
    c.title = name + " over runs";
    c.x_label = "run of this device (1 = first)";
    c.y_label = name + " (" + du.unit + ")";
    c.height_px = 260;
    c.x = x;
    c.series.push_back(ChartSeries{.label = name, .unit = du.unit, .y = v, .color = "#1f77b4", .points = true});
    c.series.push_back(ChartSeries{.label = "+1σ", .unit = du.unit, .y = hi, .color = "#9ecae1", .dashed = true});
    c.series.push_back(ChartSeries{.label = "\u22121σ", .unit = du.unit, .y = lo, .color = "#9ecae1", .dashed = true});
    page.add_chart(std::move(c));

    const fit::RunToRun all = fit::run_to_run(values, all_sigma ? sigmas : std::vector<double>{});
    const int last_n = std::max(2, options.repeatability_last_n);
    const std::size_t from = values.size() > static_cast<std::size_t>(last_n) ? values.size() - last_n : 0;
    const std::vector<double> tail(values.begin() + static_cast<std::ptrdiff_t>(from), values.end());
    const fit::RunToRun last = fit::run_to_run(tail);
    const fit::Drift d = fit::drift(x, values);
    const bool sf = is_scale_factor_unit(h.front().unit) && all.mean != 0.0;
    auto ppm = [&](double s) { return sf ? format_number(s / std::fabs(all.mean) * 1e6, 3) : std::string("—"); };
    st.rows.push_back({name, du.unit, std::to_string(all.n), format_number(all.mean, 8),
                       all.n >= 2 ? format_number(all.std_dev, 3) : "—",
                       last.n >= 2 ? format_number(last.std_dev, 3) : "—",
                       all_sigma ? format_number(all.mean_sigma, 3) : "—",
                       d.valid ? format_number(d.slope, 3) + " ± " + format_number(d.slope_sigma, 2) : "—",
                       all.n >= 2 ? ppm(all.std_dev) : "—", last.n >= 2 ? ppm(last.std_dev) : "—"});
  }
  if (!st.rows.empty()) page.add_table(std::move(st));

  page.add_heading("Current coefficients");
  if (fits.value().empty()) page.add_paragraph("No fit stored for this device.");
  else if (!current.value())
    page.add_note("No current fit: every stored fit is incomplete (fitted with --allow-incomplete).", "warn");
  else add_coefficients(page, store, current.value()->fit);

  page.add_heading("Exported coefficient sets");
  if (sets.value().empty()) {
    page.add_paragraph("No coefficient set exported for this device (`ats export`).");
  } else {
    HtmlTable ct{{"set", "fit", "format", "bytes", "CRC-32", "exported by", "exported (UTC)", "file"}, {}, "", {}};
    for (const auto& s : sets.value()) {
      char crc[16] = "—";
      if (s.crc32) std::snprintf(crc, sizeof crc, "0x%08X", static_cast<unsigned>(*s.crc32));
      ct.rows.push_back({std::to_string(s.id), std::to_string(s.fit_id), s.format, std::to_string(s.blob.size()), crc,
                         s.exported_by, s.exported_at_utc, s.output_path.empty() ? "(stdout)" : s.output_path});
    }
    page.add_table(std::move(ct));
  }
  out.charts = page.chart_count();
  out.html = page.render();
  return out;
}

}  // namespace ats::reports
