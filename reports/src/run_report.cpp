// run_report.cpp — build_run_report(): reads the run through ats::db, lays out the page.
#include "ats/reports/run_report.hpp"

#include "ats/db/fits.hpp"
#include "ats/db/readers.hpp"
#include "ats/db/repository.hpp"
#include "ats/fit/thermal_fit.hpp"
#include "ats/reports/run_report_verdict.hpp"
#include "run_report_parts.hpp"
#include "numbers.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace ats::reports {
namespace {

using detail::RunDeviceView;
constexpr double kSecondsPerHour = 3600.0;
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

std::string opt_text(const std::optional<std::int64_t>& v) { return v ? std::to_string(*v) : "—"; }

std::string coefficient_text(const fit::Coefficient& c) {
  if (c.status != fit::TermStatus::estimated || !c.value)
    return std::string(c.status == fit::TermStatus::undetermined ? "undetermined" : "not modelled") +
           (c.reason.empty() ? "" : " (" + c.reason + ")");
  std::string s = format_number(*c.value, 7);
  if (c.sigma) s += " ± " + format_number(*c.sigma, 2);
  return s + " " + c.unit;
}

/// The fit shown for `run_id`: the device's current fit when it used the run (the fit
/// `ats export` exports), else the newest complete fit that used it, else the newest that did.
db::Result<std::optional<db::FitRecord>> fit_for_run(db::Database& db, db::RowId device_id, db::RowId run_id,
                                                     const std::optional<db::RowId>& current_id) {
  auto fits = db::fits_for_device(db, device_id);
  if (!fits) return std::unexpected(fits.error());
  std::optional<db::FitRecord> newest, newest_complete;
  for (auto it = fits.value().rbegin(); it != fits.value().rend(); ++it) {
    auto runs = db::fit_run_ids(db, it->id);
    if (!runs) return std::unexpected(runs.error());
    if (std::find(runs.value().begin(), runs.value().end(), run_id) == runs.value().end()) continue;
    if (current_id && it->id == *current_id) return std::optional<db::FitRecord>(*it);
    if (!newest) newest = *it;
    if (!newest_complete && !it->incomplete) newest_complete = *it;
  }
  return newest_complete ? newest_complete : newest;
}

const nlohmann::json& member_of(const nlohmann::json& j, const char* key) {
  static const nlohmann::json null_json;
  return j.is_object() && j.contains(key) ? j[key] : null_json;
}

/// "6.1 / 21 (format 2: K0, K1, h)" from the fit's stored firmware residual, or why there is none.
std::string firmware_residual_text(const nlohmann::json& doc) {
  const auto& fw = member_of(doc, "firmware_residual");
  if (!fw.is_object()) return "not stored (fit made before firmware residuals)";
  if (!fw.value("available", false)) return "none: " + fw.value("reason", std::string("?"));
  std::string terms;
  for (const auto& t : fw.value("terms", nlohmann::json::array()))
    if (t.is_string()) terms += (terms.empty() ? "" : ", ") + t.get<std::string>();
  std::string s = format_number(fw.value("rms_ug", kNaN), 4) + " / " + format_number(fw.value("max_abs_ug", kNaN), 4) +
                  " (format " + std::to_string(fw.value("format_version", 0)) + ": " + terms + ")";
  if (fw.contains("v2") && fw["v1"].is_object())
    s += "; format 1: " + format_number(fw["v1"].value("rms_ug", kNaN), 4) + " / " +
         format_number(fw["v1"].value("max_abs_ug", kNaN), 4);
  return s;
}

db::Result<RunDeviceView> load_device(db::Database& db, const db::RunDevice& rd, db::RowId run_id) {
  RunDeviceView v;
  v.placement = rd;
  auto dev = db::find_device(db, rd.device_id);
  if (!dev) return std::unexpected(dev.error());
  v.device = dev.value();
  auto samples = db::read_samples(db, run_id, rd.device_id);
  if (!samples) return std::unexpected(samples.error());
  v.samples = std::move(samples.value());
  v.output_unit = v.samples.empty() ? "mA" : detail::output_unit_of(v.samples.front(), rd);
  v.inputs.reserve(v.samples.size());
  for (const auto& s : v.samples) {
    ModelInput in;
    in.time_s = s.time_s;
    in.output = detail::output_of(s, rd);
    // Station runs store NULL axes: a_i = cos θ, a_p = sin θ, a_o = 0 (docs/schema.md).
    in.input_g = std::cos(s.position_deg * kDegToRad);
    in.pendulous_g = std::sin(s.position_deg * kDegToRad);
    in.device_temp_c = s.dut_temp_c;
    in.case_temp_c = s.fixture_temp_c;
    v.inputs.push_back(in);
  }
  auto cur = db::current_fit(db, rd.device_id);
  if (!cur) return std::unexpected(cur.error());
  if (cur.value()) v.current_fit_id = cur.value()->fit.id;
  auto fr = fit_for_run(db, rd.device_id, run_id, v.current_fit_id);
  if (!fr) return std::unexpected(fr.error());
  v.fit_record = fr.value();
  if (v.fit_record) {
    v.fit_doc = nlohmann::json::parse(v.fit_record->result_json, nullptr, false);
    if (v.fit_doc.is_discarded()) v.fit_doc = nullptr;
    auto parsed = fit_result_from_json_text(v.fit_record->result_json);
    if (!parsed) {
      v.fit_error = parsed.error().message;
    } else if (!parsed.value().output_unit.empty() && parsed.value().output_unit != v.output_unit) {
      v.fit_error = "the fit is in " + parsed.value().output_unit + " but the readings are in " + v.output_unit;
    } else {
      v.fit = parsed.value();
      v.model = evaluate_fit(*v.fit, v.inputs);
    }
  }
  return v;
}

void add_profile_chart(HtmlPage& page, const std::vector<db::ChamberLogEntry>& log,
                       const std::vector<RunDeviceView>& devices, const RunReportOptions& options) {
  // Union of chamber-log and sample times; every series has values at its own times
  // and gaps elsewhere (lines span the gaps).
  std::map<double, std::size_t> row_of;
  for (const auto& e : log) row_of.emplace(e.time_s, 0);
  for (const auto& d : devices)
    for (const auto& s : d.samples) row_of.emplace(s.time_s, 0);
  ChartSpec c;
  c.id = "profile";
  c.title = "Thermal profile";
  c.x_label = "time since start (h)";
  c.y_label = "temperature (°C)";
  c.height_px = 380;
  c.max_points = options.max_points_per_series;
  std::size_t r = 0;
  for (auto& [t, row] : row_of) {
    row = r++;
    c.x.push_back(t / kSecondsPerHour);
  }
  auto series = [&](std::string label, std::string color, bool dashed) {
    return ChartSeries{.label = std::move(label), .unit = "°C", .y = std::vector<double>(c.x.size(), kNaN),
                       .color = std::move(color), .dashed = dashed, .span_gaps = true};
  };
  ChartSeries sp = series("setpoint", "#666666", true), air = series("air", "#000000", false),
              product = series("product", "#b8860b", false);
  bool have_log = !log.empty();
  for (const auto& e : log) {
    const std::size_t i = row_of.at(e.time_s);
    if (e.setpoint_c) sp.y[i] = *e.setpoint_c;
    if (e.air_temp_c) air.y[i] = *e.air_temp_c;
    if (e.product_temp_c) product.y[i] = *e.product_temp_c;
  }
  std::vector<ChartSeries> dev_series;
  for (const auto& d : devices) {
    const bool has_dut = std::any_of(d.samples.begin(), d.samples.end(), [](const db::Sample& s) { return s.dut_temp_c; });
    ChartSeries ds = series(d.device.serial + (has_dut ? " DUT" : " fixture"), "", false);
    for (const auto& s : d.samples) {
      const std::size_t i = row_of.at(s.time_s);
      if (!have_log) {  // no chamber log: setpoint and air from the samples
        sp.y[i] = s.setpoint_c;
        air.y[i] = s.air_temp_c;
        if (s.fixture_temp_c) product.y[i] = *s.fixture_temp_c;
      }
      const std::optional<double> t = has_dut ? s.dut_temp_c : s.fixture_temp_c;
      if (t) ds.y[i] = *t;
    }
    dev_series.push_back(std::move(ds));
  }
  c.series.push_back(std::move(sp));
  c.series.push_back(std::move(air));
  c.series.push_back(std::move(product));
  for (auto& s : dev_series) c.series.push_back(std::move(s));
  page.add_chart(std::move(c));
}

void add_verdict_section(HtmlPage& page, const std::vector<db::EventRecord>& events, const PlanLimits& limits,
                         const std::vector<RunDeviceView>& devices) {
  page.add_heading("Verdict");
  std::vector<StoredVerdict> verdicts;
  for (const auto& e : events)
    if (auto v = parse_verdict_event(e.message)) verdicts.push_back(*v);
  if (verdicts.empty()) {
    page.add_note("No verdict stored for this run (the run did not reach its end, or was imported).");
  } else {
    std::vector<std::string> names;
    for (const auto& v : verdicts)
      for (const auto& c : v.checks)
        if (std::find(names.begin(), names.end(), c.name) == names.end()) names.push_back(c.name);
    HtmlTable t;
    t.caption = "Station verdict at the end of the run (as stored in the run's events)";
    t.columns = {"device", "verdict"};
    t.columns.insert(t.columns.end(), names.begin(), names.end());
    t.columns.push_back("failed checks");
    for (const auto& v : verdicts) {
      std::vector<std::string> row{v.serial, v.overall};
      std::string failed;
      for (const auto& n : names) {
        auto it = std::find_if(v.checks.begin(), v.checks.end(), [&](const StoredCheck& c) { return c.name == n; });
        row.push_back(it == v.checks.end() ? "—" : it->status);
        if (it != v.checks.end() && !it->detail.empty()) failed += (failed.empty() ? "" : "; ") + n + ": " + it->detail;
      }
      row.push_back(failed.empty() ? "—" : failed);
      t.rows.push_back(std::move(row));
      t.row_tones.push_back(v.overall == "PASS" ? "pass" : v.overall == "FAIL" ? "fail" : "warn");
    }
    page.add_table(std::move(t));
  }
  if (!limits.error.empty()) {
    page.add_note("The plan snapshot could not be read for its limits: " + limits.error, "fail");
    return;
  }
  HtmlTable lt{{"section", "limit", "value", "unit"}, {}, "Limits of the plan as run", {}};
  for (const auto& l : limits.limits) lt.rows.push_back({"[" + l.section + "]", l.key, format_number(l.value), l.unit});
  if (lt.rows.empty()) page.add_paragraph("The plan snapshot has no [limits] or [acceptance] section.");
  else page.add_table(std::move(lt));
  if (!limits.find("acceptance", "max_abs_bias_mg") && !limits.find("acceptance", "max_residual_ug")) {
    page.add_paragraph("The plan has no [acceptance] section: no pass/fail limits apply to the fit.");
    return;
  }
  HtmlTable ft{{"device", "fit", "check", "fit value", "limit", "unit", "result", "note"}, {},
               "Stored fit against [acceptance] (residual: the firmware residual of the exported blob)", {}};
  for (const auto& d : devices) {
    if (!d.fit) continue;
    const std::string fit_id = std::to_string(d.fit_record->id);
    // The fit's own acceptance as stored (the numbers the verdict recorded), when it has one.
    const auto& stored = member_of(member_of(d.fit_doc, "acceptance"), "checks");
    if (stored.is_array() && !stored.empty()) {
      for (const auto& c : stored) {
        if (!c.is_object()) continue;
        const std::string status = c.value("status", std::string("?"));
        ft.rows.push_back({d.device.serial, fit_id, c.value("name", std::string("?")),
                           format_number(c.value("value", kNaN), 4), format_number(c.value("limit", kNaN), 4),
                           c.value("unit", std::string()), status, c.value("detail", std::string())});
        ft.row_tones.push_back(status == "pass" ? "pass" : status == "fail" ? "fail" : "warn");
      }
      continue;
    }
    for (const auto& a : acceptance_checks(*d.fit, limits)) {
      ft.rows.push_back({d.device.serial, fit_id, a.name, format_number(a.value, 4), format_number(a.limit, 4), a.unit,
                         a.pass ? "pass" : "fail", a.detail});
      ft.row_tones.push_back(a.pass ? "pass" : "fail");
    }
  }
  if (!ft.rows.empty()) page.add_table(std::move(ft));
}

/// "3 (bias_sf_lag_hyst, current)" / "2 (…, not current: 5)" / "4 (…, incomplete)".
std::string fit_label(const RunDeviceView& d) {
  std::string s = std::to_string(d.fit_record->id) + " (" + d.fit_record->model;
  if (d.current_fit_id && *d.current_fit_id == d.fit_record->id) s += ", current";
  else if (d.current_fit_id) s += ", not the current fit " + std::to_string(*d.current_fit_id);
  if (d.fit_record->incomplete) s += ", incomplete";
  return s + ")";
}

void add_fit_table(HtmlPage& page, const std::vector<RunDeviceView>& devices) {
  HtmlTable t{{"device", "fit", "created", "firmware residual rms / max (µg)", "full-model residual rms (µg)", "T source",
               "T_ref (°C)", "range (°C)", "orders n/m", "b_k", "K1_ref", "s_k", "τ", "h"},
              {},
              "Stored fits that include this run: first what firmware delivers with the exported blob, then the "
              "residual of the full fitted model",
              {}};
  for (const auto& d : devices) {
    if (!d.fit || !d.fit_record) continue;
    const fit::FitResult& f = *d.fit;
    std::string b, s;
    for (const auto& c : f.bias) b += (b.empty() ? "" : "; ") + c.name + " " + coefficient_text(c);
    for (const auto& c : f.sf) s += (s.empty() ? "" : "; ") + c.name + " " + coefficient_text(c);
    t.rows.push_back({d.device.serial, fit_label(d), d.fit_record->created_at_utc, firmware_residual_text(d.fit_doc),
                      format_number(f.residual_rms_ug, 4), f.temperature_source, format_number(f.t_ref_c),
                      format_number(f.temp_min_c, 4) + " … " + format_number(f.temp_max_c, 4),
                      std::to_string(f.bias_order) + "/" + std::to_string(f.sf_order), b.empty() ? "—" : b,
                      coefficient_text(f.k1_ref), s.empty() ? "—" : s, coefficient_text(f.tau_s),
                      coefficient_text(f.hysteresis_g)});
  }
  if (!t.rows.empty()) page.add_table(std::move(t));
}

void add_events_table(HtmlPage& page, const std::vector<db::EventRecord>& events) {
  page.add_heading("Events");
  if (events.empty()) {
    page.add_paragraph("No events recorded.");
    return;
  }
  HtmlTable t{{"time", "kind", "message", "detail"}, {}, "", {}};
  for (const auto& e : events) {
    t.rows.push_back({detail::format_run_time(e.time_s), std::string(db::to_string(e.kind)), e.message, e.detail_json});
    t.row_tones.push_back(e.kind == db::EventKind::fault ? "fail" : e.kind == db::EventKind::warning ? "warn" : "");
  }
  page.add_table(std::move(t));
}

}  // namespace

db::Result<RunReport> build_run_report(db::Database& db, db::RowId run_id, const RunReportOptions& options) {
  auto run_r = db::find_run(db, run_id);
  if (!run_r) {
    if (run_r.error().code == db::ErrorCode::not_found)
      return std::unexpected(db::Error{db::ErrorCode::not_found,
                                       "run " + std::to_string(run_id) + " not found in " + db.path().string()});
    return std::unexpected(run_r.error());
  }
  const db::RunRecord& run = run_r.value();
  auto rds = db::list_run_devices(db, run_id);
  if (!rds) return std::unexpected(rds.error());
  std::vector<RunDeviceView> devices;
  for (const auto& rd : rds.value()) {
    auto v = load_device(db, rd, run_id);
    if (!v) return std::unexpected(v.error());
    devices.push_back(std::move(v.value()));
  }
  auto log = db::read_chamber_log(db, run_id);
  if (!log) return std::unexpected(log.error());
  auto events = db::events_for_run(db, run_id);
  if (!events) return std::unexpected(events.error());
  const PlanLimits limits = plan_limits_from_toml(run.plan_toml);

  RunReport out;
  out.run_guid = run.guid;
  out.devices = devices.size();
  HtmlPage page{"ATS run report \u2014 run " + std::to_string(run.id) + (run.station.empty() ? "" : " on " + run.station)};
  page.add_heading("Run");
  std::size_t n_samples = 0;
  for (const auto& d : devices) n_samples += d.samples.size();
  page.add_key_values({{"run", std::to_string(run.id)},
                       {"GUID", run.guid},
                       {"station", run.station.empty() ? "—" : run.station},
                       {"operator", run.operator_name.empty() ? "—" : run.operator_name},
                       {"status", std::string(db::to_string(run.status))},
                       {"started (UTC)", run.started_at_utc},
                       {"ended (UTC)", run.ended_at_utc.value_or("—")},
                       {"software", run.software_version},
                       {"plan", run.plan_path.empty() ? "—" : run.plan_path},
                       {"samples", std::to_string(n_samples)},
                       {"database", db.path().string()}});
  HtmlTable dt{{"serial", "model", "lot", "slot", "channel", "load (Ω)", "samples", "output unit", "fit"}, {}, "Devices", {}};
  for (const auto& d : devices) {
    if (d.fit) ++out.devices_with_fit;
    dt.rows.push_back({d.device.serial, d.device.model.empty() ? "—" : d.device.model,
                       d.device.lot.empty() ? "—" : d.device.lot, opt_text(d.placement.slot),
                       opt_text(d.placement.channel),
                       d.placement.load_ohm ? format_number(*d.placement.load_ohm) : "—",
                       std::to_string(d.samples.size()), d.output_unit,
                       d.fit ? "fit " + fit_label(d)
                             : d.fit_record ? "unreadable fit " + std::to_string(d.fit_record->id) : "none"});
  }
  page.add_table(std::move(dt));
  if (out.devices_with_fit == 0)
    page.add_note("No fit stored for this run \u2014 run `ats fit --run " + std::to_string(run.id) +
                  "`. The profile, raw outputs and events are shown.");

  page.add_heading("Thermal profile");
  add_profile_chart(page, log.value(), devices, options);

  page.add_heading("Outputs against temperature");
  page.add_paragraph(
      "One chart per device and positioner angle: readings as points; with a fit, the fitted model "
      "K1(T)\u00b7(K0(T) + a_i + K2\u00b7a_i\u00b2 + \u03b4o\u00b7a_p \u2212 \u03b4p\u00b7a_o) as a line (hysteresis "
      "not drawn), against the fit's model temperature T. Then the residual after compensation "
      "output/K1(T) \u2212 K0(T) \u2212 a_i, in \u00b5g, against time.");
  for (const auto& d : devices) {
    page.add_heading(d.device.serial, 3);
    detail::add_device_charts(page, d, run.id, options);
  }

  add_verdict_section(page, events.value(), limits, devices);
  page.add_heading("Fit");
  if (out.devices_with_fit == 0) page.add_paragraph("No fit stored for this run.");
  else add_fit_table(page, devices);
  add_events_table(page, events.value());
  page.add_heading("Plan as run");
  page.add_preformatted("plan snapshot (runs.plan_toml)", run.plan_toml.empty() ? "(empty)" : run.plan_toml);

  out.charts = page.chart_count();
  out.html = page.render();
  return out;
}

}  // namespace ats::reports
