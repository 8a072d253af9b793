// device_report.hpp — `ats report --device SN`: one unit's history in one offline HTML file.
//
// Sections:
//  1. Device: serial, model, lot; the runs it took part in (id, GUID, station, status,
//     start/end, the station's stored verdict for this unit).
//  2. Parameters over runs: one chart per run_parameters name (bias_tref_g, sf_tref,
//     bias_b1_g_per_c, …, tau_s, residual_rms_ug, …) with value and value ± 1σ against
//     the device's run number (1 = its first run with that parameter); values stored in
//     g (unit "g", "g/°C^k", …) are drawn in µg (µg/°C^k) so they read without exponents.
//  3. Run-to-run repeatability per parameter (fit::run_to_run): runs, mean, sample
//     standard deviation over all runs and over the last N runs (training settles when
//     that stays small), mean per-run σ, drift per run (fit::drift, ≥ 3 runs); for a
//     scale factor (unit "…/g") the standard deviations also in ppm of the mean.
//  4. Current coefficients: the device's current fit (db::current_fit: pinned, else the newest
//     full-range complete fit — the one `ats export` exports; fits.result_json), every
//     coefficient with σ, status and reason, and the runs it used.
//  5. Exported coefficient sets (coefficient_sets): id, fit, format, size, CRC-32,
//     who/when, file written.
#pragma once

#include "ats/db/database.hpp"
#include "ats/db/store_reader.hpp"

#include <cstddef>
#include <string>
#include <string_view>

namespace ats::reports {

struct DeviceReportOptions {
  /// N of "std-dev of the last N runs". 3 matches the plan's default [training] last_n.
  int repeatability_last_n = 3;
};

struct DeviceReport {
  std::string html;
  std::size_t charts = 0;
  std::size_t runs = 0;        ///< runs of the device
  std::size_t parameters = 0;  ///< distinct run_parameters names
};

/// Build the history report of the device `serial` from either store (a station's file
/// or the central store: db/store_reader.hpp). Fails with not_found ("device SN-1 not
/// found in <store>") for an unknown serial, or with the store's error.
[[nodiscard]] db::Result<DeviceReport> build_device_report(db::StoreReader& store, std::string_view serial,
                                                           const DeviceReportOptions& options = {});
/// The same from a station's SQLite store.
[[nodiscard]] db::Result<DeviceReport> build_device_report(db::Database& db, std::string_view serial,
                                                           const DeviceReportOptions& options = {});

}  // namespace ats::reports
