// trend.hpp — series of one per-run parameter (run_parameters) by device, lot,
// station or over the whole store, for `ats trend` and the trend report.
//
// The rows are what the view v_parameter_series holds (schema v3), read with
// index-backed SQL instead of the view so a device or lot query on 10 000 runs
// answers in milliseconds. Order: started_at, then run id (the order of the I-MR
// chart). Statistics are NOT computed here (ats::fit::spc does that); the
// views v_parameter_moving_range, v_device_parameter_imr, v_lot_parameter_summary
// and v_station_parameter_summary give the same numbers in plain SQL.
#pragma once

#include "ats/db/database.hpp"
#include "ats/db/records.hpp"

#include <optional>
#include <string>
#include <vector>

namespace ats::db {

/// What a trend query selects.
enum class TrendScope {
  device,   ///< key = device serial
  lot,      ///< key = lot name
  station,  ///< key = station name
  all,      ///< every device (key ignored), e.g. for lot/station comparisons
};

struct TrendQuery {
  TrendScope scope = TrendScope::device;
  std::string key;        ///< serial / lot / station name (unused for `all`)
  std::string parameter;  ///< run_parameters.name, e.g. "bias_tref_g"
  /// Only runs with started_at >= since (ISO-8601 text compare, so "2026-11-01"
  /// means from that day on, UTC). nullopt = all runs.
  std::optional<std::string> since_utc;
  /// Narrow an `all`/lot/station query further (empty = no filter).
  std::string lot_filter;
  std::string station_filter;
};

/// One run × device value of the parameter (a row of v_parameter_series).
struct TrendPoint {
  RowId run_id = 0;
  std::string guid;
  RowId device_id = 0;
  std::string serial;
  std::string model;     ///< devices.model ('' if unknown)
  std::string lot;       ///< '' when the device has no lot
  std::string station;   ///< '' when the run has no station
  std::string started_at_utc;
  double value = 0.0;                ///< in `unit`
  std::optional<double> sigma;       ///< 1σ, same unit; nullopt if unknown
  std::string unit;
  /// 1 = the device's first returned run with this parameter (counted within
  /// the query, so with since_utc it restarts at the first run on/after it).
  int device_run_index = 0;
};

/// The series of `q.parameter` for the selection, ordered by started_at, run id.
/// Fails with:
///   not_found        — the device / lot / station does not exist (message names it);
///   not_found        — the selection has no value of that parameter; the message
///                      lists the parameters it does have ("available: a, b, c");
///   invalid_argument — empty parameter, or empty key for a device/lot/station scope;
///   internal         — SQLite failure.
/// An existing selection with no runs after since_utc returns an empty vector.
[[nodiscard]] Result<std::vector<TrendPoint>> parameter_series(Database& db, const TrendQuery& q);

/// Distinct parameter names stored for the selection (q.parameter ignored),
/// sorted. Same not_found rules for the key as parameter_series.
[[nodiscard]] Result<std::vector<std::string>> available_parameters(Database& db, const TrendQuery& q);

/// The model of a device (devices.model), not_found if the serial is unknown.
[[nodiscard]] Result<std::string> device_model(Database& db, const std::string& serial);

}  // namespace ats::db
