// fits.hpp — fits, the runs they came from, exported coefficient sets, and the
// per-run parameter table the trend views read.
//
// Same conventions as repository.hpp: free functions on one Database, each
// atomic, failures as values naming the file and table.
#pragma once

#include "ats/db/database.hpp"
#include "ats/db/records.hpp"

#include <optional>
#include <span>
#include <string_view>
#include <vector>

namespace ats::db {

/// Store a fit and link it to the runs it used (fit_runs), in one transaction.
/// NewFit::device_id names the device it describes (not_found if unknown); the calibrated
/// range columns are taken from result_json's "temp_range_c" (NULL when it has none).
/// invalid_argument if result_json is not valid JSON, model is empty or
/// run_ids is empty; not_found if a run does not exist. Returns fits.id.
[[nodiscard]] Result<RowId> insert_fit(Database& db, const NewFit& fit, std::span<const RowId> run_ids);
[[nodiscard]] Result<FitRecord> find_fit(Database& db, RowId fit_id);  ///< not_found if none
/// Fits of one device (fits.device_id), oldest first (ascending id).
[[nodiscard]] Result<std::vector<FitRecord>> fits_for_device(Database& db, RowId device_id);
/// Runs a fit was made from, ascending id.
[[nodiscard]] Result<std::vector<RowId>> fit_run_ids(Database& db, RowId fit_id);

/// The newest fit of `device_id` with exactly this request_key (see schema v5), or nullopt:
/// the same runs fitted with the same options again.
[[nodiscard]] Result<std::optional<FitRecord>> find_fit_by_request(Database& db, RowId device_id,
                                                                   std::string_view request_key);

/// A device's current fit, the one `ats export`, the reports and `ats trend` use: the fit
/// pinned with `ats fit --pin` (table fit_pins), else choose_current_fit() of its fits.
struct CurrentFit {
  FitRecord fit;
  bool pinned = false;  ///< chosen by `ats fit --pin`
  std::string pinned_at_utc, pinned_by;  ///< when pinned
};
/// Two fits of the same profile differ in calibrated range by tenths of a degree, a fit of
/// half the profile by tens of degrees: ranges within this of the widest are "full range".
inline constexpr double kFullRangeToleranceC = 2.0;
/// The rule (docs/fit-json.md "Lineage"), over one device's fits: among the complete ones
/// (incomplete false) with a calibrated range (temp_min_c, temp_max_c), those whose range is
/// at least the widest minus kFullRangeToleranceC; of those the newest: the last in
/// `fits`, which is oldest first (as fits_for_device() gives them). nullopt when no fit
/// qualifies. The one place the rule is written (SQLite and the central
/// store's reader both call it).
std::optional<FitRecord> choose_current_fit(std::span<const FitRecord> fits);
/// nullopt when the device has no fit the rule can choose and none is pinned.
[[nodiscard]] Result<std::optional<CurrentFit>> current_fit(Database& db, RowId device_id);
/// Make `fit_id` its device's current fit, replacing an earlier pin (pinned_at = now).
/// not_found: no such fit; invalid_argument: the fit has no device_id.
[[nodiscard]] Status pin_fit(Database& db, RowId fit_id, std::string_view pinned_by);
/// Remove the device's pin (the rule chooses again); false when there was none.
[[nodiscard]] Result<bool> unpin_fit(Database& db, RowId device_id);

/// Store an exported coefficient blob of one device from one fit.
/// not_found if the fit or device does not exist. Returns coefficient_sets.id.
[[nodiscard]] Result<RowId> insert_coefficient_set(Database& db, const NewCoefficientSet& set);
/// Coefficient sets of a device, oldest export first.
[[nodiscard]] Result<std::vector<CoefficientSetRecord>> coefficient_sets_for_device(Database& db,
                                                                                    RowId device_id);

/// Insert or replace parameters keyed on (run_id, device_id, name), all in one
/// transaction (all or none). not_found if a run/device/fit does not exist.
[[nodiscard]] Status put_run_parameters(Database& db, std::span<const RunParameter> parameters);
/// Parameters of a run, by device id then name.
[[nodiscard]] Result<std::vector<RunParameter>> run_parameters_for_run(Database& db, RowId run_id);
/// History of one parameter of one device over its runs, oldest run first.
[[nodiscard]] Result<std::vector<RunParameter>> parameter_history(Database& db, RowId device_id,
                                                                  std::string_view name);

}  // namespace ats::db
