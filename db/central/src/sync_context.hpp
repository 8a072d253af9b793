// sync_context.hpp — state one sync carries through its phases, and the helpers the
// phases share (internal to the sync: sync.cpp, sync_shared.cpp, sync_runs.cpp,
// sync_derived.cpp).
#pragma once

#include "ats/db/central/sync.hpp"
#include "ats/db/statement.hpp"
#include "sync_rows.hpp"

#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace ats::db::central::detail {

struct Context {
  db::Database& local;
  Connection& central;
  const SyncOptions& options;
  SyncReport& report;
  IdMaps maps;
  bool station_login = false;                 ///< the login is a station's (member of ats_station)
  std::optional<std::int64_t> login_station;  ///< its central station id
  std::set<std::int64_t> refused_devices;     ///< station device ids in conflict
  std::map<std::int64_t, std::string> station_names;  ///< station station id → name
  std::set<std::int64_t> central_runs;        ///< station run ids that are central now

  void refuse(std::string what, std::string key, std::string reason) {
    report.refusals.push_back({std::move(what), std::move(key), std::move(reason)});
  }
};

/// Errors that stop the whole sync; the others refuse one item and the sync goes on.
inline bool stops_sync(const Error& e) {
  return e.code == ErrorCode::connection || e.code == ErrorCode::auth || e.code == ErrorCode::schema ||
         e.code == ErrorCode::local_store;
}

/// Run `sql` on the station store, calling `row` for each result row. `bind` binds
/// parameters. A store failure becomes ErrorCode::local_store naming the file.
Status for_each_local(db::Database& local, const std::string& sql, const std::function<void(db::Statement&)>& bind,
                      const std::function<Status(const db::Statement&)>& row);

/// A central column appended to the carried ones (e.g. samples.run_month), one value per row.
struct ExtraColumn {
  std::string name;
  std::string sql_type;       ///< e.g. "date", "bigint"
  std::vector<Param> values;  ///< one per row
};

/// INSERT the rows of `table` (carried columns, then `extras`) in one statement (one
/// array per column, unnest). `tail` follows it, e.g. "ON CONFLICT DO NOTHING" or
/// "RETURNING id". Returns the server's rows (RETURNING) — affected() counts.
Result<Rows> insert_rows(Context& cx, const SyncTable& table, const std::vector<Row>& rows,
                         const std::vector<ExtraColumn>& extras = {}, std::string_view tail = {});

/// Central ids by text key: `sql` returns (key text, id) for the keys in $1::text[].
/// Keys are sent in chunks (at most kKeysPerQuery per statement).
Result<std::map<std::string, std::int64_t>> central_ids(Connection& c, const std::string& sql,
                                                        const std::vector<std::string>& keys);
inline constexpr std::size_t kKeysPerQuery = 5000;

/// Phases (see sync.hpp "What is synced when").
Status sync_shared_rows(Context& cx);   ///< stations, lots, devices
Status sync_runs(Context& cx);          ///< finished runs with their rows
Status sync_fits(Context& cx);          ///< fits and fit_runs
Status sync_parameters(Context& cx);    ///< run_parameters
Status sync_exports(Context& cx);       ///< coefficient_sets
Status sync_firmware_loads(Context& cx);  ///< firmware_loads (by guid)

}  // namespace ats::db::central::detail
