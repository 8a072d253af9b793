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
using detail::RunView;
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

std::string opt_text(const std::optional<std::int64_t>& v) { return v ? std::to_string(*v) : "—"; }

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

/// One line a calibration engineer reads first: status, verdicts, fits.
std::string at_a_glance(const RunView& v, std::size_t with_fit) {
  std::size_t pass = 0, fail = 0, other = 0;
  for (const auto& e : v.events)
    if (auto verdict = parse_verdict_event(e.message, e.detail_json)) {
      if (verdict->overall == "PASS") ++pass;
      else if (verdict->overall == "FAIL") ++fail;
      else ++other;
    }
  std::string s = "Run " + std::to_string(v.run.id) + " " + std::string(db::to_string(v.run.status)) + ": " +
                  std::to_string(v.devices.size()) + " device(s)";
  if (pass + fail + other == 0) s += ", no station verdict stored";
  else s += ", station verdict " + std::to_string(pass) + " PASS, " + std::to_string(fail) + " FAIL" +
            (other ? ", " + std::to_string(other) + " INCONCLUSIVE" : "");
  s += "; " + std::to_string(with_fit) + " with a fit.";
  return s;
}

}  // namespace

db::Result<RunReport> build_run_report(db::Database& db, db::RowId run_id, const RunReportOptions& options) {
  auto run_r = db::find_run(db, run_id);
  if (!run_r) return std::unexpected(run_r.error());
  RunView view;
  view.run = run_r.value();
  auto rds = db::list_run_devices(db, run_id);
  if (!rds) return std::unexpected(rds.error());
  for (const auto& rd : rds.value()) {
    auto v = load_device(db, rd, run_id);
    if (!v) return std::unexpected(v.error());
    view.devices.push_back(std::move(v.value()));
  }
  auto log = db::read_chamber_log(db, run_id);
  if (!log) return std::unexpected(log.error());
  view.chamber_log = std::move(log.value());
  auto events = db::events_for_run(db, run_id);
  if (!events) return std::unexpected(events.error());
  view.events = std::move(events.value());
  auto instruments = db::run_instruments_for_run(db, run_id);
  if (!instruments) return std::unexpected(instruments.error());
  view.instruments = std::move(instruments.value());
  view.limits = plan_limits_from_toml(view.run.plan_toml);
  const db::RunRecord& run = view.run;

  RunReport out;
  out.run_guid = run.guid;
  out.devices = view.devices.size();
  for (const auto& d : view.devices)
    if (d.fit) ++out.devices_with_fit;
  HtmlPage page{"ATS run report \u2014 run " + std::to_string(run.id) + (run.station.empty() ? "" : " on " + run.station)};
  page.add_note(at_a_glance(view, out.devices_with_fit), "info");
  page.add_heading("Run");
  std::size_t n_readings = 0;
  for (const auto& d : view.devices) n_readings += d.samples.size();
  page.add_key_values({{"run", std::to_string(run.id) + " (GUID " + run.guid + ")"},
                       {"station / operator", (run.station.empty() ? "—" : run.station) + " / " +
                                                  (run.operator_name.empty() ? "—" : run.operator_name)},
                       {"status", std::string(db::to_string(run.status))},
                       {"started / ended (UTC)", run.started_at_utc + " / " + run.ended_at_utc.value_or("—")},
                       {"software", run.software_version},
                       {"plan", run.plan_path.empty() ? "—" : run.plan_path},
                       {"readings", std::to_string(n_readings) + " (one device, one instant each)"},
                       {"database", db.path().string()}});
  HtmlTable dt{{"serial", "model", "lot", "slot", "channel", "load (Ω)", "readings", "output", "fit"}, {}, "Devices", {}};
  dt.numeric_columns = {3, 4, 5, 6};
  for (const auto& d : view.devices) {
    dt.rows.push_back({d.device.serial, d.device.model.empty() ? "—" : d.device.model,
                       d.device.lot.empty() ? "—" : d.device.lot, opt_text(d.placement.slot),
                       opt_text(d.placement.channel),
                       d.placement.load_ohm ? format_number(*d.placement.load_ohm) : "—",
                       std::to_string(d.samples.size()), d.output_unit,
                       d.fit ? "fit " + detail::fit_label(d)
                             : d.fit_record ? "unreadable fit " + std::to_string(d.fit_record->id) : "none"});
  }
  page.add_table(std::move(dt));
  detail::add_instruments_table(page, view);
  if (out.devices_with_fit == 0)
    page.add_note("No fit stored for this run \u2014 run `ats fit --run " + std::to_string(run.id) +
                  "`. The profile, raw outputs and events are shown.");

  detail::add_verdict_section(page, view);
  detail::add_profile_section(page, view, options);
  detail::add_training_section(page, view);

  page.add_heading(out.devices_with_fit > 0 ? "Bias, scale factor and residuals against temperature"
                                            : "Outputs against temperature");
  if (out.devices_with_fit > 0)
    page.add_paragraph(
        "Per device, against the fit's model temperature T. Bias error: each reading's bias after the "
        "fitted scale factor, minus b0 (µg); scale-factor error: each reading's scale factor relative to "
        "K1_ref (ppm, readings at |a_i| \u2265 0.5 g). Heating red, cooling blue, soaks grey; the black "
        "line is the fitted K0(T) \u2212 b0 or K1(T)/K1_ref \u2212 1, the dashed lines the heating and "
        "cooling branches \u00b1 h when the fit has hysteresis. Residuals (µg): what firmware delivers with "
        "the exported blob, rms and max |r| per temperature bin as stored with the fit (the number "
        "[acceptance] judges), and what the full fitted model leaves at each reading, with the plan's "
        "acceptance band.");
  for (const auto& d : view.devices) {
    page.add_heading(d.device.serial, 3);
    detail::add_device_charts(page, d, view, options);
  }

  detail::add_fit_section(page, view);
  detail::add_events_section(page, view);
  page.add_heading("Plan as run");
  page.add_preformatted("plan snapshot (runs.plan_toml)", run.plan_toml.empty() ? "(empty)" : run.plan_toml);

  out.charts = page.chart_count();
  out.html = page.render();
  return out;
}

}  // namespace ats::reports
