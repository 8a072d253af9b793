// cmd_fit.cpp — `ats fit`: fit the temperature model of devices from stored runs and store the fits.
//
//   ats fit --run ID | --device SN [--model M] [--bias-order N [--sf-order N]]
//           [--order-select bic|cv] [--t-ref C] [--temp-noise-c C] [--nominal-k1 MA_PER_G] [--allow-incomplete]
//           [--json] [--db FILE]
//   ats fit --pin FIT [--by NAME] [--db FILE]        make FIT its device's current fit
//   ats fit --unpin --device SN [--db FILE]          let the rule choose again
//
// Prints one table per device (or, with --json, an array of per-device objects:
// docs/fit-json.md). The same runs fitted with the same options give the stored fit back
// (said so, nothing stored). Exit codes: 0 every device fitted and stored (or found stored);
// 1 bad input (unknown run/device/fit, a run neither completed nor imported without
// --allow-incomplete, a run without samples, cv with < 3 runs, a device whose fit failed —
// the others are still stored); 2 usage; 3 the store could not be read/written.
#include "cli_common.hpp"
#include "command_registry.hpp"
#include "text_argument.hpp"
#include "json_output.hpp"

#include "ats/db/database.hpp"
#include "ats/db/fits.hpp"
#include "ats/db/repository.hpp"
#include "ats/fit/fit_types.hpp"
#include "ats/input/number_text.hpp"
#include "ats/station/jobs/fit_job.hpp"
#include "ats/station/jobs/fit_lineage.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

namespace {

using ats::station::DeviceFit;

struct FitArgs {
  std::string db_path;
  ats::db::RowId run_id = 0;
  std::string device;
  std::string model;
  int bias_order = -1, sf_order = -1;
  std::string order_select = "bic";
  double t_ref_c = NAN;
  double nominal_k1 = NAN;
  double temp_noise_c = NAN;
  bool json = false;
  bool allow_incomplete = false;
  ats::db::RowId pin = 0;
  bool unpin = false;
  std::string by;
};

std::string fmt(const char* f, double v) { return ats::input::number_text(f, v); }

// "value ± sigma unit" with value and sigma scaled to the display unit.
std::string coef_text(const ats::fit::Coefficient& c, double scale, const std::string& unit, const char* f = "%+.4g") {
  if (c.status != ats::fit::TermStatus::estimated || !c.value)
    return std::string(c.status == ats::fit::TermStatus::undetermined ? "undetermined" : "not modelled") +
           (c.reason.empty() ? "" : ": " + c.reason);
  std::string s = fmt(f, *c.value * scale);
  s += c.sigma ? " ± " + fmt("%.2g", *c.sigma * std::abs(scale)) : std::string(" (σ n/a)");
  return s + " " + unit;
}

std::string power_unit(const char* base, std::size_t k) {
  if (k == 0) return base;
  return std::string(base) + "/°C" + (k > 1 ? "^" + std::to_string(k) : "");
}

/// "firmware residual rms 6.1 µg, max 21 µg (blob format 2: K0, K1, h; format 1: 18.8 µg rms)".
std::string firmware_text(const nlohmann::json& fw) {
  if (!fw.is_object()) return "not computed";
  if (!fw.value("available", false)) return "none: " + fw.value("reason", std::string("?"));
  std::string terms;
  for (const auto& t : fw.value("terms", nlohmann::json::array())) terms += (terms.empty() ? "" : ", ") + t.get<std::string>();
  std::string s = "rms " + fmt("%.3g", fw.value("rms_ug", NAN)) + " µg, max " + fmt("%.3g", fw.value("max_abs_ug", NAN)) +
                  " µg (blob format " + std::to_string(fw.value("format_version", 0)) + ": " + terms;
  if (fw.contains("v2") && fw.contains("v1"))
    s += "; format 1 without them: rms " + fmt("%.3g", fw["v1"].value("rms_ug", NAN)) + " µg, max " +
         fmt("%.3g", fw["v1"].value("max_abs_ug", NAN)) + " µg";
  return s + ")";
}

void print_table(const DeviceFit& d) {
  const auto& r = d.result;
  std::string runs;
  for (auto id : d.run_ids) runs += (runs.empty() ? "" : ",") + std::to_string(id);
  std::cout << "device " << d.serial << "  fit " << (d.fit_id ? std::to_string(*d.fit_id) : "-") << "  runs " << runs
            << "  model " << d.json.value("fit_model", "") << (d.incomplete ? "  INCOMPLETE (not exported without --force)" : "")
            << "\n";
  if (d.reused)
    std::cout << "  stored        already fitted from these runs with these options (created "
              << d.created_at_utc << "): the stored fit, nothing new stored\n";
  std::printf("  data          %d readings, %d run(s), T = %s, T_ref %.1f °C, range %.1f … %.1f °C\n", r.n_samples,
              r.n_runs, r.temperature_source.c_str(), r.t_ref_c, r.temp_min_c, r.temp_max_c);
  std::string score = r.order_score ? fmt("%.6g", *r.order_score) : "-";
  if (r.order_method == "cv") score += " µg (held-out RMS)";
  const auto& order = d.json.contains("order") ? d.json["order"] : nlohmann::json::object();
  std::printf("  orders        bias %d, sf %d  (%s, score %s, %zu candidates)\n", r.bias_order, r.sf_order,
              r.order_method.c_str(), score.c_str(), order.value("candidates", nlohmann::json::array()).size());
  for (std::size_t k = 0; k < r.bias.size(); ++k)
    std::printf("  %-13s %s\n", r.bias[k].name.c_str(), coef_text(r.bias[k], 1e6, power_unit("µg", k)).c_str());
  if (r.scale_factor_determined) {
    std::printf("  %-13s %s\n", "K1_ref", coef_text(r.k1_ref, 1.0, r.output_unit + "/g", "%.7g").c_str());
    for (std::size_t k = 0; k < r.sf.size(); ++k)
      std::printf("  %-13s %s\n", r.sf[k].name.c_str(), coef_text(r.sf[k], 1e6, power_unit("ppm", k + 1)).c_str());
  } else {
    std::printf("  %-13s scale factor not determined: one orientation (bias in g uses nominal K1 = %.6g %s/g, %s)\n",
                "K1_ref", r.nominal_k1_used.value_or(NAN), r.output_unit.c_str(),
                d.json.value("nominal_k1_source", "").c_str());
  }
  std::printf("  %-13s %s\n", "tau", coef_text(r.tau_s, 1.0, "s", "%.4g").c_str());
  std::printf("  %-13s %s\n", "hysteresis h", coef_text(r.hysteresis_g, 1e6, "µg").c_str());
  std::printf("  %-13s %s\n", "firmware res.", firmware_text(d.json.value("firmware_residual", nlohmann::json())).c_str());
  std::printf("  %-13s rms %.3g µg, max %.3g µg, σ %.3g µg (full model, not all of it in firmware)\n", "model resid.",
              r.residual_rms_ug, r.residual_max_ug, r.residual_sigma_ug);
  const auto& robust = d.json.contains("robust") ? d.json["robust"] : nlohmann::json::object();
  std::printf("  %-13s %zu (robust loss %s)\n", "outliers", robust.value("outliers", nlohmann::json::array()).size(),
              r.robust_loss.c_str());
  for (const auto& c : d.acceptance)
    std::printf("  %-13s %s %s: %s\n", "acceptance", c.name.c_str(), ats::station::to_string(c.status).c_str(),
                c.detail.c_str());
  for (const auto* u : r.undetermined()) std::printf("  %-13s %s: %s\n", "undetermined", u->name.c_str(), u->reason.c_str());
  for (const auto& pr : d.json["per_run"]) {
    std::string line = "run " + std::to_string(pr["run_id"].get<long long>()) + ": ";
    if (pr.contains("error")) {
      line += "per-run fit failed: " + pr["error"].get<std::string>();
    } else {
      const auto& p = pr["parameters"];
      if (p.contains("bias_tref_g")) line += "b0 " + fmt("%+.2f", p["bias_tref_g"]["value"].get<double>() * 1e6) + " µg";
      if (p.contains("sf_tref")) line += ", K1 " + fmt("%.7g", p["sf_tref"]["value"].get<double>());
      if (p.contains("bias_instability_ug"))
        line += ", bias instability " + fmt("%.3g", p["bias_instability_ug"]["value"].get<double>()) + " µg";
      else if (pr.contains("bias_instability_reason"))
        line += ", no bias instability (" + pr["bias_instability_reason"].get<std::string>() + ")";
    }
    std::printf("  %-13s %s\n", "per run", line.c_str());
  }
  if (d.json.contains("stability")) {
    const auto& b = d.json["stability"]["bias_tref_g"];
    std::printf("  %-13s bias run-to-run σ %.3g µg over %d runs", "stability",
                b["run_to_run"]["std_dev"].get<double>() * 1e6, b["run_to_run"]["n"].get<int>());
    if (b["drift_per_run"]["valid"].get<bool>())
      std::printf(", drift %+.3g ± %.2g µg/run", b["drift_per_run"]["slope"].get<double>() * 1e6,
                  b["drift_per_run"]["slope_sigma"].get<double>() * 1e6);
    std::printf(", training %s\n", b["training"]["settled"].get<bool>() ? "settled" : "not settled");
  }
  for (const auto& s : d.skipped) std::printf("  %-13s %s\n", "skipped", s.c_str());
  if (d.current) std::printf("  %-13s %s\n", "current", ats::station::describe_current_fit(*d.current).c_str());
}

int run_pin(const FitArgs& a, ats::db::Database& store) {
  namespace db = ats::db;
  if (a.pin > 0) {
    auto f = db::find_fit(store, a.pin);
    if (!f) {
      std::cerr << "ats fit: --pin " << a.pin << ": " << f.error().message << "\n";
      return f.error().code == db::ErrorCode::not_found ? ats::app::kExitBadInput : ats::app::kExitRuntime;
    }
    if (auto s = ats::station::pin_current_fit(store, a.pin, ats::app::person_or_login(a.by)); !s) {
      std::cerr << "ats fit: --pin " << a.pin << ": " << s.error().message << "\n";
      return s.error().code == db::ErrorCode::invalid_argument ? ats::app::kExitBadInput : ats::app::kExitRuntime;
    }
    auto dev = db::find_device(store, *f.value().device_id);
    std::cout << "ats fit: fit " << a.pin << " is now the current fit of "
              << (dev ? dev.value().serial : "device " + std::to_string(*f.value().device_id))
              << (f.value().incomplete ? " (an incomplete fit: `ats export` still needs --force)" : "") << "\n";
    return ats::app::kExitOk;
  }
  auto dev = db::find_device(store, a.device);
  if (!dev) {
    std::cerr << "ats fit: --unpin: " << dev.error().message << "\n";
    return dev.error().code == db::ErrorCode::not_found ? ats::app::kExitBadInput : ats::app::kExitRuntime;
  }
  auto removed = ats::station::unpin_current_fit(store, dev.value().id);
  if (!removed) {
    std::cerr << "ats fit: --unpin: " << removed.error().message << "\n";
    return ats::app::kExitRuntime;
  }
  auto cur = db::current_fit(store, dev.value().id);
  std::cout << "ats fit: " << a.device << (removed.value() ? ": pin removed" : ": had no pinned fit") << "; current: "
            << (cur && cur.value() ? ats::station::describe_current_fit(*cur.value()) : std::string("none")) << "\n";
  return ats::app::kExitOk;
}

int run_fit(const FitArgs& a) {
  ats::station::FitJobRequest req;
  if (a.run_id > 0) req.run_id = a.run_id;
  if (!a.device.empty()) req.device_serial = a.device;
  if (!a.model.empty()) {
    req.model = ats::station::parse_fit_model(a.model);
    if (!req.model) {
      std::cerr << "ats fit: --model '" << a.model << "': expected one of " << ats::station::fit_model_names() << "\n";
      return ats::app::kExitBadInput;
    }
  }
  if (a.bias_order >= 0) req.bias_order = a.bias_order;
  if (a.sf_order >= 0) req.sf_order = a.sf_order;
  req.order_select = a.order_select == "cv" ? ats::station::OrderSelect::cv : ats::station::OrderSelect::bic;
  if (std::isfinite(a.t_ref_c)) req.t_ref_c = a.t_ref_c;
  if (std::isfinite(a.nominal_k1)) req.nominal_k1_per_g = a.nominal_k1;
  req.allow_incomplete = a.allow_incomplete;
  if (std::isfinite(a.temp_noise_c)) req.temp_noise_c = a.temp_noise_c;

  auto db = ats::app::open_existing_store("fit", ats::app::database_path(a.db_path), false);
  if (!db) return db.error();
  if (a.pin > 0 || a.unpin) return run_pin(a, db.value());
  const auto res = ats::station::run_fit_job(db.value(), req);
  if (res.failure != ats::station::FitJobFailure::none) {
    std::cerr << "ats fit: " << res.message << "\n";
    return res.failure == ats::station::FitJobFailure::bad_input ? ats::app::kExitBadInput : ats::app::kExitRuntime;
  }
  if (a.json) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& d : res.devices)
      out.push_back(d.ok ? d.json : nlohmann::json{{"device_serial", d.serial}, {"device_id", d.device_id},
                                                     {"error", d.error}});
    std::cout << ats::app::json_text(out, 1) << "\n";
  } else {
    for (const auto& d : res.devices)
      if (d.ok) print_table(d);
  }
  for (const auto& d : res.devices)
    if (!d.ok) std::cerr << "ats fit: " << d.error << " (nothing stored for this device)\n";
  return res.all_ok() ? ats::app::kExitOk : ats::app::kExitBadInput;
}

}  // namespace

ATS_REGISTER_COMMAND("fit", 50, [](CLI::App& app) {
  auto* sub = app.add_subcommand("fit", "Fit the temperature model of devices from stored runs and store the fits");
  auto a = std::make_shared<FitArgs>();
  auto* run = sub->add_option("--run", a->run_id, "fit every device of this run (runs.id)")->check(ats::app::row_id("run"));
  auto* dev = sub->add_option("--device", a->device, "fit this device (serial) over all its completed/imported runs")
      ->check(ats::app::text_argument());
  run->excludes(dev);
  sub->add_option("--model", a->model,
                  "terms: " + ats::station::fit_model_names() +
                      " (default: from the plan's [fit] use_lag/use_hysteresis, else bias_sf_lag_hyst)");
  sub->add_option("--bias-order", a->bias_order, "fix the bias polynomial order n (0..5)")->check(CLI::Range(0, 5));
  sub->add_option("--sf-order", a->sf_order, "fix the scale-factor polynomial order m (0..5)")->check(CLI::Range(0, 5));
  sub->add_option("--order-select", a->order_select, "automatic orders: bic (default) or cv (leave-one-run-out, ≥ 3 runs)")
      ->check(CLI::IsMember({"bic", "cv"}));
  sub->add_option("--t-ref", a->t_ref_c, "reference temperature T_ref, °C (default: plan [fit] t_ref_c, else 25)");
  sub->add_option("--temp-noise-c", a->temp_noise_c,
                  "noise of each temperature reading, °C rms, 0…10, propagated into the σ (default: plan [fit] temp_noise_c, else 0.01)")
      ->check(CLI::Range(0.0, 10.0));
  sub->add_option("--nominal-k1", a->nominal_k1,
                  "K1 for devices read at one orientation, mA/g (default: the device's last fitted K1_ref, else 1.3)");
  sub->add_flag("--allow-incomplete", a->allow_incomplete,
                "also fit runs that are not completed (running, aborted, interrupted); the fit is marked "
                "incomplete and `ats export` refuses it without --force");
  auto* pin = sub->add_option("--pin", a->pin, "make fit FIT (fits.id) its device's current fit (export, reports, trend)")
                  ->check(CLI::PositiveNumber);
  auto* unpin = sub->add_flag("--unpin", a->unpin, "with --device SN: remove its pin (the rule chooses the current fit)");
  auto* by = sub->add_option("--by", a->by, "with --pin: who pins (default: the login name)");
  sub->add_flag("--json", a->json, "print the fits as JSON (docs/fit-json.md)");
  sub->add_option("--db", a->db_path, "database file (default: $ATS_DB, else out/ats.db)");
  pin->excludes(run)->excludes(dev)->excludes(unpin);
  by->needs(pin);
  ats::app::set_run(sub, [a] {
    if (a->unpin && a->device.empty()) {
      std::cerr << "ats fit: --unpin needs --device SN\n";
      return ats::app::kExitUsage;
    }
    if (a->pin == 0 && !a->unpin && (a->run_id > 0) == !a->device.empty()) {
      std::cerr << "ats fit: give exactly one of --run ID or --device SN (or --pin FIT)\n";
      return ats::app::kExitUsage;
    }
    return run_fit(*a);
  });
});
