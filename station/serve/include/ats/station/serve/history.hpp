// history.hpp — the station's past as the history, device and compare pages show it,
// read from the database (JSON for the page's script).
//
// Runs list: newest first, filtered by
//   status   one of running, completed, aborted, interrupted ("" = any);
//   plan     text found in the plan's file name or path;
//   serial   text found in the serial of one of the run's devices;
//   lot      text found in the lot of one of the run's devices;
//   from/to  UTC dates YYYY-MM-DD, both included;
// each row with its devices, lots, sample count and the station's verdicts (counted
// from the verdict events: pass / fail / inconclusive).
//
// Device page: the device, its runs (with its verdict in each), its current fit (the
// one export and the reports use: db::current_fit, pins included), its trend of bias and scale factor at T_ref
// (run_parameters bias_tref_g, sf_tref, as stored by `ats fit`) and its exported
// coefficient sets.
//
// Compare: two runs of one device side by side — every fitted per-run parameter of
// the device in both (value, σ, difference A − B and its significance
// |A − B| / √(σA² + σB²)), the station's verdicts, and the output at θ0 against
// temperature in bins of 1 °C (mean per bin, mA) for both runs and their difference
// (µA): where the unit changed between the two runs.
#pragma once

#include "ats/db/database.hpp"
#include "ats/db/records.hpp"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>

namespace ats::station::serve {

struct RunFilter {
  std::string status, plan, serial, lot;
  std::string from_date, to_date;  ///< "YYYY-MM-DD" or ""
  int limit = 200;                 ///< 1…1000
};

/// Fails with invalid_argument naming the filter ("status 'x': expected one of …",
/// "from '2026-13-01': expected a date YYYY-MM-DD").
[[nodiscard]] db::Result<nlohmann::json> list_runs_json(db::Database& db, const RunFilter& filter);

/// not_found ("device SN not found") for an unknown serial.
[[nodiscard]] db::Result<nlohmann::json> device_json(db::Database& db, const std::string& serial);

/// not_found for an unknown serial or a run the device was not in.
[[nodiscard]] db::Result<nlohmann::json> compare_json(db::Database& db, const std::string& serial, db::RowId run_a,
                                                      db::RowId run_b);

/// The fit as the device page shows it: id, model, created_at, t_ref_c, temp_range_c,
/// temperature_source, residual_rms_ug, the runs it used and its coefficients
/// (bias b_k, K1_ref, s_k, τ, h: name, status, value, sigma, unit, reason).
nlohmann::json fit_summary_json(const db::FitRecord& fit);

}  // namespace ats::station::serve
