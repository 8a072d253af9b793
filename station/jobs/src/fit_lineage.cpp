// fit_lineage.cpp — usable runs, request keys, current fit and its parameters (fit_lineage.hpp).
#include "ats/station/jobs/fit_lineage.hpp"

#include "ats/db/statement.hpp"
#include "ats/input/enum_names.hpp"

#include <nlohmann/json.hpp>

namespace ats::station {
namespace {

constexpr input::EnumNames<fit::OrderSelection, 3> kOrderSelection{{
    {fit::OrderSelection::bic, "bic"},
    {fit::OrderSelection::fixed, "fixed"},
    {fit::OrderSelection::cross_validation, "cv"},
}};
constexpr input::EnumNames<fit::LagMode, 3> kLagMode{{
    {fit::LagMode::auto_fit, "auto"},
    {fit::LagMode::off, "off"},
    {fit::LagMode::fixed, "fixed"},
}};
constexpr input::EnumNames<fit::RobustLoss, 3> kRobustLoss{{
    {fit::RobustLoss::none, "none"},
    {fit::RobustLoss::huber, "huber"},
    {fit::RobustLoss::cauchy, "cauchy"},
}};

/// Every FitOptions field: a new option must be added here, or two fits that differ in it
/// would count as the same.
nlohmann::json options_json(const fit::FitOptions& o) {
  return {{"t_ref_c", o.t_ref_c},
          {"max_bias_order", o.max_bias_order},
          {"max_sf_order", o.max_sf_order},
          {"order_selection", input::name_of(kOrderSelection, o.order_selection, "?")},
          {"bias_order", o.bias_order},
          {"sf_order", o.sf_order},
          {"cv_tolerance", o.cv_tolerance},
          {"lag", input::name_of(kLagMode, o.lag, "?")},
          {"tau_s", o.tau_s},
          {"tau_min_s", o.tau_min_s},
          {"tau_max_s", o.tau_max_s},
          {"hysteresis", o.hysteresis},
          {"hysteresis_rate_term", o.hysteresis_rate_term},
          {"rate_deadband_c_per_min", o.rate_deadband_c_per_min},
          {"rate_window_s", o.rate_window_s},
          {"k2_and_misalignment", o.k2_and_misalignment},
          {"robust_loss", input::name_of(kRobustLoss, o.robust_loss, "?")},
          {"robust_scale_ug", o.robust_scale_ug},
          {"outlier_weight_below", o.outlier_weight_below},
          {"nominal_k1_per_g", o.nominal_k1_per_g ? nlohmann::json(*o.nominal_k1_per_g) : nlohmann::json(nullptr)},
          {"rank_tolerance", o.rank_tolerance},
          {"min_branch_samples", o.min_branch_samples},
          {"min_transient_rate_c_per_min", o.min_transient_rate_c_per_min},
          {"temp_bin_width_c", o.temp_bin_width_c},
          {"temp_noise_c", o.temp_noise_c}};
}

// run_parameters names a fit owns, replaced as a set (fit_job.hpp lists them).
constexpr std::string_view kDeleteFitParameters =
    "DELETE FROM run_parameters WHERE run_id = ? AND device_id = ? AND (name LIKE 'bias\\_%' ESCAPE '\\' "
    "OR name LIKE 'sf\\_%' ESCAPE '\\' OR name IN ('tau_s', 'hysteresis_g', 'residual_rms_ug'))";
// (bias_instability_ug matches 'bias\_%'.)

}  // namespace

bool run_usable(db::RunStatus status, const std::string& source) {
  return status == db::RunStatus::completed || source == "import";
}

std::string unusable_run_reason(db::RowId run_id, db::RunStatus status) {
  return "run " + std::to_string(run_id) + " is " + std::string(db::to_string(status)) +
         ": a fit uses completed or imported runs only (--allow-incomplete fits it anyway; that fit is marked "
         "incomplete and `ats export` refuses it without --force)";
}

std::string request_key(const std::vector<LineageRun>& runs, std::string_view model, const fit::FitOptions& options,
                        std::string_view software_version) {
  nlohmann::json r = nlohmann::json::array();
  for (const auto& run : runs)
    r.push_back({{"run_id", run.run_id}, {"status", db::to_string(run.status)}, {"samples", run.samples}});
  return nlohmann::json{{"runs", r},
                        {"model", model},
                        {"options", options_json(options)},
                        {"software_version", software_version}}
      .dump();
}

db::Status apply_current_fit_parameters(db::Database& db, db::RowId device_id) {
  auto cur = db::current_fit(db, device_id);
  if (!cur) return std::unexpected(cur.error());
  if (!cur.value()) return {};
  const db::FitRecord& fit = cur.value()->fit;
  const auto doc = nlohmann::json::parse(fit.result_json, nullptr, false);
  if (doc.is_discarded() || !doc.is_object())
    return std::unexpected(db::Error{db::ErrorCode::invalid_argument,
                                     db.path().string() + ": fit " + std::to_string(fit.id) + ": result_json unreadable"});
  std::vector<db::RunParameter> rows;
  std::vector<db::RowId> runs;
  for (const auto& pr : doc.value("per_run", nlohmann::json::array())) {
    if (!pr.is_object() || !pr.contains("run_id") || !pr["run_id"].is_number_integer() || !pr.contains("parameters"))
      continue;  // a run whose own fit failed has no parameters: keep what it had
    const db::RowId run = pr["run_id"].get<db::RowId>();
    runs.push_back(run);
    for (const auto& [name, p] : pr["parameters"].items()) {
      if (!p.is_object() || !p.contains("value") || !p["value"].is_number()) continue;
      std::optional<double> sigma;
      if (p.contains("sigma") && p["sigma"].is_number()) sigma = p["sigma"].get<double>();
      rows.push_back({run, device_id, name, p["value"].get<double>(), sigma, p.value("unit", std::string()), fit.id});
    }
  }
  if (auto s = db.begin(); !s) return s;
  if (auto s = replace_fit_parameters(db, device_id, runs, rows); !s) {
    (void)db.rollback();
    return s;
  }
  if (auto s = db.commit(); !s) {
    (void)db.rollback();
    return s;
  }
  return {};
}

db::Status replace_fit_parameters(db::Database& db, db::RowId device_id, const std::vector<db::RowId>& runs,
                                  const std::vector<db::RunParameter>& rows) {
  auto del = db::Statement::prepare(db, kDeleteFitParameters);
  if (!del) return std::unexpected(del.error());
  for (db::RowId run : runs) {
    del.value().bind(1, run);
    del.value().bind(2, device_id);
    if (auto s = del.value().run(); !s) return s;
    del.value().reset();
  }
  return db::put_run_parameters(db, rows);
}

db::Status pin_current_fit(db::Database& db, db::RowId fit_id, std::string_view pinned_by) {
  if (auto s = db::pin_fit(db, fit_id, pinned_by); !s) return s;
  auto fit = db::find_fit(db, fit_id);
  if (!fit) return std::unexpected(fit.error());
  return apply_current_fit_parameters(db, *fit.value().device_id);
}

db::Result<bool> unpin_current_fit(db::Database& db, db::RowId device_id) {
  auto removed = db::unpin_fit(db, device_id);
  if (!removed) return removed;
  if (auto s = apply_current_fit_parameters(db, device_id); !s) return std::unexpected(s.error());
  return removed;
}

std::string describe_current_fit(const db::CurrentFit& c) {
  const std::string id = "fit " + std::to_string(c.fit.id);
  if (c.pinned) return id + " (pinned by " + c.pinned_by + " at " + c.pinned_at_utc + ")";
  return id + " (newest full-range fit of completed or imported runs)";
}

}  // namespace ats::station
