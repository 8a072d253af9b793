// fits.hpp — fits, the runs they came from, exported coefficient sets, and the
// per-run parameter table the trend views read.
//
// Same conventions as repository.hpp: free functions on one Database, each
// atomic, failures as values naming the file and table.
#pragma once

#include "ats/db/database.hpp"
#include "ats/db/records.hpp"

#include <span>
#include <string_view>
#include <vector>

namespace ats::db {

/// Store a fit and link it to the runs it used (fit_runs), in one transaction.
/// NewFit::device_id names the device it describes (not_found if unknown).
/// invalid_argument if result_json is not valid JSON, model is empty or
/// run_ids is empty; not_found if a run does not exist. Returns fits.id.
[[nodiscard]] Result<RowId> insert_fit(Database& db, const NewFit& fit, std::span<const RowId> run_ids);
[[nodiscard]] Result<FitRecord> find_fit(Database& db, RowId fit_id);  ///< not_found if none
/// Fits of one device (fits.device_id), oldest first (ascending id).
[[nodiscard]] Result<std::vector<FitRecord>> fits_for_device(Database& db, RowId device_id);
/// Runs a fit was made from, ascending id.
[[nodiscard]] Result<std::vector<RowId>> fit_run_ids(Database& db, RowId fit_id);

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
