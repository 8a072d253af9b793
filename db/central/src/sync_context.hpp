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

/// A write of one transaction failed with `e`: roll the transaction back; an error that
/// stops the sync is returned, any other refuses `key` (a `what`, e.g. "export") with
/// e's message and the sync goes on ({}).
inline Status roll_back_and_refuse(Context& cx, const Error& e, std::string what, std::string key) {
  cx.central.rollback();
  if (stops_sync(e)) return std::unexpected(e);
  cx.refuse(std::move(what), std::move(key), e.message);
  return {};
}

/// Writes `batch` in one transaction: `write(batch)` begins, writes, commits (and counts
/// what it wrote) and returns its first failure. On a failure the transaction is rolled
/// back and `forget(item)` drops the central ids recorded for each item; an error that
/// stops the sync is returned; otherwise a batch of several is written again one item per
/// transaction, so that only the failing items are refused, and a single item is handed
/// to `refuse(item, error)`.
template <class Item, class Write, class Forget, class Refuse>
Status write_batch_or_each(Context& cx, const std::vector<const Item*>& batch, const Write& write,
                           const Forget& forget, const Refuse& refuse) {
  if (batch.empty()) return {};
  Status written = write(batch);
  if (written) return {};
  cx.central.rollback();
  for (const Item* item : batch) forget(*item);
  if (stops_sync(written.error())) return written;
  if (batch.size() > 1) {
    for (const Item* item : batch)
      if (auto s = write_batch_or_each(cx, std::vector<const Item*>{item}, write, forget, refuse); !s) return s;
    return {};
  }
  refuse(*batch.front(), written.error());
  return {};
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
