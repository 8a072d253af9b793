// runs.cpp — runs and the devices taking part in them.
#include "ats/version.h"
#include "ats/db/names.hpp"
#include "ats/db/repository.hpp"
#include "ats/db/leases.hpp"

#include "sql_util.hpp"

#include <functional>

namespace ats::db {

using detail::in_file;
using detail::Savepoint;

namespace {

constexpr std::string_view kRunSelect =
    "SELECT r.id, r.guid, r.station_id, coalesce(st.name, ''), r.operator, r.plan_path, "
    "r.plan_toml, r.status, r.software_version, r.started_at, r.ended_at, r.notes "
    "FROM runs r LEFT JOIN stations st ON st.id = r.station_id ";

RunRecord read_run(const Statement& st) {
  RunRecord r;
  r.id = st.column_int(0);
  r.guid = st.column_text(1);
  r.station_id = st.column_optional_int(2);
  r.station = st.column_text(3);
  r.operator_name = st.column_text(4);
  r.plan_path = st.column_text(5);
  r.plan_toml = st.column_text(6);
  r.status = parse_run_status(st.column_text(7)).value_or(RunStatus::running);
  r.software_version = st.column_text(8);
  r.started_at_utc = st.column_text(9);
  if (!st.column_is_null(10)) r.ended_at_utc = st.column_text(10);
  r.notes = st.column_text(11);
  return r;
}

template <class Bind>
Result<std::vector<RunRecord>> query_runs(Database& db, std::string_view tail, Bind bind) {
  return detail::query_rows<RunRecord>(db, std::string(kRunSelect) + std::string(tail), "read runs", bind, read_run);
}

/// The one run of `r`; `not_found` is the error when there is none.
Result<RunRecord> single_run(Result<std::vector<RunRecord>> r, const std::function<Error()>& not_found) {
  if (!r) return std::unexpected(r.error());
  if (r.value().empty()) return std::unexpected(not_found());
  return std::move(r.value().front());
}

}  // namespace

Result<RunRef> create_run(Database& db, const NewRun& run) {
  Savepoint sp(db);
  if (!sp.status()) return std::unexpected(sp.status().error());
  auto station_id = detail::id_unless_empty(run.station, [&](std::string_view name) { return upsert_station(db, name); });
  if (!station_id) return std::unexpected(station_id.error());
  auto st = Statement::prepare(
      db, "INSERT INTO runs(guid, station_id, operator, plan_path, plan_toml, status, "
          "software_version, started_at, notes) VALUES (?, ?, ?, ?, ?, 'running', ?, ?, ?) "
          "RETURNING id");
  if (!st) return std::unexpected(st.error());
  RunRef ref{0, generate_guid_v4()};
  st.value().bind(1, ref.guid);
  st.value().bind(2, station_id.value());
  st.value().bind(3, run.operator_name);
  st.value().bind(4, run.plan_path);
  st.value().bind(5, run.plan_toml);
  st.value().bind(6, run.software_version.empty() ? std::string_view(ats_software_version())
                                                   : std::string_view(run.software_version));
  st.value().bind(7, run.started_at_utc.empty() ? utc_now_iso8601() : run.started_at_utc);
  st.value().bind(8, run.notes);
  if (!st.value().step_row()) return std::unexpected(in_file(db, "create run", st.value().status().error()));
  ref.id = st.value().column_int(0);
  st.value().reset();
  if (auto s = sp.release(); !s) return std::unexpected(s.error());
  return ref;
}

Status set_run_status(Database& db, RowId run_id, RunStatus status, std::string_view ended_at_utc) {
  auto st = Statement::prepare(db, "UPDATE runs SET status = ?, ended_at = ? WHERE id = ?");
  if (!st) return std::unexpected(st.error());
  st.value().bind(1, to_string(status));
  if (status == RunStatus::running) {
    st.value().bind_null(2);
  } else {
    st.value().bind(2, ended_at_utc.empty() ? utc_now_iso8601() : std::string(ended_at_utc));
  }
  st.value().bind(3, run_id);
  if (auto s = st.value().run(); !s) return std::unexpected(in_file(db, "set run status", s.error()));
  if (db.changes() == 0) {
    return std::unexpected(id_not_found(db, "run", "runs", run_id));
  }
  return {};
}

Result<int> mark_interrupted_runs(Database& db, std::string_view station) {
  // A run whose lease a live process holds is running, not interrupted.
  auto live = active_leases(db);
  if (!live) return std::unexpected(live.error());
  const double now = unix_now_s();
  std::vector<RowId> keep;
  for (const auto& l : live.value())
    if (!lease_is_stale(l, now)) keep.push_back(l.run_id);
  auto st = Statement::prepare(
      db, "UPDATE runs SET status = 'interrupted', ended_at = ?1 WHERE status = 'running' AND "
          "(?2 = '' OR station_id = (SELECT id FROM stations WHERE name = ?2)) AND "
          "id NOT IN (SELECT value FROM json_each(?3))");
  if (!st) return std::unexpected(st.error());
  std::string ids = "[";
  for (std::size_t i = 0; i < keep.size(); ++i) ids += (i ? "," : "") + std::to_string(keep[i]);
  ids += "]";
  st.value().bind(1, utc_now_iso8601());
  st.value().bind(2, station);
  st.value().bind(3, ids);
  if (auto s = st.value().run(); !s) return std::unexpected(in_file(db, "mark interrupted runs", s.error()));
  return db.changes();
}

Result<RunRecord> find_run(Database& db, RowId run_id) {
  return single_run(query_runs(db, "WHERE r.id = ?", [&](Statement& s) { s.bind(1, run_id); }),
                    [&] { return id_not_found(db, "run", "runs", run_id); });
}

Result<RunRecord> find_run_by_guid(Database& db, std::string_view guid) {
  return single_run(query_runs(db, "WHERE r.guid = ?", [&](Statement& s) { s.bind(1, guid); }), [&] {
    return Error{ErrorCode::not_found, "run with GUID '" + std::string(guid) + "' not found in " + db.path().string()};
  });
}

Result<std::vector<RunRecord>> list_runs_for_device(Database& db, RowId device_id) {
  return query_runs(db,
                    "JOIN run_devices rd ON rd.run_id = r.id WHERE rd.device_id = ? "
                    "ORDER BY r.started_at, r.id",
                    [&](Statement& s) { s.bind(1, device_id); });
}

Result<std::vector<RunRecord>> list_runs_for_lot(Database& db, std::string_view lot) {
  return query_runs(db,
                    "WHERE r.id IN (SELECT rd.run_id FROM run_devices rd "
                    "  JOIN devices d ON d.id = rd.device_id JOIN lots l ON l.id = d.lot_id "
                    "  WHERE l.name = ?) ORDER BY r.started_at, r.id",
                    [&](Statement& s) { s.bind(1, lot); });
}

Result<std::vector<RunRecord>> list_runs_for_station(Database& db, std::string_view station) {
  return query_runs(db, "WHERE st.name = ? ORDER BY r.started_at, r.id",
                    [&](Statement& s) { s.bind(1, station); });
}

Status add_run_device(Database& db, const RunDevice& rd) {
  auto st = Statement::prepare(
      db, "INSERT INTO run_devices(run_id, device_id, slot, channel, load_ohm) VALUES (?, ?, ?, ?, ?) "
          "ON CONFLICT(run_id, device_id) DO UPDATE SET slot = coalesce(excluded.slot, slot), "
          "channel = coalesce(excluded.channel, channel), load_ohm = coalesce(excluded.load_ohm, load_ohm)");
  if (!st) return std::unexpected(st.error());
  st.value().bind(1, rd.run_id);
  st.value().bind(2, rd.device_id);
  st.value().bind(3, rd.slot);
  st.value().bind(4, rd.channel);
  st.value().bind(5, rd.load_ohm);
  if (auto s = st.value().run(); !s) {
    return std::unexpected(in_file(db, "add device " + std::to_string(rd.device_id) + " to run " + std::to_string(rd.run_id), s.error()));
  }
  return {};
}

Result<std::vector<RunDevice>> list_run_devices(Database& db, RowId run_id) {
  return detail::query_rows<RunDevice>(
      db, "SELECT run_id, device_id, slot, channel, load_ohm FROM run_devices WHERE run_id = ? ORDER BY device_id",
      "read run devices", [&](Statement& s) { s.bind(1, run_id); },
      [](const Statement& s) {
        return RunDevice{s.column_int(0), s.column_int(1), s.column_optional_int(2), s.column_optional_int(3),
                         s.column_optional_double(4)};
      });
}

}  // namespace ats::db
