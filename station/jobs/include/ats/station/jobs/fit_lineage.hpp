// fit_lineage.hpp — which runs a fit may use, when a fit is "the same" as a stored one,
// and which fit is a device's current one (docs/fit-json.md "Lineage").
//
//   usable run     status completed, or imported (runs.source = 'import'); any other run
//                  (running, aborted, interrupted) only with --allow-incomplete, and the
//                  fit is then stored with fits.incomplete = 1: never current by the rule,
//                  never exported without `ats export --force`.
//   same fit       fits.request_key equal: the same runs (id, status and the device's
//                  sample count at fitting time), the same model and FitOptions (the nominal
//                  K1 as asked: --nominal-k1, else automatic), the same software version.
//                  `ats fit` then returns the stored fit.
//   current fit    db::current_fit() (db::choose_current_fit()): the pinned fit, else the newest
//                  full-range complete fit. The device's run_parameters (the trend's
//                  source) follow it: for every run the current fit used, the rows are that
//                  fit's per-run parameters (fit JSON "per_run"); runs it did not use keep
//                  what the last complete fit that used them stored.
#pragma once

#include "ats/db/database.hpp"
#include "ats/db/fits.hpp"
#include "ats/db/records.hpp"
#include "ats/fit/fit_types.hpp"

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ats::station {

/// A run as the fit sees it when choosing its data.
struct LineageRun {
  db::RowId run_id = 0;
  db::RunStatus status = db::RunStatus::running;
  std::string source;  ///< "station" or "import"
  std::int64_t samples = 0;  ///< the device's samples used from it
};

/// Completed or imported.
bool run_usable(db::RunStatus status, const std::string& source);

/// "run 3 is aborted: a fit uses completed or imported runs only (…)" for a run that is not
/// usable (the --run refusal and the --device skip reason).
std::string unusable_run_reason(db::RowId run_id, db::RunStatus status);

/// Canonical JSON text of what a fit is made from (see the file comment): runs in the order
/// given, the model name, every field of FitOptions, the software version.
std::string request_key(const std::vector<LineageRun>& runs, std::string_view model, const fit::FitOptions& options,
                        std::string_view software_version);

/// Replace, for each of `runs`, the device's run_parameters a fit owns (bias_*, sf_*, tau_s,
/// hysteresis_g, residual_rms_ug) by `rows`. No transaction of its own: the caller's.
[[nodiscard]] db::Status replace_fit_parameters(db::Database& db, db::RowId device_id, const std::vector<db::RowId>& runs,
                                                const std::vector<db::RunParameter>& rows);

/// Rewrite the device's run_parameters from its current fit's per-run parameters (one
/// transaction); nothing when the device has no current fit. Fails with the store's error,
/// or invalid_argument when the current fit's JSON cannot be read.
[[nodiscard]] db::Status apply_current_fit_parameters(db::Database& db, db::RowId device_id);

/// Pin `fit_id` as its device's current fit (`ats fit --pin`) and make its parameters the
/// device's run_parameters. Fails like db::pin_fit (not_found: no such fit).
[[nodiscard]] db::Status pin_current_fit(db::Database& db, db::RowId fit_id, std::string_view pinned_by);
/// Remove the device's pin (`ats fit --unpin`); the rule chooses again and the parameters
/// follow. Returns whether there was a pin.
[[nodiscard]] db::Result<bool> unpin_current_fit(db::Database& db, db::RowId device_id);

/// "fit 7 (pinned by alice at …)" / "fit 7 (newest full-range fit of completed runs)".
std::string describe_current_fit(const db::CurrentFit& current);

}  // namespace ats::station
