// sync_spec.hpp — which tables and columns `ats sync` carries from a station's SQLite
// store to the central store: the one list the sync reads, writes and compares by.
//
// A column has the same name on both sides. Its type says how it travels:
//   integer, real (IEEE double, exact: shortest round-trip text), text, uuid (text on the
//   station, uuid centrally), blob (bytea),
//   timestamp (station: UTC ISO-8601 text; central: timestamptz, read back with ats_iso()).
// `maps_to` names the table whose STATION id the column holds (runs.station_id →
// "stations"): the sync writes the central id of the same station / lot / device / run /
// fit instead. Ids themselves are never carried: the central store numbers its rows.
//
// A new column on both schemas is one line here (plus the central migration adding it).
// The test sync_spec_test fails when the station schema has a column or table that is
// neither carried nor listed in not_carried() with the reason, and when a carried
// column is missing from the central schema.
#pragma once

#include <span>
#include <string>
#include <string_view>

namespace ats::db::central {

enum class ColumnType { integer, real, text, uuid, blob, timestamp };

struct SyncColumn {
  std::string_view name;
  ColumnType type;
  std::string_view maps_to = {};  ///< table whose station id this column holds; "" = a plain value
};

struct SyncTable {
  std::string_view name;
  std::span<const SyncColumn> columns;
};

/// A station column (or, with column "*", a whole table) the sync leaves behind, and why.
struct NotCarried {
  std::string_view table;
  std::string_view column;  ///< "*" = the whole table
  std::string_view reason;
};

/// Every carried table: stations, lots, devices, runs, run_devices, samples, chamber_log,
/// events, fits, fit_runs, coefficient_sets, run_parameters.
std::span<const SyncTable> sync_tables();
/// The carried table `name`. Throws std::out_of_range for a name not in sync_tables()
/// (a programmer error: the sync only asks for its own tables).
const SyncTable& sync_table(std::string_view name);
/// What is deliberately not carried (ids, local bookkeeping, local creation times).
std::span<const NotCarried> not_carried();

/// "a, b, c" of the table's columns, optionally each prefixed ("r." → "r.a, r.b").
std::string column_list(const SyncTable& table, std::string_view prefix = {});

}  // namespace ats::db::central
