// fit_job.cpp — `ats fit` orchestration: which devices and runs, options, store (fit_job.hpp).
#include "ats/station/jobs/fit_job.hpp"

#include "ats/db/fit_samples.hpp"
#include "ats/db/fits.hpp"
#include "ats/db/repository.hpp"
#include "ats/fit/fit_json.hpp"
#include "ats/fit/thermal_fit.hpp"
#include "ats/reports/run_report_model.hpp"
#include "ats/station/jobs/fit_lineage.hpp"
#include "ats/station/plan/plan.hpp"
#include "ats/version.h"
#include "fit_job_firmware.hpp"
#include "fit_job_stability.hpp"

#include <map>

namespace ats::station {

namespace {

constexpr double kGPerUg = 1e-6;
constexpr double kPerPpm = 1e-6;

struct RunUse {
  db::RowId run_id = 0;
  std::string guid, started_at_utc;
  db::RunStatus status = db::RunStatus::completed;
  std::string source;  ///< "station" or "import"
  db::DeviceRunSamples samples;
};

struct Target {
  db::RowId device_id = 0;
  std::string serial;
  std::vector<RunUse> runs;
  std::vector<std::string> skipped;
};

/// Settings the run's plan snapshot contributes ([fit], [training], [acceptance]).
struct PlanDefaults {
  std::optional<FitConfig> fit;
  TrainingConfig training;
  std::optional<AcceptanceLimits> acceptance;
  db::RowId run_id = 0;  ///< whose plan snapshot
};

PlanDefaults plan_defaults(db::Database& db, db::RowId run_id) {
  PlanDefaults d;
  d.run_id = run_id;
  auto run = db::find_run(db, run_id);
  if (!run || run.value().plan_toml.empty()) return d;
  const auto loaded = load_plan_text(run.value().plan_toml, "run " + std::to_string(run_id) + " plan snapshot");
  if (!loaded.ok()) return d;  // imported or older plans: library defaults
  d.fit = loaded.plan->fit;
  if (loaded.plan->training) d.training = *loaded.plan->training;
  d.acceptance = loaded.plan->acceptance;
  return d;
}

FitJobResult fail(FitJobFailure kind, std::string message) {
  FitJobResult r;
  r.failure = kind;
  r.message = std::move(message);
  return r;
}

FitJobFailure kind_of(const db::Error& e) {
  return e.code == db::ErrorCode::not_found || e.code == db::ErrorCode::invalid_argument ? FitJobFailure::bad_input
                                                                                         : FitJobFailure::runtime;
}

/// K1 for a device measured at one orientation (see nominal_k1_source in fit_job.hpp).
std::pair<double, std::string> nominal_k1(db::Database& db, db::RowId device_id, const FitJobRequest& req) {
  if (req.nominal_k1_per_g) return {*req.nominal_k1_per_g, "option"};
  if (auto fits = db::fits_for_device(db, device_id)) {
    for (auto it = fits.value().rbegin(); it != fits.value().rend(); ++it) {
      const auto j = nlohmann::json::parse(it->result_json, nullptr, false);
      if (j.is_discarded() || !j.contains("scale_factor")) continue;
      const auto& sf = j["scale_factor"];
      if (sf.value("determined", false) && sf.contains("k1_ref") && sf["k1_ref"]["value"].is_number())
        return {sf["k1_ref"]["value"].get<double>(), "previous_fit"};
    }
  }
  return {kDefaultNominalK1MaPerG, "default"};
}

fit::FitOptions options_for(const FitJobRequest& req, FitModel model, const PlanDefaults& pd, int n_runs) {
  fit::FitOptions o;
  if (pd.fit) {
    o.t_ref_c = pd.fit->t_ref_c;
    o.max_bias_order = pd.fit->max_bias_order;
    o.max_sf_order = pd.fit->max_sf_order;
  }
  if (req.t_ref_c) o.t_ref_c = *req.t_ref_c;
  o.temp_noise_c = req.temp_noise_c ? *req.temp_noise_c : (pd.fit ? pd.fit->temp_noise_c : kDefaultTempNoiseC);
  o.lag = model == FitModel::bias_sf_lag || model == FitModel::bias_sf_lag_hyst ? fit::LagMode::auto_fit
                                                                                 : fit::LagMode::off;
  o.hysteresis = model == FitModel::bias_sf_lag_hyst;
  if (model == FitModel::bias) o.max_sf_order = 0;
  if (req.bias_order) {
    o.order_selection = fit::OrderSelection::fixed;
    o.bias_order = *req.bias_order;
    o.sf_order = model == FitModel::bias ? 0 : req.sf_order.value_or(0);
  } else if (req.order_select == OrderSelect::cv && n_runs >= 3) {
    o.order_selection = fit::OrderSelection::cross_validation;
  }
  return o;
}

FitModel model_for(const FitJobRequest& req, const PlanDefaults& pd) {
  if (req.model) return *req.model;
  if (pd.fit && !pd.fit->use_lag) return pd.fit->use_hysteresis ? FitModel::bias_sf_lag_hyst : FitModel::bias_sf;
  if (pd.fit && !pd.fit->use_hysteresis) return FitModel::bias_sf_lag;
  return FitModel::bias_sf_lag_hyst;
}

/// Options and where the nominal K1 came from, for one device.
struct DeviceOptions {
  fit::FitOptions options;
  std::string k1_source;
};

DeviceOptions device_options(db::Database& db, const Target& tg, const FitJobRequest& req, const PlanDefaults& pd) {
  DeviceOptions d;
  d.options = options_for(req, model_for(req, pd), pd, static_cast<int>(tg.runs.size()));
  const auto [k1_nominal, k1_source] = nominal_k1(db, tg.device_id, req);
  d.options.nominal_k1_per_g = k1_nominal;
  d.k1_source = k1_source;
  return d;
}

std::vector<LineageRun> lineage_of(const Target& tg) {
  std::vector<LineageRun> out;
  for (const auto& r : tg.runs)
    out.push_back({r.run_id, r.status, r.source, static_cast<std::int64_t>(r.samples.samples.size())});
  return out;
}

bool incomplete(const Target& tg) {
  for (const auto& r : tg.runs)
    if (!run_usable(r.status, r.source)) return true;
  return false;
}

/// The stored fit returned instead of fitting again (same request key).
DeviceFit reused_fit(const Target& tg, const db::FitRecord& rec) {
  DeviceFit out;
  out.device_id = tg.device_id;
  out.serial = tg.serial;
  out.skipped = tg.skipped;
  for (const auto& r : tg.runs) out.run_ids.push_back(r.run_id);
  out.json = nlohmann::json::parse(rec.result_json, nullptr, false);
  auto parsed = reports::fit_result_from_json(out.json);
  if (out.json.is_discarded() || !parsed) {
    out.error = "fit " + std::to_string(rec.id) + " (stored for these runs and options) is unreadable: " +
                (parsed ? std::string("not JSON") : parsed.error().message);
    return out;
  }
  out.result = parsed.value();
  out.fit_id = rec.id;
  out.json["fit_id"] = rec.id;
  out.reused = true;
  out.created_at_utc = rec.created_at_utc;
  out.incomplete = rec.incomplete;
  out.ok = true;
  return out;
}

/// Fit one device, fill DeviceFit (not stored yet).
DeviceFit fit_device(const Target& tg, const FitJobRequest& req, const PlanDefaults& pd, const DeviceOptions& dopt) {
  DeviceFit out;
  out.device_id = tg.device_id;
  out.serial = tg.serial;
  out.skipped = tg.skipped;
  out.incomplete = incomplete(tg);
  const FitModel model = model_for(req, pd);
  fit::FitDataset data;
  data.device_serial = tg.serial;
  data.output_unit = "mA";
  std::vector<std::vector<fit::FitSample>> per_run(tg.runs.size());
  for (std::size_t r = 0; r < tg.runs.size(); ++r) {
    out.run_ids.push_back(tg.runs[r].run_id);
    for (const auto& row : tg.runs[r].samples.samples) {
      fit::FitSample s;
      s.time_s = row.time_s;
      s.output = row.output;
      s.input_g = row.input_g;
      s.pendulous_g = row.pendulous_g;
      s.output_axis_g = row.output_axis_g;
      s.device_temp_c = row.dut_temp_c;
      s.case_temp_c = row.case_temp_c;
      s.run_index = static_cast<int>(r);
      per_run[r].push_back(s);
      data.samples.push_back(s);
    }
  }
  std::string runs_text;
  for (auto id : out.run_ids) runs_text += (runs_text.empty() ? "" : ", ") + std::to_string(id);
  if (data.samples.empty()) {
    out.error = "device " + tg.serial + ": no samples with a temperature in run(s) " + runs_text;
    return out;
  }
  const fit::FitOptions& o = dopt.options;
  auto pooled = fit::fit_thermal_model(data, o);
  if (!pooled) {
    out.error = pooled.error().message;
    return out;
  }
  out.result = pooled.value();
  const fit::FitResult& res = out.result;

  // Per-run fits with the chosen orders (the pooled fit is the per-run fit for one run).
  fit::FitOptions per = o;
  per.order_selection = fit::OrderSelection::fixed;
  per.bias_order = res.bias_order;
  per.sf_order = res.scale_factor_determined ? res.sf_order : 0;
  nlohmann::json per_json = nlohmann::json::array();
  std::vector<detail::RunPoint> bias_pts, sf_pts;
  for (std::size_t r = 0; r < tg.runs.size(); ++r) {
    nlohmann::json pj = {{"run_id", tg.runs[r].run_id}, {"run_index", r}};
    std::optional<fit::FitResult> run_fit;
    if (tg.runs.size() == 1) {
      run_fit = res;
    } else if (!per_run[r].empty()) {
      fit::FitDataset d{tg.serial, "mA", per_run[r]};
      auto f = fit::fit_thermal_model(d, per);
      if (f) run_fit = f.value();
      else pj["error"] = f.error().message;
    } else {
      pj["error"] = "no samples with a temperature";
    }
    if (run_fit) {
      const auto soak = detail::soak_bias_instability(*run_fit, per_run[r], o, kMinSoakPoints);
      auto params = detail::run_parameters_from(*run_fit, tg.runs[r].run_id, tg.device_id, soak);
      nlohmann::json pv = nlohmann::json::object();
      for (const auto& p : params)
        pv[p.name] = {{"value", p.value}, {"sigma", p.sigma ? nlohmann::json(*p.sigma) : nlohmann::json(nullptr)},
                      {"unit", p.unit}};
      pj["parameters"] = pv;
      if (!soak.valid) pj["bias_instability_reason"] = soak.reason;
      else pj["soak_s"] = {soak.soak_begin_s, soak.soak_end_s};
      const double days = detail::days_between(tg.runs[0].started_at_utc, tg.runs[r].started_at_utc);
      const auto& b0 = run_fit->bias.front();
      if (b0.value) bias_pts.push_back({static_cast<int>(r), days, *b0.value, b0.sigma.value_or(0.0)});
      if (run_fit->scale_factor_determined && run_fit->k1_ref.value)
        sf_pts.push_back({static_cast<int>(r), days, *run_fit->k1_ref.value, run_fit->k1_ref.sigma.value_or(0.0)});
      out.run_parameters.insert(out.run_parameters.end(), params.begin(), params.end());
    }
    per_json.push_back(pj);
  }

  nlohmann::json j = fit::to_json(res);
  j["fit_model"] = std::string(to_string(model));
  j["device_id"] = tg.device_id;
  j["software_version"] = req.software_version.empty() ? std::string(ats_software_version()) : req.software_version;
  nlohmann::json runs = nlohmann::json::array();
  for (std::size_t r = 0; r < tg.runs.size(); ++r)
    runs.push_back({{"run_id", tg.runs[r].run_id}, {"run_index", r}, {"guid", tg.runs[r].guid},
                    {"started_at_utc", tg.runs[r].started_at_utc}, {"status", db::to_string(tg.runs[r].status)},
                    {"source", tg.runs[r].source},
                    {"skipped_no_temperature", tg.runs[r].samples.skipped_no_temperature}});
  j["runs"] = runs;
  j["incomplete"] = out.incomplete;
  j["skipped_runs"] = tg.skipped;
  j["per_run"] = per_json;
  if (!res.scale_factor_determined) j["nominal_k1_source"] = dopt.k1_source;
  if (tg.runs.size() >= 2) {
    const auto& t = pd.training;
    const double k1 = res.k1_ref.value.value_or(res.nominal_k1_used.value_or(kDefaultNominalK1MaPerG));
    j["stability"] = {
        {"bias_tref_g", detail::across_runs_json(bias_pts, t.last_n, t.bias_spread_limit_ug * kGPerUg, "g")},
        {"sf_tref", detail::across_runs_json(sf_pts, t.last_n, t.sf_spread_limit_ppm * kPerPpm * k1,
                                             res.output_unit + "/g")}};
  }
  // What firmware will deliver with this fit, and what [acceptance] makes of it.
  j["firmware_rate"] = {{"window_s", o.rate_window_s}, {"deadband_c_per_min", o.rate_deadband_c_per_min}};
  std::vector<const db::DeviceRunSamples*> samples;
  for (const auto& r : tg.runs) samples.push_back(&r.samples);
  const auto fw = detail::firmware_figures(res, j, samples, o.temp_bin_width_c);
  j["firmware_residual"] = fw.json;
  if (pd.acceptance) {
    out.acceptance = acceptance_checks(fw.acceptance, *pd.acceptance);
    j["acceptance"] = {{"limits_from", "run " + std::to_string(pd.run_id) + " plan snapshot [acceptance]"},
                       {"overall", to_string(overall_of(out.acceptance))},
                       {"checks", to_json(out.acceptance)}};
  }
  out.json = std::move(j);
  out.ok = true;
  return out;
}

/// Store one device's fit and (when it is complete) its run parameters in one transaction,
/// then make the device's parameters follow its current fit (fit_lineage.hpp).
db::Status store(db::Database& db, DeviceFit& d, FitModel model, const std::string& version, const std::string& key) {
  if (auto s = db.begin(); !s) return s;
  auto undo = [&](const db::Error& e) {
    (void)db.rollback();
    return std::unexpected(e);
  };
  db::NewFit nf;
  nf.model = std::string(to_string(model));
  nf.result_json = d.json.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  nf.software_version = version;
  nf.device_id = d.device_id;
  nf.request_key = key;
  nf.incomplete = d.incomplete;
  auto id = db::insert_fit(db, nf, d.run_ids);
  if (!id) return undo(id.error());
  for (auto& p : d.run_parameters) p.fit_id = id.value();
  // An incomplete fit never feeds the trend (unless pinned, which applies it then).
  if (!d.incomplete)
    if (auto s = replace_fit_parameters(db, d.device_id, d.run_ids, d.run_parameters); !s) return undo(s.error());
  if (auto s = db.commit(); !s) return undo(s.error());
  d.fit_id = id.value();
  d.json["fit_id"] = id.value();
  return apply_current_fit_parameters(db, d.device_id);
}

}  // namespace

bool FitJobResult::all_ok() const {
  if (failure != FitJobFailure::none) return false;
  for (const auto& d : devices)
    if (!d.ok) return false;
  return true;
}

FitJobResult run_fit_job(db::Database& db, const FitJobRequest& req) {
  const std::string file = db.path().string();
  if (req.run_id.has_value() == req.device_serial.has_value())
    return fail(FitJobFailure::bad_input, "give exactly one of --run ID or --device SN");
  for (auto [name, v] : {std::pair{"--bias-order", req.bias_order}, std::pair{"--sf-order", req.sf_order}})
    if (v && (*v < 0 || *v > 5)) return fail(FitJobFailure::bad_input, std::string(name) + " must be within 0..5");
  const bool bias_only = req.model == FitModel::bias;
  if (req.sf_order && !req.bias_order)
    return fail(FitJobFailure::bad_input, "--sf-order needs --bias-order too (fixed orders are given together)");
  if (req.bias_order && !req.sf_order && !bias_only)
    return fail(FitJobFailure::bad_input, "--bias-order needs --sf-order too (except with --model bias)");

  std::vector<Target> targets;
  if (req.run_id) {
    auto all = db::read_run_fit_samples(db, *req.run_id);
    if (!all)
      return fail(kind_of(all.error()), all.error().message);
    auto devs = db::fit_devices_of_run(db, *req.run_id);
    if (!devs) return fail(FitJobFailure::runtime, devs.error().message);
    auto run = db::find_run(db, *req.run_id);
    if (!run) return fail(FitJobFailure::runtime, run.error().message);
    auto source = db::run_source(db, *req.run_id);
    if (!source) return fail(FitJobFailure::runtime, source.error().message);
    if (!run_usable(run.value().status, source.value()) && !req.allow_incomplete)
      return fail(FitJobFailure::bad_input, file + ": " + unusable_run_reason(*req.run_id, run.value().status));
    std::size_t total = 0;
    for (const auto& [id, s] : all.value()) total += s.samples.size();
    if (devs.value().empty() || total == 0)
      return fail(FitJobFailure::bad_input,
                  file + ": run " + std::to_string(*req.run_id) + " has no samples" +
                      (devs.value().empty() ? " (no devices registered)" : " with a temperature"));
    for (const auto& d : devs.value()) {
      Target t{d.device_id, d.serial, {}, {}};
      t.runs.push_back({*req.run_id, run.value().guid, run.value().started_at_utc, run.value().status, source.value(),
                        all.value()[d.device_id]});
      targets.push_back(std::move(t));
    }
  } else {
    auto dev = db::find_device(db, *req.device_serial);
    if (!dev)
      return fail(kind_of(dev.error()), dev.error().message);
    auto runs = db::fit_runs_of_device(db, dev.value().id);
    if (!runs) return fail(FitJobFailure::runtime, runs.error().message);
    Target t{dev.value().id, dev.value().serial, {}, {}};
    for (const auto& r : runs.value()) {
      const std::string id = "run " + std::to_string(r.run_id);
      if (r.sample_count == 0) {
        t.skipped.push_back(id + ": no samples of this device");
      } else if (!run_usable(r.status, r.source) && !req.allow_incomplete) {
        t.skipped.push_back(id + ": status " + std::string(db::to_string(r.status)) +
                            " (only completed or imported runs; --allow-incomplete to use it)");
      } else {
        auto s = db::read_device_fit_samples(db, r.run_id, dev.value().id);
        if (!s) return fail(kind_of(s.error()), s.error().message);
        t.runs.push_back({r.run_id, r.guid, r.started_at_utc, r.status, r.source, std::move(s.value())});
      }
    }
    if (t.runs.empty()) {
      std::string why;
      for (const auto& s : t.skipped) why += "; " + s;
      return fail(FitJobFailure::bad_input,
                  file + ": device " + t.serial + " has no completed or imported run with samples" + why);
    }
    targets.push_back(std::move(t));
  }
  const std::size_t n_runs = targets.front().runs.size();
  if (req.order_select == OrderSelect::cv && !req.bias_order && n_runs < 3)
    return fail(FitJobFailure::bad_input,
                "--order-select cv needs at least 3 runs of a device, got " + std::to_string(n_runs) +
                    (req.run_id ? " (--run fits one run: use --device SN over several runs, or bic)" : ""));

  const PlanDefaults pd = plan_defaults(db, targets.front().runs.front().run_id);
  const FitModel model = model_for(req, pd);
  const std::string version = req.software_version.empty() ? std::string(ats_software_version()) : req.software_version;
  FitJobResult out;
  for (const Target& t : targets) {
    const DeviceOptions dopt = device_options(db, t, req, pd);
    // The nominal K1 enters the key as asked (--nominal-k1, else automatic), not as found:
    // the automatic one follows the device's newest fit, which this very fit becomes.
    fit::FitOptions keyed = dopt.options;
    keyed.nominal_k1_per_g = req.nominal_k1_per_g;
    const std::string key = request_key(lineage_of(t), to_string(model), keyed, version);
    auto stored = db::find_fit_by_request(db, t.device_id, key);
    if (!stored) return fail(FitJobFailure::runtime, stored.error().message);
    DeviceFit d = stored.value() ? reused_fit(t, *stored.value()) : fit_device(t, req, pd, dopt);
    if (d.ok && !d.reused) {
      if (auto s = store(db, d, model, version, key); !s)
        return fail(FitJobFailure::runtime, "storing the fit of " + d.serial + ": " + s.error().message);
    }
    if (d.ok && d.reused && d.json.contains("acceptance"))
      d.acceptance = checks_from_json(d.json["acceptance"].value("checks", nlohmann::json::array()));
    if (d.ok) {
      auto cur = db::current_fit(db, d.device_id);
      if (!cur) return fail(FitJobFailure::runtime, cur.error().message);
      d.current = cur.value();
    }
    out.devices.push_back(std::move(d));
  }
  return out;
}

}  // namespace ats::station
