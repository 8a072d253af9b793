// device_history.cpp — the device and compare pages (history.hpp).
#include "ats/station/serve/history.hpp"

#include "ats/db/fits.hpp"
#include "ats/db/readers.hpp"
#include "ats/db/repository.hpp"
#include "ats/db/statement.hpp"
#include "ats/db/trend.hpp"
#include "ats/reports/run_report_verdict.hpp"
#include "run_brief.hpp"

#include <cmath>
#include <map>
#include <set>

namespace ats::station::serve {

using nlohmann::json;

namespace {

constexpr double kBinWidthC = 1.0;           // compare: output averaged per 1 °C of temperature
constexpr double kAngleToleranceDeg = 1e-6;  // angles are stored as the plan wrote them

json opt(std::optional<double> v) { return v ? json(*v) : json(nullptr); }

/// The station's verdict for `serial` in run `run_id` ({verdict, checks}), null if none.
db::Result<json> stored_verdict(db::Database& db, db::RowId run_id, const std::string& serial) {
  auto st = db::Statement::prepare(db, "SELECT message FROM events WHERE run_id = ?1 AND message LIKE 'verdict %' ORDER BY id");
  if (!st) return std::unexpected(st.error());
  st.value().bind(1, run_id);
  json out = nullptr;
  while (st.value().step_row()) {
    auto v = reports::parse_verdict_event(st.value().column_text(0));
    if (!v || v->serial != serial) continue;
    json checks = json::array();
    for (const auto& c : v->checks) checks.push_back({{"name", c.name}, {"status", c.status}, {"detail", c.detail}});
    out = {{"verdict", v->overall}, {"checks", checks}};
  }
  if (!st.value().status()) return std::unexpected(st.value().status().error());
  return out;
}

json coefficient(const json& c) {
  if (!c.is_object()) return nullptr;
  return {{"name", c.value("name", "")}, {"status", c.value("status", "")},    {"value", c.value("value", json(nullptr))},
          {"sigma", c.value("sigma", json(nullptr))}, {"unit", c.value("unit", "")}, {"reason", c.value("reason", "")}};
}

db::Result<json> trend_of(db::Database& db, const std::string& serial, const std::string& parameter) {
  db::TrendQuery q;
  q.scope = db::TrendScope::device;
  q.key = serial;
  q.parameter = parameter;
  auto series = db::parameter_series(db, q);
  json points = json::array();
  if (!series) {
    if (series.error().code == db::ErrorCode::not_found) return json{{"parameter", parameter}, {"points", points}};
    return std::unexpected(series.error());
  }
  std::string unit;
  for (const auto& p : series.value()) {
    unit = p.unit;
    points.push_back({{"run_id", p.run_id}, {"started_at", p.started_at_utc}, {"index", p.device_run_index},
                      {"value", p.value}, {"sigma", opt(p.sigma)}});
  }
  return json{{"parameter", parameter}, {"unit", unit}, {"points", points}};
}

/// Mean output at θ0 (mA) per 1 °C bin of the device's temperature in one run.
db::Result<std::map<double, double>> binned_output(db::Database& db, db::RowId run_id, db::RowId device_id,
                                                   std::optional<double>& angle_deg) {
  auto rds = db::list_run_devices(db, run_id);
  if (!rds) return std::unexpected(rds.error());
  std::optional<double> load_ohm;
  for (const auto& rd : rds.value())
    if (rd.device_id == device_id) load_ohm = rd.load_ohm;
  std::map<double, std::pair<double, int>> sums;
  auto st = db::for_each_sample(db, run_id, device_id, [&](const db::Sample& s) {
    if (!angle_deg) angle_deg = s.position_deg;
    if (std::abs(s.position_deg - *angle_deg) > kAngleToleranceDeg) return true;
    const std::optional<double> t = s.dut_temp_c ? s.dut_temp_c : s.fixture_temp_c;
    std::optional<double> ma;
    if (s.raw_unit == "mA") ma = s.raw_value;
    else if (s.raw_unit == "V" && load_ohm && *load_ohm > 0) ma = s.raw_value / *load_ohm * 1000.0;
    if (!t || !ma) return true;
    const double bin = (std::floor(*t / kBinWidthC) + 0.5) * kBinWidthC;
    sums[bin].first += *ma;
    sums[bin].second += 1;
    return true;
  });
  if (!st) return std::unexpected(st.error());
  std::map<double, double> out;
  for (const auto& [bin, s] : sums) out[bin] = s.first / s.second;
  return out;
}

}  // namespace

json fit_summary_json(const db::FitRecord& fit) {
  const json r = json::parse(fit.result_json, nullptr, /*allow_exceptions=*/false);
  json out = {{"fit_id", fit.id}, {"model", fit.model}, {"created_at", fit.created_at_utc}};
  if (!r.is_object()) {
    out["error"] = "the stored result of fit " + std::to_string(fit.id) + " is not a JSON object";
    return out;
  }
  json coeffs = json::array();
  for (const auto& b : r.value("bias", json::array())) coeffs.push_back(coefficient(b));
  const json sf = r.value("scale_factor", json::object());
  if (sf.contains("k1_ref")) coeffs.push_back(coefficient(sf["k1_ref"]));
  for (const auto& s : sf.value("s", json::array())) coeffs.push_back(coefficient(s));
  if (r.contains("tau_s")) coeffs.push_back(coefficient(r["tau_s"]));
  if (r.contains("hysteresis") && r["hysteresis"].contains("h")) coeffs.push_back(coefficient(r["hysteresis"]["h"]));
  json runs = json::array();
  for (const auto& run : r.value("runs", json::array())) runs.push_back(run.value("run_id", json(nullptr)));
  out["fit_model"] = r.value("fit_model", fit.model);
  out["t_ref_c"] = r.value("t_ref_c", json(nullptr));
  out["temp_range_c"] = r.value("temp_range_c", json(nullptr));
  out["temperature_source"] = r.value("temperature_source", "");
  out["output_unit"] = r.value("output_unit", "");
  out["residual_rms_ug"] = r.contains("residual") ? r["residual"].value("rms_ug", json(nullptr)) : json(nullptr);
  out["runs"] = runs;
  out["coefficients"] = coeffs;
  return out;
}

db::Result<json> device_json(db::Database& db, const std::string& serial) {
  auto dev = db::find_device(db, serial);
  if (!dev) return std::unexpected(dev.error());
  const db::DeviceRecord& d = dev.value();
  auto runs = db::list_runs_for_device(db, d.id);
  if (!runs) return std::unexpected(runs.error());
  json run_list = json::array();
  for (const auto& r : runs.value()) {
    json b = run_brief(r);
    auto v = stored_verdict(db, r.id, serial);
    if (!v) return std::unexpected(v.error());
    b["verdict"] = v.value();
    run_list.push_back(b);
  }
  auto fit = db::current_fit(db, d.id);  // the rule export and the reports use (pins included)
  if (!fit) return std::unexpected(fit.error());
  auto bias = trend_of(db, serial, "bias_tref_g");
  if (!bias) return std::unexpected(bias.error());
  auto sf = trend_of(db, serial, "sf_tref");
  if (!sf) return std::unexpected(sf.error());
  auto sets = db::coefficient_sets_for_device(db, d.id);
  if (!sets) return std::unexpected(sets.error());
  json exports = json::array();
  for (const auto& c : sets.value())
    exports.push_back({{"id", c.id}, {"fit_id", c.fit_id}, {"format", c.format}, {"bytes", c.blob.size()},
                       {"crc32", c.crc32 ? json(*c.crc32) : json(nullptr)}, {"exported_by", c.exported_by},
                       {"exported_at", c.exported_at_utc}, {"output_path", c.output_path}});
  return json{{"device", {{"device_id", d.id}, {"serial", d.serial}, {"model", d.model}, {"lot", d.lot}}},
              {"runs", run_list},
              {"current_fit", fit.value() ? fit_summary_json(fit.value()->fit) : json(nullptr)},
              {"trend", {{"bias_tref_g", bias.value()}, {"sf_tref", sf.value()}}},
              {"exports", exports}};
}

db::Result<json> compare_json(db::Database& db, const std::string& serial, db::RowId run_a, db::RowId run_b) {
  auto dev = db::find_device(db, serial);
  if (!dev) return std::unexpected(dev.error());
  const db::RowId device_id = dev.value().id;
  json runs = json::array();
  std::map<std::string, std::array<json, 2>> params;
  std::array<std::map<double, double>, 2> curves;
  std::optional<double> angle_deg;
  const std::array<db::RowId, 2> ids{run_a, run_b};
  for (std::size_t k = 0; k < 2; ++k) {
    auto run = db::find_run(db, ids[k]);
    if (!run) return std::unexpected(run.error());
    auto rds = db::list_run_devices(db, ids[k]);
    if (!rds) return std::unexpected(rds.error());
    if (std::none_of(rds.value().begin(), rds.value().end(), [&](const auto& rd) { return rd.device_id == device_id; }))
      return std::unexpected(db::Error{db::ErrorCode::not_found,
                                       "device " + serial + " was not in run " + std::to_string(ids[k])});
    json b = run_brief(run.value());
    auto v = stored_verdict(db, ids[k], serial);
    if (!v) return std::unexpected(v.error());
    b["verdict"] = v.value();
    runs.push_back(b);
    auto ps = db::run_parameters_for_run(db, ids[k]);
    if (!ps) return std::unexpected(ps.error());
    for (const auto& p : ps.value())
      if (p.device_id == device_id) params[p.name][k] = {{"value", p.value}, {"sigma", opt(p.sigma)}, {"unit", p.unit}};
    auto curve = binned_output(db, ids[k], device_id, angle_deg);
    if (!curve) return std::unexpected(curve.error());
    curves[k] = std::move(curve).value();
  }
  json table = json::array();
  for (const auto& [name, ab] : params) {
    json row = {{"name", name}, {"a", ab[0]}, {"b", ab[1]}, {"difference", nullptr}, {"z", nullptr}};
    if (ab[0].is_object() && ab[1].is_object()) {
      const double diff = ab[0]["value"].get<double>() - ab[1]["value"].get<double>();
      row["difference"] = diff;
      if (ab[0]["sigma"].is_number() && ab[1]["sigma"].is_number()) {
        const double s = std::hypot(ab[0]["sigma"].get<double>(), ab[1]["sigma"].get<double>());
        if (s > 0) row["z"] = std::abs(diff) / s;
      }
    }
    table.push_back(row);
  }
  std::set<double> bins;
  for (const auto& c : curves)
    for (const auto& [bin, _] : c) bins.insert(bin);
  json x = json::array(), ya = json::array(), yb = json::array(), diff_ua = json::array();
  for (double bin : bins) {
    const auto a = curves[0].find(bin), b = curves[1].find(bin);
    x.push_back(bin);
    ya.push_back(a != curves[0].end() ? json(a->second) : json(nullptr));
    yb.push_back(b != curves[1].end() ? json(b->second) : json(nullptr));
    diff_ua.push_back(a != curves[0].end() && b != curves[1].end() ? json((a->second - b->second) * 1000.0) : json(nullptr));
  }
  return json{{"device", {{"serial", serial}, {"model", dev.value().model}, {"lot", dev.value().lot}}},
              {"runs", runs},
              {"parameters", table},
              {"curve", {{"angle_deg", opt(angle_deg)}, {"bin_width_c", kBinWidthC}, {"temp_c", x},
                         {"a_ma", ya}, {"b_ma", yb}, {"difference_ua", diff_ua}}}};
}

}  // namespace ats::station::serve
