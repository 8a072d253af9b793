// device_report.cpp — build_device_report(): a unit's runs, parameter history, repeatability,
// latest coefficients and exported sets.
#include "ats/reports/device_report.hpp"

#include "ats/fit/stability.hpp"
#include "ats/reports/display_units.hpp"
#include "ats/reports/html_page.hpp"
#include "ats/reports/run_report_model.hpp"
#include "ats/reports/run_report_verdict.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace ats::reports {
namespace {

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
  HtmlTable t{{"coefficient", "value ± 1σ", "unit", "status", "reason"}, {}, "Coefficients (display units)", {}};
  t.numeric_columns = {1};
  auto row = [&](const fit::Coefficient& c) {
    const bool est = c.status == fit::TermStatus::estimated && c.value;
    t.rows.push_back({c.name, est ? coefficient_display(c, false) : "—", display_unit(c.unit).unit, status_text(c.status),
                      c.reason});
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
  if (!dev_r) return std::unexpected(dev_r.error());  // the store's own "not found" wording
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
  HtmlTable st{{"parameter", "unit", "runs", "mean", "σ all runs",
                "σ last " + std::to_string(options.repeatability_last_n), "mean per-run σ", "drift per run"},
               {}, "Run-to-run repeatability (sample standard deviation over runs)", {}};
  st.numeric_columns = {2, 3, 4, 5, 6, 7};
  std::size_t chart_k = 0;
  for (const auto& name : names.value()) {
    auto hist = store.parameter_history(dev.id, name);
    if (!hist) return std::unexpected(hist.error());
    const auto& h = hist.value();
    if (h.empty()) continue;
    const ParameterDisplay pd = parameter_display(name, h.front().unit);
    double raw_mean = 0.0;
    for (const auto& p : h) raw_mean += p.value / static_cast<double>(h.size());
    std::vector<double> x, values, lo, hi, sigmas;
    bool all_sigma = true;
    for (std::size_t i = 0; i < h.size(); ++i) {
      x.push_back(static_cast<double>(i + 1));
      const double v = to_display(pd, h[i].value, raw_mean);
      values.push_back(v);
      const double sd = h[i].sigma ? spread_to_display(pd, *h[i].sigma, raw_mean) : NAN;
      lo.push_back(v - sd);
      hi.push_back(v + sd);
      if (h[i].sigma) sigmas.push_back(sd);
      else all_sigma = false;
    }
    const std::string mean_text = pd.relative ? format_number(raw_mean, 8) + " " + h.front().unit : "";
    ChartSpec c;
    c.id = "param-" + std::to_string(chart_k++);
    c.title = pd.title + " over runs" + (pd.relative ? " (ppm of the mean " + mean_text + ")" : "");
    c.x_label = "run of this device (#, 1 = its first)";
    c.y_label = pd.title + " (" + pd.unit + ")";
    c.height_px = 260;
    c.half_width = true;
    c.x_integer = true;
    c.x = x;
    c.series.push_back(ChartSeries{.label = pd.title, .unit = pd.unit, .y = values, .color = "#1f77b4",
                                   .with_markers = true, .point_size_px = 6});
    c.series.push_back(ChartSeries{.label = "+1σ", .unit = pd.unit, .y = hi, .color = "#9ecae1", .dashed = true});
    c.series.push_back(ChartSeries{.label = "\u22121σ", .unit = pd.unit, .y = lo, .color = "#9ecae1", .dashed = true});
    page.add_chart(std::move(c));

    const fit::RunToRun all = fit::run_to_run(values, all_sigma ? sigmas : std::vector<double>{});
    const int last_n = std::max(2, options.repeatability_last_n);
    const std::size_t from = values.size() > static_cast<std::size_t>(last_n) ? values.size() - last_n : 0;
    const std::vector<double> tail(values.begin() + static_cast<std::ptrdiff_t>(from), values.end());
    const fit::RunToRun last = fit::run_to_run(tail);
    const fit::Drift d = fit::drift(x, values);
    // Digits follow the spread: the run-to-run σ when there is one, else the mean per-run σ.
    const double digits_sigma = all.n >= 2 && all.std_dev > 0.0 ? all.std_dev : all.mean_sigma;
    st.rows.push_back({pd.title + " (" + name + ")", pd.relative ? "ppm of mean" : pd.unit, std::to_string(all.n),
                       pd.relative ? mean_text : format_like_sigma(all.mean, digits_sigma, 6),
                       all.n >= 2 ? format_number(all.std_dev, 2) : "—", last.n >= 2 ? format_number(last.std_dev, 2) : "—",
                       all_sigma ? format_number(all.mean_sigma, 2) : "—",
                       d.valid ? format_with_sigma(d.slope, d.slope_sigma) : "—"});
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
