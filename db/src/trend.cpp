// trend.cpp — parameter series by device / lot / station (see ats/db/trend.hpp).
#include "ats/db/trend.hpp"

#include "ats/db/names.hpp"
#include "ats/db/statement.hpp"
#include "sql_util.hpp"

#include <string>
#include <unordered_map>

namespace ats::db {
namespace {

const char* scope_word(TrendScope s) {
  switch (s) {
    case TrendScope::device: return "device";
    case TrendScope::lot: return "lot";
    case TrendScope::station: return "station";
    case TrendScope::all: return "store";
  }
  return "?";
}

// The WHERE fragment for the scope and the filters; ?1 = name, ?2 = since,
// ?3 = key, ?4 = lot filter, ?5 = station filter (NULL = unused).
std::string where_clause(const TrendQuery& q, bool with_name) {
  std::string w = with_name ? "p.name = ?1" : "1";
  w += " AND (?2 IS NULL OR r.started_at >= ?2)";
  switch (q.scope) {
    case TrendScope::device: w += " AND d.serial = ?3"; break;
    case TrendScope::lot: w += " AND l.name = ?3"; break;
    case TrendScope::station: w += " AND st.name = ?3"; break;
    case TrendScope::all: break;
  }
  w += " AND (?4 IS NULL OR l.name = ?4) AND (?5 IS NULL OR st.name = ?5)";
  return w;
}

// FROM clause per scope. CROSS JOIN fixes SQLite's join order so the selective
// key is looked up first (lot -> its devices -> ix_run_parameters_device;
// station -> ix_runs_station -> the run's rows by primary key); without it the
// planner scans every row of the parameter (measured 12 ms vs <1 ms per lot).
std::string from_clause(TrendScope scope) {
  switch (scope) {
    case TrendScope::device:
      return " FROM devices d CROSS JOIN run_parameters p ON p.device_id = d.id"
             " JOIN runs r ON r.id = p.run_id"
             " LEFT JOIN lots l ON l.id = d.lot_id"
             " LEFT JOIN stations st ON st.id = r.station_id";
    case TrendScope::lot:
      return " FROM lots l CROSS JOIN devices d ON d.lot_id = l.id"
             " CROSS JOIN run_parameters p ON p.device_id = d.id"
             " JOIN runs r ON r.id = p.run_id"
             " LEFT JOIN stations st ON st.id = r.station_id";
    case TrendScope::station:
      return " FROM stations st CROSS JOIN runs r ON r.station_id = st.id"
             " CROSS JOIN run_parameters p ON p.run_id = r.id"
             " JOIN devices d ON d.id = p.device_id"
             " LEFT JOIN lots l ON l.id = d.lot_id";
    case TrendScope::all:
      break;
  }
  return " FROM run_parameters p"
         " JOIN devices d ON d.id = p.device_id"
         " JOIN runs r ON r.id = p.run_id"
         " LEFT JOIN lots l ON l.id = d.lot_id"
         " LEFT JOIN stations st ON st.id = r.station_id";
}

void bind_common(Statement& st, const TrendQuery& q) {
  st.bind(1, q.parameter);
  if (q.since_utc) st.bind(2, *q.since_utc); else st.bind_null(2);
  st.bind(3, q.key);
  if (!q.lot_filter.empty()) st.bind(4, q.lot_filter); else st.bind_null(4);
  if (!q.station_filter.empty()) st.bind(5, q.station_filter); else st.bind_null(5);
}

// not_found when the device / lot / station of the query does not exist.
Status check_key(Database& db, const TrendQuery& q) {
  if (q.scope == TrendScope::all) return {};
  if (q.key.empty()) {
    return std::unexpected(Error{ErrorCode::invalid_argument,
                                 std::string("trend query: empty ") + scope_word(q.scope) + " name"});
  }
  const char* sql = q.scope == TrendScope::device ? "SELECT 1 FROM devices WHERE serial = ?"
                    : q.scope == TrendScope::lot  ? "SELECT 1 FROM lots WHERE name = ?"
                                                  : "SELECT 1 FROM stations WHERE name = ?";
  auto st = Statement::prepare(db, sql);
  if (!st) return std::unexpected(detail::in_file(db, "trend", st.error()));
  st.value().bind(1, q.key);
  if (st.value().step_row()) return {};
  if (!st.value().status()) return std::unexpected(detail::in_file(db, "trend", st.value().status().error()));
  const NameKind kind = q.scope == TrendScope::device ? NameKind::device
                        : q.scope == TrendScope::lot  ? NameKind::lot
                                                      : NameKind::station;
  return std::unexpected(name_not_found(db, kind, q.key));
}

}  // namespace

Result<std::vector<std::string>> available_parameters(Database& db, const TrendQuery& q) {
  if (auto s = check_key(db, q); !s) return std::unexpected(s.error());
  auto st = Statement::prepare(
      db, std::string("SELECT DISTINCT p.name") + from_clause(q.scope) + " WHERE " + where_clause(q, false) +
              " ORDER BY p.name");
  if (!st) return std::unexpected(detail::in_file(db, "trend parameters", st.error()));
  bind_common(st.value(), q);
  std::vector<std::string> names;
  while (st.value().step_row()) names.push_back(st.value().column_text(0));
  if (!st.value().status()) return std::unexpected(detail::in_file(db, "trend parameters", st.value().status().error()));
  return names;
}

Result<std::vector<TrendPoint>> parameter_series(Database& db, const TrendQuery& q) {
  if (q.parameter.empty()) {
    return std::unexpected(Error{ErrorCode::invalid_argument, "trend query: empty parameter name"});
  }
  if (auto s = check_key(db, q); !s) return std::unexpected(s.error());
  auto st = Statement::prepare(
      db, std::string("SELECT r.id, r.guid, d.id, d.serial, d.model, coalesce(l.name, ''),"
                      " coalesce(st.name, ''), r.started_at, p.value, p.sigma, p.unit") +
              from_clause(q.scope) + " WHERE " + where_clause(q, true) +
              " ORDER BY r.started_at, r.id, d.serial");
  if (!st) return std::unexpected(detail::in_file(db, "trend series", st.error()));
  bind_common(st.value(), q);
  std::vector<TrendPoint> points;
  std::unordered_map<RowId, int> index_of_device;
  while (st.value().step_row()) {
    const Statement& s = st.value();
    TrendPoint p;
    p.run_id = s.column_int(0);
    p.guid = s.column_text(1);
    p.device_id = s.column_int(2);
    p.serial = s.column_text(3);
    p.model = s.column_text(4);
    p.lot = s.column_text(5);
    p.station = s.column_text(6);
    p.started_at_utc = s.column_text(7);
    p.value = s.column_double(8);
    p.sigma = s.column_optional_double(9);
    p.unit = s.column_text(10);
    p.device_run_index = ++index_of_device[p.device_id];
    points.push_back(std::move(p));
  }
  if (!st.value().status()) return std::unexpected(detail::in_file(db, "trend series", st.value().status().error()));
  if (points.empty()) {
    // Distinguish "no such parameter here" (an error) from "nothing since DATE".
    TrendQuery any_time = q;
    any_time.since_utc.reset();
    auto names = available_parameters(db, any_time);
    if (!names) return std::unexpected(names.error());
    bool known = false;
    for (const auto& n : names.value()) known = known || n == q.parameter;
    if (!known) {
      return std::unexpected(Error{ErrorCode::not_found,
                                   parameter_not_found_message(q.parameter, scope_word(q.scope), q.key,
                                                               db.path().string(), names.value())});
    }
  }
  return points;
}

Result<std::string> device_model(Database& db, const std::string& serial) {
  auto st = Statement::prepare(db, "SELECT model FROM devices WHERE serial = ?");
  if (!st) return std::unexpected(detail::in_file(db, "device model", st.error()));
  st.value().bind(1, serial);
  if (st.value().step_row()) return st.value().column_text(0);
  if (!st.value().status()) return std::unexpected(detail::in_file(db, "device model", st.value().status().error()));
  return std::unexpected(name_not_found(db, NameKind::device, serial));
}

}  // namespace ats::db
