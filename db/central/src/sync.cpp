// sync.cpp — sync_store(): the phases in order, and the helpers they share
// (see ats/db/central/sync.hpp).
#include "ats/db/central/sync.hpp"

#include "ats/db/central/migrations.hpp"
#include "sync_context.hpp"

#include <chrono>

namespace ats::db::central {
namespace detail {

Status for_each_local(db::Database& local, const std::string& sql, const std::function<void(db::Statement&)>& bind,
                      const std::function<Status(const db::Statement&)>& row) {
  auto st = db::Statement::prepare(local, sql);
  if (!st) return std::unexpected(Error{ErrorCode::local_store, local.path().string() + ": " + st.error().message, {}});
  if (bind) bind(st.value());
  while (st.value().step_row()) {
    if (auto s = row(st.value()); !s) return s;
  }
  if (!st.value().status())
    return std::unexpected(
        Error{ErrorCode::local_store, local.path().string() + ": " + st.value().status().error().message, {}});
  return {};
}

Result<Rows> insert_rows(Context& cx, const SyncTable& table, const std::vector<Row>& rows,
                         const std::vector<ExtraColumn>& extras, std::string_view tail) {
  std::string cols, arrays;
  std::vector<Param> params;
  int n = 0;
  auto add = [&](std::string_view name, std::string_view type, std::vector<Param> values) {
    cols += (cols.empty() ? "" : ", ") + std::string(name);
    arrays += (arrays.empty() ? "" : ", ") + ("$" + std::to_string(++n) + "::" + std::string(type) + "[]");
    params.push_back(array_literal(values));
  };
  for (std::size_t i = 0; i < table.columns.size(); ++i) {
    const SyncColumn& c = table.columns[i];
    std::vector<Param> values;
    values.reserve(rows.size());
    for (const Row& r : rows) {
      auto t = central_text(c, r[i], cx.maps);
      if (!t) return std::unexpected(Error{t.error().code, std::string(table.name) + "." + t.error().message, {}});
      values.push_back(std::move(*t));
    }
    add(c.name, sql_type(c.type), std::move(values));
  }
  for (const auto& e : extras) add(e.name, e.sql_type, e.values);
  const std::string sql = "INSERT INTO " + std::string(table.name) + " (" + cols + ") SELECT * FROM unnest(" + arrays +
                          ") " + std::string(tail);
  return cx.central.query(sql, params);
}

Result<std::map<std::string, std::int64_t>> central_ids(Connection& c, const std::string& sql,
                                                        const std::vector<std::string>& keys) {
  std::map<std::string, std::int64_t> out;
  for (std::size_t from = 0; from < keys.size(); from += kKeysPerQuery) {
    std::vector<Param> chunk(keys.begin() + static_cast<std::ptrdiff_t>(from),
                             keys.begin() + static_cast<std::ptrdiff_t>(std::min(keys.size(), from + kKeysPerQuery)));
    auto rows = c.query(sql, {array_literal(chunk)});
    if (!rows) return std::unexpected(rows.error());
    for (int r = 0; r < rows.value().size(); ++r) out[rows.value().text(r, 0)] = rows.value().integer(r, 1);
  }
  return out;
}

}  // namespace detail

Result<SyncReport> sync_store(db::Database& local, Connection& central, const SyncOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (auto s = require_schema(central); !s) return std::unexpected(s.error());
  SyncReport report;
  report.local = local.path().string();
  report.central = central.describe();
  detail::Context cx{local, central, options, report, {}, false, std::nullopt, {}, {}, {}};

  auto who = central.query(
      "SELECT ats_is_station_login(), ats_login_station(), (SELECT name FROM stations WHERE id = ats_login_station())");
  if (!who) return std::unexpected(who.error());
  cx.station_login = who.value().text(0, 0) == "t";
  cx.login_station = who.value().opt_integer(0, 1);
  report.login_station = who.value().text(0, 2);
  if (cx.station_login && !cx.login_station) {
    return std::unexpected(Error{ErrorCode::auth,
                                 central.describe() + ": login " + central.user() +
                                     " is a station login but writes for no station yet: run `ats central grant " +
                                     central.user() + " --station NAME` as the store's owner",
                                 {}});
  }

  // One read transaction: the station store as it is now, whatever a run writes meanwhile.
  if (auto s = local.exec("BEGIN"); !s)
    return std::unexpected(Error{ErrorCode::local_store, s.error().message, {}});
  Status s = detail::sync_shared_rows(cx);
  if (s) s = detail::sync_runs(cx);
  if (s) s = detail::sync_fits(cx);
  if (s) s = detail::sync_parameters(cx);
  if (s) s = detail::sync_exports(cx);
  if (s) s = detail::sync_firmware_loads(cx);
  (void)local.exec("COMMIT");
  if (!s) return std::unexpected(s.error());
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

}  // namespace ats::db::central
